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
Unit-quaternion helpers for body orientation, scalar-first (w, x, y, z).

Written out by hand rather than with scipy.spatial.transform.Rotation because they run in
the right-hand side, many thousand times per simulated second, on single quaternions.
"""

import math

import numpy as np


def to_matrix(q):
    """
    Return the rotation matrix (body to world) of a quaternion; normalises on the fly.

    :param q: quaternion (w, x, y, z), any non-zero norm
    :return: 3×3 rotation matrix
    """
    w, x, y, z = q / math.sqrt(q @ q)
    return np.array([
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ])


def multiply(a, b):
    """Return the Hamilton product a ⊗ b."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw])


def conjugate(q):
    """Return the quaternion conjugate, the inverse of a unit quaternion."""
    return np.array([q[0], -q[1], -q[2], -q[3]])


def about_z(angle):
    """
    Return the quaternion of a rotation about z.

    :param angle: rotation angle [rad]
    """
    return np.array([math.cos(0.5 * angle), 0.0, 0.0, math.sin(0.5 * angle)])


def rate(q, omega_b):
    """Return q̇ = ½ q ⊗ (0, ω_b) for a body angular velocity ω_b [rad/s]."""
    w, x, y, z = q
    p, r, s = omega_b
    return 0.5 * np.array([-x * p - y * r - z * s,
                           w * p + y * s - z * r,
                           w * r - x * s + z * p,
                           w * s + x * r - y * p])


def twist_angle(q):
    """
    Return the swing-twist twist angle about z of a rotation [rad].

    The range is (−2π, 2π]: the double cover of the quaternion, kept continuous by the
    integrated states, lets a joint turn a full revolution either way without a wrap.
    """
    return 2.0 * math.atan2(q[3], q[0])
