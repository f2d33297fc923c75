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
A URDF arm through the whole package: offline, in lockstep and from launch.sh.

- The paper's arm, written as a URDF from its parameters and read back through the URDF
  path with its Table 2 springs as a compliance file, gives today's joint angles (≤ 1e-12
  rad) offline and in a lockstep node set.
- The published UR5 (example-robot-data) holds its home pose under gravity for 5 s in
  lockstep with one PID per URDF joint, the parameters of ``arm_parameters``; its holding
  torques equal the gravity torques an independent rigid-body library (MuJoCo) computes.
- ``./launch.sh --urdf`` runs the six-joint test arm with six PIDs named by the URDF.

Processes use ROS_DOMAIN_IDs 220–229 (this file's), loopback discovery only.
"""

import math
import os
from pathlib import Path
import re
import subprocess

from harness.node_set import joint_states, node_environment, run_node_set
from harness.published_arms import published_ur5
import numpy as np
from planar2dof_sim import closed_loop, params
from planar2dof_sim.bag.writer import bag_message_counts
from planar2dof_sim.description.arm_parameters import arm_values
from planar2dof_sim.description.urdf_reader import read_urdf_file
from planar2dof_sim.urdf import urdf_text
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SIX_JOINT_ARM = ROOT / 'test' / 'urdf' / 'six_joint_arm.urdf'
RUN_DURATION = 1.5
UR5_HOLD = 5.0
requires_ur5 = pytest.mark.skipif(published_ur5() is None,
                                  reason='example-robot-data (the UR5 URDF) is not installed')


def paper_as_urdf(tmp_path, values):
    """Write the paper's arm as URDF + compliance files; return the parameter overrides."""
    urdf = tmp_path / 'paper.urdf'
    urdf.write_text(urdf_text(values), encoding='utf-8')
    # Table 2 as a compliance file, written from the schema's joint.* values by hand.
    joints = {}
    for i, name in enumerate(('joint1', 'joint2')):
        k_xy, k_z, c_xy, c_z = (values[f'joint.{key}'][i]
                                for key in ('k_xy', 'k_z', 'c_xy', 'c_z'))
        joints[name] = {
            'stiffness': [k_xy, k_xy, k_z], 'damping': [c_xy, c_xy, c_z],
            'tilt_stiffness': [values['joint.k_tilt'][i]] * 2,
            'tilt_damping': [values['joint.c_tilt'][i]] * 2, 'gap': values['joint.gap'][i]}
    compliance = tmp_path / 'paper_compliance.yaml'
    compliance.write_text(yaml.safe_dump({'joints': joints}), encoding='utf-8')
    return {'robot_description_file': str(urdf), 'compliance_file': str(compliance)}


def test_the_papers_urdf_gives_todays_joint_angles_offline(tmp_path):
    """Prove the URDF path reproduces the paper's model on its maneuver (≤ 1e-12 rad)."""
    values = params.load()
    today = closed_loop.run(values)
    through_urdf = closed_loop.run(params.load(overrides=paper_as_urdf(tmp_path, values)))
    assert np.max(np.abs(through_urdf.q - today.q)) <= 1e-12


def test_the_urdf_as_text_is_the_urdf_as_a_file(tmp_path):
    """Prove robot_description (the URDF text, as robot_state_publisher takes it) = its file."""
    values = params.load()
    files = paper_as_urdf(tmp_path, values)
    as_file = closed_loop.run(params.load(overrides=files))
    as_text = closed_loop.run(params.load(overrides={
        'robot_description': Path(files['robot_description_file']).read_text(encoding='utf-8'),
        'compliance_file': files['compliance_file']}))
    assert np.array_equal(as_text.q, as_file.q)


def test_the_papers_urdf_gives_simulates_joint_angles_in_lockstep(tmp_path):
    """Prove a lockstep node set on the paper's URDF equals simulate's loop (≤ 1e-12 rad)."""
    values = params.load(overrides={'run_duration': RUN_DURATION})
    files = paper_as_urdf(tmp_path, values)
    bag, codes, logs = run_node_set(tmp_path, 220, [
        '-p', f'robot_description_file:={files["robot_description_file"]}',
        '-p', f'compliance_file:={files["compliance_file"]}'])
    assert all(code == 0 for code in codes.values()), codes
    record = closed_loop.run(values)
    states = joint_states(bag)
    assert sorted(states) == list(range(len(record.t)))
    q = np.array([states[k][0] for k in sorted(states)])
    assert np.max(np.abs(q - record.q)) <= 1e-12


def mujoco_gravity_torques(urdf_path, joint_names):
    """Return the torques that hold the rigid arm at q = 0 under gravity, from MuJoCo [N·m]."""
    mujoco = pytest.importorskip('mujoco')
    text = Path(urdf_path).read_text(encoding='utf-8')
    text = re.sub(r'<(visual|collision)>.*?</\1>', '', text, flags=re.S)
    text = re.sub(r'<robot([^>]*)>', r'<robot\1><mujoco><compiler discardvisual="true" '
                  r'fusestatic="false" balanceinertia="false"/></mujoco>', text, count=1)
    model = mujoco.MjModel.from_xml_string(text)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return np.array([data.qfrc_bias[model.joint(name).dofadr[0]] for name in joint_names])


@requires_ur5
def test_the_ur5_holds_its_home_pose_in_lockstep(tmp_path):
    """
    Prove the UR5 holds its home pose 5 s under gravity with one PID per URDF joint.

    The run's parameters are arm_parameters' (home pose held, gains from the arm's
    inertias). The arm starts at rest without a holding torque, so it first sags under its
    weight until the integral terms take the load: every joint stays within 5° of home,
    within 0.01° over the last second, the states stay finite, and the torques the PIDs
    settle on equal MuJoCo's gravity torques for the rigid arm (the compliant joints' sag
    is far below what would change them).
    """
    urdf = published_ur5()
    description = read_urdf_file(urdf)
    values = arm_values(description, urdf)
    values['run_duration'] = UR5_HOLD
    parameter_file = tmp_path / 'ur5.yaml'
    parameter_file.write_text(params.ros_parameter_file(values), encoding='utf-8')
    bag, codes, logs = run_node_set(
        tmp_path, 221, ['--params-file', str(parameter_file), '-p', f'run_duration:={UR5_HOLD}'],
        joint_names=description.joint_names)
    assert all(code == 0 for code in codes.values()), (
        codes, (logs / 'plant.log').read_text()[-2000:])
    states = joint_states(bag)
    assert len(states) == round(UR5_HOLD / values['control_period']) + 1
    q = np.array([states[k][0] for k in sorted(states)])
    effort = np.array([states[k][2] for k in sorted(states)])
    assert np.all(np.isfinite(q)) and np.all(np.isfinite(effort))
    assert np.degrees(np.max(np.abs(q))) < 5.0
    last_second = round(1.0 / values['control_period'])
    assert np.degrees(np.max(np.abs(q[-last_second:]))) < 0.01
    np.testing.assert_allclose(effort[-1], mujoco_gravity_torques(urdf, description.joint_names),
                               rtol=1e-2, atol=0.05)


def test_launch_runs_a_urdf_arm_with_a_pid_per_joint(tmp_path):
    """Prove ./launch.sh --urdf runs the six-joint arm: six PIDs by URDF name, one bag."""
    env = dict(node_environment(222), ROS_LOG_DIR=str(tmp_path / 'ros_log'))
    bag_name = f'test_urdf_{os.getpid()}'
    result = subprocess.run(
        [str(ROOT / 'launch.sh'), '--urdf', str(SIX_JOINT_ARM), '--duration', '0.5', '--bag',
         bag_name, '--no-report'], cwd=ROOT, env=env, capture_output=True, text=True,
        timeout=600)
    bag = ROOT / 'bags' / bag_name
    try:
        assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
        names = read_urdf_file(SIX_JOINT_ARM).joint_names
        logs = ROOT / 'log' / 'runs' / bag_name
        for j, name in enumerate(names, start=1):
            assert f'pid {name}:' in (logs / f'pid_joint{j}.log').read_text()
        counts = bag_message_counts(bag)
        steps = round(0.5 / 0.001) + 1
        assert counts['/joint_states'] >= steps
        for name in names:
            assert counts[f'/{name}/reaction'] == counts['/joint_states']
        assert counts['/effort_commands'] >= len(names) * steps
        assert math.isclose(len(joint_states(bag)), steps)
    finally:
        subprocess.run(['rm', '-rf', str(bag), str(ROOT / 'log' / 'runs' / bag_name)],
                       check=False)
