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
Bond-graph elements of the multibond model, each with its constitutive law.

Vectors are numpy arrays of shape (3,). Efforts are forces [N] or torques [N·m], flows are
velocities [m/s] or angular velocities [rad/s]; the frame a vector is expressed in is named
where it matters (``w`` world, ``b`` body, ``j`` joint frame).
"""

import numpy as np


def skew(v):
    """
    Return the cross-product matrix [v×] of a 3-vector.

    :param v: 3-vector
    :return: 3×3 matrix with ``skew(v) @ u == cross(v, u)``
    """
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def cross(a, b):
    """Return the cross product of two 3-vectors (cheaper than np.cross for one pair)."""
    return np.array([a[1] * b[2] - a[2] * b[1],
                     a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


class TranslationalInertia:
    """
    I element on the translational multibond: flow v = p / m.

    :param mass: body mass [kg]
    """

    def __init__(self, mass):
        self.mass = float(mass)

    def flow(self, momentum):
        """Return the centre-of-mass velocity [m/s] for a momentum p [kg·m/s]."""
        return momentum / self.mass

    def energy(self, momentum):
        """Return the kinetic co-energy p·p / 2m [J]."""
        return float(momentum @ momentum) / (2.0 * self.mass)


class RotationalInertia:
    """
    I element on the rotational multibond, body frame: flow ω_b = J⁻¹ h_b.

    :param principal_moments: principal moments of inertia about the body axes [kg·m²]
    """

    def __init__(self, principal_moments):
        self.moments = np.asarray(principal_moments, dtype=float)
        self.inverse_moments = 1.0 / self.moments

    def flow(self, angular_momentum_b):
        """Return the body angular velocity ω_b [rad/s] for h_b [kg·m²/s]."""
        return angular_momentum_b * self.inverse_moments

    def energy(self, angular_momentum_b):
        """Return the rotational kinetic energy ½ h·J⁻¹h [J]."""
        return 0.5 * float(angular_momentum_b @ (angular_momentum_b * self.inverse_moments))


class EulerJunctionStructure:
    """
    Gyrator ring modulated by ω that closes Euler's equations in the body frame.

    The rotational I element sees the effort τ_b − ω_b × h_b, so that ḣ_b = τ_b − ω_b × h_b.
    The structure is power-conserving: (ω × h)·ω = 0.
    """

    @staticmethod
    def gyroscopic_effort(omega_b, angular_momentum_b):
        """Return ω_b × h_b [N·m], the effort the junction structure takes from τ_b."""
        return cross(omega_b, angular_momentum_b)


class ModulatedTransformer:
    """
    MTF from a body's centre of mass to a point fixed in the body.

    Flow: v_point = v_cm + ω × r. Effort (the transpose): a force F at the point acts on the
    body as F at the centre of mass plus the torque r × F. ``r`` is the lever arm in the world
    frame, r_w = R · r_b, so the modulation is the body orientation.

    :param offset_b: point position relative to the centre of mass, body frame [m]
    """

    def __init__(self, offset_b):
        self.offset_b = np.asarray(offset_b, dtype=float)

    def lever_arm(self, rotation):
        """Return r_w = R · r_b [m] for the body rotation matrix R (body to world)."""
        return rotation @ self.offset_b

    @staticmethod
    def point_flow(v_cm_w, omega_w, lever_w):
        """Return the point velocity v_cm + ω × r, world frame [m/s]."""
        return v_cm_w + cross(omega_w, lever_w)

    @staticmethod
    def torque_of(force_w, lever_w):
        """Return the torque r × F [N·m] that a point force exerts about the centre of mass."""
        return cross(lever_w, force_w)


class Spring:
    """
    C element on a multibond, diagonal stiffness: e = K (q − q_rest).

    :param stiffness: diagonal of K, [N/m] for translation or [N·m/rad] for rotation
    """

    def __init__(self, stiffness):
        self.stiffness = np.asarray(stiffness, dtype=float)

    def effort(self, displacement):
        """Return the spring effort K·q for a displacement from rest q."""
        return self.stiffness * displacement

    def energy(self, displacement):
        """Return the stored energy ½ qᵀKq [J]."""
        return 0.5 * float(displacement @ (self.stiffness * displacement))


class Damper:
    """
    R element on a multibond, diagonal resistance: e = C f.

    :param damping: diagonal of C, [N·s/m] for translation or [N·m·s/rad] for rotation
    """

    def __init__(self, damping):
        self.damping = np.asarray(damping, dtype=float)

    def effort(self, flow):
        """Return the damper effort C·f."""
        return self.damping * flow

    def dissipation(self, flow):
        """Return the dissipated power fᵀCf ≥ 0 [W]."""
        return float(flow @ (self.damping * flow))


class GravitySource:
    """
    Se element: the weight m·g of a body, world frame.

    :param mass: body mass [kg]
    :param gravity_w: gravitational acceleration vector, world frame [m/s²]
    """

    def __init__(self, mass, gravity_w):
        self.force_w = float(mass) * np.asarray(gravity_w, dtype=float)

    def potential(self, position_w):
        """Return the potential energy −m g·r [J] of a centre of mass at r [m]."""
        return -float(self.force_w @ position_w)
