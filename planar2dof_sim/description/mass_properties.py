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
Rigid-body mass properties: rotations from roll-pitch-yaw, combined inertias, validity.

A mass property is (m, c, I): mass m [kg], centre of mass c [m] and the inertia tensor I
about the centre of mass [kg·m²], both in one frame. Numpy only, no ROS.
"""

import numpy as np

#: Relative tolerance of the definiteness check (of the largest principal moment).
TOLERANCE = 1e-9
#: Relative tolerance of the triangle inequality: a URDF often prints 6 significant digits,
#: so a thin plate's I_1 + I_2 = I_3 may come out short by a few parts in 10⁷.
TRIANGLE_TOLERANCE = 1e-6


def rpy_matrix(rpy):
    """
    Return the rotation of URDF roll-pitch-yaw angles: R = Rz(yaw) · Ry(pitch) · Rx(roll).

    :param rpy: (roll, pitch, yaw) about the fixed x, y, z axes [rad]
    :return: (3, 3) rotation matrix (child axes in the parent frame)
    """
    roll, pitch, yaw = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
                              np.cos(yaw), np.sin(yaw))
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def inertia_matrix(ixx, ixy, ixz, iyy, iyz, izz):
    """Return the symmetric (3, 3) tensor of the six URDF inertia entries [kg·m²]."""
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float)


def moved(mass, com, inertia, position, rotation):
    """
    Return a mass property expressed in a parent frame.

    :param mass: mass [kg]
    :param com: centre of mass in the child frame [m]
    :param inertia: (3, 3) inertia about the centre of mass, child axes [kg·m²]
    :param position: child frame origin in the parent frame [m]
    :param rotation: (3, 3) child axes in the parent frame
    :return: (mass, centre of mass in the parent frame, R I Rᵀ)
    """
    rotation = np.asarray(rotation, dtype=float)
    return (float(mass), np.asarray(position, dtype=float) + rotation @ np.asarray(com),
            rotation @ np.asarray(inertia, dtype=float) @ rotation.T)


def combined(parts):
    """
    Return the mass property of rigidly joined parts (parallel-axis theorem).

    :param parts: iterable of (mass [kg], centre of mass [m], inertia about it [kg·m²]),
        all in one frame
    :return: (total mass, common centre of mass, inertia about it); a zero total mass gives
        (0, origin, the sum of the inertias)
    """
    # A link without an inertial adds nothing; one part alone is returned as read, so that a
    # URDF written from the parameters gives the very numbers it was written from.
    parts = [part for part in parts if part[0] != 0.0 or np.any(np.asarray(part[2]) != 0.0)]
    if len(parts) == 1:
        m, c, tensor = parts[0]
        return float(m), np.asarray(c, dtype=float), np.asarray(tensor, dtype=float)
    mass = float(sum(m for m, _, _ in parts))
    com = (sum(m * np.asarray(c, dtype=float) for m, c, _ in parts) / mass if mass > 0.0
           else np.zeros(3))
    inertia = np.zeros((3, 3))
    for m, c, tensor in parts:
        d = np.asarray(c, dtype=float) - com
        inertia += np.asarray(tensor, dtype=float) + m * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com, 0.5 * (inertia + inertia.T)


def principal(inertia):
    """
    Return the principal moments (ascending) and axes of an inertia tensor.

    :param inertia: (3, 3) symmetric inertia [kg·m²]
    :return: (moments (3,) [kg·m²], rotation (3, 3) whose columns are the principal axes, a
        proper rotation: determinant +1)
    """
    moments, axes = np.linalg.eigh(0.5 * (inertia + inertia.T))
    if np.linalg.det(axes) < 0.0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes


def inertia_fault(inertia, definite=True):
    """
    Return what is wrong with an inertia tensor, or None when it is physical.

    :param inertia: (3, 3) inertia about the centre of mass [kg·m²]
    :param definite: require positive definite (a body); False accepts semi-definite (a
        point mass or a massless frame fixed to a body)
    :return: None, or a phrase naming the fault
    """
    if not np.allclose(inertia, inertia.T, rtol=0.0,
                       atol=TOLERANCE * max(np.abs(inertia).max(), 1e-300)):
        return 'the inertia tensor is not symmetric'
    moments, _ = principal(inertia)
    scale = max(abs(moments[-1]), 1e-300)
    text = ', '.join(f'{m:.6g}' for m in moments)
    if moments[0] <= (TOLERANCE * scale if definite else -TOLERANCE * scale):
        return (f'principal moments ({text}) kg·m² are not all positive' if definite
                else f'principal moments ({text}) kg·m² are not all ≥ 0')
    if moments[0] + moments[1] < moments[2] * (1.0 - TRIANGLE_TOLERANCE):
        return f'principal moments ({text}) kg·m² violate the triangle inequality'
    return None


def equivalent_box(mass, inertia):
    """
    Return the uniform box with a body's mass and principal moments.

    Edge a_k = sqrt(6 (I_j + I_l − I_k) / m) along principal axis k, since a box of edges
    (a, b, c) has I_a = m (b² + c²) / 12.

    :param mass: mass [kg] (> 0)
    :param inertia: (3, 3) inertia about the centre of mass [kg·m²], valid
    :return: (edges (3,) [m], rotation (3, 3): the box axes, the principal axes)
    """
    moments, axes = principal(inertia)
    edges = np.sqrt(np.maximum(6.0 * (moments.sum() - 2.0 * moments) / mass, 0.0))
    return edges, axes
