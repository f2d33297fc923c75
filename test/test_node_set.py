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
The node set as separate processes over DDS (loopback only, own ROS_DOMAIN_IDs).

Runs plant, trajectory, two PIDs and the recorder from the installed executables in
lockstep, twice, and checks the bags against the offline closed loop and each other.
"""

import os
import signal
import subprocess

from harness.bag_checks import read_with_rosbags
from harness.node_set import (BIN, joint_states, node_environment, PER_STEP_TOPICS,
                              published_and_recorded, RUN_DURATION, run_node_set)
import numpy as np
from planar2dof_sim import closed_loop, interface, params
from planar2dof_sim.bag.completeness import bag_reports
from planar2dof_sim.bag.writer import bag_message_counts


def test_every_node_exits_cleanly(two_runs):
    """Prove the plant ends the run by itself and every node exits 0 on SIGINT."""
    for _bag, codes, logs in two_runs:
        assert all(code == 0 for code in codes.values()), (
            codes, {f.name: f.read_text()[-2000:] for f in logs.iterdir()})


def test_ros_loop_equals_offline_simulate(two_runs):
    """Prove the ROS loop's joint angles equal the offline closed loop's at every step."""
    record = closed_loop.run(params.load(overrides={'run_duration': RUN_DURATION}))
    states = joint_states(two_runs[0][0])
    assert sorted(states) == list(range(len(record.t)))
    ros_q = np.array([states[k][0] for k in sorted(states)])
    assert np.max(np.abs(ros_q - record.q)) <= 1e-9
    ros_tau = np.array([states[k][2] for k in sorted(states)])
    # effort on /joint_states at step k is what was applied over [t_(k-1), t_k)
    assert np.max(np.abs(ros_tau[1:] - record.tau[:-1])) <= 1e-12


def test_two_runs_are_bit_identical(two_runs):
    """Prove lockstep is deterministic, whatever the setpoint window: the same state bits."""
    assert joint_states(two_runs[0][0]) == joint_states(two_runs[1][0])


def test_bag_holds_every_published_message(two_runs):
    """Prove the bag counts equal the counts every node reports having published."""
    bag, _codes, logs = two_runs[0]
    reports = bag_reports(bag)
    assert set(reports) == {'/plant', '/trajectory', '/pid_joint1', '/pid_joint2'}
    pairs = published_and_recorded(bag)
    short = {topic: pair for topic, pair in pairs.items() if pair[0] != pair[1]}
    assert not short, f'(published, recorded) differ: {short}'
    counts = bag_message_counts(bag)
    steps = round(RUN_DURATION / 0.001) + 1
    for topic in PER_STEP_TOPICS:
        assert pairs[topic][0] >= steps, topic  # at least once per step, re-sends on top
    assert counts['/planned_trajectory'] == 1 and counts['/run_complete'] == 1
    assert counts['/run_parameters'] == counts['/robot_description'] == 1
    assert counts['/visualization_markers'] == round(RUN_DURATION / 0.02) + 1
    assert 'bag complete: ' in (logs / 'recorder.log').read_text()


def test_rosbags_reads_the_bag(two_runs):
    """Prove the independent rosbags reader decodes every message of the bag."""
    bag = two_runs[0][0]
    messages, _times, _connections = read_with_rosbags(bag)
    decoded = {topic: len(items) for topic, items in messages.items()}
    assert decoded == {topic: n for topic, n in bag_message_counts(bag).items() if n}


def test_bad_parameter_exits_2_naming_it(tmp_path, reliability):
    """Prove a node refuses a bad start-up value with the parameter's name and range."""
    env = node_environment(165)
    result = subprocess.run([str(BIN / 'pid'), '--ros-args', '-p', 'kp:=-1.0'],
                            env=env, capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert 'kp = -1.0 is out of range: must be a finite number >= 0' in result.stderr
    result = subprocess.run([str(BIN / 'pid'), '--ros-args', '-p', 'joint_name:=joint7'],
                            env=env, capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and 'joint_name' in result.stderr + result.stdout
    reliability('bad start-up parameter', 'kp = -1.0; joint_name = joint7',
                'exit 2, one line naming the parameter, value and range', '0')


def test_realtime_mode_completes(tmp_path):
    """Prove the realtime plant runs to run_duration on the wall clock and ends cleanly."""
    bag, codes, logs = run_node_set(tmp_path, 166, ['-p', 'plant.mode:=realtime'])
    assert all(code == 0 for code in codes.values()), (
        codes, {f.name: f.read_text()[-2000:] for f in logs.iterdir()})
    states = joint_states(bag)
    assert max(states) == round(RUN_DURATION / 1e-3)
    assert all(np.all(np.isfinite(s[0])) for s in states.values())


def test_pid_gains_change_at_run_time_and_bad_ones_are_refused(reliability):
    """Prove a running pid accepts valid gains and refuses bad ones, keeping the old ones."""
    import rclpy
    from rclpy.parameter import Parameter
    env = node_environment(167)
    process = subprocess.Popen([str(BIN / 'pid'), '--ros-args', '-r', '__node:=pid_joint1'],
                               env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               start_new_session=True)
    saved = {k: os.environ.get(k) for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')}
    os.environ.update(ROS_DOMAIN_ID='167', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    rclpy.init()
    try:
        node = rclpy.create_node('param_tester')
        from rcl_interfaces.srv import GetParameters, SetParameters
        setter = node.create_client(SetParameters, '/pid_joint1/set_parameters')
        getter = node.create_client(GetParameters, '/pid_joint1/get_parameters')
        assert setter.wait_for_service(timeout_sec=30.0) and getter.wait_for_service(10.0)

        def call(client, request):
            # A request sent just after wait_for_service can be lost while the server still
            # matches the client's reply reader (a DDS service race): ask again (setting the
            # same value twice changes nothing).
            for _ in range(5):
                future = client.call_async(request)
                rclpy.spin_until_future_complete(node, future, timeout_sec=5.0)
                if future.done():
                    return future.result()
                client.remove_pending_request(future)
            raise AssertionError(f'{client.srv_name} did not answer in 25 s')

        def set_kp(value):
            request = SetParameters.Request(parameters=[
                Parameter('kp', Parameter.Type.DOUBLE, value).to_parameter_msg()])
            return call(setter, request).results[0]

        def kp():
            return call(getter, GetParameters.Request(names=['kp'])).values[0].double_value

        default = params.SCHEMA['pid.kp'].default[0]
        refused = set_kp(-1.0)
        # rclpy's FloatingPointRange check words it: one line, the name, the value, the bounds.
        assert not refused.successful and 'kp' in refused.reason and '-1.0' in refused.reason
        assert '\n' not in refused.reason and kp() == default
        assert set_kp(2.0).successful and kp() == 2.0
        reliability('bad parameter set while running', 'kp = -1.0 on /pid_joint1',
                    f'refused: "{refused.reason}"; old gains kept', '0')
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
        os.killpg(process.pid, signal.SIGINT)
        process.wait(10)
        os.environ.update({k: v for k, v in saved.items() if v is not None})


def test_topics_and_types_as_documented(two_runs):
    """Prove the bag's topics and types are the documented interface table, no more."""
    from mcap.reader import make_reader
    bag = two_runs[0][0]
    # The table's names are relative; a set in the root namespace resolves them to /name.
    documented = {interface.resolve(t.name): t.type_name for t in interface.all_topics(2)}
    with open(next(bag.glob('*.mcap')), 'rb') as stream:
        summary = make_reader(stream).get_summary()
    recorded = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert recorded == documented
