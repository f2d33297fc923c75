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
Soak: run the recorded node set (``./launch.sh``) many times and count what any run lost.

:usage: ``python -m bench.soak [--runs 50] [--duration 2.0] [--busy-share 0.5]``

Runs alternate lockstep and paced realtime; a share of them (every other one by default)
runs beside a CPU-bound process, as on a 2-core laptop that is never idle. For each run it
prints the launcher's exit status, the messages each topic lacks (the bag's own count
against what its nodes said they published, read from the bag here, not from the launcher's
words) and whether report.md was written. It ends with the totals and exits 1 when any run
lost a message, exited non-zero or wrote no report: a rate to watch, not a timed test.
Bags of clean runs are deleted; those of failed runs are kept and named.
"""

import argparse
import itertools
import os
from pathlib import Path
import shutil
import subprocess
import sys
import time

from harness.node_set import published_and_recorded

ROOT = Path(__file__).resolve().parents[1]
#: Modes the runs take in turn (launch.sh options).
MODES = ('--lockstep', '--realtime')


def busy_core():
    """Start and return a process that keeps one core busy until it is killed."""
    return subprocess.Popen([sys.executable, '-c', 'while True: pass'])


def busy_runs(runs, share):
    """Return the indices of the runs beside a busy core: ``share`` of them, spread evenly."""
    return {i for i in range(runs) if int((i + 1) * share) > int(i * share)}


def soak_run(index, mode, busy, duration, prefix):
    """
    Run ``launch.sh`` once; return its row: exit status, losses per topic, report, wall time.

    :param mode: a launch.sh mode option
    :param busy: run beside a CPU-bound process
    :param duration: simulated time of the run [s]
    :param prefix: bag name prefix, unique to this soak
    """
    name = f'{prefix}_{index:03d}'
    hog = busy_core() if busy else None
    start = time.monotonic()
    try:
        result = subprocess.run([str(ROOT / 'launch.sh'), mode, '--duration', str(duration),
                                 '--bag', name], cwd=ROOT, capture_output=True, text=True,
                                stdin=subprocess.DEVNULL, timeout=600)
    finally:
        if hog is not None:
            hog.kill()
            hog.wait()
    bag = ROOT / 'bags' / name
    try:
        pairs = published_and_recorded(bag)
        lost = {topic: published - recorded for topic, (published, recorded)
                in pairs.items() if recorded < published}
        if not pairs:
            lost = {'(no node reported what it published)': '?'}
        reported = True
    except (OSError, ValueError) as error:  # no bag, or one not closed
        lost, reported = {'(bag unreadable)': str(error)}, False
    return {'name': name, 'mode': mode.lstrip('-'), 'busy': busy, 'status': result.returncode,
            'lost': lost, 'report': reported and (bag / 'report.md').exists(),
            'wall': time.monotonic() - start, 'bag': bag,
            'tail': (result.stdout + result.stderr).strip().splitlines()[-3:]}


def main(argv=None):
    """Run the soak; print a row per run and the totals; exit 1 on any loss or failure."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--runs', type=int, default=50, help='runs (default 50)')
    parser.add_argument('--duration', type=float, default=2.0,
                        help='simulated time of each run [s] (default 2.0)')
    parser.add_argument('--busy-share', type=float, default=0.5,
                        help='share of the runs beside a CPU-bound process, 0 … 1 (default 0.5)')
    args = parser.parse_args(argv)
    if args.runs < 1 or not 0.0 <= args.busy_share <= 1.0 or not args.duration > 0.0:
        parser.error('--runs must be >= 1, --busy-share in 0 … 1, --duration > 0 [s]')
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    os.environ.setdefault('ROS_DOMAIN_ID', '70')
    prefix = time.strftime('soak_%Y%m%d_%H%M%S')
    busy = busy_runs(args.runs, args.busy_share)
    rows = []
    print('| run | mode | beside a busy core | launch.sh exit | messages lost | report '
          '| wall [s] |')
    print('|---|---|---|---|---|---|---|')
    for index, mode in zip(range(args.runs), itertools.cycle(MODES)):
        row = soak_run(index, mode, index in busy, args.duration, prefix)
        rows.append(row)
        lost = ', '.join(f'{topic} {count}' for topic, count in row['lost'].items()) or '0'
        print(f'| {index} | {row["mode"]} | {"yes" if row["busy"] else "no"} | '
              f'{row["status"]} | {lost} | {"yes" if row["report"] else "NO"} | '
              f'{row["wall"]:.1f} |', flush=True)
        failed = row['lost'] or row['status'] != 0 or not row['report']
        if failed:
            print(f'  kept {row["bag"]}; launch.sh ended: ' + ' / '.join(row['tail']),
                  flush=True)
        elif row['bag'].exists():
            shutil.rmtree(row['bag'])
    lossy = [row for row in rows if row['lost']]
    exits = [row for row in rows if row['status'] != 0]
    reports = [row for row in rows if not row['report']]
    print(f'soak: {len(rows)} runs ({len(busy)} beside a busy core), {args.duration:g} s '
          f'each: {len(lossy)} lost messages, {len(exits)} exited non-zero, '
          f'{len(reports)} without a report')
    return 1 if lossy or exits or reports else 0


if __name__ == '__main__':
    sys.exit(main())
