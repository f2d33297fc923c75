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
``run_summary``: Table 3, tracking errors and timing of a recorded run, from its bag.

:usage: ``run_summary BAG_DIR``
"""

import argparse
import math
import sys

import numpy as np
from rclpy.serialization import deserialize_message

from . import interface, params
from .bag import read_bag
from .closed_loop import table3_lines, tracking_errors


def load_run(path):
    """
    Return per-step arrays of a run read from a bag (duplicate re-sends dropped).

    :param path: bag directory
    :return: dict with ``t`` [s], ``q`` [rad], ``q_des`` [rad] (rows matched by stamp),
        ``wall`` (first and last receive time of /joint_states [s])
    """
    states, setpoints, wall = {}, {}, []  # keyed by sim time [ns]
    for topic, _type, log_time, data in read_bag(path):
        if topic == interface.JOINT_STATES.name:
            msg = deserialize_message(data, interface.JOINT_STATES.type)
            states[interface.stamp_nanoseconds(msg.header.stamp)] = list(msg.position)
            wall.append(log_time * 1e-9)
        elif topic == interface.SETPOINT.name:
            msg = deserialize_message(data, interface.SETPOINT.type)
            for t, point in zip(interface.point_nanoseconds(msg), msg.points):
                setpoints[t] = list(point.positions)
    if not states:
        raise LookupError(f'the bag {path} has no {interface.JOINT_STATES.name} messages')
    times, common = sorted(states), sorted(set(states) & set(setpoints))
    return {'t': 1e-9 * np.array(times), 'q': np.array([states[t] for t in times]),
            't_matched': 1e-9 * np.array(common),
            'q_matched': np.array([states[t] for t in common]),
            'q_des': np.array([setpoints[t] for t in common]),
            'wall': (min(wall), max(wall))}


def summary_lines(run, start, final):
    """Return Table 3 and the error lines of a loaded run."""
    lines = table3_lines('Table 3 (this run, from the bag): initial, set and achieved angles',
                         start, final, run['q'][-1])
    if len(run['t_matched']):
        peak, rms = tracking_errors(run['q_des'], run['q_matched'])
        for j in range(len(peak)):
            lines.append(f'tracking error joint{j + 1}: max {math.degrees(peak[j]):.4f}°, '
                         f'RMS {math.degrees(rms[j]):.4f}°')
    simulated = run['t'][-1] - run['t'][0]
    wall = run['wall'][1] - run['wall'][0]
    if wall > 0:
        lines.append(f'sim time {simulated:.3f} s in {wall:.2f} s wall: real-time factor '
                     f'{simulated / wall:.3f}')
    return lines


def main(argv=None):
    """Print the summary of a bag; exit 1 when it cannot be read."""
    parser = argparse.ArgumentParser(prog='run_summary', description=__doc__.split('\n')[1])
    parser.add_argument('bag', help='bag directory (rosbag2 layout)')
    parser.add_argument('--params', help='parameter file of the run (for the set angles)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        values = params.load(args.params)
        run = load_run(args.bag)
    except (OSError, LookupError, ValueError) as error:
        print(f'run_summary: {error}', file=sys.stderr)
        return 1
    print('\n'.join(summary_lines(run, values['trajectory.start'], values['trajectory.final'])))
    return 0


if __name__ == '__main__':
    sys.exit(main())
