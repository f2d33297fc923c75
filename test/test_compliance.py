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
A URDF arm's compliance file and its first parameter set (no DDS).

- The compliance YAML: defaults, a default section, per-joint sections, numbers as YAML
  1.2 writes them (1.0e6), and every refusal one line naming the joint, the key and the
  accepted range.
- Dampings not given damp each joint mode at the damping ratio (a free decay's
  logarithmic decrement).
- arm_parameters: the rigid mass matrix it tunes on equals MuJoCo's (an independent
  rigid-body library reading the same URDF), the gains follow the documented formulas, the
  home pose respects the limits, and the file it prints loads as the run's parameters.
"""

from pathlib import Path
import re

import numpy as np
from planar2dof_sim import assembly, params
from planar2dof_sim.description import arm_parameters
from planar2dof_sim.description.compliance import DEFAULTS, read_compliance
from planar2dof_sim.description.compliant_chain import compliant_chain
from planar2dof_sim.description.urdf_reader import read_urdf, read_urdf_file
from planar2dof_sim.integrator import PlantIntegrator
from planar2dof_sim.model import quaternion
from planar2dof_sim.params import ParameterError
import pytest

SIX_JOINT_ARM = Path(__file__).resolve().parent / 'urdf' / 'six_joint_arm.urdf'
NAMES = ['joint1', 'joint2', 'joint3']


def test_an_empty_file_gives_every_joint_the_documented_defaults():
    """Prove no file (or an empty one) means DEFAULTS at every joint."""
    assert read_compliance('', NAMES) == [DEFAULTS] * 3
    assert DEFAULTS.stiffness == (1.0e6, 1.0e6, 1.0e6) and DEFAULTS.gap == 0.0


def test_default_and_joint_sections_layer_in_that_order():
    """Prove default overrides DEFAULTS, a joint's section overrides default, key by key."""
    text = ('default:\n  stiffness: [1.0e6, 2e6, 3.0e+6]\n  gap: 0.001\n'
            'joints:\n  joint2:\n    tilt_stiffness: [5.0e4, 6.0e4]\n    gap: 0.0\n')
    first, second, third = read_compliance(text, NAMES)
    assert first == third
    assert first.stiffness == (1.0e6, 2.0e6, 3.0e6) and first.gap == 0.001
    assert first.tilt_stiffness == DEFAULTS.tilt_stiffness
    assert second.stiffness == first.stiffness and second.tilt_stiffness == (5.0e4, 6.0e4)
    assert second.gap == 0.0


@pytest.mark.parametrize('text, message', [
    ('joints:\n  joint2:\n    stiffness: [1.0, -2.0, 3.0]\n',
     r'joints\.joint2\.stiffness\[1\] = -2\.0 is out of range: must be a finite number '
     r'>= 0 \[N/m\]'),
    ('joints:\n  joint3:\n    tilt_damping: [1.0]\n',
     r'joints\.joint3\.tilt_damping = \[1\.0\] must have 2 entries'),
    ('joints:\n  elbow:\n    gap: 0.1\n',
     r'joints\.elbow is not a joint of the arm; its joints: joint1, joint2, joint3'),
    ('default:\n  stifness: [1, 2, 3]\n', r'default\.stifness is not a compliance key'),
    ('default:\n  gap: .inf\n', r'default\.gap = inf is out of range'),
    ('links: {}\n', r'holds the sections default and joints only'),
    ('default: [1, 2\n', r'not valid YAML'),
], ids=['negative', 'length', 'unknown-joint', 'unknown-key', 'infinite', 'section', 'yaml'])
def test_refusals_name_joint_key_and_range(text, message):
    """Prove each bad entry is one line naming where it is and what is accepted."""
    with pytest.raises(ParameterError, match=message) as refused:
        read_compliance(text, NAMES, source='arm.yaml')
    assert '\n' not in str(refused.value) and str(refused.value).startswith('arm.yaml: ')


def test_the_mass_matrix_equals_mujocos():
    """Prove arm_parameters' rigid mass matrix is MuJoCo's for the same URDF, at two poses."""
    mujoco = pytest.importorskip('mujoco')
    description = read_urdf_file(SIX_JOINT_ARM)
    text = re.sub(r'<(visual|collision)>.*?</\1>', '', SIX_JOINT_ARM.read_text(), flags=re.S)
    text = re.sub(r'<robot([^>]*)>', r'<robot\1><mujoco><compiler discardvisual="true" '
                  r'fusestatic="false" balanceinertia="false"/></mujoco>', text, count=1)
    model = mujoco.MjModel.from_xml_string(text)
    data = mujoco.MjData(model)
    address = [model.joint(name).qposadr[0] for name in description.joint_names]
    for angles in (np.zeros(6), np.array([0.3, -0.6, 0.9, 0.4, -1.2, 0.2])):
        data.qpos[address] = angles
        mujoco.mj_forward(model, data)
        full = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, full)
        reference = full[np.ix_(address, address)]
        np.testing.assert_allclose(arm_parameters.mass_matrix(description, angles), reference,
                                   rtol=1e-9, atol=1e-12)


def test_gains_follow_the_documented_formulas(tmp_path):
    """Prove kp = Jω², kd = 2Jω, ki = kp·ω/10 on J = 1/(M⁻¹)_ii, and the file loads."""
    description = read_urdf_file(SIX_JOINT_ARM)
    values = arm_parameters.arm_values(description, str(SIX_JOINT_ARM))
    home = np.array(values['initial_positions'])
    for joint, angle in zip(description.joints, home):
        assert (joint.lower or 0.0) <= angle <= (joint.upper or 0.0)
    inertia = 1.0 / np.diag(np.linalg.inv(arm_parameters.mass_matrix(description, home)))
    omega = arm_parameters.BANDWIDTH
    np.testing.assert_allclose(values['pid.kp'], inertia * omega ** 2)
    np.testing.assert_allclose(values['pid.kd'], 2.0 * inertia * omega)
    np.testing.assert_allclose(values['pid.ki'], inertia * omega ** 3 / 10.0)
    assert values['pid.effort_limit'] == [j.effort or arm_parameters.UNLIMITED_EFFORT
                                          for j in description.joints]
    path = tmp_path / 'arm.yaml'
    path.write_text(params.ros_parameter_file(values), encoding='utf-8')
    loaded = params.load(path)
    assert loaded['robot_description_file'] == str(SIX_JOINT_ARM)
    assert assembly.joint_names(loaded) == description.joint_names
    np.testing.assert_allclose(loaded['pid.kp'], values['pid.kp'])


def test_per_joint_values_must_match_the_urdf():
    """Prove a URDF run with 2-entry per-joint arrays is refused, naming both counts."""
    with pytest.raises(ParameterError, match=r'initial_positions has 2 entries; the URDF .* '
                       r'has 6 joints \(joint1, joint2, joint3, joint4, joint5, joint6\)'):
        assembly.arm_description(params.load(overrides={
            'robot_description_file': str(SIX_JOINT_ARM)}))


#: One link on one joint, its centre of mass at the joint point: the joint's translational
#: and tilt modes are single-degree-of-freedom oscillators of the link's mass and inertia.
PENDULUM = """<?xml version="1.0"?>
<robot name="bob">
  <link name="base"/>
  <joint name="hinge" type="continuous">
    <parent link="base"/><child link="bob"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <link name="bob">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial>
  </link>
</robot>
"""


def measured_damping_ratio(signal, dt):
    """Return ζ of a decaying oscillation from its successive peaks (logarithmic decrement)."""
    peaks = [k for k in range(1, len(signal) - 1)
             if signal[k] > signal[k - 1] and signal[k] >= signal[k + 1] and signal[k] > 0]
    decrement = np.log(signal[peaks[0]] / signal[peaks[1]])
    return decrement / np.sqrt(4 * np.pi ** 2 + decrement ** 2)


@pytest.mark.parametrize('mode', ['translation z', 'tilt x'])
def test_dampings_from_the_ratio_damp_each_mode_at_that_ratio(mode):
    """
    Prove a joint without dampings given rings down at its damping ratio (ζ = 0.2).

    The bob is pushed along joint z, or turned about joint x, and let go (gravity off): the
    free decay's logarithmic decrement gives ζ, independent of how the damping was computed.
    """
    arm = read_urdf(PENDULUM)
    chain = compliant_chain(arm, read_compliance('', arm.joint_names), 0.0)
    x = chain.initial_state([0.0])
    if mode == 'translation z':
        x[2] += 1e-4  # 0.1 mm along joint z
    else:
        x[3:7] = quaternion.multiply([np.cos(5e-4), np.sin(5e-4), 0.0, 0.0], x[3:7])
    integrator = PlantIntegrator(chain, 'DOPRI5', 1e-10, 1e-14, 1e-4)
    dt, signal = 2e-5, []
    for k in range(3000):
        x = integrator.step(x, [0.0], k * dt, dt)
        out = chain.outputs(x, [0.0])
        signal.append(out.joint_displacements[0, 2] if mode == 'translation z'
                      else out.tilt_angles[0, 0])
    assert measured_damping_ratio(np.array(signal), dt) == pytest.approx(
        DEFAULTS.damping_ratio, rel=0.02)
