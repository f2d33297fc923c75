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

"""``simulate``: the paper's closed-loop maneuver offline, in one process, without DDS."""

import argparse
import sys
import time

import numpy as np

from . import closed_loop, metrics, params
from .integration_methods import METHODS
from .integrator import NonFiniteStateError


def command_delay(text):
    """
    Return ``--command-delay`` as an int; argparse reports the error otherwise.

    :param text: the argument, a whole number of control periods >= 0
    :raises argparse.ArgumentTypeError: if it is not an integer >= 0
    """
    try:
        periods = int(text)
    except ValueError:
        periods = -1
    if periods < 0:
        raise argparse.ArgumentTypeError(
            f'{text!r} is not an integer >= 0 [control periods]')
    return periods


def parse_arguments(argv):
    """Return the parsed command line."""
    parser = argparse.ArgumentParser(
        prog='simulate', description='Run the two-link arm closed loop offline (no ROS).')
    parser.add_argument('--params', metavar='FILE',
                        help='YAML overrides of any model, trajectory or controller value '
                             '(ROS parameter file or plain mapping)')
    parser.add_argument('--method', choices=METHODS,
                        help='integrator method (default: integrator.method, DOPRI5)')
    parser.add_argument('--duration', type=float, metavar='S',
                        help='simulated time [s] (default: run_duration)')
    parser.add_argument('--command-delay', type=command_delay, default=0, metavar='N',
                        help='the PID sees the joint state N control periods late (a pure '
                             'measurement delay of N·control_period, as late commands in '
                             'realtime mode; default 0)')
    parser.add_argument('--csv', metavar='PATH', help='write one row per control step here')
    parser.add_argument('--quiet', action='store_true', help='no progress line')
    return parser.parse_args(argv)


def summary(record, values, wall_time, command_delay=0):
    """
    Return the printed summary: Table 3, tracking errors, efforts, energy balance, timing.

    :param command_delay: the run's measurement delay [control periods]
    """
    peak, rms = record.tracking_error()
    simulated = record.t[-1]
    lines = metrics.table3_lines('Table 3: initial and final joint angles',
                                 values['trajectory.start'], values['trajectory.final'],
                                 record.q[-1])
    lines.append('tracking error e = q_des − q:')
    for j in range(len(peak)):
        lines.append(f'  joint{j + 1}: max {np.degrees(peak[j]):.4f}° '
                     f'({peak[j]:.3e} rad), RMS {np.degrees(rms[j]):.4f}°')
    limits = values['pid.effort_limit']
    share, peak_effort = metrics.saturation(record.tau, limits)
    lines.append(f'efforts: at the effort limit (|tau| >= pid.effort_limit) on {share:.1%} of '
                 'steps; peak |tau| ' + ', '.join(
                     f'joint{j + 1} {p:.4g} N·m (limit {limit:g})'
                     for j, (p, limit) in enumerate(zip(peak_effort, limits))))
    final_error = np.degrees(np.array(values['trajectory.final']) - record.q[-1])
    lines.append('final error: ' + ', '.join(f'joint{j + 1} {e:+.4f}°'
                                             for j, e in enumerate(final_error)))
    lines.append(f'energy balance residual: {record.energy_residual():.3e} (relative; '
                 f'ΔE_stored = {record.stored_energy[-1] - record.stored_energy[0]:.6f} J, '
                 f'actuator work = {record.actuator_work[-1]:.6f} J, '
                 f'dissipated = {record.dissipated_energy[-1]:.6f} J)')
    lines.append(f'integrator: {values["integrator.method"]} (rtol {values["integrator.rtol"]:g},'
                 f' atol {values["integrator.atol"]:g}), control period '
                 f'{values["control_period"] * 1e3:g} ms, command delay {command_delay} '
                 f'periods ({command_delay * values["control_period"] * 1e3:g} ms)')
    lines.append(f'wall time: {wall_time:.2f} s for {simulated:.3f} s simulated, '
                 f'real-time factor {simulated / wall_time:.3f}')
    return lines


def write_csv(path, record):
    """Write the per-step table with a header row (SI units)."""
    names, table = record.csv_columns()
    np.savetxt(path, table, delimiter=',', header=','.join(names), comments='', fmt='%.12g')


def main(argv=None):
    """Entry point of ``ros2 run planar2dof_sim simulate``."""
    args = parse_arguments(sys.argv[1:] if argv is None else argv)
    overrides = {}
    if args.method:
        overrides['integrator.method'] = args.method
    if args.duration is not None:
        overrides['run_duration'] = args.duration
    try:
        values = params.load(args.params, overrides)
    except params.ParameterError as error:
        print(f'simulate: {error}', file=sys.stderr)
        return 2

    def progress(k, n_steps):
        if k % 500 == 0 or k == n_steps:
            print(f'\r  t = {k * values["control_period"]:7.3f} s', end='', file=sys.stderr)

    shown = not args.quiet and sys.stderr.isatty()
    start = time.perf_counter()
    try:
        # Without a progress line to show, the run can be one compiled call.
        record = closed_loop.run(values, progress if shown else None, args.command_delay)
    except (NonFiniteStateError, ValueError) as error:
        print(f'\nsimulate: {error}', file=sys.stderr)
        return 1
    wall_time = time.perf_counter() - start
    if shown:
        print(file=sys.stderr)
    print('\n'.join(summary(record, values, wall_time, args.command_delay)))
    if args.csv:
        write_csv(args.csv, record)
        print(f'CSV: {args.csv} ({len(record.t)} rows)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
