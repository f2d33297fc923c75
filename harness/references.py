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
Physics references written independently of the model, for the tests and the benchmarks.

Both are shared by the physics tests and the benchmarks. :func:`lagrangian_two_link` is the
closed-form rigid planar two-link arm, written from Lagrange's equations without the model
(the flexible arm's rigid limit); :func:`static_equilibrium` solves the model's ẋ = 0 for the
arm at rest under gravity by root finding, so that the sag and tilt there can be checked
against statics by hand (test_model) or against another simulator (bench.mujoco_reference).
:data:`STATE` and the slices :data:`POS`, :data:`QUAT`, :data:`MOM`, :data:`ANG` give the
model's state layout of one link.
"""

import math

import numpy as np
from scipy.optimize import root
from scipy.spatial.transform import Rotation

STATE = 13  # states per link: r_w(3), quaternion wxyz(4), p_w(3), h_b(3)
POS, QUAT, MOM, ANG = slice(0, 3), slice(3, 7), slice(7, 10), slice(10, 13)


def static_equilibrium(chain, joint_angles):
    """
    Return (state, holding torques) of the arm at rest under gravity, by root finding.

    Unknowns per link: the centre-of-mass position and a swing (rotation vector about the
    body x and y axes after the heading rotation about z); the twist about each joint axis is
    held at the given angle by a motor torque, also an unknown (the free joint rotations are
    neutral, so without it the equilibrium would not be isolated). Momenta are zero, so the
    equations are ṗ = 0 and ḣ = 0 for every link.
    """
    n = chain.n_links
    x0 = chain.initial_state(np.asarray(joint_angles, dtype=float))
    headings = np.cumsum(joint_angles)

    def state(z):
        x = x0.copy()
        for i in range(n):
            s = x[STATE * i:STATE * (i + 1)]
            s[POS] = x0[STATE * i:][POS] + z[5 * i:5 * i + 3]
            rot = (Rotation.from_rotvec([0.0, 0.0, headings[i]])
                   * Rotation.from_rotvec([z[5 * i + 3], z[5 * i + 4], 0.0]))
            s[QUAT] = rot.as_quat(scalar_first=True)
            s[MOM] = 0.0
            s[ANG] = 0.0
        return x

    def residual(z):
        xdot = chain.derivative(state(z), z[5 * n:])
        return np.concatenate([xdot[STATE * i:STATE * (i + 1)][7:13] for i in range(n)])

    solution = root(residual, np.zeros(6 * n), method='hybr', tol=1e-13)
    assert np.max(np.abs(solution.fun)) < 1e-9, solution.message
    return state(solution.x), solution.x[5 * n:]


def lagrangian_two_link(values, torque):
    """
    Return f(t, s) of the rigid planar two-link arm, s = (θ1, θ2, θ̇1, θ̇2), θ2 relative.

    M(q)q̈ + C(q, q̇)q̇ = τ with CMs at L_i/2 and centroidal moments about the vertical axis
    I_i = m_i(3r_i² + L_i²)/12; τ1 acts between ground and link 1, τ2 between the links.
    """
    m1, m2 = values['link.mass']
    l1, l2 = values['link.length']
    r1, r2 = values['link.radius']
    i1 = m1 * (3.0 * r1 ** 2 + l1 ** 2) / 12.0
    i2 = m2 * (3.0 * r2 ** 2 + l2 ** 2) / 12.0
    a1, a2 = 0.5 * l1, 0.5 * l2

    def rhs(t, s):
        _, q2, w1, w2 = s
        c2, s2 = math.cos(q2), math.sin(q2)
        m12 = i2 + m2 * (a2 ** 2 + l1 * a2 * c2)
        mass = np.array([[i1 + i2 + m1 * a1 ** 2 + m2 * (l1 ** 2 + a2 ** 2 + 2 * l1 * a2 * c2),
                          m12], [m12, i2 + m2 * a2 ** 2]])
        h = m2 * l1 * a2 * s2
        coriolis = np.array([-h * (2.0 * w1 * w2 + w2 ** 2), h * w1 ** 2])
        acc = np.linalg.solve(mass, torque(t) - coriolis)
        return [w1, w2, acc[0], acc[1]]
    return rhs
