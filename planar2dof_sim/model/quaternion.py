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

Written out by hand and numba-compiled because they run in the right-hand side, many
thousand times per simulated second, on single quaternions. The compiled functions (names
ending in ``_t``, and :func:`rotation`, :func:`twist_angle`) take tuples or arrays and return
tuples (a matrix as a tuple of rows); the compiled model calls them without allocating. The
Python-facing names without the suffix return numpy arrays.
"""

import math

from numba import njit
import numpy as np
from scipy.spatial.transform import Rotation


@njit(cache=True, error_model='numpy')
def rotation(q):
    """
    Return the rotation matrix (body to world) of a quaternion as a tuple of rows.

    Normalises on the fly: any non-zero norm gives the same rotation.

    :param q: quaternion (w, x, y, z)
    """
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    w, x, y, z = q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm
    return ((1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
            (2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)),
            (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)))


def to_matrix(q):
    """
    Return the rotation matrix (body to world) of a quaternion; normalises on the fly.

    :param q: quaternion (w, x, y, z), any non-zero norm
    :return: 3×3 numpy rotation matrix
    """
    return np.array(rotation(np.asarray(q, dtype=float)))


@njit(cache=True, error_model='numpy')
def normalised(q):
    """Return q / |q|."""
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm)


@njit(cache=True, error_model='numpy')
def multiply_t(a, b):
    """Return the Hamilton product a ⊗ b."""
    aw, ax, ay, az = a[0], a[1], a[2], a[3]
    bw, bx, by, bz = b[0], b[1], b[2], b[3]
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


@njit(cache=True, error_model='numpy')
def conjugate_t(q):
    """Return the quaternion conjugate, the inverse of a unit quaternion."""
    return (q[0], -q[1], -q[2], -q[3])


@njit(cache=True, error_model='numpy')
def about_z_t(angle):
    """
    Return the quaternion of a rotation about z.

    :param angle: rotation angle [rad]
    """
    return (math.cos(0.5 * angle), 0.0, 0.0, math.sin(0.5 * angle))


@njit(cache=True, error_model='numpy')
def rate_t(q, omega_b):
    """Return q̇ = ½ q ⊗ (0, ω_b) for a body angular velocity ω_b [rad/s]."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    p, r, s = omega_b[0], omega_b[1], omega_b[2]
    return (0.5 * (-x * p - y * r - z * s),
            0.5 * (w * p + y * s - z * r),
            0.5 * (w * r - x * s + z * p),
            0.5 * (w * s + x * r - y * p))


def multiply(a, b):
    """Return the Hamilton product a ⊗ b as an array (:func:`multiply_t`)."""
    return np.array(multiply_t(a, b))


def conjugate(q):
    """Return the quaternion conjugate as an array (:func:`conjugate_t`)."""
    return np.array(conjugate_t(q))


def about_z(angle):
    """Return the quaternion of a rotation about z by ``angle`` [rad] (:func:`about_z_t`)."""
    return np.array(about_z_t(float(angle)))


def rate(q, omega_b):
    """Return q̇ = ½ q ⊗ (0, ω_b) as an array (:func:`rate_t`)."""
    return np.array(rate_t(q, omega_b))


def from_matrix(rotation_matrix):
    """
    Return the unit quaternion (w, x, y, z) of a rotation matrix (scipy's conversion).

    :param rotation_matrix: 3×3 rotation matrix (body to world)
    :return: array (w, x, y, z) with w ≥ 0; the identity gives exactly (1, 0, 0, 0)
    """
    x, y, z, w = Rotation.from_matrix(np.asarray(rotation_matrix, dtype=float)).as_quat(
        canonical=True)
    return np.array([w, x, y, z])


@njit(cache=True, error_model='numpy')
def twist_angle(q):
    """
    Return the swing-twist twist angle about z of a rotation [rad].

    The range is (−2π, 2π]: the double cover of the quaternion, kept continuous by the
    integrated states, lets a joint turn a full revolution either way without a wrap.
    """
    return 2.0 * math.atan2(q[3], q[0])
