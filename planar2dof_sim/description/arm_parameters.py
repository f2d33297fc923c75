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
A first parameter file for a URDF arm: hold the home pose with PIDs tuned to the arm.

``python -m planar2dof_sim.description.arm_parameters ARM.urdf [--compliance FILE]``
prints a ROS parameter file (the layout of config/params.yaml) that ``./launch.sh --urdf``
uses when no ``--params`` is given. The home pose is every joint at 0, moved inside its
position limits; the plan holds it. Each joint's PID is tuned from the rigid arm's
effective inertia J about that joint at home (:func:`effective_inertias`):

    kp = J ω², kd = 2 ζ J ω, ki = kp ω / 10,

a critically damped (ζ = 1) loop of bandwidth ω (:data:`BANDWIDTH`) with an integral that
takes the gravity load within a few 1/ω; the effort limit is the URDF's. The rate error is
low-passed over :data:`DERIVATIVE_FILTER_PERIODS` control periods: near the sampling
frequency a light link between two compliant joints moves on its joint springs alone, and
the derivative gain, meeting only that link's inertia there, would drive it unstable at
half the sampling rate.
"""

import argparse
import os
import sys

import numpy as np
from scipy.spatial.transform import Rotation

from .urdf_reader import read_urdf_file
from .. import params

#: Closed-loop bandwidth ω of the tuned PIDs [rad/s].
BANDWIDTH = 40.0
#: Time constant of the derivative filter, in control periods.
DERIVATIVE_FILTER_PERIODS = 2
#: Effort limit of a joint whose URDF gives none [N·m].
UNLIMITED_EFFORT = 1000.0


def home_pose(description):
    """Return the home joint angles [rad]: 0, or the nearest limit when 0 is outside."""
    return np.array([min(max(0.0, joint.lower if joint.lower is not None else 0.0),
                         joint.upper if joint.upper is not None else 0.0)
                     for joint in description.joints])


def mass_matrix(description, angles):
    """
    Return the joint-space mass matrix of the rigid arm at the given joint angles [kg·m²].

    M = Σ_k m_k J_v,kᵀ J_v,k + J_ω,kᵀ I_k J_ω,k over the bodies (world frame), with body k's
    Jacobian columns a_i × (c_k − o_i) and a_i for the joints i ≤ k (a_i the axis, o_i the
    origin of joint i, c_k and I_k the body's centre of mass and inertia).

    :param angles: joint angles [rad]
    """
    rotation, position = np.eye(3), np.zeros(3)
    n = len(description.joints)
    matrix = np.zeros((n, n))
    axes, origins = np.zeros((n, 3)), np.zeros((n, 3))
    parts = zip(description.joints, description.bodies, angles)
    for k, (joint, body, angle) in enumerate(parts):
        position = position + rotation @ joint.position
        rotation = rotation @ joint.rotation
        axes[k], origins[k] = rotation @ joint.axis, position
        rotation = rotation @ Rotation.from_rotvec(joint.axis * angle).as_matrix()
        centre = position + rotation @ body.com
        linear = np.cross(axes[:k + 1], centre - origins[:k + 1]).T  # (3, k + 1)
        angular = axes[:k + 1].T
        matrix[:k + 1, :k + 1] += (body.mass * linear.T @ linear
                                   + angular.T @ (rotation @ body.inertia @ rotation.T) @ angular)
    return matrix


def effective_inertias(description, angles):
    """
    Return the inertia each joint's PID drives, the others' PIDs being as soft [kg·m²].

    1 / (M⁻¹)_ii, the inertia joint i meets with every other joint free: never above the
    mass-matrix diagonal M_ii, and much below it where joints couple strongly (a wrist
    whose joints swing the same light body). Tuning on it keeps every loop well damped
    where tuning on M_ii lets the derivative gains of coupled joints drive a fast mode
    past the control period's stability limit.

    :param angles: joint angles [rad]
    """
    return 1.0 / np.diag(np.linalg.inv(mass_matrix(description, angles)))


def arm_values(description, urdf_path, compliance_path=''):
    """
    Return the flat parameter values of a run that holds the arm's home pose.

    :param urdf_path: the URDF file (the run's robot_description_file)
    :param compliance_path: its compliance file ('' for the defaults)
    """
    home = home_pose(description)
    inertia = effective_inertias(description, home)
    n = len(home)
    values = {name: spec.default for name, spec in params.SCHEMA.items()}
    duration = values['trajectory.duration']
    values.update({
        'robot_description_file': str(urdf_path), 'compliance_file': str(compliance_path),
        'initial_positions': list(home), 'trajectory.start': list(home),
        'trajectory.final': list(home), 'trajectory.via': list(home),
        'trajectory.via_times': [duration / 2], 'trajectory.via_frame': 'joint',
        'pid.kp': list(inertia * BANDWIDTH ** 2), 'pid.kd': list(2.0 * inertia * BANDWIDTH),
        'pid.ki': list(inertia * BANDWIDTH ** 3 / 10.0),
        'pid.derivative_filter_tau': [DERIVATIVE_FILTER_PERIODS * values['control_period']] * n,
        'pid.effort_limit': [UNLIMITED_EFFORT if joint.effort is None else joint.effort
                             for joint in description.joints],
        'pid.tracking_time_constant': [values['pid.tracking_time_constant'][0]] * n,
    })
    return params.validate(values)


def main(argv=None):
    """Print the parameter file of a URDF arm; exit 2 with one line on a refused input."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[1])
    parser.add_argument('urdf', help='URDF file of a serial arm')
    parser.add_argument('--compliance', default='', help='compliance YAML of its joints')
    args = parser.parse_args(argv)
    try:
        values = arm_values(read_urdf_file(args.urdf), os.path.abspath(args.urdf),
                            os.path.abspath(args.compliance) if args.compliance else '')
    except (OSError, ValueError) as error:
        print(f'arm_parameters: {error}', file=sys.stderr)
        return 2
    sys.stdout.write(params.ros_parameter_file(values))
    return 0


if __name__ == '__main__':
    sys.exit(main())
