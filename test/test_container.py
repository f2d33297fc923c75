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
The node set composed in one process (``container``) is the same ROS graph (domain 168).

Each node keeps its own name and parameters: ``ros2 node list`` shows every one, and a gain
set on /pid_joint1 changes that PID alone. The whole run (bit-equal to simulate, a complete
bag) is proved by the shared ``two_runs`` fixture, whose first run is composed.
"""

import signal
import subprocess
import time

from harness.node_set import BIN, node_environment
from planar2dof_sim import params
import pytest
from rcl_interfaces.srv import GetParameters, SetParameters
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

DOMAIN_ID = 168


@pytest.fixture
def container():
    """Start a container of the trajectory and two PIDs (no plant: it runs until SIGINT)."""
    process = subprocess.Popen(
        [str(BIN / 'container'), '--trajectory', '--pid', 'pid_joint1=joint1',
         '--pid', 'pid_joint2=joint2'], env=node_environment(DOMAIN_ID),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    yield process
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        process.wait(10)


def call(node, client, request):
    """Call a service, asking again if a request is lost while the server still matches."""
    assert client.wait_for_service(timeout_sec=30.0), client.srv_name
    executor = SingleThreadedExecutor(context=node.context)
    for _ in range(5):
        future = client.call_async(request)
        rclpy.spin_until_future_complete(node, future, executor=executor, timeout_sec=5.0)
        if future.done():
            return future.result()
        client.remove_pending_request(future)
    raise AssertionError(f'{client.srv_name} did not answer in 25 s')


def test_each_node_of_one_process_keeps_its_name_and_parameters(container):
    """Prove the graph lists every node, and a set on /pid_joint1 leaves /pid_joint2 as it was."""
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    node = rclpy.create_node('container_tester', context=context)
    try:
        wanted = {('trajectory', '/'), ('pid_joint1', '/'), ('pid_joint2', '/')}
        deadline = time.monotonic() + 30.0
        while not wanted <= set(node.get_node_names_and_namespaces()):
            assert time.monotonic() < deadline, node.get_node_names_and_namespaces()
            assert container.poll() is None, container.stdout.read()
            time.sleep(0.1)

        def kp(name):
            client = node.create_client(GetParameters, f'/{name}/get_parameters')
            return call(node, client, GetParameters.Request(names=['kp'])).values[0].double_value

        setter = node.create_client(SetParameters, '/pid_joint1/set_parameters')
        result = call(node, setter, SetParameters.Request(parameters=[
            Parameter('kp', Parameter.Type.DOUBLE, 2.5).to_parameter_msg()])).results[0]
        assert result.successful, result.reason
        assert kp('pid_joint1') == 2.5
        assert kp('pid_joint2') == params.SCHEMA['pid.kp'].default[1]
    finally:
        node.destroy_node()
        rclpy.shutdown(context=context)
    container.send_signal(signal.SIGINT)
    assert container.wait(10) == 0
    output = container.stdout.read()
    assert output.count('SIGINT received; stopping') == 3, output  # each node says so


def test_a_bad_parameter_of_one_node_refuses_the_process(tmp_path):
    """Prove a refused value is one line naming it, exit 2; no nodes is a usage error."""
    env = node_environment(DOMAIN_ID + 1)
    result = subprocess.run([str(BIN / 'container'), '--trajectory', '--pid',
                             'pid_joint1=joint1', '--ros-args', '-p', 'kp:=-1.0'], env=env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert 'kp = -1.0 is out of range: must be a finite number >= 0' in result.stderr
    result = subprocess.run([str(BIN / 'container')], env=env, capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 2 and 'no node' in result.stderr
