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
Two arms on one domain: node sets in /arm1 and /arm2 at the same time, and /robot_description.

Real processes, loopback discovery, both sets in domain 80 (domains 80–89 belong to this
file): /arm1 in lockstep, /arm2 realtime (``plant.wait_for_controllers`` as in every run of
harness.node_set), each with its own recorder in its namespace (``-r __ns:=/armN`` for every
node). Each bag must hold its own namespace's topics only, as many messages as its own nodes
published, joint angles equal to the offline closed loop, and a complete report; the plant's
robot_description must be the URDF of the run's parameters.
"""

from concurrent.futures import ThreadPoolExecutor
import subprocess
import xml.etree.ElementTree as ElementTree

from harness.node_set import BIN, joint_states, published_and_recorded, RUN_DURATION, run_node_set
import numpy as np
from planar2dof_sim import closed_loop, interface, params
from planar2dof_sim.bag import reader as bag_reader
from planar2dof_sim.bag.completeness import bag_reports
from planar2dof_sim.bag.reader import read_run
from planar2dof_sim.bag.writer import bag_message_counts, BagWriter, QosDescription, read_bag
from planar2dof_sim.urdf import urdf_text
import pytest
from rclpy.serialization import deserialize_message

DOMAIN_ID = 80
#: Namespace: plant.mode of its node set.
ARMS = {'/arm1': 'lockstep', '/arm2': 'realtime'}
#: Every figure the report writes for a complete bag (named independently of report/).
FIGURES = ('fig04_theta1.png', 'fig05_link1_cm.png', 'fig06_link1_momentum.png',
           'fig07_joint_angles.png', 'fig08_end_effector_path.png', 'fig09_arm_t0.png',
           'fig10_arm_via.png', 'fig11_arm_final.png', 'fig12_stroboscopic.png',
           'tracking_error.png', 'torques.png', 'reaction_forces.png', 'energy.png', 'arm.gif')


@pytest.fixture(scope='module')
def arms(tmp_path_factory):
    """Run both node sets at the same time on one domain: {namespace: (bag, codes, logs)}."""
    def run(namespace):
        folder = tmp_path_factory.mktemp(namespace.strip('/'))
        return run_node_set(folder, DOMAIN_ID, ['-p', f'plant.mode:={ARMS[namespace]}'],
                            namespace=namespace)

    with ThreadPoolExecutor(len(ARMS)) as pool:
        futures = {namespace: pool.submit(run, namespace) for namespace in ARMS}
    return {namespace: future.result() for namespace, future in futures.items()}


def test_both_sets_run_to_the_end(arms):
    """Prove both plants end their runs and every node of both sets exits 0."""
    for namespace, (_bag, codes, logs) in arms.items():
        assert all(code == 0 for code in codes.values()), (
            namespace, codes, {f.name: f.read_text()[-2000:] for f in logs.iterdir()})
        plant_log = (logs / 'plant.log').read_text()
        assert 'no command from' not in plant_log, 'a watchdog fired'
        # The recorder acknowledged everything, /run_complete included, before the plant left.
        assert 'not every subscriber acknowledged' not in plant_log, plant_log[-2000:]


def test_each_bag_holds_its_own_namespace_only(arms):
    """Prove a bag holds every topic under its namespace, none of the other set's."""
    for namespace, (bag, _codes, logs) in arms.items():
        counts = bag_message_counts(bag)
        assert set(counts) == {interface.resolve(topic.name, namespace)
                               for topic in interface.all_topics(2)}, namespace
        # Not one message more or less than its own nodes sent: the other set's never
        # reached it, and none of its own was lost.
        assert set(bag_reports(bag)) == {f'{namespace}/{node}' for node in (
            'plant', 'trajectory', 'pid_joint1', 'pid_joint2')}, namespace
        pairs = published_and_recorded(bag)
        assert all(topic.startswith(f'{namespace}/') for topic in pairs), namespace
        short = {topic: pair for topic, pair in pairs.items() if pair[0] != pair[1]}
        assert not short, f'{namespace}: (published, recorded) differ: {short}'
        for name in ('run_parameters', 'robot_description', 'run_complete',
                     'planned_trajectory'):
            assert counts[f'{namespace}/{name}'] == 1, (namespace, name)


def test_each_set_equals_the_offline_loop(arms):
    """Prove each set's joint angles equal closed_loop.run's at every step (≤ 1e-9 rad)."""
    record = closed_loop.run(params.load(overrides={'run_duration': RUN_DURATION}))
    for namespace, (bag, _codes, _logs) in arms.items():
        run = read_run(bag)
        assert run.namespace == namespace and run.values['plant.mode'] == ARMS[namespace]
        states = joint_states(bag)
        assert sorted(states) == list(range(len(record.t))), namespace
        q = np.array([states[k][0] for k in sorted(states)])
        assert np.max(np.abs(q - record.q)) <= 1e-9, namespace


def test_each_bag_gets_a_complete_report(arms, tmp_path):
    """Prove the report executable writes every figure of a namespaced bag, skipping none."""
    for namespace, (bag, _codes, _logs) in arms.items():
        out = tmp_path / namespace.strip('/')
        result = subprocess.run([str(BIN / 'report'), str(bag), '--out', str(out)],
                                capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, result.stderr
        # Messages left out are re-sends only (a step the plant sent again after 0.25 s
        # without an answer): none of another shape, none of the other set.
        assert all(bag_reader.REPEATED_STAMP in line for line in result.stderr.splitlines()
                   if line.startswith('report: skipped')), result.stderr
        markdown = (out / 'report.md').read_text(encoding='utf-8')
        assert f'| namespace | `{namespace}` |' in markdown
        assert '## Skipped' not in markdown, markdown  # no output lacks its topic
        assert all((out / name).stat().st_size > 0 for name in FIGURES), namespace
        summary = subprocess.run([str(BIN / 'run_summary'), str(bag)], capture_output=True,
                                 text=True, timeout=120)
        assert summary.returncode == 0 and 'θ1' in summary.stdout, summary.stderr


def test_a_bag_of_both_arms_is_read_one_namespace_at_a_time(arms, tmp_path):
    """Prove a bag of both runs is refused without a namespace and reads each run whole."""
    both = tmp_path / 'both'
    records = sorted((record for bag, _codes, _logs in arms.values() for record in read_bag(bag)),
                     key=lambda record: record[2])
    with BagWriter(both) as writer:
        for topic in dict.fromkeys(record[0] for record in records):
            writer.add_topic(topic, next(r[1] for r in records if r[0] == topic),
                             QosDescription())
        for topic, _type, log_time, data in records:
            writer.write(topic, data, log_time)
    with pytest.raises(ValueError, match='several namespaces .*/arm1, /arm2'):
        read_run(both)
    for namespace, (bag, _codes, _logs) in arms.items():
        alone, merged = read_run(bag), read_run(both, namespace=namespace)
        assert merged.namespace == namespace and merged.values == alone.values
        assert set(merged.streams) == set(alone.streams)
        for name, stream in alone.streams.items():
            assert np.array_equal(merged.streams[name].rows, stream.rows), (namespace, name)


def test_robot_description_is_the_urdf_of_the_run(arms):
    """
    Prove the plant's robot_description is urdf_text of the run's parameters, as URDF.

    The text is the bag's one latched message; the parameters are the bag's run_parameters.
    As URDF: a <robot> whose joints name existing links, every link but the root the child of
    exactly one joint, and one revolute joint per arm link named as on /joint_states.
    """
    for namespace, (bag, _codes, _logs) in arms.items():
        run = read_run(bag)
        texts = [deserialize_message(data, interface.ROBOT_DESCRIPTION.type).data
                 for topic, _type, _time, data in read_bag(bag)
                 if topic == run.topic(interface.ROBOT_DESCRIPTION.name)]
        assert texts == [urdf_text(run.values)], namespace
        robot = ElementTree.fromstring(texts[0])
        assert robot.tag == 'robot'
        links = [link.get('name') for link in robot.findall('link')]
        joints = robot.findall('joint')
        children = [joint.find('child').get('link') for joint in joints]
        assert sorted(children) == sorted(links[1:]) and links[0] == 'world'
        assert all(joint.find('parent').get('link') in links for joint in joints)
        revolute = [joint for joint in joints if joint.get('type') == 'revolute']
        names = [joint.get('name') for joint in revolute]
        assert tuple(names) == run.joints == tuple(interface.joint_names(2))
        for i, joint in enumerate(revolute):
            link = robot.find(f"link[@name='{joint.find('child').get('link')}']")
            assert float(link.find('inertial/mass').get('value')) == pytest.approx(
                run.values['link.mass'][i])
