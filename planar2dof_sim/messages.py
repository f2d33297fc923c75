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
The plant's per-step messages, built as CDR bytes from the chain's outputs.

One :class:`StepMessages` per run holds a fixed-layout encoder per topic (see
:mod:`planar2dof_sim.cdr`): the joint names, frames and link count do not change during a
run. Each method returns the bytes of one message of control step stamped ``sec``,
``nanosec`` (sim time), ready for ``Publisher.publish``. Units and frames are the topic
table's (:mod:`planar2dof_sim.interface`).
"""

import numpy as np

from . import cdr
from .interface import ENERGY_FIELDS

#: Frame of the world-fixed outputs (poses, end effector).
WORLD_FRAME = 'world'


class StepMessages:
    """
    Encoders of the plant's per-step topics for one arm.

    :param joint_names: joints in chain order (one link per joint)
    """

    def __init__(self, joint_names):
        n_links = len(joint_names)
        self._joint_state = cdr.joint_state(joint_names)
        self._clock = cdr.clock()
        self._poses = cdr.pose_array(n_links, WORLD_FRAME)
        self._momenta = cdr.float64_multi_array(('link', 'component'), (n_links, 3))
        self._tip = cdr.point_stamped(WORLD_FRAME)
        self._energy = cdr.float64_multi_array(('sample', 'value'), (1, len(ENERGY_FIELDS)))
        self._wrenches = [cdr.wrench_stamped(name) for name in joint_names]

    def joint_state(self, sec, nanosec, outputs, efforts):
        """
        Return /joint_states: angles [rad], rates [rad/s] and applied efforts [N·m].

        :param outputs: :class:`~planar2dof_sim.model.chain.ChainOutputs` of the step
        :param efforts: torque applied per joint [N·m]
        """
        return self._joint_state.pack(sec, nanosec, *outputs.joint_angles.tolist(),
                                      *outputs.joint_rates.tolist(), *efforts)

    def clock(self, sec, nanosec):
        """Return /clock of the step."""
        return self._clock.pack(sec, nanosec)

    def link_poses(self, sec, nanosec, outputs):
        """Return /link_poses: each link's centre of mass [m] and orientation, frame world."""
        # ROS orders a quaternion x, y, z, w; the model keeps w first.
        rows = np.hstack((outputs.cm_positions, outputs.link_orientations[:, (1, 2, 3, 0)]))
        return self._poses.pack(sec, nanosec, *rows.ravel().tolist())

    def link_momenta(self, outputs):
        """Return /link_momenta: rows (px, py, pz) per link, world frame [kg·m/s]."""
        return self._momenta.pack(*outputs.link_momenta.ravel().tolist())

    def end_effector(self, sec, nanosec, outputs):
        """Return /end_effector: the tip of the last link, frame world [m]."""
        return self._tip.pack(sec, nanosec, *outputs.end_effector.tolist())

    def energy(self, outputs):
        """Return /energy: the ENERGY_FIELDS entries of the outputs [J, W]."""
        return self._energy.pack(*(float(getattr(outputs, name)) for name in ENERGY_FIELDS))

    def reaction(self, joint, sec, nanosec, outputs):
        """
        Return /jointN/reaction: the wrench of joint ``joint`` (0-based) on its child.

        Force [N] and torque [N·m], in the frame of that joint.
        """
        return self._wrenches[joint].pack(sec, nanosec, *outputs.reaction_forces[joint].tolist(),
                                          *outputs.reaction_torques[joint].tolist())
