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
Studies of many offline runs: gain sweeps, Monte Carlo and tuning (no ROS).

:mod:`.spec` reads and checks a study's YAML, :mod:`.sampling` turns it into samples,
:mod:`.evaluate` runs one sample into one row, :mod:`.engine` runs them on Dask
distributed, :mod:`.store` writes the table as rows finish (and resumes), :mod:`.figures`
draws it; :mod:`.sweep` and :mod:`.tune` are the executables.
"""
