# Copyright 2026 The planar2dof_sim Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""README documents every topic and every parameter the code defines."""

from pathlib import Path

from planar2dof_sim import interface, params

README = (Path(__file__).resolve().parents[1] / 'README.md').read_text()


def test_every_topic_is_in_the_readme_table():
    """Prove each topic of the interface table has a README row (root namespace) and type."""
    for topic in interface.all_topics(2):
        name = interface.resolve(topic.name)
        assert f'| `{name}` | `{topic.type_name}` |' in README, name


def test_every_parameter_is_in_the_readme():
    """Prove each schema parameter is named in README's parameter table."""
    missing = [name for name in params.SCHEMA
               if not any(form in README for form in (
                   f'| {name} |', f'| {name} /', f'/ {name} |', f'/ {name.split(".")[-1]} |'))]
    assert not missing, missing
