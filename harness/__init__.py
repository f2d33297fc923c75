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

"""
What the tests and the benchmarks share: node-set runs, references, bag and process helpers.

``test/`` cannot be a package (its name is the standard library's ``test``), so what both
``test/`` and ``bench/`` import lives here, at the repository root: pytest finds it through
``pythonpath`` in setup.cfg, ``python -m bench.…`` from the root. It may import
planar2dof_sim; planar2dof_sim never imports it, and it is not installed (setup.py).

- :mod:`harness.node_set`: the node set as separate processes, and what its bag holds;
- :mod:`harness.references`: physics references written independently of the model;
- :mod:`harness.bag_checks`: a bag read back with rosbags, messages compared field by field;
- :mod:`harness.subprocess_lines`: a child process whose output lines a thread collects.
"""
