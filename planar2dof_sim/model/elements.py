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

Each law is one numba-compiled function on small tuples (``@njit(cache=True,
error_model='numpy')``: a division by zero gives inf or NaN as in numpy, which the
integrators report, instead of raising). A 3-vector is a tuple ``(x, y, z)``, a rotation
matrix a tuple of its three rows. The compiled chain (:mod:`planar2dof_sim.model.chain`)
calls them without allocating; from Python they accept tuples or numpy arrays and return
tuples. The classes hold the named element parameters and expose the same laws as methods.

Efforts are forces [N] or torques [N·m], flows are velocities [m/s] or angular velocities
[rad/s]; the frame a vector is expressed in is named where it matters (``w`` world, ``b``
body, ``j`` joint frame).
"""

from numba import njit
import numpy as np

ZERO3 = (0.0, 0.0, 0.0)


# --- 3-vector algebra on tuples (the junction structures' bookkeeping) ---------------------

@njit(cache=True, error_model='numpy')
def vec3(a, start):
    """Return the 3-vector ``(a[start], a[start + 1], a[start + 2])`` of an array."""
    return (a[start], a[start + 1], a[start + 2])


@njit(cache=True, error_model='numpy')
def add(a, b):
    """Return a + b."""
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True, error_model='numpy')
def sub(a, b):
    """Return a − b."""
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@njit(cache=True, error_model='numpy')
def neg(a):
    """Return −a."""
    return (-a[0], -a[1], -a[2])


@njit(cache=True, error_model='numpy')
def mul(a, b):
    """Return the element-wise product a ∘ b (a diagonal matrix times a vector)."""
    return (a[0] * b[0], a[1] * b[1], a[2] * b[2])


@njit(cache=True, error_model='numpy')
def scale(s, a):
    """Return s·a for a scalar s."""
    return (s * a[0], s * a[1], s * a[2])


@njit(cache=True, error_model='numpy')
def dot(a, b):
    """Return a·b."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, error_model='numpy')
def cross(a, b):
    """Return the cross product a × b of two 3-vectors."""
    return (a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0])


@njit(cache=True, error_model='numpy')
def mat_vec(m, v):
    """Return M·v for a 3×3 matrix M given as a tuple of rows."""
    return (dot(m[0], v), dot(m[1], v), dot(m[2], v))


@njit(cache=True, error_model='numpy')
def mat_t_vec(m, v):
    """Return Mᵀ·v for a 3×3 matrix M given as a tuple of rows."""
    return (m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
            m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
            m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2])


@njit(cache=True, error_model='numpy')
def row_times(a_row, b):
    """Return one row of a · b: the row vector ``a_row`` times the 3×3 matrix ``b`` (rows)."""
    return (a_row[0] * b[0][0] + a_row[1] * b[1][0] + a_row[2] * b[2][0],
            a_row[0] * b[0][1] + a_row[1] * b[1][1] + a_row[2] * b[2][1],
            a_row[0] * b[0][2] + a_row[1] * b[1][2] + a_row[2] * b[2][2])


@njit(cache=True, error_model='numpy')
def mat_mat(a, b):
    """Return the product a · b of two 3×3 matrices given as tuples of rows."""
    return (row_times(a[0], b), row_times(a[1], b), row_times(a[2], b))


def skew(v):
    """
    Return the cross-product matrix [v×] of a 3-vector.

    :param v: 3-vector
    :return: 3×3 numpy matrix with ``skew(v) @ u == cross(v, u)``
    """
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


# --- constitutive laws --------------------------------------------------------------------

@njit(cache=True, error_model='numpy')
def translational_flow(momentum, mass):
    """Return the I element's flow v = p / m [m/s] for p [kg·m/s] and m [kg]."""
    return scale(1.0 / mass, momentum)


@njit(cache=True, error_model='numpy')
def translational_energy(momentum, mass):
    """Return the translational kinetic co-energy p·p / 2m [J]."""
    return dot(momentum, momentum) / (2.0 * mass)


@njit(cache=True, error_model='numpy')
def rotational_flow(angular_momentum_b, inverse_inertia):
    """
    Return ω_b = J⁻¹ h_b [rad/s] for h_b [kg·m²/s].

    :param inverse_inertia: J⁻¹ about the centre of mass, body frame, rows [1/(kg·m²)]
    """
    return mat_vec(inverse_inertia, angular_momentum_b)


@njit(cache=True, error_model='numpy')
def rotational_energy(angular_momentum_b, inverse_inertia):
    """Return the rotational kinetic energy ½ h·J⁻¹h [J]."""
    return 0.5 * dot(angular_momentum_b, mat_vec(inverse_inertia, angular_momentum_b))


@njit(cache=True, error_model='numpy')
def gyroscopic_effort(omega_b, angular_momentum_b):
    """Return ω_b × h_b [N·m], the effort the Euler junction structure takes from τ_b."""
    return cross(omega_b, angular_momentum_b)


@njit(cache=True, error_model='numpy')
def lever_arm(rotation, offset_b):
    """Return the MTF modulation r_w = R · r_b [m] (R body to world, r_b [m])."""
    return mat_vec(rotation, offset_b)


@njit(cache=True, error_model='numpy')
def point_flow(v_cm_w, omega_w, lever_w):
    """Return the MTF flow v_point = v_cm + ω × r, world frame [m/s]."""
    return add(v_cm_w, cross(omega_w, lever_w))


@njit(cache=True, error_model='numpy')
def torque_of(force_w, lever_w):
    """Return the MTF effort r × F [N·m] a point force F [N] exerts about the centre of mass."""
    return cross(lever_w, force_w)


@njit(cache=True, error_model='numpy')
def spring_effort(stiffness, displacement):
    """Return the C element's effort K·q: [N] for q [m] and K [N/m], or [N·m] for rad."""
    return mul(stiffness, displacement)


@njit(cache=True, error_model='numpy')
def spring_energy(stiffness, displacement):
    """Return the C element's stored energy ½ qᵀKq [J]."""
    return 0.5 * dot(displacement, mul(stiffness, displacement))


@njit(cache=True, error_model='numpy')
def damper_effort(damping, flow):
    """Return the R element's effort C·f: [N] for f [m/s] and C [N·s/m], or [N·m] for rad/s."""
    return mul(damping, flow)


@njit(cache=True, error_model='numpy')
def damper_dissipation(damping, flow):
    """Return the power fᵀCf ≥ 0 [W] the R element dissipates."""
    return dot(flow, mul(damping, flow))


@njit(cache=True, error_model='numpy')
def gravity_potential(weight_w, position_w):
    """Return the Se element's potential energy −m g·r [J] for the weight m·g [N] at r [m]."""
    return -dot(weight_w, position_w)


# --- parameter holders --------------------------------------------------------------------

class TranslationalInertia:
    """
    I element on the translational multibond: flow v = p / m.

    :param mass: body mass [kg]
    """

    def __init__(self, mass):
        self.mass = float(mass)

    def flow(self, momentum):
        """Return the centre-of-mass velocity [m/s] for a momentum p [kg·m/s]."""
        return np.array(translational_flow(momentum, self.mass))

    def energy(self, momentum):
        """Return the kinetic co-energy p·p / 2m [J]."""
        return translational_energy(momentum, self.mass)


class RotationalInertia:
    """
    I element on the rotational multibond, body frame: flow ω_b = J⁻¹ h_b.

    :param inertia_b: inertia tensor about the centre of mass, body frame [kg·m²]
        (symmetric positive definite 3×3; diagonal for a body on its principal axes)
    """

    def __init__(self, inertia_b):
        self.inertia = np.array(inertia_b, dtype=float).reshape(3, 3)
        self.inverse_inertia = np.linalg.inv(self.inertia)

    @property
    def rows(self):
        """Return J⁻¹ as the tuple of rows the compiled laws take [1/(kg·m²)]."""
        return tuple(tuple(row) for row in self.inverse_inertia)

    def flow(self, angular_momentum_b):
        """Return the body angular velocity ω_b [rad/s] for h_b [kg·m²/s]."""
        return np.array(rotational_flow(angular_momentum_b, self.rows))

    def energy(self, angular_momentum_b):
        """Return the rotational kinetic energy ½ h·J⁻¹h [J]."""
        return rotational_energy(angular_momentum_b, self.rows)


class EulerJunctionStructure:
    """
    Gyrator ring modulated by ω that closes Euler's equations in the body frame.

    The rotational I element sees the effort τ_b − ω_b × h_b, so that ḣ_b = τ_b − ω_b × h_b.
    The structure is power-conserving: (ω × h)·ω = 0.
    """

    gyroscopic_effort = staticmethod(gyroscopic_effort)


class ModulatedTransformer:
    """
    MTF from a body's centre of mass to a port frame fixed in the body.

    Flow: v_point = v_cm + ω × r. Effort (the transpose): a force F at the point acts on the
    body as F at the centre of mass plus the torque r × F. ``r`` is the lever arm in the world
    frame, r_w = R · r_b, so the modulation is the body orientation. The port's axes (a joint
    frame, its z the joint axis) are fixed in the body: port to world is R · R_p.

    :param offset_b: port origin relative to the centre of mass, body frame [m]
    :param rotation_b: R_p, the port axes in the body frame (port to body, 3×3; default:
        the body's own axes)
    """

    point_flow = staticmethod(point_flow)
    torque_of = staticmethod(torque_of)

    def __init__(self, offset_b, rotation_b=None):
        self.offset_b = np.asarray(offset_b, dtype=float)
        self.rotation_b = (np.eye(3) if rotation_b is None
                           else np.array(rotation_b, dtype=float))

    def lever_arm(self, rotation):
        """Return r_w = R · r_b [m] for the body rotation matrix R (body to world)."""
        return np.array(lever_arm(np.asarray(rotation, dtype=float), self.offset_b))


class Spring:
    """
    C element on a multibond, diagonal stiffness: e = K (q − q_rest).

    :param stiffness: diagonal of K, [N/m] for translation or [N·m/rad] for rotation
    """

    def __init__(self, stiffness):
        self.stiffness = np.asarray(stiffness, dtype=float)

    def effort(self, displacement):
        """Return the spring effort K·q for a displacement from rest q."""
        return np.array(spring_effort(self.stiffness, displacement))

    def energy(self, displacement):
        """Return the stored energy ½ qᵀKq [J]."""
        return spring_energy(self.stiffness, displacement)


class Damper:
    """
    R element on a multibond, diagonal resistance: e = C f.

    :param damping: diagonal of C, [N·s/m] for translation or [N·m·s/rad] for rotation
    """

    def __init__(self, damping):
        self.damping = np.asarray(damping, dtype=float)

    def effort(self, flow):
        """Return the damper effort C·f."""
        return np.array(damper_effort(self.damping, flow))

    def dissipation(self, flow):
        """Return the dissipated power fᵀCf ≥ 0 [W]."""
        return damper_dissipation(self.damping, flow)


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
        return gravity_potential(self.force_w, position_w)
