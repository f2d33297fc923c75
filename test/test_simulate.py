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

"""The offline closed loop: the paper's maneuver, the CLI, its CSV and its errors."""

import csv
import math

import numpy as np
from planar2dof_sim import metrics, simulate
from planar2dof_sim.kinematics import planar_forward_kinematics
import pytest
from scipy.interpolate import CubicSpline

REQUIRED = ['t', 'q1', 'q2', 'qd1', 'qd2', 'tau1', 'tau2', 'q1_des', 'q2_des', 'x_ee', 'y_ee']


@pytest.fixture(scope='module')
def paper_run(tmp_path_factory):
    """Run ``simulate`` once on the paper's maneuver (defaults, gravity on) with a CSV."""
    path = tmp_path_factory.mktemp('simulate') / 'run.csv'
    assert simulate.main(['--csv', str(path), '--quiet']) == 0
    with open(path, newline='') as stream:
        rows = list(csv.reader(stream))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return {name: data[:, i] for i, name in enumerate(header)}


def test_final_angles_within_a_tenth_of_a_degree(paper_run):
    """Prove the default gains bring both joints within 0.1° of the set angles at T = 10 s."""
    assert paper_run['t'][-1] == pytest.approx(10.0)
    assert abs(math.degrees(paper_run['q1'][-1]) - 150.0) < 0.1
    assert abs(math.degrees(paper_run['q2'][-1]) + 30.0) < 0.1


def test_csv_layout(paper_run):
    """Prove the CSV has the documented columns and one row per control step (0…N)."""
    assert set(REQUIRED) <= set(paper_run)
    assert len(paper_run['t']) == 10001
    assert np.allclose(np.diff(paper_run['t']), 1e-3)


def test_setpoints_are_the_clamped_spline(paper_run):
    """Prove the logged setpoints equal scipy's clamped spline through the paper's knots."""
    knots = np.array([[math.pi / 6, math.pi / 6], [0.2606 * math.pi, 0.5384 * math.pi],
                      [5 * math.pi / 6, -math.pi / 6]])
    spline = CubicSpline([0.0, 5.0, 10.0], knots, bc_type='clamped')
    expected = spline(paper_run['t'])
    assert np.max(np.abs(expected[:, 0] - paper_run['q1_des'])) < 1e-9
    assert np.max(np.abs(expected[:, 1] - paper_run['q2_des'])) < 1e-9


def test_end_effector_follows_the_joint_angles(paper_run):
    """Prove the flexible model's tip stays within 5 mm of rigid FK of the measured angles."""
    x, y = planar_forward_kinematics(paper_run['q1'], paper_run['q2'], 0.1, 0.1)
    assert np.max(np.hypot(x - paper_run['x_ee'], y - paper_run['y_ee'])) < 5e-3


def test_energy_balance_closes(paper_run):
    """Prove ΔE_stored = actuator work − dissipation over the maneuver to 1e-6 relative."""
    stored = paper_run['stored_energy'][-1] - paper_run['stored_energy'][0]
    supplied = paper_run['actuator_work'][-1] - paper_run['dissipated_energy'][-1]
    scale = max(abs(stored), abs(paper_run['dissipated_energy'][-1]))
    assert abs(stored - supplied) / scale < 1e-6


def test_efforts_respect_the_limit(paper_run):
    """Prove the logged efforts never exceed the default effort limits (5 and 2 N·m)."""
    assert np.max(np.abs(paper_run['tau1'])) <= 5.0
    assert np.max(np.abs(paper_run['tau2'])) <= 2.0


def test_prints_table3(capsys):
    """Prove the summary prints Table 3 with the paper's achieved values beside ours."""
    assert simulate.main(['--duration', '0.01', '--quiet']) == 0
    out = capsys.readouterr().out
    assert 'Table 3' in out and '150°7′' in out and '-32°42′' in out
    assert 'real-time factor' in out and 'energy balance residual' in out


def test_bad_parameter_file_exits_2_naming_the_field(tmp_path, capsys):
    """Prove a bad --params file is refused before running, naming the field and range."""
    path = tmp_path / 'bad.yaml'
    path.write_text('link:\n  mass: [1.0, -2.0]\n')
    assert simulate.main(['--params', str(path), '--quiet']) == 2
    assert 'link.mass[1] = -2.0 is out of range' in capsys.readouterr().err


def test_degrees_minutes():
    """Prove the Table 3 formatting against hand conversions."""
    assert metrics.degrees_minutes(math.radians(150 + 7 / 60)) == '150°7′'
    assert metrics.degrees_minutes(math.radians(-(32 + 42 / 60))) == '-32°42′'
    assert metrics.degrees_minutes(0.0) == '0°0′'


def test_saturation_counts_steps_at_the_limit():
    """Prove the saturation share counts |tau| >= limit on any joint, against a hand count."""
    tau = [[5.0, 0.0], [1.0, -2.0], [0.5, 1.9], [-4.9, 0.0]]
    share, peak = metrics.saturation(tau, [5.0, 2.0])
    assert share == 0.5  # rows 0 and 1
    assert list(peak) == [5.0, 2.0]


def test_summary_reports_the_delay_and_the_share_at_the_limit(tmp_path, capsys):
    """Prove the printed delay and saturated share match the CSV of a run clipped on purpose."""
    overrides = tmp_path / 'weak.yaml'
    overrides.write_text('pid:\n  effort_limit: [1.0e-4, 1.0e-4]\n')
    path = tmp_path / 'run.csv'
    assert simulate.main(['--params', str(overrides), '--duration', '0.2', '--quiet',
                          '--command-delay', '3', '--csv', str(path)]) == 0
    out = capsys.readouterr().out
    assert 'command delay 3 periods (3 ms)' in out
    with open(path, newline='') as stream:
        rows = list(csv.DictReader(stream))
    at_limit = sum(max(abs(float(r['tau1'])), abs(float(r['tau2']))) >= 1e-4 for r in rows)
    assert 0 < at_limit < len(rows)
    assert f'on {at_limit / len(rows):.1%} of steps' in out


@pytest.mark.parametrize('bad', ['-1', '1.5', 'ten'])
def test_bad_command_delay_is_an_argparse_error(bad, capsys):
    """Prove --command-delay takes only integers >= 0: exit 2 with argparse's message."""
    with pytest.raises(SystemExit) as exit_info:
        simulate.main(['--command-delay', bad, '--quiet'])
    assert exit_info.value.code == 2
    assert 'is not an integer >= 0' in capsys.readouterr().err
