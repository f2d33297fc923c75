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
Studies on Dask: a 20-sample sweep, its faults, its determinism and the bad-spec errors.

The sweeps run 1 s of the maneuver (the paper's 10 s only in the benchmark); every local
cluster binds 127.0.0.1. Each table is checked against closed_loop.run of the same values
computed here, and the fault cases against the undisturbed table.
"""

from contextlib import suppress
import os
import signal
import subprocess
import sys
import time

from distributed import Client, LocalCluster
from harness.node_set import BIN
import numpy as np
from planar2dof_sim import closed_loop, params
from planar2dof_sim.study import evaluate, sampling, spec as study_spec, store, sweep
import pyarrow.csv
import pyarrow.parquet as pq
import pytest
from scipy.stats import qmc
import yaml

#: 4 × 5 grid of the gains of both joints, 1 s of the maneuver each.
GRID = {'name': 'grid20', 'seed': 7, 'fixed': {'run_duration': 1.0},
        'parameters': {'pid.kp[0]': {'grid': [0.5, 1.0, 2.0, 3.0]},
                       'pid.kd[1]': {'grid': {'low': 0.005, 'high': 0.025, 'num': 5}}}}


def comparable(table):
    """Return a table's rows without the wall time (the one column that differs)."""
    return [{k: v for k, v in row.items() if k != 'wall_time_s'} for row in table.to_pylist()]


@pytest.fixture(scope='module')
def cluster():
    """Yield a local cluster of two single-threaded worker processes on loopback."""
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host='127.0.0.1',
                      dashboard_address='127.0.0.1:0') as local:
        yield local


@pytest.fixture(scope='module')
def grid_run(cluster, tmp_path_factory):
    """Run the 20-sample sweep once on the two workers: (spec, table, paths, out)."""
    spec = study_spec.parse(GRID)
    out = tmp_path_factory.mktemp('grid')
    table, paths, ran, _ = sweep.run_sweep(spec, out, address=cluster.scheduler_address,
                                           progress=False)
    assert ran == 20
    return spec, table, paths, out


def test_a_sweep_of_20_samples_gives_every_row_of_the_closed_loop(grid_run):
    """Prove the table holds the grid's 20 points once each, with closed_loop.run's metrics."""
    spec, table, paths, _ = grid_run
    rows = table.to_pylist()
    assert [row['sample'] for row in rows] == list(range(20))
    points = {(row['pid.kp[0]'], row['pid.kd[1]']) for row in rows}
    assert points == {(kp, kd) for kp in (0.5, 1.0, 2.0, 3.0)
                      for kd in np.linspace(0.005, 0.025, 5)}
    for row in (rows[0], rows[13]):
        values = params.load(overrides={
            'run_duration': 1.0, 'pid.kp': [row['pid.kp[0]'], 0.4],
            'pid.kd': [0.07, row['pid.kd[1]']], 'integrator.method': row['integrator']})
        record = closed_loop.run(values)
        error = record.q_des - record.q
        for j in range(2):
            assert row[f'max_error_j{j + 1}_rad'] == np.max(np.abs(error[:, j]))
            assert row[f'rms_error_j{j + 1}_rad'] == pytest.approx(
                np.sqrt(np.mean(error[:, j] ** 2)), rel=1e-12)
            assert row[f'final_error_j{j + 1}_rad'] == error[-1, j]
            assert row[f'peak_torque_j{j + 1}_Nm'] == np.max(np.abs(record.tau[:, j]))
        assert row['max_error_rad'] == np.max(np.abs(error))
        assert row['energy_residual'] == record.energy_residual()
        assert row['stable'] and row['saturated_share'] == 0.0 and row['failure'] == ''
        assert 0.0 < row['wall_time_s'] < 60.0
    metadata = pq.read_schema(paths['table']).metadata
    assert metadata[store.SPEC_KEY].decode() == spec.text
    assert metadata[store.VERSION_KEY].decode() == store.package_version() == '0.1.0'
    assert paths['heatmap'].stat().st_size > 10000 and 'errors' not in paths


def test_the_csv_table_holds_the_same_rows_and_the_metadata_lines(grid_run):
    """Prove ``--csv``'s table: two ``#`` lines (version, spec), then the Parquet rows."""
    spec, table, _, out = grid_run
    path = store.ResultStore(out, spec).write_results(csv=True)
    head = path.read_text().splitlines()[:2]
    assert head == [f'# planar2dof_sim.version: {store.package_version()}',
                    f'# planar2dof_sim.spec: {spec.text}']
    rows = pyarrow.csv.read_csv(path, read_options=pyarrow.csv.ReadOptions(skip_rows=2))
    assert rows.column_names == table.column_names
    assert rows['sample'].to_pylist() == table['sample'].to_pylist()
    np.testing.assert_array_equal(rows['max_error_j2_rad'].to_numpy(),
                                  table['max_error_j2_rad'].to_numpy())


def test_dask_s_environment_variable_names_the_cluster():
    """Prove DASK_SCHEDULER_ADDRESS is the address used when --address is not given."""
    code = 'from planar2dof_sim.study import engine; print(engine.scheduler_address())'
    env = dict(os.environ, DASK_SCHEDULER_ADDRESS='tcp://127.0.0.1:8786')
    printed = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                             text=True, check=True).stdout
    assert printed.strip() == 'tcp://127.0.0.1:8786'


def test_one_worker_gives_the_same_table(grid_run, tmp_path):
    """Prove the table does not depend on the number of workers (1 vs 2)."""
    spec, table, _, _ = grid_run
    alone, _, _, _ = sweep.run_sweep(spec, tmp_path, workers=1, progress=False)
    assert comparable(alone) == comparable(table)


def test_a_killed_worker_leaves_every_row_once(grid_run, tmp_path):
    """Prove a sweep whose worker is SIGKILLed mid-way completes with each row once."""
    spec, table, _, _ = grid_run
    killed = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host='127.0.0.1',
                      dashboard_address='127.0.0.1:0') as local, \
            Client(local) as client:
        def kill_one(row):
            if not killed:
                pid = next(iter(client.run(os.getpid).values()))
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
        again, _, ran, _ = sweep.run_sweep(spec, tmp_path, address=local.scheduler_address,
                                           progress=False, on_row=kill_one)
    assert killed and ran == 20
    with pytest.raises(ProcessLookupError):
        os.kill(killed[0], 0)
    assert comparable(again) == comparable(table)


#: 10 × 10 grid: its first part is written at FLUSH_ROWS = 50 rows at the latest, half the
#: samples still to run however fast they are (the 20 of GRID may all end before the first
#: FLUSH_SECONDS flush, leaving no sweep to kill mid-way).
RESUME = dict(GRID, name='grid100', parameters={
    'pid.kp[0]': {'grid': {'low': 0.5, 'high': 3.0, 'num': 10}},
    'pid.kd[1]': {'grid': {'low': 0.005, 'high': 0.025, 'num': 10}}})


def test_a_killed_sweep_resumes_where_it_stopped(tmp_path, cluster):
    """Prove rerunning a SIGKILLed ``sweep`` runs only the missing samples: the same table."""
    assert store.FLUSH_ROWS <= 50
    spec = study_spec.parse(RESUME)
    table, _, _, _ = sweep.run_sweep(spec, tmp_path / 'undisturbed',
                                     address=cluster.scheduler_address, progress=False)
    path = tmp_path / 'grid.yaml'
    path.write_text(yaml.safe_dump(RESUME, sort_keys=False))
    out = tmp_path / 'out'
    process = subprocess.Popen([str(BIN / 'sweep'), str(path), '--out', str(out),
                                '--workers', '2', '--no-progress'], start_new_session=True,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120.0
    while not list((out / 'rows').glob('part-*.parquet')):
        assert process.poll() is None and time.monotonic() < deadline
        time.sleep(0.02)
    os.kill(process.pid, signal.SIGKILL)
    process.wait()
    with suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)   # its local cluster's processes, if alive
    finished = len(store.ResultStore(out, spec).done)
    assert 0 < finished < 100
    resumed, _, ran, _ = sweep.run_sweep(spec, out, address=cluster.scheduler_address,
                                         progress=False)
    assert ran == 100 - finished
    assert comparable(resumed) == comparable(table)


def test_a_run_that_diverges_is_a_row_not_stable_with_its_failure(cluster, tmp_path):
    """Prove RK4 past its stability limit gives a NaN row naming the failure, the other not."""
    spec = study_spec.parse({'fixed': {'run_duration': 0.2}, 'options': {'integrator': 'RK4'},
                             'parameters': {'integrator.max_step': {'grid': [1e-4, 1e-3]}}})
    table, _, ran, _ = sweep.run_sweep(spec, tmp_path, address=cluster.scheduler_address,
                                       progress=False)
    fine, diverged = table.to_pylist()
    assert ran == 2 and fine['integrator'] == diverged['integrator'] == 'RK4'
    assert fine['stable'] and fine['failure'] == '' and fine['max_error_rad'] < 1e-3
    assert not diverged['stable'] and np.isnan(diverged['max_error_rad'])
    assert 'the state is not finite' in diverged['failure']


@pytest.mark.parametrize('error, tail_effort, stable', [
    (0.05, 1.0, True), (0.15, 1.0, False), (0.05, 2.0, False), (float('nan'), 1.0, False)])
def test_the_stable_flag_needs_bounded_error_and_no_effort_at_the_limit_at_the_end(
        error, tail_effort, stable):
    """Prove stable means finite, max error <= 0.1 rad, not at the limit in the last 10 %."""
    n = 101
    t = np.linspace(0.0, 1.0, n)
    q_des = np.zeros((n, 2))
    q = np.zeros((n, 2))
    q[50, 1] = error
    tau = np.full((n, 2), 0.5)
    tau[95, 1] = tail_effort           # pid.effort_limit of joint 2: 2 N·m
    energy = np.linspace(0.0, 1.0, n)
    record = closed_loop.RunRecord(t, q, q, tau, q_des, q_des, np.zeros((n, 3)), energy,
                                   energy, np.zeros(n))
    row = evaluate.metric_values(record, params.load())
    assert row['stable'] is stable
    if error == error:
        assert row['max_error_j2_rad'] == error and row['max_error_rad'] == error
        assert row['saturated_share'] == (1 / n if tail_effort == 2.0 else 0.0)


def test_monte_carlo_draws_follow_their_distributions():
    """Prove LHS strata hold one sample each, normal draws stay in range, draws reproduce."""
    tree = {'seed': 3, 'count': 50, 'parameters': {
        'joint.k_xy[0]': {'latin-hypercube': {'low': 800.0, 'high': 1200.0}},
        'joint.k_tilt[0]': {'latin-hypercube': {'low': 80.0, 'high': 120.0}},
        'link.mass[1]': {'normal': {'mean': 0.1, 'std': 0.05}},
        'joint.k_z[1]': {'uniform': {'low': 900.0, 'high': 1100.0}}}}
    spec = study_spec.parse(tree)
    drawn = sampling.samples(spec)
    k_xy = np.array([s.values['joint.k_xy'][0] for s in drawn])
    k_tilt = np.array([s.values['joint.k_tilt'][0] for s in drawn])
    assert sorted(np.floor((k_xy - 800.0) / 8.0).astype(int)) == list(range(50))
    assert sorted(np.floor((k_tilt - 80.0) / 0.8).astype(int)) == list(range(50))
    design = qmc.LatinHypercube(d=2, seed=3).random(50)
    np.testing.assert_allclose(k_xy, 800.0 + 400.0 * design[:, 0], rtol=1e-15)
    mass = np.array([s.values['link.mass'][1] for s in drawn])
    assert np.all(mass > 0.0) and abs(np.mean(mass) - 0.1) < 0.03
    k_z = [s.values['joint.k_z'][1] for s in drawn]
    assert all(900.0 <= v <= 1100.0 for v in k_z)
    rng = np.random.default_rng([3, 17]).random(2)
    assert k_z[17] == 900.0 + 200.0 * rng[1]
    assert [s.values for s in sampling.samples(study_spec.parse(tree))] == [
        s.values for s in drawn]


BAD_SPECS = [
    ({'colour': 1}, "unknown key 'colour'; accepted: name, seed, count"),
    ({'kq': {'grid': [1.0]}}, "parameters: unknown key 'kq'; accepted: a schema name"),
    ({'pid.kp': {'grid': [1.0]}},
     'parameters.pid.kp: pid.kp is an array of 2; name one entry, pid.kp[0] … pid.kp[1]'),
    ({'pid.kp[2]': {'grid': [1.0]}}, 'parameters.pid.kp[2]: pid.kp has 2 entries'),
    ({'gravity[0]': {'grid': [1.0]}}, 'gravity is a scalar'),
    ({'link.mass[0]': {'uniform': {'low': -1.0, 'high': 2.0}}},
     'parameters.link.mass[0].uniform.low = -1.0 is outside the schema: link.mass must be a '
     'finite number > 0 [kg]'),
    ({'initial_positions[1]': {'grid': [0.0, 7.0]}},
     'parameters.initial_positions[1].grid[1] = 7.0 is outside the schema: initial_positions '
     'must be a finite number >= -6.28319 and <= 6.28319 [rad]'),
    ({'link.mass[1]': {'normal': {'mean': 0.1}}},
     "parameters.link.mass[1].normal: missing 'std'; normal takes mean, std, low, high"),
    ({'link.mass[1]': {'normal': {'mean': 0.1, 'std': 0.0}}}, 'std = 0.0 must be > 0 [kg]'),
    ({'pid.ki[0]': {'uniform': {'low': 1.0}}}, "missing 'high'; uniform takes low, high"),
    ({'pid.ki[0]': {'latin-hypercube': {'low': 1.0, 'high': 2.0, 'num': 3}}},
     "unknown argument 'num'; latin-hypercube takes low, high"),
    ({'pid.ki[0]': {'beta': {'a': 1.0}}}, 'must name one distribution: grid, uniform, normal'),
    ({'pid.ki[0]': {'grid': {'low': 1.0, 'high': 2.0}}}, "missing 'num'"),
    ({'trajectory.setpoint_window': {'uniform': {'low': 1, 'high': 9}}},
     'trajectory.setpoint_window must be an integer >= 1 and <= 10000 [control periods]; '
     'draw it with grid'),
    ({'pid.anti_windup': {'grid': ['clamp', 'soft']}},
     "grid[1] = 'soft' is outside the schema: pid.anti_windup must be one of 'clamp'"),
]


@pytest.mark.parametrize('parameters, message', BAD_SPECS)
def test_a_bad_parameter_is_refused_naming_key_and_accepted_values(parameters, message):
    """Prove each bad entry raises SpecError with one line holding the expected words."""
    tree = parameters if 'colour' in parameters else {'parameters': parameters}
    with pytest.raises(study_spec.SpecError) as caught:
        study_spec.parse(tree)
    assert message in str(caught.value) and '\n' not in str(caught.value)


@pytest.mark.parametrize('extra, message', [
    ({'count': 3}, 'count = 3: every axis is a grid'),
    ({'count': 0}, 'count = 0 must be an integer >= 1'),
    ({'options': {'integrator': 'Euler'}}, "options.integrator = 'Euler' must be one of RK45"),
    ({'options': {'command_delay': -1}}, 'options.command_delay = -1 must be an integer >= 0'),
    ({'options': {'delay': 1}}, "options: unknown option 'delay'; accepted: command_delay"),
    ({'fixed': {'gravity': -1.0}}, 'fixed: gravity = -1.0 is out of range'),
    ({'heatmap': {'x': 'pid.kp[0]', 'y': 'gravity'}},
     "heatmap.y = 'gravity' must be a grid axis: pid.kp[0], pid.kd[1]"),
    ({'heatmap': {'x': 'pid.kp[0]', 'y': 'pid.kd[1]', 'metric': 'speed'}},
     "heatmap.metric = 'speed' must be one of max_error_j1_rad"),
])
def test_a_bad_study_option_is_refused(extra, message):
    """Prove count, options, fixed and heatmap are checked, one line each."""
    with pytest.raises(study_spec.SpecError) as caught:
        study_spec.parse(dict(GRID, **extra))
    assert message in str(caught.value) and '\n' not in str(caught.value)


@pytest.mark.parametrize('extra, method', [
    ({}, 'ROSW'),
    ({'fixed': {'integrator.method': 'DOPRI5'}}, 'DOPRI5'),
    ({'fixed': {'integrator.method': 'DOPRI5'}, 'options': {'integrator': 'RK4'}}, 'RK4'),
])
def test_the_integrator_is_rosw_unless_the_spec_names_one(extra, method):
    """Prove a study runs ROSW by default, and a method in fixed or options is kept."""
    spec = study_spec.parse(dict(GRID, **extra))
    assert spec.integrator == method
    assert {s.values['integrator.method'] for s in sampling.samples(spec)} == {method}


def test_the_executable_refuses_a_bad_spec_before_anything_runs(tmp_path, capsys):
    """Prove ``sweep`` exits 2 with one line and writes nothing for a range the schema refuses."""
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump({'parameters': {'joint.k_xy[0]': {'grid': [100.0, -5.0]}}}))
    assert sweep.main([str(path), '--out', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ('sweep: parameters.joint.k_xy[0].grid[1] = -5.0 is outside the schema: '
                   'joint.k_xy must be a finite number >= 0 [N/m]')
    assert not (tmp_path / 'out').exists()
