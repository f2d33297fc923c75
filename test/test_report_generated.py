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
``report`` on generated bags of any part of a run (issue 20): it never fails a good run.

A run of the paper's arm is stepped here as the plant steps it (the model and the PIDs of
the run's parameters, each state published with the efforts applied over the period
before it) and encoded as the node set publishes it: the plant's per-step messages by its
own encoders (:class:`planar2dof_sim.messages.StepMessages`), the trajectory node's
/setpoint windows, one step ahead, the PIDs' /effort_commands and the latched
/run_parameters, /robot_description and, at the end, /run_complete, in the order the
recorder receives them. A :class:`Damage` then takes from the bag what a recording can
lack: the steps before a late start, gaps that differ per topic or are common to all (a
lost chunk), a cut end (no /run_complete), whole topics; and it adds the steps the plant
re-sent (every per-step message again, the windows and the answers too). Hypothesis draws
the damage; a few named cases stand beside it, among them the bag whose first
/joint_states stamp was 0.001 s, which made Fig. 12 fail on an opacity above 1.

For each bag ``report`` (its ``main``) must exit 0 with a report.md whose every linked file
exists; every output is either drawn or named in report.md with why not; the figures that
need only the steps there are drawn; and report.md names each topic the damage shortened,
with the first and last time it holds, and /run_complete when the end was cut. Nothing is
compared with numbers of the report's own making. No DDS.
"""

import contextlib
from dataclasses import dataclass, field
import io
import math
import re

from builtin_interfaces.msg import Duration
from harness.bag_checks import write_bag
from hypothesis import given, settings, strategies as st
import numpy as np
from planar2dof_sim import assembly, closed_loop, interface, lockstep, params
from planar2dof_sim.messages import StepMessages
from planar2dof_sim.report import figures
from planar2dof_sim.report.cli import main
from planar2dof_sim.urdf import urdf_text
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

#: Every file of a report, named here independently of the code under test.
OUTPUTS = ('fig04_theta1.png', 'fig05_link1_cm.png', 'fig06_link1_momentum.png',
           'fig07_joint_angles.png', 'fig08_end_effector_path.png', 'fig09_arm_t0.png',
           'fig10_arm_via.png', 'fig11_arm_final.png', 'fig12_stroboscopic.png',
           'tracking_error.png', 'torques.png', 'reaction_forces.png', 'energy.png', 'arm.gif')
#: The arm at one instant, drawn from /joint_states alone (a single step is enough).
SNAPSHOTS = ('fig09_arm_t0.png', 'fig10_arm_via.png', 'fig11_arm_final.png')
#: Drawn over time from /joint_states alone: two steps are enough.
FROM_STATES = ('torques.png', 'fig12_stroboscopic.png', 'arm.gif')
JOINTS = ('joint1', 'joint2')
#: The plant's per-step topics (relative names), in the order it publishes them.
PLANT_TOPICS = ('joint_states', 'clock', 'link_poses', 'link_momenta', 'end_effector',
                'energy') + tuple(f'{joint}/reaction' for joint in JOINTS)
#: The per-step topics the report reads, each of which report.md must name when short.
READ_TOPICS = tuple(topic for topic in PLANT_TOPICS if topic != 'clock') + ('setpoint',)
#: The plant's topics whose messages carry their step's stamp.
STAMPED = ('joint_states', 'link_poses', 'end_effector') + tuple(
    f'{joint}/reaction' for joint in JOINTS)
#: Every topic with messages at every step.
EVERY_STEP = PLANT_TOPICS + ('setpoint', 'effort_commands')
#: Topics a recording may lack whole (the latched ones the plant sends at its start too).
DROPPABLE = EVERY_STEP + ('robot_description', 'run_parameters')
GENERATED = 10  # bags Hypothesis draws: 3 to 6 s of report each on a 2-core machine
GIF_FRAMES_HERE = 4  # frames of arm.gif in the reports of damaged bags
SHORT_RUN = 0.2  # [s] of sim time: the bags Hypothesis damages
LONG_RUN = 4.5  # [s]: Fig. 12 draws every 0.5 s from 4 s on; 4.5 s ends on that grid
MOVE = np.array([0.3, -0.2])  # [rad] of each joint from the default start to the end
VIA = np.array([0.2, -0.05])  # [rad] from the default start to the via point
WINDOW = 10  # [steps] per /setpoint window of the short run: a lost window is a gap
STEP_WALL = 1_000_000  # [ns] of wall time between two steps as the recorder receives them
RESEND_WALL = 250_000_000  # [ns]: the plant re-sends a step after 0.25 s without an answer
TYPES = {topic.name: topic.type_name for topic in (
    interface.JOINT_STATES, interface.CLOCK, interface.LINK_POSES, interface.LINK_MOMENTA,
    interface.END_EFFECTOR, interface.ENERGY, interface.SETPOINT, interface.EFFORT_COMMANDS,
    interface.RUN_PARAMETERS, interface.ROBOT_DESCRIPTION, interface.RUN_COMPLETE)}
TYPES.update({interface.reaction_topic(joint).name: interface.reaction_topic(joint).type_name
              for joint in JOINTS})


def run_values(duration, window):
    """
    Return the parameters of a run of ``duration`` [s] whose whole plan fits in it.

    The arm moves by MOVE from the default start, through a via point halfway; the
    setpoints go out in windows of ``window`` steps.
    """
    start = np.array(params.load()['trajectory.start'])
    return params.load(overrides={
        'run_duration': duration, 'trajectory.duration': duration,
        'trajectory.via_times': [duration / 2.0], 'trajectory.final': (start + MOVE).tolist(),
        'trajectory.via': (start + VIA).tolist(), 'trajectory.setpoint_window': window})


#: The steps of the short run, 0 … N.
SHORT_STEPS = assembly.step_count(run_values(SHORT_RUN, WINDOW)) + 1


@dataclass(frozen=True)
class Run:
    """
    The messages of one run as its nodes publish them, step by step.

    :ivar values: the run's parameters
    :ivar states: per control step k (t = k · control_period), the plant's messages of it,
        [(relative topic, CDR bytes)] in publish order
    :ivar answers: per step, the PIDs' /effort_commands of it (CDR bytes)
    :ivar windows: per window w, /setpoint of the steps w·W … (w + 1)·W − 1 (CDR bytes)
    """

    values: dict
    states: list
    answers: list
    windows: list


def plant_messages(build, k, dt, out, applied):
    """Return [(relative topic, CDR bytes)] of step k as the plant publishes them, in order."""
    sec, nanosec = lockstep.split_nanoseconds(round(k * dt * 1e9))
    return [('joint_states', build.joint_state(sec, nanosec, out, applied)),
            ('clock', build.clock(sec, nanosec)),
            ('link_poses', build.link_poses(sec, nanosec, out)),
            ('link_momenta', build.link_momenta(out)),
            ('end_effector', build.end_effector(sec, nanosec, out)),
            ('energy', build.energy(out))] + [
        (f'{joint}/reaction', build.reaction(j, sec, nanosec, out))
        for j, joint in enumerate(JOINTS)]


def setpoint_window(plan, first, window, dt):
    """Return the CDR bytes of /setpoint of steps first … first + window − 1, as sent."""
    q, qd, qdd = plan.sample_many((first + np.arange(window)) * dt)
    message = JointTrajectory(joint_names=list(JOINTS))
    message.header.stamp = interface.step_stamp(first, dt)
    for i in range(window):
        sec, nanosec = lockstep.split_nanoseconds(round(i * dt * 1e9))
        message.points.append(JointTrajectoryPoint(
            positions=q[i].tolist(), velocities=qd[i].tolist(), accelerations=qdd[i].tolist(),
            time_from_start=Duration(sec=sec, nanosec=nanosec)))
    return serialize_message(message)


def step_run(values):
    """
    Return the :class:`Run` of ``values``: the plant and the PIDs stepped as the node set does.

    Step k's state is published with the efforts applied over the period before it (the
    safe torque, 0 N·m, at step 0), and the PIDs answer it from it and the setpoint of k.
    """
    chain, integrator, x = assembly.build_plant(values)
    controllers = assembly.build_controllers(values)
    dt, n_steps = values['control_period'], assembly.step_count(values)
    plan = assembly.build_trajectory(values)
    q_des, qd_des, _ = plan.sample_many(np.arange(n_steps + 1) * dt)
    build = StepMessages(JOINTS)
    applied, states, answers = [0.0] * len(JOINTS), [], []
    for k in range(n_steps + 1):
        out = chain.outputs(x, applied)
        states.append(plant_messages(build, k, dt, out, applied))
        efforts = closed_loop.control_efforts(controllers, q_des[k], qd_des[k],
                                              out.joint_angles, out.joint_rates)
        commands = [JointState(name=[joint], effort=[float(effort)])
                    for joint, effort in zip(JOINTS, efforts)]
        for command in commands:
            command.header.stamp = interface.step_stamp(k, dt)
        answers.append([serialize_message(command) for command in commands])
        applied = list(chain.checked_torques(efforts))
        if k < n_steps:
            x = integrator.step(x, applied, k * dt, dt)
    window = values['trajectory.setpoint_window']
    # Through the window of step N + 1: the trajectory node answers the clock of N with it.
    windows = [setpoint_window(plan, first, window, dt)
               for first in range(0, n_steps + 2, window)]
    return Run(values, states, answers, windows)


@dataclass(frozen=True)
class Damage:
    """
    What a recording lacks of a run, and what it holds twice.

    :ivar first: first step recorded (a late start: the steps before it are lost)
    :ivar last: last step recorded, None: up to the run's end and /run_complete
    :ivar lost: {relative topic: steps of it the recorder lost}; a /setpoint step is the
        window messages published at that step
    :ivar resent: steps the plant re-sent (every per-step message again, and the answers)
    :ivar absent: relative topics not recorded at all
    """

    first: int = 0
    last: object = None
    lost: dict = field(default_factory=dict)
    resent: frozenset = frozenset()
    absent: frozenset = frozenset()

    def keeps(self, topic, step):
        """Return whether the bag holds ``topic``'s message(s) published at ``step``."""
        return topic not in self.absent and self.first <= step and (
            self.last is None or step <= self.last) and step not in self.lost.get(topic, ())


def due_windows(step, window, again=False):
    """
    Return the /setpoint windows the trajectory node sends on the clock of ``step``.

    It answers step k with the windows up to the one holding k + 1, each once; a clock
    seen ``again`` (a re-sent step) with every one of those.
    """
    covering = range(step // window, (step + 1) // window + 1)
    return [w for w in covering if again or step == 0 or w * window > step]


def write_run(path, run, damage):
    """Write the bag of ``run`` with ``damage`` as the recorder would have; return its path."""
    values, records, log_time = run.values, [], 1_700_000_000 * 1_000_000_000
    window = values['trajectory.setpoint_window']

    def add(topic, data, step):
        nonlocal log_time
        log_time += 1_000  # 1 µs between two messages received
        if damage.keeps(topic, step):
            records.append((interface.resolve(topic), TYPES[topic], log_time, data))

    latched = (('run_parameters', String(data=params.ros_parameter_file(values))),
               ('robot_description', String(data=urdf_text(values))))
    for topic, message in latched:  # transient local: a late recorder gets them too
        add(topic, serialize_message(message), damage.first)
    for k, (state, answers) in enumerate(zip(run.states, run.answers)):
        for again in (False, True) if k in damage.resent else (False,):
            log_time += RESEND_WALL if again else STEP_WALL
            for topic, data in state:
                add(topic, data, k)
            for w in due_windows(k, window, again):
                add('setpoint', run.windows[w], k)
            for data in answers:  # a re-sent state is answered again, alike
                add('effort_commands', data, k)
    if damage.last is None:
        add('run_complete', serialize_message(Bool(data=True)), len(run.states) - 1)
    return write_bag(path, records)


def run_report(bag, folder):
    """Run report's main() on ``bag`` into ``folder``; return (status, report.md, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(bag), '--out', str(folder)])
    path = folder / 'report.md'
    return status, path.read_text(encoding='utf-8') if path.exists() else None, err.getvalue()


def section(markdown, heading):
    """Return the text of the '## heading' section of report.md ('' when it has none)."""
    parts = markdown.split(f'\n## {heading}', 1)
    return parts[1].split('\n## ', 1)[0] if len(parts) > 1 else ''


def recorded_steps(run, damage, topic):
    """Return the steps of the run whose ``topic`` the bag holds, sorted (0 … N only)."""
    n_steps = len(run.states)
    if topic != 'setpoint':
        return [k for k in range(n_steps) if damage.keeps(topic, k)]
    window = run.values['trajectory.setpoint_window']
    sent = {w for k in range(n_steps) if damage.keeps('setpoint', k)
            for w in due_windows(k, window, again=k in damage.resent)}
    return sorted({w * window + i for w in sent for i in range(window)} & set(range(n_steps)))


def run_steps(run, damage):
    """
    Return the steps of the run a report can know of: 0 … N by its /run_parameters.

    Without them the run's length is unknown: up to the last step a stamped topic of the
    plant holds (its unstamped ones take their stamps from /joint_states).
    """
    if 'run_parameters' not in damage.absent:
        return list(range(len(run.states)))
    held = [k for topic in STAMPED for k in recorded_steps(run, damage, topic)]
    return list(range(max(held, default=0) + 1))


def time_text(run, step):
    """Return the time of ``step`` as a report names a time [s]: its shortest decimal."""
    return f'{round(step * run.values["control_period"], 9)}'


def check_report(run, damage, folder):
    """Report the bag of ``run`` with ``damage``; assert it is whole and names what is lacking."""
    bag = write_run(folder / 'bag', run, damage)
    status, markdown, stderr = run_report(bag, folder / 'report')
    assert status == 0, stderr
    assert markdown is not None, stderr
    linked = re.findall(r'!\[[^\]]*\]\(([^)]+)\)', markdown)
    for name in linked:
        assert (folder / 'report' / name).stat().st_size > 0, name
    skipped = section(markdown, 'Skipped')
    for name in OUTPUTS:
        assert (name in linked) != (name in skipped), (name, skipped)
    states = recorded_steps(run, damage, 'joint_states')
    drawn = SNAPSHOTS if len(states) == 1 else SNAPSHOTS + FROM_STATES if states else ()
    for name in drawn:
        assert name in linked, (name, skipped)
    recorded = section(markdown, 'Recorded data')
    assert recorded, markdown
    whole = run_steps(run, damage)
    for topic in READ_TOPICS:
        steps = [k for k in recorded_steps(run, damage, topic) if k <= whole[-1]]
        if steps != whole:
            assert f'- /{topic}: ' in recorded, (topic, recorded)
        if steps and steps != whole and topic == 'joint_states':
            line = recorded.split(f'- /{topic}: ', 1)[1].split('\n', 1)[0]
            assert f't = {time_text(run, steps[0])} ' in line, line
            assert f' {time_text(run, steps[-1])} s' in line, line
    if damage.last is not None:
        assert '- /run_complete ' in recorded, recorded
    if damage == Damage():
        assert '\n- ' not in recorded, recorded


@pytest.fixture(scope='module')
def short_run():
    """Return the :class:`Run` of SHORT_RUN seconds, setpoints in windows of WINDOW steps."""
    return step_run(run_values(SHORT_RUN, WINDOW))


@pytest.fixture(scope='module')
def few_gif_frames():
    """Make arm.gif of GIF_FRAMES_HERE frames while a test of this module runs."""
    # Every frame is drawn alike: a few exercise the writer as fifty do, at a tenth of the
    # time, which the damaged bags spend on their figures instead.
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(figures, 'GIF_FRAMES', GIF_FRAMES_HERE)
        yield


def test_report_of_a_bag_that_starts_after_t0(few_gif_frames, tmp_path):
    """Prove a bag whose first /joint_states is at t = 0.001 s (step 0 lost) gets a report."""
    # The recording that failed: 4.5 s at 1 kHz, so Fig. 12's strobe ran from 0.001 s in
    # 0.5 s steps to 4.501 s, past the last state.
    run = step_run(run_values(LONG_RUN, params.load()['trajectory.setpoint_window']))
    check_report(run, Damage(first=1), tmp_path)
    assert (tmp_path / 'report' / 'fig12_stroboscopic.png').stat().st_size > 0


@pytest.mark.parametrize('damage', [
    Damage(),
    Damage(first=120, last=120),
    Damage(last=0),
    Damage(first=40, lost={topic: frozenset(range(60, 80)) for topic in PLANT_TOPICS}),
    Damage(lost={'joint_states': frozenset({5, 6, 150})}, resent=frozenset({0, 5, 99})),
    Damage(absent=frozenset({'setpoint', 'link_poses', 'energy'}), last=150),
    Damage(absent=frozenset({'joint_states'})),
    Damage(last=100, absent=frozenset({'run_parameters', 'robot_description'})),
], ids=['whole', 'single_step', 'only_step_0', 'late_start_and_lost_chunk',
        'state_gaps_and_resends', 'topics_absent_and_cut', 'no_joint_states',
        'no_parameters_and_cut'])
def test_named_damage(short_run, few_gif_frames, damage, tmp_path):
    """Prove named cases of what a recording may lack give a whole report that says so."""
    check_report(short_run, damage, tmp_path)


def runs_of_steps(n_steps):
    """Return a strategy of sets of steps of 0 … n_steps − 1 in a few runs (gaps)."""
    return st.lists(st.tuples(st.integers(0, n_steps - 1), st.integers(1, n_steps // 4)),
                    max_size=3).map(lambda runs: frozenset(
                        k for start, length in runs for k in range(start, start + length)))


def lost_steps(n_steps):
    """Return a strategy of the steps one topic loses: a few gaps, perhaps its first steps."""
    # A volatile reader misses what a writer sent before the two matched: each topic its own.
    head = st.just(0) | st.integers(1, n_steps // 3)
    return st.builds(lambda gaps, first: gaps | frozenset(range(first)),
                     runs_of_steps(n_steps), head)


@st.composite
def damages(draw, n_steps):
    """Draw a :class:`Damage` of a run of ``n_steps`` steps (0 … n_steps − 1)."""
    first = draw(st.just(0) | st.integers(0, n_steps - 1))
    last = draw(st.none() | st.just(first) | st.integers(first, n_steps - 1))
    common = draw(runs_of_steps(n_steps))  # a chunk lost: every topic at once
    lost = {topic: common | draw(lost_steps(n_steps))
            for topic in draw(st.sets(st.sampled_from(EVERY_STEP)))}
    lost.update({topic: common for topic in EVERY_STEP if topic not in lost and common})
    resent = draw(st.frozensets(st.integers(0, n_steps - 1), max_size=5))
    return Damage(first, last, lost, resent, draw(st.sets(st.sampled_from(DROPPABLE),
                                                          max_size=3)))


@settings(max_examples=GENERATED, deadline=None, derandomize=True, database=None)
@given(damage=damages(SHORT_STEPS))
def test_generated_damage(short_run, few_gif_frames, tmp_path_factory, damage):
    """Prove any damage Hypothesis draws gives a whole report naming what the bag lacks."""
    check_report(short_run, damage, tmp_path_factory.mktemp('generated'))


def test_the_generated_run_is_the_offline_loop(short_run):
    """Prove the generated states are simulate's closed loop: its angles, rates and efforts."""
    record = closed_loop.run(short_run.values)
    states = [deserialize_message(dict(state)['joint_states'], JointState)
              for state in short_run.states]
    assert len(states) == len(record.t)
    assert np.array_equal([state.position for state in states], record.q)
    assert np.array_equal([state.velocity for state in states], record.qd)
    # Each state carries the efforts applied over the period before it, 0 N·m before step 0.
    assert np.array_equal([state.effort for state in states[1:]], record.tau[:-1])
    assert np.allclose(record.q[-1], record.q[0] + MOVE, atol=math.radians(10.0))
