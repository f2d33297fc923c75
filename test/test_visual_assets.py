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

"""The shipped URDF, RViz config and Foxglove layout against the parameters and topics."""

import json
from pathlib import Path
import xml.etree.ElementTree as ElementTree

from planar2dof_sim import interface, params
from planar2dof_sim.urdf import urdf_text
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope='module')
def robot():
    """Parse the shipped URDF with Python's own XML parser."""
    return ElementTree.parse(ROOT / 'urdf' / 'planar2dof.urdf').getroot()


def numbers(text):
    """Return the floats of a space-separated attribute."""
    return [float(v) for v in text.split()]


def test_urdf_is_what_the_generator_writes():
    """Prove the shipped URDF is up to date with the parameter defaults."""
    assert (ROOT / 'urdf' / 'planar2dof.urdf').read_text() == urdf_text()


def test_urdf_links_have_table1_dimensions_and_cylinder_inertias(robot):
    """Prove each link's cylinder, mass and inertia equal the parameter file's values."""
    values = params.read_yaml(ROOT / 'config' / 'params.yaml')
    for i in range(2):
        link = robot.find(f"link[@name='link{i + 1}']")
        m, length, r = (values['link.mass'][i], values['link.length'][i],
                        values['link.radius'][i])
        cylinder = link.find('visual/geometry/cylinder')
        assert float(cylinder.get('length')) == pytest.approx(length)
        assert float(cylinder.get('radius')) == pytest.approx(r)
        assert float(link.find('inertial/mass').get('value')) == pytest.approx(m)
        assert numbers(link.find('inertial/origin').get('xyz')) == pytest.approx(
            [length / 2, 0, 0])
        inertia = link.find('inertial/inertia')
        assert float(inertia.get('ixx')) == pytest.approx(m * r * r / 2)
        for axis in ('iyy', 'izz'):
            assert float(inertia.get(axis)) == pytest.approx(m * (3 * r * r + length ** 2) / 12)


def test_urdf_joints_are_revolute_about_z_at_the_link_ends(robot):
    """Prove joint1 and joint2 are revolute about z, joint2 at link 1's far end."""
    values = params.load()
    joints = {j.get('name'): j for j in robot.findall('joint')}
    for name, parent, x in (('joint1', 'world', 0.0),
                            ('joint2', 'link1', values['link.length'][0])):
        joint = joints[name]
        assert joint.get('type') == 'revolute'
        assert joint.find('parent').get('link') == parent
        assert numbers(joint.find('axis').get('xyz')) == [0.0, 0.0, 1.0]
        assert numbers(joint.find('origin').get('xyz'))[0] == pytest.approx(x)


def test_rviz_config_shows_the_plant_markers_in_world():
    """Prove the RViz config parses and points at the documented marker topic and frame."""
    config = yaml.safe_load((ROOT / 'rviz' / 'planar2dof.rviz').read_text())
    manager = config['Visualization Manager']
    assert manager['Global Options']['Fixed Frame'] == 'world'
    topics = [d['Topic']['Value'] for d in manager['Displays'] if 'Topic' in d]
    assert topics == [interface.MARKERS.name]  # relative: rviz2 -r __ns:=/arm1 follows arm1


def test_rviz_robot_model_reads_the_plants_robot_description():
    """Prove RViz's RobotModel takes the URDF from the plant's latched topic, QoS matching."""
    config = yaml.safe_load((ROOT / 'rviz' / 'planar2dof.rviz').read_text())
    model, = [d for d in config['Visualization Manager']['Displays']
              if d['Class'] == 'rviz_default_plugins/RobotModel']
    assert model['Description Source'] == 'Topic'
    topic = model['Description Topic']
    assert topic['Value'] == interface.ROBOT_DESCRIPTION.name
    assert (topic['Reliability Policy'], topic['Durability Policy']) == (
        'Reliable', 'Transient Local') == (
        interface.ROBOT_DESCRIPTION.qos.reliability.name.title(),
        interface.ROBOT_DESCRIPTION.qos.durability.name.replace('_', ' ').title())


def test_foxglove_layout_uses_documented_topics_and_fields():
    """Prove every plotted path names a documented topic, and /energy indices are right."""
    layout = json.loads((ROOT / 'foxglove' / 'planar2dof_layout.json').read_text())
    # Foxglove opens a bag by its fully qualified names: the root namespace's.
    documented = {interface.resolve(t.name) for t in interface.all_topics(2)}
    paths = [p['value'] for panel in layout['configById'].values()
             for p in panel.get('paths', [])]
    assert paths and all(p.split('.')[0] in documented for p in paths)
    energy = {p['label']: p['value'] for p in layout['configById']['Plot!energy']['paths']}
    for label, field in (('stored', 'stored_energy'), ('actuator work', 'actuator_work'),
                         ('dissipated', 'dissipated_energy')):
        assert energy[label] == f'/energy.data[{interface.ENERGY_FIELDS.index(field)}]'
    arm = layout['configById']['3D!arm']
    assert interface.resolve(interface.MARKERS.name) in arm['topics']
    urdf, = [layer for layer in arm['layers'].values() if layer['layerId'] == 'foxglove.Urdf']
    assert urdf['sourceType'] == 'topic'
    assert urdf['topic'] == interface.resolve(interface.ROBOT_DESCRIPTION.name)
