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
Run the node set as separate processes, for the tests and the benchmarks.

Each run starts the recorder, waits for its ready line, then trajectory, two PIDs and the
plant from the installed executables, in lockstep, with loopback-only discovery and the
caller's ROS_DOMAIN_ID; every process is stopped before the run returns.
"""

import os
from pathlib import Path
import signal
import subprocess
import time

from ament_index_python.packages import get_package_prefix
from planar2dof_sim import interface, lockstep
from planar2dof_sim.bag.reader import read_run

# The executables of the package the ament index finds (the sourced install), wherever the
# workspace is: <prefix>/lib/planar2dof_sim.
BIN = Path(get_package_prefix('planar2dof_sim')) / 'lib' / 'planar2dof_sim'
RUN_DURATION = 1.5


def node_environment(domain_id):
    """Return the environment of a test's processes: loopback discovery, own domain."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=str(domain_id), PYTHONUNBUFFERED='1')
    env.setdefault('ROS_LOG_DIR', '/tmp/planar2dof_sim_test_logs')
    return env


def start(name, args, env, logs):
    """Start one installed executable in its own process group; output to a log file."""
    log = open(logs / f'{name}.log', 'w')
    return subprocess.Popen([str(BIN / args[0])] + args[1:], env=env, stdout=log,
                            stderr=subprocess.STDOUT, start_new_session=True)


def stop(processes, timeout=10.0):
    """
    SIGINT every process group still alive, the recorder last; SIGKILL what hangs.

    The recorder is stopped once the others have exited: a node waits at exit until its
    subscribers acknowledged what it sent (node_main.flush_publishers), and a sample the
    transport dropped comes again only then, to a recorder that must still be there.

    A node still alive after ``timeout`` first gets SIGUSR1, which prints its threads' Python
    stacks into its log (node_main registers faulthandler), so a hang can be told apart.
    """
    codes = {}
    for last in (False, True):
        group = {name: process for name, process in processes.items()
                 if (name == 'recorder') == last}
        for process in group.values():
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        for name, process in group.items():
            try:
                codes[name] = process.wait(timeout)
            except subprocess.TimeoutExpired:
                process.send_signal(signal.SIGUSR1)
                time.sleep(1.0)
                os.killpg(process.pid, signal.SIGKILL)
                codes[name] = process.wait()
    return {name: codes[name] for name in processes}


def wait_for_line(logs, name, text, process, timeout=30.0):
    """Wait until a process's log holds ``text`` (polling its log file)."""
    deadline = time.monotonic() + timeout
    while text not in (logs / f'{name}.log').read_text():
        assert process.poll() is None, (logs / f'{name}.log').read_text()
        assert time.monotonic() < deadline, f'{name} did not log {text!r} within {timeout} s'
        time.sleep(0.05)


def start_pid(j, common, env, logs, name=None, joint_name=None):
    """Start the PID of joint j (1-based) with the common arguments (joint jN by default)."""
    return start(name or f'pid{j}', ['pid', '--ros-args', '-r', f'__node:=pid_joint{j}', '-p',
                                     f'joint_name:={joint_name or f"joint{j}"}'] + common,
                 env, logs)


def start_composed(common, env, logs, joint_names):
    """
    Start plant, trajectory and one PID per joint as nodes of one process (``container``).

    Its log is plant.log; trajectory.log and pidN.log link to it (each line names its node).
    """
    members = ['--plant', '--trajectory'] + [item for j, name in enumerate(joint_names, start=1)
                                             for item in ('--pid', f'pid_joint{j}={name}')]
    process = start('plant', ['container'] + members + ['--ros-args'] + common + [
        '-p', f'plant.wait_for_controllers:={len(joint_names)}'], env, logs)
    for name in ['trajectory'] + [f'pid{j}' for j in range(1, len(joint_names) + 1)]:
        (logs / f'{name}.log').symlink_to('plant.log')
    return process


def parameter_files(arguments):
    """
    Return (the ``--params-file FILE`` pairs, the other arguments) of a node's arguments.

    rcl applies parameter assignments in the order given, a file's ``/**`` section like a
    ``-p``: a file after the harness's ``-p wait_for_recorder:=true`` would undo it (a whole
    parameter set says false) and start the run without the recorder. A file is the base of
    a run, so it goes first and every ``-p`` overrides it, as in launch.sh.
    """
    files, others = [], []
    arguments = list(arguments)
    while arguments:
        argument = arguments.pop(0)
        if argument == '--params-file':
            files += [argument, arguments.pop(0)]
        else:
            others.append(argument)
    return files, others


def run_node_set(tmp_path, domain_id, extra=(), during=None, timeout=600.0, record=True,
                 controllers=None, namespace=None, joint_names=('joint1', 'joint2'),
                 composed=False):
    """
    Run the full node set once; return (bag path, exit codes, logs folder).

    :param extra: further ``--ros-args`` for every node
    :param during: callable(processes, common, env, logs) run once the plant has started
        the run (fault injection); it may add processes to the dict
    :param timeout: wall time the plant may take to finish the run [s]
    :param record: start the recorder (and make the plant wait for it); the bag path
        returned does not exist otherwise
    :param controllers: callable(common, env, logs) that starts the controllers in place of
        the two PIDs and returns them as {name: process} (a user's node); None: the PIDs
    :param namespace: namespace of every node, recorder included (``-r __ns:=/NS``, in
        ``common``); None: the root namespace
    :param joint_names: the arm's joints (a URDF arm's): one PID each, and the recorder's
        per-joint topics
    :param composed: plant, trajectory and the PIDs as nodes of one process (``container``,
        as launch.sh starts them), keyed 'plant'; its log is plant.log, which trajectory.log
        and pidN.log link to. Not with ``controllers``.
    """
    bag = tmp_path / 'bag'
    logs = tmp_path / 'logs'
    logs.mkdir()
    env = node_environment(domain_id)
    moved = ['-r', f'__ns:=/{namespace.strip("/")}'] if namespace else []
    files, extra = parameter_files(extra)
    common = moved + files + [
        '-p', 'plant.mode:=lockstep', '-p', f'run_duration:={RUN_DURATION}',
        '-p', f'wait_for_recorder:={str(record).lower()}'] + extra
    processes = {}
    if record:
        processes['recorder'] = start('recorder', ['recorder', '--ros-args'] + moved + [
            '-p', f'bag_path:={bag}', '-p', f'joint_names:=[{",".join(joint_names)}]'],
            env, logs)
    try:
        if record:
            wait_for_line(logs, 'recorder', 'recorder ready:', processes['recorder'])
        if composed:
            processes['plant'] = start_composed(common, env, logs, joint_names)
        else:
            processes['trajectory'] = start('trajectory', ['trajectory', '--ros-args'] + common,
                                            env, logs)
            if controllers is None:
                for j, name in enumerate(joint_names, start=1):
                    processes[f'pid{j}'] = start_pid(j, common, env, logs, joint_name=name)
            else:
                processes.update(controllers(common, env, logs))
            controller_nodes = len(processes) - record - 1  # but the recorder and the planner
            processes['plant'] = start('plant', ['plant', '--ros-args'] + common + [
                '-p', f'plant.wait_for_controllers:={controller_nodes}'], env, logs)
        if during is not None:
            wait_for_line(logs, 'plant', 'run starts', processes['plant'])
            during(processes, common, env, logs)
        plant_code = processes['plant'].wait(timeout=timeout)
    finally:
        codes = stop(processes)
    codes['plant'] = plant_code
    return bag, codes, logs


def joint_states(bag):
    """
    Return {step: (position, velocity, effort)} of /joint_states in a bag, via the bag reader.

    One entry per step (re-sends collapsed, the first kept); steps of the run's own
    control_period.
    """
    run = read_run(bag)
    states = run.streams[interface.JOINT_STATES.name]
    dt = run.values['control_period']
    return {lockstep.time_step(int(stamp), dt): tuple(tuple(values) for values in row.tolist())
            for stamp, row in zip(states.stamps, states.rows)}


#: Topics the plant publishes once per control step (every one recorded in a test run).
PER_STEP_TOPICS = ('/clock', '/joint_states', '/link_poses', '/link_momenta', '/end_effector',
                   '/energy', '/joint1/reaction', '/joint2/reaction')


def published_and_recorded(bag):
    """
    Return {topic: (published, recorded)} of every topic a node of the run reported.

    Published counts are the nodes' own (their published_counts reports in the bag: a
    re-sent step counts again), recorded ones the bag's index.
    """
    from planar2dof_sim.bag.completeness import bag_reports
    from planar2dof_sim.bag.writer import bag_message_counts

    counts = bag_message_counts(bag)
    published = {}
    for topics in bag_reports(bag).values():
        for topic, count in topics.items():
            published[topic] = published.get(topic, 0) + count
    return {topic: (count, counts.get(topic, 0)) for topic, count in published.items()}


def max_error_deg(states, values):
    """
    Return the max |q_des − q| per joint of a run's /joint_states [deg].

    :param states: {step: (position, velocity, effort)}, see :func:`joint_states`
    :param values: the run's parameters (the plan is rebuilt from them)
    """
    import numpy as np
    from planar2dof_sim import assembly
    plan = assembly.build_trajectory(values)
    steps = sorted(states)
    q = np.array([states[k][0] for k in steps])
    q_des = np.array([plan.sample(k * values['control_period'])[0] for k in steps])
    return np.degrees(np.max(np.abs(q_des - q), axis=0))


def run_with_flood(tmp_path, domain_id, flood, sent, extra=()):
    """
    Run the node set while a thread of this process floods it; return (bag, codes, logs).

    :param flood: callable(domain_id, stop_event, sent) publishing until the event is set,
        started once the plant has started the run
    :param sent: the flood's own record of what it sent, handed to it
    :param extra: further ``--ros-args`` for every node
    """
    import threading
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    stop_event = threading.Event()
    thread = threading.Thread(target=flood, args=(domain_id, stop_event, sent))
    try:
        return run_node_set(tmp_path, domain_id, list(extra),
                            lambda *_: thread.start())
    finally:
        stop_event.set()
        if thread.is_alive():
            thread.join(10)
