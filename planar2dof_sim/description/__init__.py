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
The arm as a URDF describes it, in neutral terms the model builder consumes (no ROS).

:mod:`.urdf_reader` turns the URDF of a serial chain into the :mod:`.arm` description: one
body per movable joint with every link fixed to it merged in (mass, centre of mass and
inertia by the parallel-axis theorem, visuals moved into its frame), the joints with their
origins, axes and limits, and the end-effector point. :mod:`.mass_properties` holds the
rigid-body arithmetic it uses (rotations from roll-pitch-yaw, combining inertias, the
validity of an inertia tensor, the inertia-equivalent box).
"""
