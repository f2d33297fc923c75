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
A sweep of the paper's 10 s maneuver on the Dask engine, beside the same sweep on MuJoCo.

:usage: ``python -m bench.sweep_bench [--samples 1000] [--workers 2] [--out DIR]``
(needs bench/requirements.txt for MuJoCo)

The sweep is examples/studies/monte_carlo.yaml (link masses and joint stiffnesses ±20 %,
Latin hypercube) with ``--samples`` samples. Ours: :func:`planar2dof_sim.study.sweep.run_sweep`
on a local cluster of ``--workers`` processes (the ``sweep`` executable's path: cluster
start, the samples, shut-down, the table and its pictures). MuJoCo: the same samples'
parameters built into bench.mujoco_reference's model and run under the same PID and plan,
through the same engine (:func:`planar2dof_sim.study.engine.run_all`) on the same cores,
cluster start and shut-down included. Both wall times are printed with their ratio against
the goals (≤ 60 s, ≤ 0.1× MuJoCo), beside what bounds them: one maneuver alone in this
process for each model, the CPU of one of our plant steps from Python
(``PlantIntegrator.step``, what the plant node pays), the accuracy of ours against the
tight reference run, and the
engine's own start-up and per-task overhead (bench.engine_overhead). The two models' max
tracking errors are compared sample by sample (they agree to about 1e-5 rad).
"""

import argparse
from pathlib import Path
import tempfile
import time

from bench import bench_core, engine_overhead, mujoco_reference
import numpy as np
from planar2dof_sim import assembly, params
from planar2dof_sim.study import engine, sampling, spec as study_spec, sweep
import yaml

SPEC = Path(__file__).resolve().parents[1] / 'examples' / 'studies' / 'monte_carlo.yaml'
#: Goals of issue 14: the sweep's wall time [s] and its ratio to MuJoCo's.
GOAL_SECONDS = 60.0
GOAL_RATIO = 0.1


def mujoco_sample(sample):
    """Run one sample on the MuJoCo model; return its max error per joint [rad], wall [s]."""
    start = time.perf_counter()
    _, t, q = mujoco_reference.run_maneuver(sample.values)
    plan = assembly.build_trajectory(sample.values)
    q_des = np.array([plan.sample(time_k)[0] for time_k in t])
    return {'sample': sample.index, 'max_error': np.max(np.abs(q_des - q), axis=0),
            'wall_time_s': time.perf_counter() - start}


def monte_carlo_spec(samples):
    """Return the Monte Carlo study spec with ``samples`` samples."""
    tree = yaml.safe_load(SPEC.read_text(encoding='utf-8'))
    return study_spec.parse(dict(tree, count=samples))


def measure(samples=1000, workers=2, out=None):
    """
    Time the sweep on both models; return a dict of the figures (seconds unless named).

    :param out: folder of our sweep's table and pictures (None: a temporary one)
    """
    spec = monte_carlo_spec(samples)
    values = params.validate(dict(spec.base, **{'integrator.method': spec.integrator}))
    figures = {'samples': samples, 'workers': workers, 'method': spec.integrator}
    overhead = engine_overhead.measure('dask', workers)
    figures['engine'] = engine_overhead.describe('dask', overhead, workers)
    figures['ours_alone'], q = bench_core.flexible_maneuver(values)
    _, q_reference = bench_core.flexible_maneuver(bench_core.reference_values(values,
                                                                              'compiled'))
    figures['ours_accuracy'] = float(np.max(np.abs(q - q_reference)))
    figures['ours_step_us'], _ = bench_core.step_microseconds(values)
    mujoco_sample(sampling.samples(monte_carlo_spec(1))[0])   # MuJoCo's import and first run
    figures['mujoco_alone'] = mujoco_reference.run_maneuver(values)[0]
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(out or scratch)
        start = time.perf_counter()
        table, paths, ran, _ = sweep.run_sweep(spec, folder, workers=workers, progress=False)
        figures['ours'] = time.perf_counter() - start
        assert ran == samples, f'{folder} held rows already: give an empty --out'
        ours_errors = np.column_stack([table['max_error_j1_rad'].to_numpy(),
                                       table['max_error_j2_rad'].to_numpy()])
        figures['ours_sample_median'] = float(np.median(table['wall_time_s'].to_numpy()))
        figures['paths'] = {name: str(path) for name, path in paths.items()}
    todo = sampling.samples(spec)
    start = time.perf_counter()
    with engine.connect(workers=workers) as client:
        rows = list(engine.run_all(client, mujoco_sample, todo,
                                   sweep.task_keys(spec, todo, 'mujoco')))
    figures['mujoco'] = time.perf_counter() - start
    rows.sort(key=lambda row: row['sample'])
    mujoco_errors = np.array([row['max_error'] for row in rows])
    figures['mujoco_sample_median'] = float(np.median([row['wall_time_s'] for row in rows]))
    figures['error_difference'] = float(np.max(np.abs(mujoco_errors - ours_errors)))
    figures['stable'] = sum(table['stable'].to_pylist())
    return figures


def lines(figures):
    """Return the printed report of :func:`measure`'s figures."""
    n, workers = figures['samples'], figures['workers']
    ratio = figures['ours'] / figures['mujoco']
    return [
        f'{n} samples of the 10 s maneuver, {workers} workers (cluster start and shut-down '
        'included):',
        f'  planar2dof_sim: {figures["ours"]:.1f} s ({n / figures["ours"]:.1f} samples/s; '
        f'goal ≤ {GOAL_SECONDS:g} s: {"met" if figures["ours"] <= GOAL_SECONDS else "not met"})',
        f'  MuJoCo:         {figures["mujoco"]:.1f} s ({n / figures["mujoco"]:.1f} samples/s)',
        f'  ratio:          {ratio:.3f} (goal ≤ {GOAL_RATIO:g}: '
        f'{"met" if ratio <= GOAL_RATIO else "not met"})',
        f'  per sample on a worker (median): ours {figures["ours_sample_median"]:.3f} s, '
        f'MuJoCo {figures["mujoco_sample_median"]:.3f} s',
        f'  one maneuver alone in this process: ours {figures["ours_alone"]:.3f} s (one '
        f'compiled call; a plant step from Python, as the plant node takes it: '
        f'{figures["ours_step_us"]:.1f} µs of CPU), MuJoCo {figures["mujoco_alone"]:.3f} s',
        f'  ours integrates with {figures["method"]}: max |Δθ| {figures["ours_accuracy"]:.1e} '
        f'rad against the tight run (DOPRI5, rtol 1e-11; bound {bench_core.ANGLE_BOUND:g})',
        f'  {figures["engine"]}',
        f'  stable runs: {figures["stable"]} of {n}; max |Δ max error| ours vs MuJoCo over the '
        f'samples: {figures["error_difference"]:.1e} rad',
    ]


def main():
    """Print the sweep benchmark."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--samples', type=int, default=1000)
    parser.add_argument('--workers', type=int, default=2)
    parser.add_argument('--out', help="folder of our sweep's table and pictures (must be "
                                      'empty; default: a temporary one)')
    args = parser.parse_args()
    figures = measure(args.samples, args.workers, args.out)
    print('\n'.join(lines(figures)))
    for name, path in figures['paths'].items():
        print(f'  {name}: {path}')


if __name__ == '__main__':
    main()
