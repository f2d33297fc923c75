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
Each node's ROS parameters: only its own names, typed ranges, read-only, one file for all.

Starts plant, trajectory and both PIDs from the installed executables (own ROS domain 93,
loopback) with one parameter file, and asks them over the rcl_interfaces parameter services,
as `ros2 param list/describe/get` do.
"""

import math
import os
import signal

from harness.node_set import node_environment, start, stop
from planar2dof_sim import interface, params
from planar2dof_sim.pid import GAIN_FIELDS
import pytest

DOMAIN_ID = 93
#: Parameters rclpy declares on every node by itself.
RCLPY_OWN = {'use_sim_time', 'start_type_description_service'}
#: The file's values that differ from the defaults, one per node.
PID2_KP = 0.55
WINDOW = 9
FILE = f"""/**:
  ros__parameters:
    plant: {{mode: lockstep, exit_when_done: false}}
    trajectory: {{setpoint_window: {WINDOW}}}
/**/pid_joint2:
  ros__parameters: {{kp: {PID2_KP}}}
"""
#: What each node declares: {node: (names, names changeable while running)}.
EXPECTED = {
    'plant': (set(params.NODE_PARAMETERS['plant']), set()),
    'trajectory': (set(params.NODE_PARAMETERS['trajectory']), set()),
    'pid_joint1': ({'joint_name', *params.PID_SHARED, *GAIN_FIELDS}, set(GAIN_FIELDS)),
    'pid_joint2': ({'joint_name', *params.PID_SHARED, *GAIN_FIELDS}, set(GAIN_FIELDS)),
}


@pytest.fixture(scope='module')
def node_set(tmp_path_factory):
    """Run the four nodes on one parameter file; yield (client node, call, file path)."""
    import rclpy
    folder = tmp_path_factory.mktemp('node_parameters')
    path = folder / 'params.yaml'
    path.write_text(FILE, encoding='utf-8')
    env, logs = node_environment(DOMAIN_ID), folder
    file_args = ['--params-file', str(path)]
    processes = {
        'plant': start('plant', ['plant', '--ros-args'] + file_args, env, logs),
        'trajectory': start('trajectory', ['trajectory', '--ros-args'] + file_args, env, logs)}
    for j in (1, 2):
        processes[f'pid{j}'] = start(f'pid{j}', [
            'pid', '--ros-args', '-r', f'__node:=pid_joint{j}', '-p', f'joint_name:=joint{j}']
            + file_args, env, logs)
    saved = {k: os.environ.get(k) for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')}
    os.environ.update(ROS_DOMAIN_ID=str(DOMAIN_ID), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    rclpy.init()
    try:
        node = rclpy.create_node('parameter_tester')
        clients = {}

        def call(kind, target, request):
            key = (kind, target)
            if key not in clients:
                service = {'ListParameters': 'list_parameters',
                           'DescribeParameters': 'describe_parameters',
                           'GetParameters': 'get_parameters'}[kind.__name__]
                clients[key] = node.create_client(kind, f'/{target}/{service}')
                assert clients[key].wait_for_service(timeout_sec=60.0), (
                    target, {f.name: f.read_text()[-2000:] for f in logs.glob('*.log')})
            # A request sent just after wait_for_service can be lost while the server still
            # matches the client's reply reader (a DDS service race): ask again.
            for _ in range(5):
                future = clients[key].call_async(request)
                rclpy.spin_until_future_complete(node, future, timeout_sec=5.0)
                if future.done():
                    return future.result()
                clients[key].remove_pending_request(future)
            raise AssertionError(f'{target} did not answer {kind.__name__} in 25 s')

        yield node, call, path
        node.destroy_node()
    finally:
        rclpy.try_shutdown()
        os.environ.update({k: v for k, v in saved.items() if v is not None})
        for process in processes.values():
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        stop(processes)


def test_each_node_declares_only_what_it_reads(node_set):
    """Prove `ros2 param list` of each node shows its own names, none of another node's."""
    from rcl_interfaces.srv import ListParameters
    _node, call, _path = node_set
    for target, (names, _changeable) in EXPECTED.items():
        listed = set(call(ListParameters, target, ListParameters.Request()).result.names)
        assert listed - RCLPY_OWN == names, target


def test_descriptors_carry_typed_ranges_and_read_only(node_set):
    """Prove each descriptor has a fixed type, the schema's bounds as a ROS range, the unit."""
    from rcl_interfaces.msg import ParameterType
    from rcl_interfaces.srv import DescribeParameters
    _node, call, _path = node_set
    for target, (names, changeable) in EXPECTED.items():
        names = sorted(names - {'joint_name'})
        reply = call(DescribeParameters, target, DescribeParameters.Request(names=names))
        for name, described in zip(names, reply.descriptors):
            spec = GAIN_FIELDS.get(name) or params.SCHEMA[name]
            assert not described.dynamic_typing and described.read_only == (
                name not in changeable), (target, name)
            assert described.type != ParameterType.PARAMETER_NOT_SET, (target, name)
            assert spec.unit in described.description, (target, name)
            if not spec.minimum_inclusive:
                assert f'exclusive minimum: must be > {spec.minimum:g}' in (
                    described.description), (target, name)
            if spec.choices or (spec.minimum is None and spec.maximum is None):
                assert not described.floating_point_range and not described.integer_range
            elif spec.integer:
                bounds = described.integer_range[0]
                assert (bounds.from_value, bounds.to_value) == (spec.minimum, spec.maximum)
            else:
                bounds = described.floating_point_range[0]
                assert (bounds.from_value, bounds.to_value) == (
                    -math.inf if spec.minimum is None else spec.minimum,
                    math.inf if spec.maximum is None else spec.maximum), (target, name)


def test_one_file_reaches_each_node_as_simulate_reads_it(node_set):
    """Prove each node holds the file's values and /run_parameters is simulate's whole set."""
    from rcl_interfaces.srv import GetParameters
    from rclpy.parameter import parameter_value_to_python
    import rclpy
    node, call, path = node_set
    offline = params.load(path)
    assert offline['pid.kp'][1] == PID2_KP
    for j in (0, 1):
        got = call(GetParameters, f'pid_joint{j + 1}',
                   GetParameters.Request(names=list(GAIN_FIELDS)))
        assert {name: parameter_value_to_python(v) for name, v in zip(GAIN_FIELDS, got.values)
                } == {name[len('pid.'):]: offline[name][j] if isinstance(offline[name], list)
                      else offline[name] for name in params.GAINS}
    for target in ('plant', 'trajectory'):
        names = list(params.NODE_PARAMETERS[target])
        got = call(GetParameters, target, GetParameters.Request(names=names))
        assert {n: parameter_value_to_python(v) for n, v in zip(names, got.values)} == {
            n: offline[n] for n in names}, target
    texts = []
    topic = interface.RUN_PARAMETERS
    node.create_subscription(topic.type, topic.name, lambda msg: texts.append(msg.data),
                             topic.qos)
    for _ in range(600):
        if texts:
            break
        rclpy.spin_once(node, timeout_sec=0.1)
    (path.parent / 'run_parameters.yaml').write_text(texts[0], encoding='utf-8')
    assert params.load(path.parent / 'run_parameters.yaml') == offline
