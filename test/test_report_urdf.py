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
The bag reader, ``run_summary`` and ``report`` on URDF arms (issue 13).

- A lockstep node set of the six-joint test arm (domain 230), its URDF file deleted before
  the bag is read: the joints and the arm come from the bag's /robot_description; every
  figure is written, report.md names the arm and has one row per URDF joint, run_summary
  names its errors by joint; the arm drawn from /link_poses ends at /end_effector and
  sits where the URDF's rigid forward kinematics puts it (to the joints' compliance).
- Bags written offline (BagWriter, closed loop) of a 3- and a 6-joint URDF arm with joint
  names of their own, in the root and the /arm1 namespace: ``<name>/reaction`` is read,
  one curve per joint named in the legends; without /robot_description the arm comes from
  robot_description_file, and with that file gone too the arm drawings are skipped with a
  line saying why while the rest of the report and run_summary still work.

Domains 230–232 belong to this file (Fast DDS computes no port for a domain above 232).
"""

import contextlib
import io
from pathlib import Path

from builtin_interfaces.msg import Duration
from geometry_msgs.msg import PointStamped, WrenchStamped
from harness.node_set import run_node_set
import numpy as np
from PIL import Image
from planar2dof_sim import closed_loop, interface, lockstep, params, run_summary
from planar2dof_sim.bag.reader import read_run
from planar2dof_sim.bag.writer import BagWriter, QosDescription
from planar2dof_sim.description.arm_parameters import arm_values
from planar2dof_sim.description.urdf_reader import read_urdf_file
from planar2dof_sim.report import cli as report
from planar2dof_sim.report import figures
from planar2dof_sim.report.data import arm_points, load_data, rigid_points
from planar2dof_sim.urdf import urdf_text
import pytest
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

SIX_JOINT_ARM = Path(__file__).resolve().parent / 'urdf' / 'six_joint_arm.urdf'
#: Every PNG and the GIF of a report with every topic, named independently of the code.
PNGS = ('fig04_theta1.png', 'fig05_link1_cm.png', 'fig06_link1_momentum.png',
        'fig07_joint_angles.png', 'fig08_end_effector_path.png', 'fig09_arm_t0.png',
        'fig10_arm_via.png', 'fig11_arm_final.png', 'fig12_stroboscopic.png',
        'tracking_error.png', 'torques.png', 'reaction_forces.png', 'energy.png')
GIF = 'arm.gif'
#: The drawings of the arm's links, which a URDF arm's bag without its URDF cannot give.
ARM_DRAWINGS = ('fig09_arm_t0.png', 'fig10_arm_via.png', 'fig11_arm_final.png',
                'fig12_stroboscopic.png', GIF)
#: Joint names of the arms written offline, unlike joint1 … jointN.
UR_NAMES = ('shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint', 'wrist_1_joint',
            'wrist_2_joint', 'wrist_3_joint')
THREE_NAMES = ('base_yaw', 'elbow', 'wrist')
RUN_DURATION = 0.8  # [s] of the node-set run
OFFLINE_DURATION = 0.3  # [s] of the bags written offline


def run_main(main, *argv):
    """Run a main() in this process; return (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(arg) for arg in argv])
    return status, out.getvalue(), err.getvalue()


def moving_values(urdf_path, duration, offsets):
    """
    Return the parameters of a run of a URDF arm moving from its home pose by ``offsets``.

    The PIDs and the home pose are arm_parameters'; the move takes the whole run, with its
    via point halfway.
    """
    values = arm_values(read_urdf_file(urdf_path), urdf_path)
    home = np.array(values['trajectory.start'])
    final = home + np.asarray(offsets)
    values.update({'trajectory.final': final.tolist(),
                   'trajectory.via': ((home + final) / 2.0 + 0.05).tolist(),
                   'trajectory.duration': duration, 'trajectory.via_times': [duration / 2.0],
                   'run_duration': duration})
    return params.validate(values)


def renamed(text, names):
    """Return URDF text with its joints joint1 … jointN renamed ``names``."""
    for i, name in enumerate(names):
        assert text.count(f'name="joint{i + 1}"') == 1, i
        text = text.replace(f'name="joint{i + 1}"', f'name="{name}"')
    return text


def six_joint_urdf(folder):
    """Write the six-joint test arm with UR-like joint names; return (path, overrides)."""
    path = folder / 'six_ur_names.urdf'
    path.write_text(renamed(SIX_JOINT_ARM.read_text(encoding='utf-8'), UR_NAMES),
                    encoding='utf-8')
    return path, [0.6, -0.3, 0.4, -0.5, 0.5, 0.8]


def three_joint_urdf(folder):
    """Write a planar three-link arm (the paper's links, one more) as a URDF; (path, offsets)."""
    defaults = params.load()
    three = {name: list(defaults[name]) + [defaults[name][-1]] for name in params.PER_LINK}
    path = folder / 'three_link.urdf'
    text = renamed(urdf_text({**defaults, **three}), THREE_NAMES)
    path.write_text(text.replace('<robot name="planar2dof"', '<robot name="three_link_arm"'),
                    encoding='utf-8')
    return path, [0.8, -0.4, 0.3]


def stamped(message, stamp_ns):
    """Return ``message`` with header.stamp set to ``stamp_ns`` [ns]."""
    message.header.stamp.sec, message.header.stamp.nanosec = lockstep.split_nanoseconds(
        stamp_ns)
    return message


def offline_bag(path, values, names, namespace='/', with_description=True):
    """
    Write the bag of an offline closed-loop run as the node set records it; return its record.

    /run_parameters, /robot_description (the URDF text, unless ``with_description`` is
    false), /joint_states, /setpoint windows of 50 steps, /end_effector and every joint's
    ``<name>/reaction`` (zero wrenches): no /link_poses, /link_momenta, /energy.
    """
    record = closed_loop.run(values)
    urdf = Path(values['robot_description_file']).read_text(encoding='utf-8')
    dt, window, rows = values['control_period'], 50, []

    def add(topic, message, log_time):
        rows.append((interface.resolve(topic.name, namespace), topic.type_name, log_time,
                     serialize_message(message)))

    add(interface.RUN_PARAMETERS, String(data=params.ros_parameter_file(values)), 0)
    if with_description:
        add(interface.ROBOT_DESCRIPTION, String(data=urdf), 1)
    for k in range(len(record.t)):
        stamp, log_time = round(k * dt * 1e9), 1_000 + k * 10_000
        if k % window == 0:
            points = [JointTrajectoryPoint(
                positions=record.q_des[i].tolist(), velocities=record.qd_des[i].tolist(),
                accelerations=[0.0] * len(names), time_from_start=Duration(nanosec=round(
                    (i - k) * dt * 1e9))) for i in range(k, min(k + window, len(record.t)))]
            add(interface.SETPOINT, stamped(JointTrajectory(joint_names=list(names),
                                                            points=points), stamp), log_time)
        add(interface.JOINT_STATES, stamped(JointState(
            name=list(names), position=record.q[k].tolist(), velocity=record.qd[k].tolist(),
            effort=record.tau[k].tolist()), stamp), log_time + 1)
        tip = stamped(PointStamped(), stamp)
        tip.point.x, tip.point.y, tip.point.z = record.end_effector[k].tolist()
        add(interface.END_EFFECTOR, tip, log_time + 2)
        for name in names:
            add(interface.reaction_topic(name), stamped(WrenchStamped(), stamp), log_time + 3)
    with BagWriter(path) as writer:
        for topic in dict.fromkeys(row[0] for row in rows):
            writer.add_topic(topic, next(row[1] for row in rows if row[0] == topic),
                             QosDescription())
        for topic, _type, log_time, data in rows:
            writer.write(topic, data, log_time)
    return record


def legend_texts(draw, data):
    """Return every legend entry of a figure ``draw(fig, data)`` draws."""
    fig = figures.new_figure()
    draw(fig, data)
    return [text.get_text() for ax in fig.axes if ax.get_legend()
            for text in ax.get_legend().get_texts()]


def assert_one_curve_per_joint(data, names):
    """Assert Fig. 7, the tracking error and the torques have a named entry per joint."""
    angles = legend_texts(figures.fig07_joint_angles, data)
    assert angles == [f'θ{j + 1} ({name}) {kind}' for j, name in enumerate(names)
                      for kind in ('achieved', 'desired')]
    errors = [text for text in legend_texts(figures.tracking_error, data)
              if text.startswith('e')]
    assert errors == [f'e{j + 1} ({name}) = θ{j + 1} desired − achieved'
                      for j, name in enumerate(names)]
    torques = [text for text in legend_texts(figures.torques, data) if text.startswith('τ')]
    assert torques == [f'τ{j + 1} {name} applied' for j, name in enumerate(names)]


def table_rows(markdown, heading):
    """Return the cells of the joint rows (| θN … |) of the table under a '## heading'."""
    section = markdown.split(f'## {heading}', 1)[1].split('\n## ', 1)[0]
    return [[cell.strip() for cell in line.strip('|').split('|')]
            for line in section.splitlines() if line.startswith('| θ')]


def assert_names_the_arm(markdown, robot, names):
    """Assert report.md names the arm, its joints, and has one table row per joint."""
    joints = ', '.join(f'`{name}`' for name in names)
    assert f'| arm | `{robot}` (a URDF arm), {len(names)} joints: {joints} |' in markdown
    for heading in ('Table 3', 'Tracking error'):
        rows = table_rows(markdown, heading)
        assert [row[0] for row in rows] == [f'θ{j + 1} ({name})'
                                            for j, name in enumerate(names)], heading
    assert all(row[-1] == '-' for row in table_rows(markdown, 'Table 3'))  # no paper column
    for j, name in enumerate(names):
        assert f'| {name} | ' in markdown  # its gains


@pytest.fixture(scope='module')
def six_joint_run(tmp_path_factory):
    """
    Run the node set on the six-joint test arm in lockstep (domain 230); return (bag, values).

    Its URDF is a copy that is deleted once the run is over: the reader must take the arm
    from the bag.
    """
    folder = tmp_path_factory.mktemp('six_joint')
    urdf = folder / 'six_joint_arm.urdf'
    urdf.write_text(SIX_JOINT_ARM.read_text(encoding='utf-8'), encoding='utf-8')
    values = moving_values(urdf, RUN_DURATION, [0.6, -0.3, 0.4, -0.5, 0.5, 0.8])
    parameter_file = folder / 'params.yaml'
    parameter_file.write_text(params.ros_parameter_file(values), encoding='utf-8')
    names = read_urdf_file(urdf).joint_names
    bag, codes, logs = run_node_set(
        folder, 230, ['--params-file', str(parameter_file), '-p', f'run_duration:={RUN_DURATION}'],
        joint_names=names)
    assert all(code == 0 for code in codes.values()), (codes, logs)
    urdf.unlink()
    return bag, values


def test_reader_takes_the_arm_from_the_bags_urdf(six_joint_run):
    """Prove the joints and the arm are the bag's /robot_description's, every topic read."""
    bag, values = six_joint_run
    run = read_run(bag)
    names = tuple(f'joint{j}' for j in range(1, 7))
    assert run.joints == names
    assert run.arm.name == 'six_joint_arm' and run.arm.tip_link == 'tool0'
    assert run.arm_source == "the bag's /robot_description (URDF)"
    assert run.parameter_note is None and run.unusable == {}
    assert {f'{name}/reaction' for name in names} | {'link_poses', 'link_momenta',
                                                     'end_effector', 'energy'} <= set(run.streams)
    steps = round(RUN_DURATION / values['control_period']) + 1
    assert run.streams['link_poses'].rows.shape == (steps, 7 * 6)


def test_arm_points_of_a_urdf_arm(six_joint_run):
    """Prove the drawn arm ends at /end_effector and sits at the URDF's rigid FK pose."""
    data = load_data(six_joint_run[0])
    assert not data.paper_arm and data.views == ((0, 1), (0, 2))
    t, points, source = arm_points(data)
    assert source == '/link_poses' and points.shape == (len(t), 7, 3)
    tip = data.bag.streams['end_effector']
    assert np.array_equal(tip.stamps, data.bag.streams['link_poses'].stamps)
    assert np.max(np.abs(points[:, -1] - tip.rows)) < 1e-9
    # The compliant joints sag under load: a few millimetres from the rigid arm at most.
    rigid = rigid_points(data.arm, data.run['q'])
    deviation = np.max(np.linalg.norm(points - rigid, axis=2))
    assert 0.0 < deviation < 5e-3, deviation


def test_report_of_a_six_joint_run(six_joint_run, tmp_path):
    """Prove every figure is written, report.md names the arm, one row per URDF joint."""
    status, stdout, stderr = run_main(report.main, six_joint_run[0], '--out', tmp_path)
    assert status == 0, stderr
    assert 'report: skipped fig' not in stderr and ' not in the bag' not in stderr
    for name in PNGS:
        with Image.open(tmp_path / name) as image:
            assert (image.format, image.size) == ('PNG', (800, 500)), name
    with Image.open(tmp_path / GIF) as image:
        assert image.format == 'GIF' and image.n_frames > 1
    markdown = (tmp_path / 'report.md').read_text(encoding='utf-8')
    names = [f'joint{j}' for j in range(1, 7)]
    assert_names_the_arm(markdown, 'six_joint_arm', names)
    assert "| arm read from | the bag's /robot_description (URDF) |" in markdown
    assert '## Skipped' not in markdown
    for name in PNGS + (GIF,):
        assert f']({name})' in markdown, name
    assert_one_curve_per_joint(load_data(six_joint_run[0]), names)


def test_run_summary_of_a_six_joint_run(six_joint_run):
    """Prove run_summary names the arm and gives a tracking-error line per URDF joint."""
    status, stdout, stderr = run_main(run_summary.main, six_joint_run[0])
    assert status == 0, stderr
    lines = stdout.splitlines()
    names = [f'joint{j}' for j in range(1, 7)]
    assert lines[0] == f'arm six_joint_arm: 6 joints ({", ".join(names)})'
    assert [line.split()[0] for line in lines[3:9]] == [f'θ{j}' for j in range(1, 7)]
    errors = [line for line in lines if line.startswith('tracking error ')]
    assert [line.split()[2] for line in errors] == [f'{name}:' for name in names]


@pytest.mark.parametrize('arm, namespace', [(three_joint_urdf, '/'),
                                            (six_joint_urdf, '/arm1')],
                         ids=['three_joints', 'six_joints_in_arm1'])
def test_offline_bag_of_a_urdf_arm(tmp_path, arm, namespace):
    """Prove URDF joint names and <name>/reaction are read and the report follows them."""
    urdf, offsets = arm(tmp_path)
    names = read_urdf_file(urdf).joint_names
    robot = read_urdf_file(urdf).name
    values = moving_values(urdf, OFFLINE_DURATION, offsets)
    bag = tmp_path / 'bag'
    record = offline_bag(bag, values, names, namespace)
    urdf.unlink()  # the report must take the arm from the bag
    run = read_run(bag)
    assert run.namespace == namespace and run.joints == tuple(names)
    assert run.arm.name == robot and run.skipped == {} and run.unusable == {}
    for name in names:
        assert run.streams[f'{name}/reaction'].rows.shape == (len(record.t), 6)
    assert np.array_equal(run.streams['joint_states'].rows[:, 0], record.q)
    status, _stdout, stderr = run_main(report.main, bag, '--out', tmp_path / 'out')
    assert status == 0, stderr
    missing = {'fig05_link1_cm.png': 'link_poses', 'fig06_link1_momentum.png': 'link_momenta',
               'energy.png': 'energy'}
    for name in PNGS + (GIF,):
        assert (tmp_path / 'out' / name).exists() == (name not in missing), name
    for name, topic in missing.items():
        assert f'report: {interface.resolve(topic, namespace)} not in the bag: {name}' in stderr
    markdown = (tmp_path / 'out' / 'report.md').read_text(encoding='utf-8')
    assert_names_the_arm(markdown, robot, names)
    data = load_data(bag)
    assert_one_curve_per_joint(data, names)
    reactions = legend_texts(figures.reaction_forces, data)
    assert reactions == ['Fx', 'Fy', 'Fz (along the axis)']  # the first joint's axes only
    titles = [ax.get_title() for ax in _figure_axes(figures.reaction_forces, data)]
    assert titles == list(names)
    status, stdout, stderr = run_main(run_summary.main, bag)
    assert status == 0, stderr
    assert [line.split()[2] for line in stdout.splitlines()
            if line.startswith('tracking error ')] == [f'{name}:' for name in names]


def _figure_axes(draw, data):
    """Return the visible axes of a figure ``draw(fig, data)`` draws."""
    fig = figures.new_figure()
    draw(fig, data)
    return [ax for ax in fig.axes if ax.get_visible()]


@pytest.mark.parametrize('keep_file', [True, False], ids=['urdf_file', 'no_urdf_at_all'])
def test_bag_without_robot_description(tmp_path, keep_file):
    """
    Prove a bag without /robot_description takes the arm from robot_description_file.

    With that file gone too, the joints are /joint_states' and the arm drawings are skipped
    with a line saying why; the other figures, report.md and run_summary are made.
    """
    urdf, offsets = six_joint_urdf(tmp_path)
    values = moving_values(urdf, OFFLINE_DURATION, offsets)
    bag = tmp_path / 'bag'
    offline_bag(bag, values, UR_NAMES, with_description=False)
    if not keep_file:
        urdf.unlink()
    run = read_run(bag)
    assert run.joints == UR_NAMES
    status, _stdout, stderr = run_main(report.main, bag, '--out', tmp_path / 'out')
    assert status == 0, stderr
    markdown = (tmp_path / 'out' / 'report.md').read_text(encoding='utf-8')
    if keep_file:
        assert run.arm.joint_names == list(UR_NAMES)
        assert run.arm_source == (f'robot_description_file {urdf} (the bag has no '
                                  '/robot_description)')
        assert all((tmp_path / 'out' / name).exists() for name in ARM_DRAWINGS)
        assert 'report: skipped fig' not in stderr
        return
    assert run.arm is None and 'cannot be read' in run.arm_source
    for name in ARM_DRAWINGS:
        line = f"skipped {name}: the URDF arm's links are unknown ({run.arm_source})"
        assert f'report: {line}' in stderr.splitlines()
        assert f'- {line}' in markdown
        assert not (tmp_path / 'out' / name).exists()
    for name in ('fig04_theta1.png', 'fig07_joint_angles.png', 'fig08_end_effector_path.png',
                 'tracking_error.png', 'torques.png', 'reaction_forces.png'):
        assert (tmp_path / 'out' / name).exists(), name
    assert '| arm | `unknown` (a URDF arm), 6 joints: ' in markdown
    status, stdout, stderr = run_main(run_summary.main, bag)
    assert status == 0, stderr
    assert 'tracking error wrist_3_joint: ' in stdout
