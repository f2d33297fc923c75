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
``sweep SPEC.yaml``: run every sample of a study on Dask; the table, a heat map, the spreads.

:usage: ``sweep SPEC.yaml [--out DIR] [--csv] [--address tcp://HOST:PORT] [--workers N]``

The spec is checked whole, and every sample's parameters validated, before anything runs
(exit status 2 and one line naming the key). Rows go to ``DIR/rows/`` as they finish
(default DIR: ``studies/<spec name>``); rerunning the same command skips the samples
already there. At the end ``DIR/results.parquet`` (``--csv``: ``results.csv``) holds every
row once, sorted by sample, beside ``heatmap.png`` (two grid axes) and
``errors.png`` (histogram and CDF of final and max errors per joint, for random draws).
"""

import argparse
import hashlib
from pathlib import Path
import sys
import time

from tqdm import tqdm

from . import engine, evaluate, figures, sampling, spec as study_spec, store


def task_keys(spec, samples, prefix='sweep'):
    """Return one Dask task key per sample: the spec's hash and the sample index."""
    digest = hashlib.sha1(spec.text.encode()).hexdigest()[:12]
    return [f'{prefix}-{digest}-{sample.index}' for sample in samples]


def run_sweep(spec, out, address=None, workers=None, csv=False, progress=True, on_row=None):
    """
    Run the samples of ``spec`` not yet in ``out``; write the table and the pictures.

    :param spec: a :class:`~planar2dof_sim.study.spec.StudySpec`
    :param out: the output folder
    :param address: scheduler address (None: Dask's configured one, else a local cluster)
    :param workers: local cluster worker processes (None: one per core)
    :param on_row: optional callable(row) after each row is stored (tests inject faults)
    :return: (results table (pyarrow), {name: path written}, samples run now, wall time [s])
    :raises SpecError: for a sample the schema refuses; StoreError for another spec's rows
    """
    samples = sampling.samples(spec)
    results = store.ResultStore(out, spec)
    todo = [sample for sample in samples if sample.index not in results.done]
    print(f'sweep: {spec.n_samples} samples, {spec.n_samples - len(todo)} already in {out}, '
          f'{len(todo)} to run', flush=True)
    start = time.perf_counter()
    if todo:
        with engine.connect(address, workers) as client:
            print(engine.describe(client), flush=True)
            with tqdm(total=spec.n_samples, initial=spec.n_samples - len(todo), unit='sample',
                      disable=not progress, file=sys.stderr, smoothing=0.1) as bar:
                for row in engine.run_all(client, evaluate.run_sample, todo,
                                          task_keys(spec, todo)):
                    if results.add(row):
                        bar.update()
                    if on_row is not None:
                        on_row(row)
    results.flush()
    wall = time.perf_counter() - start
    paths = {'table': results.write_results(csv)}
    table = results.table()
    if spec.heatmap:
        x, y, metric = spec.heatmap
        paths['heatmap'] = figures.heatmap(table, x, y, metric, Path(out) / 'heatmap.png')
    if spec.is_monte_carlo:
        paths['errors'] = figures.error_distributions(table, len(spec.base['link.mass']),
                                                      Path(out) / 'errors.png')
    return table, paths, len(todo), wall


def summary(table, ran, wall):
    """Return the closing lines: samples run, rate, stable runs, the worst and best rows."""
    lines = [f'sweep: ran {ran} samples in {wall:.1f} s'
             + (f' ({ran / wall:.2f} samples/s)' if ran and wall > 0 else '')]
    stable = table['stable'].to_pylist()
    lines.append(f'stable: {sum(stable)} of {len(stable)} runs')
    errors = [e for e in table['max_error_rad'].to_pylist() if e == e]
    if errors:
        lines.append(f'max tracking error over the joints: best {min(errors):.3e} rad, '
                     f'worst {max(errors):.3e} rad')
    return lines


def parse_arguments(argv):
    """Return the parsed command line."""
    parser = argparse.ArgumentParser(prog='sweep', description=__doc__.split('\n')[1].strip())
    parser.add_argument('spec', help='the study spec (YAML)')
    parser.add_argument('--out', metavar='DIR',
                        help='output folder (default: studies/<spec name>)')
    parser.add_argument('--csv', action='store_true', help='results.csv instead of Parquet')
    engine.add_arguments(parser)
    parser.add_argument('--no-progress', action='store_true', help='no progress bar')
    return parser.parse_args(argv)


def main(argv=None):
    """Entry point of ``ros2 run planar2dof_sim sweep``."""
    args = parse_arguments(sys.argv[1:] if argv is None else argv)
    try:
        spec = study_spec.load(args.spec)
        out = Path(args.out or Path('studies') / spec.name)
        table, paths, ran, wall = run_sweep(spec, out, args.address, args.workers, args.csv,
                                            not args.no_progress)
    except (study_spec.SpecError, store.StoreError) as error:
        print(f'sweep: {error}', file=sys.stderr)
        return 2
    print('\n'.join(summary(table, ran, wall)))
    for name, path in paths.items():
        print(f'{name}: {path}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
