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
``tune SPEC.yaml``: Optuna searches the gains; each trial runs with and without a delay.

:usage: ``tune SPEC.yaml [--out FILE] [--trials N] [--address ADDR] [--workers N]``

The spec is a study spec (:mod:`.spec`) whose axes are ``uniform`` ranges (the search
space), plus ``trials`` (default 40), ``delay`` (the delayed evaluation's measurement delay
[control periods], default 5), ``weights`` (one per joint on the max errors, default 1) and
``margin`` (default 0). A trial's objective is Σ_j w_j · max|e_j| [rad] of the undelayed run;
it is feasible when its delayed run is stable and its weighted max error is at most
(1 + margin) times the defaults' at that delay, so the tuned gains keep the defaults'
tracking under the stated delay. Optuna's TPE sampler (seeded) takes the feasibility as its
constraint; trials run on the Dask engine, as many at a time as it has workers (both runs
of a trial are tasks). It writes the best feasible trial's parameters as a ROS parameter
file (:func:`planar2dof_sim.params.ros_parameter_file`) that ``./launch.sh --params FILE``
runs, and prints the defaults beside the tuned values. No feasible trial better than the
defaults: the file holds the defaults, and the exit status is 1.
"""

import argparse
import hashlib
import math
from pathlib import Path
import sys

import optuna
import yaml

from . import engine, evaluate, sampling, spec as study_spec
from .. import params

#: tune's own keys of the spec, with their defaults.
TUNE_DEFAULTS = {'trials': 40, 'delay': 5, 'weights': None, 'margin': 0.0}


class Tuning:
    """
    A checked tuning spec.

    :ivar study: the :class:`~planar2dof_sim.study.spec.StudySpec` of the search space
    :ivar trials: number of trials; :ivar delay: delayed evaluation [control periods]
    :ivar weights: weight of each joint's max error; :ivar margin: allowed excess of the
        delayed error over the defaults' (0.1: 10 %)
    """

    def __init__(self, tree):
        """
        Check tune's keys, then the rest as a study spec.

        :param tree: the spec mapping
        :raises SpecError: one line naming the bad key
        """
        tree = dict(study_spec.mapping('the spec', tree))
        own = {key: tree.pop(key, default) for key, default in TUNE_DEFAULTS.items()}
        self.study = study_spec.parse(tree)
        self.trials = study_spec.whole('trials', own['trials'], 1)
        self.delay = study_spec.whole('delay', own['delay'], 1)
        n_joints = len(self.study.base['link.mass'])
        weights = own['weights'] if own['weights'] is not None else [1.0] * n_joints
        if not isinstance(weights, list) or len(weights) != n_joints:
            raise study_spec.SpecError(f'weights = {weights!r} must be a list of {n_joints} '
                                       'numbers >= 0, one per joint')
        self.weights = [study_spec.number(f'weights[{j}]', w) for j, w in enumerate(weights)]
        if min(self.weights) < 0.0 or max(self.weights) == 0.0:
            raise study_spec.SpecError(f'weights = {weights!r} must be >= 0, one of them > 0')
        self.margin = study_spec.number('margin', own['margin'])
        if self.margin < 0.0:
            raise study_spec.SpecError(f'margin = {self.margin!r} must be >= 0')
        bad = [axis.key for axis in self.study.axes if axis.kind != 'uniform']
        if bad:
            raise study_spec.SpecError(f'parameters.{bad[0]}: tune searches uniform ranges; '
                                       'give {uniform: {low: …, high: …}}')
        if self.study.command_delay:
            raise study_spec.SpecError('options.command_delay: tune runs each trial at 0 and '
                                       'at delay; give delay instead')

    def objective(self, row):
        """Return Σ_j w_j · max|e_j| of a row [rad] (inf for a run that stopped)."""
        total = sum(w * row[f'max_error_j{j + 1}_rad'] for j, w in enumerate(self.weights))
        return total if total == total else float('inf')


def load(path):
    """Return the :class:`Tuning` of a YAML file; raise SpecError if it is bad."""
    try:
        with open(path, encoding='utf-8') as stream:
            tree = yaml.safe_load(stream)
    except (OSError, yaml.YAMLError) as error:
        raise study_spec.SpecError(f'spec {str(path)!r} cannot be read: {error}') from None
    return Tuning(tree)


def _values(tuning, point):
    """Return the validated flat parameters of a trial's point {key: value}."""
    values = dict(tuning.study.base, **{'integrator.method': tuning.study.integrator})
    for axis in tuning.study.axes:
        sampling.with_value(values, axis, point[axis.key])
    return params.validate(values)


def _evaluate(client, tuning, points, first, digest):
    """Return [(undelayed row, delayed row)] of trial points numbered from ``first``."""
    samples = []
    for n, point in enumerate(points):
        values = _values(tuning, point)
        for delay in (0, tuning.delay):
            samples.append(sampling.Sample(first + n, tuple(point.items()), values, delay))
    keys = [f'tune-{digest}-{s.index}-{s.command_delay}' for s in samples]
    rows = {(r['sample'], r['command_delay']): r
            for r in engine.run_all(client, evaluate.run_sample, samples, keys)}
    return [(rows[(first + n, 0)], rows[(first + n, tuning.delay)])
            for n in range(len(points))]


def tune(tuning, address=None, workers=None):
    """
    Run the search; return (defaults' rows, best point or None, its rows, Optuna study).

    The defaults are the spec's base values (schema defaults and ``fixed``), evaluated
    first; their delayed error sets the constraint's bound.
    """
    digest = hashlib.sha1(f'{tuning.study.text} {tuning.trials} {tuning.delay}'.encode()
                          ).hexdigest()[:12]
    default_point = {a.key: tuning.study.base[a.name] if a.index is None
                     else tuning.study.base[a.name][a.index] for a in tuning.study.axes}
    sampler = optuna.samplers.TPESampler(seed=tuning.study.seed)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(direction='minimize', sampler=sampler)
    with engine.connect(address, workers) as client:
        print(engine.describe(client), flush=True)
        (defaults,) = _evaluate(client, tuning, [default_point], -1, digest)
        bound = (1.0 + tuning.margin) * tuning.objective(defaults[1])
        batch = max(1, len(client.scheduler_info()['workers']))
        best, best_rows = None, None
        best_value = tuning.objective(defaults[0])
        done = 0
        while done < tuning.trials:
            trials = [study.ask() for _ in range(min(batch, tuning.trials - done))]
            points = [{a.key: t.suggest_float(a.key, a.argument('low'), a.argument('high'))
                       for a in tuning.study.axes} for t in trials]
            for trial, point, rows in zip(trials, points,
                                          _evaluate(client, tuning, points, done, digest)):
                value = tuning.objective(rows[0])
                feasible = rows[1]['stable'] and tuning.objective(rows[1]) <= bound
                trial.set_constraint('delayed_excess', tuning.objective(rows[1]) - bound
                                     if rows[1]['stable'] else float('inf'))
                study.tell(trial, value)
                print(f'trial {trial.number}: objective {value:.4e} rad, delayed '
                      f'{tuning.objective(rows[1]):.4e} rad (bound {bound:.4e})'
                      f'{"" if feasible else ", infeasible"}', flush=True)
                if feasible and value < best_value:
                    best, best_rows, best_value = point, rows, value
            done += len(trials)
    return defaults, best, best_rows, study


def table_lines(tuning, defaults, best_rows):
    """Return the before/after table: errors [°] with and without the delay, saturation."""
    n_joints = len(tuning.weights)
    after = best_rows or defaults
    lines = [f'{"":<40}{"defaults":>14}{"tuned":>14}']
    for label, index in (('no delay', 0), (f'delay {tuning.delay} periods', 1)):
        for j in range(1, n_joints + 1):
            name = f'max_error_j{j}_rad'
            lines.append(f'{"max error joint " + str(j) + ", " + label + " [°]":<40}'
                         f'{math.degrees(defaults[index][name]):>14.4f}'
                         f'{math.degrees(after[index][name]):>14.4f}')
        lines.append(f'{"at effort limit, " + label:<40}'
                     f'{defaults[index]["saturated_share"]:>14.1%}'
                     f'{after[index]["saturated_share"]:>14.1%}')
    lines.append(f'{"objective (weighted, no delay) [rad]":<40}'
                 f'{tuning.objective(defaults[0]):>14.4e}{tuning.objective(after[0]):>14.4e}')
    return lines


def parse_arguments(argv):
    """Return the parsed command line."""
    parser = argparse.ArgumentParser(prog='tune', description=__doc__.split('\n')[1].strip())
    parser.add_argument('spec', help='the tuning spec (YAML)')
    parser.add_argument('--out', metavar='FILE',
                        help='ROS parameter file to write (default: <spec name>_params.yaml)')
    parser.add_argument('--trials', type=int, metavar='N', help="overrides the spec's trials")
    engine.add_arguments(parser)
    return parser.parse_args(argv)


def main(argv=None):
    """Entry point of ``ros2 run planar2dof_sim tune``."""
    args = parse_arguments(sys.argv[1:] if argv is None else argv)
    try:
        tuning = load(args.spec)
        if args.trials is not None:
            tuning.trials = study_spec.whole('--trials', args.trials, 1)
    except study_spec.SpecError as error:
        print(f'tune: {error}', file=sys.stderr)
        return 2
    defaults, best, best_rows, _ = tune(tuning, args.address, args.workers)
    out = Path(args.out or f'{tuning.study.name}_params.yaml')
    values = _values(tuning, best) if best else dict(tuning.study.base)
    # The trials' integrator is the studies' (ROSW, within 1e-9 rad of the plant's default on
    # the maneuver); the file a launch runs keeps the run's own, the spec's fixed one or the
    # schema's.
    values['integrator.method'] = tuning.study.base['integrator.method']
    out.write_text(params.ros_parameter_file(values), encoding='utf-8')
    print('\n'.join(table_lines(tuning, defaults, best_rows)))
    print(f'tune: {"best trial" if best else "no trial beat the defaults; wrote them"}: '
          + (', '.join(f'{k} = {v:.6g}' for k, v in best.items()) if best else '')
          + f' → {out} (./launch.sh --params {out})')
    return 0 if best else 1


if __name__ == '__main__':
    sys.exit(main())
