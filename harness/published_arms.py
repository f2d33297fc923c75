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
Published arm URDFs the tests and benchmarks load: example-robot-data's (PyPI, test-only).

The wheel ships no importable module, only files under its cmeel prefix; they are found
through the installed distribution's file list.
"""

import importlib.metadata
from pathlib import Path


def published_urdf(suffix):
    """
    Return the path of an example-robot-data URDF, or None when the package is not installed.

    :param suffix: the end of its path, e.g. ``ur_description/urdf/ur5_robot.urdf``
    """
    try:
        distribution = importlib.metadata.distribution('example-robot-data')
    except importlib.metadata.PackageNotFoundError:
        return None
    files = [f for f in distribution.files or () if str(f).endswith(suffix)]
    return Path(distribution.locate_file(files[0])) if files else None


def published_ur5():
    """Return the path of example-robot-data's ur5_robot.urdf (None: not installed)."""
    return published_urdf('ur_description/urdf/ur5_robot.urdf')
