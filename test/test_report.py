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
The ``report`` executable on a bag of the node set (the shared ``two_runs`` fixture).

Figures, report.md numbers checked against the independent rosbags reader, a bag missing
/energy, and a directory that is not a bag.
"""

import contextlib
import io
import math

from harness.bag_checks import read_with_rosbags
from PIL import Image
from planar2dof_sim.bag.writer import BagWriter, QosDescription, read_bag
from planar2dof_sim.report.cli import main
import pytest

#: Every PNG the report writes, named here independently of the code under test.
PNGS = ('fig04_theta1.png', 'fig05_link1_cm.png', 'fig06_link1_momentum.png',
        'fig07_joint_angles.png', 'fig08_end_effector_path.png', 'fig09_arm_t0.png',
        'fig10_arm_via.png', 'fig11_arm_final.png', 'fig12_stroboscopic.png',
        'tracking_error.png', 'torques.png', 'reaction_forces.png', 'energy.png')
GIF = 'arm.gif'
PNG_SIZE = (800, 500)  # [px]: 8 × 5 in at 100 dpi


def run_report(*argv):
    """Run report's main() in this process; return (exit status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main([str(arg) for arg in argv])
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope='module')
def report(two_runs, tmp_path_factory):
    """Run the report once on the first node-set bag: (status, out folder, stdout, stderr)."""
    folder = tmp_path_factory.mktemp('report')
    status, stdout, stderr = run_report(two_runs[0][0], '--out', folder)
    return status, folder, stdout, stderr


def degrees_minutes(angle):
    """Format an angle [rad] as whole degrees and rounded arc minutes, e.g. -32°42′."""
    total = round(abs(math.degrees(angle)) * 60.0)
    return f'{"-" if angle < 0 and total else ""}{total // 60}°{total % 60}′'


def table_rows(markdown, heading):
    """Return the cells of the joint rows (| θN | …) of the table under a '## heading'."""
    section = markdown.split(f'## {heading}', 1)[1].split('\n## ', 1)[0]
    return [[cell.strip() for cell in line.strip('|').split('|')]
            for line in section.splitlines() if line.startswith('| θ')]


def expected_numbers(bag):
    """
    Return (achieved angles as degrees-minutes, max |setpoint − state| [deg]) per joint.

    Computed from messages decoded by rosbags' own typestore, keyed by sim time [ns]: a
    state's header stamp, a setpoint point's header stamp plus its time_from_start.
    """
    messages, _times, _connections = read_with_rosbags(bag)

    def nanoseconds(time):
        return time.sec * 1_000_000_000 + time.nanosec

    states = {nanoseconds(m.header.stamp): list(m.position) for m in messages['/joint_states']}
    setpoints = {nanoseconds(m.header.stamp) + nanoseconds(p.time_from_start): list(p.positions)
                 for m in messages['/setpoint'] for p in m.points}
    achieved = [degrees_minutes(angle) for angle in states[max(states)]]
    common = set(states) & set(setpoints)
    peak = [max(abs(setpoints[s][j] - states[s][j]) for s in common)
            for j in range(len(achieved))]
    return achieved, [math.degrees(p) for p in peak]


def test_report_writes_every_figure(report):
    """Prove the report writes every 800×500 px PNG, a multi-frame GIF and links them all."""
    status, folder, stdout, stderr = report
    assert status == 0, stderr
    assert stdout.strip().splitlines()[-1] == str(folder / 'report.md')
    for name in PNGS:
        path = folder / name
        assert path.stat().st_size > 0, name
        with Image.open(path) as image:
            assert (image.format, image.size) == ('PNG', PNG_SIZE), name
    with Image.open(folder / GIF) as image:
        assert image.format == 'GIF' and image.n_frames > 1
    markdown = (folder / 'report.md').read_text(encoding='utf-8')
    for name in PNGS + (GIF,):
        assert f']({name})' in markdown, name


def test_report_numbers_match_the_bag(report, two_runs):
    """Prove Table 3's achieved angles and the max tracking errors match rosbags' reading."""
    _status, folder, _stdout, _stderr = report
    markdown = (folder / 'report.md').read_text(encoding='utf-8')
    achieved, peak = expected_numbers(two_runs[0][0])
    table3 = table_rows(markdown, 'Table 3')
    assert [row[3] for row in table3] == achieved
    tracking = table_rows(markdown, 'Tracking error')
    assert len(tracking) == len(peak)
    for row, expected in zip(tracking, peak):
        assert float(row[1]) == pytest.approx(expected, abs=0.6e-4), row  # 4 decimals


def test_bag_without_energy(two_runs, tmp_path):
    """Prove a bag missing /energy skips only energy.png, says so, and still exits 0."""
    bag = tmp_path / 'no_energy'
    added = set()
    with BagWriter(bag) as writer:
        for topic, type_name, log_time, data in read_bag(two_runs[0][0]):
            if topic == '/energy':
                continue
            if topic not in added:
                writer.add_topic(topic, type_name, QosDescription())
                added.add(topic)
            writer.write(topic, data, log_time)
    folder = tmp_path / 'out'
    status, _stdout, stderr = run_report(bag, '--out', folder)
    assert status == 0, stderr
    assert '/energy' in stderr and 'energy.png' in stderr
    assert not (folder / 'energy.png').exists()
    for name in PNGS + (GIF,):
        if name != 'energy.png':
            assert (folder / name).stat().st_size > 0, name
    assert '/energy' in (folder / 'report.md').read_text(encoding='utf-8')


def test_not_a_bag(tmp_path):
    """Prove a directory without metadata.yaml exits 1 with a message naming it."""
    (tmp_path / 'notes.txt').write_text('not a bag\n')
    status, _stdout, stderr = run_report(tmp_path, '--out', tmp_path / 'out')
    assert status == 1
    assert str(tmp_path) in stderr and 'not a bag' in stderr
    assert not (tmp_path / 'out').exists()
