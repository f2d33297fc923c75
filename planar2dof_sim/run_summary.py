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

:usage: ``run_summary BAG_DIR [--params FILE]``

A URDF arm's summary is led by its name and joints, and its tracking errors are named by
the URDF's joints. Prints, after the summary, the messages the bag reader skipped, per
topic and reason (:mod:`planar2dof_sim.bag.reader`), and the bag's completeness: whether it
holds every message its nodes said they published (:mod:`planar2dof_sim.bag.completeness`).

Exit status: 0, 1 when the bag cannot be read, :data:`EXIT_SHORT_BAG` when it lacks messages
that were published.
"""

import argparse
import math
import sys

from mcap.exceptions import McapError
import numpy as np

from . import interface, params
from .bag.completeness import bag_line
from .bag.reader import joint_count, read_run, skipped_lines
from .metrics import table3_lines, tracking_errors
from .published_counts import is_short

#: Exit status of a bag that lacks messages its publishers sent (launch.sh passes it on).
EXIT_SHORT_BAG = 3


def run_arrays(bag):
    """
    Return the per-step arrays of a run from a :func:`planar2dof_sim.bag.reader.read_run` result.

    :param bag: the RunBag (one message per step, skipped messages left out)
    :return: dict with ``t`` [s], ``q`` [rad], ``q_des`` [rad] (rows matched by stamp, with
        ``t_matched`` [s] and ``q_matched`` [rad]), ``wall`` (first and last receive time of
        /joint_states [s])
    :raises LookupError: the bag has no usable /joint_states message
    """
    states = bag.streams.get(interface.JOINT_STATES.name)
    if states is None:
        raise LookupError(f'the bag {bag.path} has no usable '
                          f'{bag.topic(interface.JOINT_STATES.name)} messages')
    setpoints = bag.streams.get(interface.SETPOINT.name)
    common = np.intersect1d(states.stamps, setpoints.stamps if setpoints else [])
    in_states = np.searchsorted(states.stamps, common)
    return {'t': states.t, 'q': states.rows[:, 0],
            't_matched': common * 1e-9, 'q_matched': states.rows[in_states, 0],
            'q_des': setpoints.rows[np.searchsorted(setpoints.stamps, common), 0]
            if setpoints else np.empty((0, len(bag.joints))),
            'wall': bag.wall}


def summary_lines(run, start, final, joints=None):
    """
    Return Table 3 and the error lines of a loaded run.

    :param joints: the joints' names, one error line each (default joint1 … jointN)
    """
    lines = table3_lines('Table 3 (this run, from the bag): initial, set and achieved angles',
                         start, final, run['q'][-1])
    joints = list(joints or interface.joint_names(len(run['q'][-1])))
    if len(run['t_matched']):
        peak, rms = tracking_errors(run['q_des'], run['q_matched'])
        for j in range(len(peak)):
            lines.append(f'tracking error {joints[j]}: max {math.degrees(peak[j]):.4f}°, '
                         f'RMS {math.degrees(rms[j]):.4f}°')
    simulated = run['t'][-1] - run['t'][0]
    wall = run['wall'][1] - run['wall'][0]
    if wall > 0:
        lines.append(f'sim time {simulated:.3f} s in {wall:.2f} s wall: real-time factor '
                     f'{simulated / wall:.3f}')
    return lines


def main(argv=None):
    """Print the summary of a bag; exit 1 when it cannot be read, 3 when it is short."""
    parser = argparse.ArgumentParser(prog='run_summary', description=__doc__.split('\n')[1])
    parser.add_argument('bag', help='bag directory (rosbag2 layout)')
    parser.add_argument('--params', help='parameter file of the run, for the set angles '
                        "(default: the bag's own /run_parameters)")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        bag = read_run(args.bag)
        values = params.load(args.params) if args.params else bag.values
        if joint_count(values) != len(bag.joints):
            raise ValueError(f"the bag's joints are {', '.join(bag.joints)}, but the "
                             f'parameters are for {joint_count(values)} joints: pass the '
                             "run's parameter file with --params")
        run = run_arrays(bag)
        completeness = bag_line(args.bag)
    except (OSError, LookupError, KeyError, ValueError, McapError) as error:
        print(f'run_summary: {error}', file=sys.stderr)
        return 1
    if bag.arm is not None and params.urdf_arm(values):
        print(f'arm {bag.arm.name}: {len(bag.joints)} joints ({", ".join(bag.joints)})')
    print('\n'.join(summary_lines(run, values['trajectory.start'], values['trajectory.final'],
                                  bag.joints)))
    for line in skipped_lines(bag):
        print(f'skipped {line}')
    print(completeness)
    return EXIT_SHORT_BAG if is_short(completeness) else 0


if __name__ == '__main__':
    sys.exit(main())
