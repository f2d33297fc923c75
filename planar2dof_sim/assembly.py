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
The run's objects built from parameter values: plant, planner and controllers (no ROS).

Every consumer of parameters (the offline loop, the plant, trajectory and PID nodes, the
report, the benchmarks) builds its objects here, so that one set of values makes the same
chain, integrator, plan and gains everywhere: that is what keeps a lockstep run of the node
set bit-identical to ``simulate``.
"""

from dataclasses import dataclass

import numpy as np

from . import params, pid
from .description.compliance import read_compliance, read_compliance_file
from .description.compliant_chain import compliant_chain
from .description.urdf_reader import read_urdf, read_urdf_file, UrdfError
from .integrator import PlantIntegrator
from .model.chain import SerialChain
from .model.names import numbered_names
from .trajectory import JointTrajectory
from .urdf import urdf_text


@dataclass(frozen=True)
class ModelParameters:
    """Physical parameters of the chain (arrays have one entry per link/joint, base first)."""

    gravity: float
    mass: np.ndarray
    length: np.ndarray
    radius: np.ndarray
    k_xy: np.ndarray
    k_z: np.ndarray
    c_xy: np.ndarray
    c_z: np.ndarray
    k_tilt: np.ndarray
    c_tilt: np.ndarray
    gap: np.ndarray

    @property
    def n_links(self):
        """Return the number of links."""
        return len(self.mass)

    @classmethod
    def from_values(cls, values):
        """Build from a validated flat parameter dict (see :func:`planar2dof_sim.params.load`)."""
        arrays = {name.split('.')[1]: np.array(values[name]) for name in params.PER_LINK
                  if name.startswith(('link.', 'joint.'))}
        return cls(gravity=values['gravity'], **arrays)


def arm_description(values):
    """
    Return the :class:`~planar2dof_sim.description.urdf_reader.ArmDescription` of the run.

    :param values: validated flat parameters
    :return: the URDF arm of ``robot_description`` (text) or ``robot_description_file``,
        or None for the paper's arm
    :raises ParameterError: the URDF cannot be read or is refused, or the per-joint
        parameters do not have one entry per URDF joint
    """
    text, path = values.get('robot_description'), values.get('robot_description_file')
    if not (text or path):
        return None
    source = 'robot_description' if text else f'robot_description_file = {path!r}'
    try:
        description = (read_urdf(text, source='robot_description') if text
                       else read_urdf_file(path))
    except OSError as error:
        raise params.ParameterError(f'{source} cannot be read: '
                                    f'{error.strerror or error}') from None
    except UrdfError as error:
        raise params.ParameterError(f'{source.split(" ")[0]}: {error}') from None
    n = len(description.joints)
    for name in params.PER_LINK:
        if name in values and not name.startswith(params.PAPER_ARM) and len(values[name]) != n:
            raise params.ParameterError(
                f'{name} has {len(values[name])} entries; the URDF of {source} has {n} '
                f'joints ({", ".join(description.joint_names)}): give one value per joint')
    return description


def robot_description(values):
    """
    Return (URDF text, ArmDescription) of the run's arm, the one robot_description carries.

    :return: the URDF loaded (``robot_description`` or its file), or for the paper's arm the URDF
        written from the parameters (:func:`planar2dof_sim.urdf.urdf_text`), read back
    """
    description = arm_description(values)
    if description is None:
        text = urdf_text(values)
        return text, read_urdf(text)
    return description.urdf, description


def joint_names(values):
    """Return the run's joint names, base first: the URDF's, or joint1 … jointN."""
    description = arm_description(values)
    if description is not None:
        return list(description.joint_names)
    return numbered_names('joint', len(values['trajectory.start']))


def build_chain(values, description=None):
    """
    Return the :class:`~planar2dof_sim.model.chain.SerialChain` of the run.

    :param values: validated flat parameters
    :param description: the run's :func:`arm_description` if already read (None: read it);
        the paper's arm is built from its parameters whatever is given (the description of
        its URDF, :func:`robot_description`'s, is ignored)
    """
    if not params.urdf_arm(values):
        return SerialChain.from_parameters(ModelParameters.from_values(values))
    description = description or arm_description(values)
    path = values['compliance_file']
    compliance = (read_compliance_file(path, description.joint_names) if path
                  else read_compliance('', description.joint_names))
    return compliant_chain(description, compliance, values['gravity'])


def pid_gains(values, joint_index):
    """Return the :class:`~planar2dof_sim.pid.PidGains` of one joint (0-based index)."""
    scalar = {name: values['pid.' + name][joint_index] if params.SCHEMA['pid.' + name].is_array
              else values['pid.' + name] for name in pid.GAIN_FIELDS}
    return pid.PidGains(**scalar)


def build_trajectory(values):
    """
    Return the :class:`~planar2dof_sim.trajectory.JointTrajectory` the parameters describe.

    :param values: validated flat parameters (:func:`planar2dof_sim.params.load`)
    """
    n_links = len(values['trajectory.start'])
    via = np.array(values['trajectory.via'])
    common = {'q_start': values['trajectory.start'], 'q_final': values['trajectory.final'],
              'duration': values['trajectory.duration'],
              'via_times': values['trajectory.via_times']}
    if values['trajectory.via_frame'] == 'cartesian':
        if params.urdf_arm(values):
            raise params.ParameterError(
                "trajectory.via_frame = cartesian needs the paper's planar two-link arm (its "
                'inverse kinematics uses link.length); with a URDF arm give the '
                'via points as joint angles (via_frame = joint)')
        return JointTrajectory.from_cartesian_vias(
            via_points_xy=via.reshape(-1, 2), link_lengths=values['link.length'],
            elbow=values['trajectory.elbow'], **common)
    return JointTrajectory.from_via_points(q_vias=via.reshape(-1, n_links), **common)


def build_controllers(values):
    """Return one :class:`~planar2dof_sim.pid.PidController` per joint."""
    return [pid.PidController(pid_gains(values, j), values['control_period'])
            for j in range(len(values['pid.kp']))]


def build_plant(values, description=None):
    """
    Return (chain, integrator, initial state) for the parameters.

    :param description: the run's :func:`arm_description` if already read (None: read it;
        ignored for the paper's arm, see :func:`build_chain`)
    """
    chain = build_chain(values, description)
    integrator = PlantIntegrator(chain, values['integrator.method'],
                                 values['integrator.rtol'], values['integrator.atol'],
                                 values['integrator.max_step'])
    return chain, integrator, chain.initial_state(values['initial_positions'])


def step_count(values):
    """Return the number of control periods in a run (run_duration / control_period)."""
    return int(round(values['run_duration'] / values['control_period']))
