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
A URDF arm and its compliance assembled into the bond-graph chain (:mod:`..model`).

Each URDF body becomes a :class:`~planar2dof_sim.model.rigid_link.RigidLink` whose body
frame has its origin at the centre of mass and the axes of the URDF link frame, with the
full inertia tensor in them. Its two MTF ports are joint frames fixed in the body, each with
its z along the joint axis: the proximal port at the link frame's origin (where the URDF puts
the child end of the joint), the distal port at the next joint's origin, moved back by that
joint's spring gap along its axis (at rest, unloaded, the arm then sits where the URDF puts
it). The last body's distal port is the end effector (:attr:`ArmDescription.tip`). Each
URDF joint becomes a :class:`~planar2dof_sim.model.joint.FlexibleJoint` with the springs and
dampers of its compliance, end stops at the URDF's position limits and the URDF's effort
limit.

At zero joint angle the child's port frame is the parent's: both are the URDF joint frame
turned so that z is the joint axis, so the model's joint angle is the URDF's.
"""

import math

import numpy as np
from scipy.spatial.transform import Rotation

from ..model.chain import SerialChain
from ..model.elements import ModulatedTransformer
from ..model.joint import EndStop, FlexibleJoint, FREE
from ..model.rigid_link import Ground, RigidLink

Z_AXIS = np.array([0.0, 0.0, 1.0])


def axis_frame(axis):
    """
    Return a rotation R with R·z = ``axis``: the joint frame's axes turned onto the axis.

    The smallest such rotation (about z × axis); the identity, exactly, for the z axis.

    :param axis: unit joint axis, joint frame
    :return: 3×3 rotation matrix (axis frame to joint frame)
    """
    axis = np.asarray(axis, dtype=float)
    turn = np.cross(Z_AXIS, axis)
    sine = np.linalg.norm(turn)
    if sine == 0.0:
        # Parallel: no rotation, or a half turn about x for −z.
        return np.eye(3) if axis[2] > 0.0 else np.diag([1.0, -1.0, -1.0])
    return Rotation.from_rotvec(turn / sine * math.atan2(sine, axis[2])).as_matrix()


def _joint_port(joint, gap, com):
    """Return the parent-side MTF of a joint: its frame in the parent body, less the gap."""
    rotation = joint.rotation @ axis_frame(joint.axis)
    origin = joint.position - gap * (rotation @ Z_AXIS)
    return origin - com, rotation


def damping_from_ratio(compliance, body, axis):
    """
    Return the joint's (damping, tilt damping) with those not given from its damping ratio.

    c = 2ζ√(k·m) along each axis, m the child body's mass; c = 2ζ√(k_t·J) about the joint
    frame's x and y, J the child body's inertia about those axes through the joint point.

    :param body: the joint's child :class:`~planar2dof_sim.description.arm.Body`
    :param axis: the joint axis in the child's link frame
    :return: (damping (x, y, z) [N·s/m], tilt damping (x, y) [N·m·s/rad])
    """
    ratio = compliance.damping_ratio
    damping = compliance.damping or tuple(
        2.0 * ratio * math.sqrt(k * body.mass) for k in compliance.stiffness)
    if compliance.tilt_damping is not None:
        return damping, compliance.tilt_damping
    r = body.com  # the centre of mass from the joint point (the link frame's origin)
    about_point = body.inertia + body.mass * (r @ r * np.eye(3) - np.outer(r, r))
    frame = axis_frame(axis)
    inertia_xy = [frame[:, k] @ about_point @ frame[:, k] for k in (0, 1)]
    return damping, tuple(2.0 * ratio * math.sqrt(k * j)
                          for k, j in zip(compliance.tilt_stiffness, inertia_xy))


def _end_stop(joint, compliance):
    if joint.kind != 'revolute' or (joint.lower is None and joint.upper is None):
        return FREE
    return EndStop(-math.inf if joint.lower is None else joint.lower,
                   math.inf if joint.upper is None else joint.upper,
                   compliance.end_stop_stiffness, compliance.end_stop_damping)


def compliant_chain(description, compliance, gravity):
    """
    Return the :class:`~planar2dof_sim.model.chain.SerialChain` of a URDF arm.

    :param description: :class:`~planar2dof_sim.description.urdf_reader.ArmDescription`
    :param compliance: one :class:`~planar2dof_sim.description.compliance.JointCompliance`
        per joint, base first
    :param gravity: gravitational acceleration along −z of the world (the root link's
        frame) [m/s²]
    """
    if len(compliance) != len(description.joints):
        raise ValueError(f'{len(compliance)} joint compliances for the '
                         f'{len(description.joints)} joints of {description.name}')
    gravity_w = np.array([0.0, 0.0, -float(gravity)])
    joints = description.joints
    position, rotation = _joint_port(joints[0], compliance[0].gap, np.zeros(3))
    ground = Ground(position, rotation)
    links = []
    for i, body in enumerate(description.bodies):
        proximal = ModulatedTransformer(-body.com, axis_frame(joints[i].axis))
        if i + 1 < len(joints):
            distal = ModulatedTransformer(*_joint_port(joints[i + 1], compliance[i + 1].gap,
                                                       body.com))
        else:
            distal = ModulatedTransformer(description.tip - body.com)
        links.append(RigidLink(body.name, body.mass, body.inertia, proximal, distal, gravity_w))
    flexible = []
    for joint, body, c in zip(joints, description.bodies, compliance):
        damping, tilt_damping = damping_from_ratio(c, body, joint.axis)
        flexible.append(FlexibleJoint(joint.name, c.stiffness, damping, c.tilt_stiffness,
                                      tilt_damping, c.gap, _end_stop(joint, c),
                                      math.inf if joint.effort is None else joint.effort))
    return SerialChain(links, flexible, ground)
