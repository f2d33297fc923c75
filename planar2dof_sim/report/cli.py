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
``report``: the paper's Figs. 4–12, diagnostic plots, an arm animation and report.md of a run.

Reads a bag of the node set (rosbag2 layout, MCAP storage) once, through
:mod:`planar2dof_sim.bag.reader`, and writes the PNGs (800 × 500 px), ``arm.gif`` and
``report.md`` into one folder. A topic the bag lacks skips the figures that need it, with one
line on stderr; so does a drawing of the arm a URDF arm's bag cannot give (``report:
skipped NAME: REASON``: no /robot_description and its robot_description_file not readable
here) and a curve over time of a topic with a single step. Messages the reader skipped
(another shape than the node set's, repeated stamps) are listed in report.md and on stderr,
and the rest makes the figures and tables. What the bag lacks of the run (steps before its
first, gaps, a cut end, no /run_complete) is named per topic in report.md and on stderr
(``report: missing: TOPIC: …``), and the figures are drawn from the steps it holds: a bag of
any part of a run gives a whole report of that part. Any serial arm is reported: the
paper's two-link arm, or a URDF's with its joints' names.

:usage: ``report [BAG_DIR] [--out DIR]`` (BAG_DIR: ``bags/latest``; DIR: BAG_DIR itself)
"""

import argparse
import os
import sys
import time

from mcap.exceptions import McapError

from .data import is_bag, load_data
from .figures import write_outputs
from .markdown import coverage_lines, report_markdown, skipped_lines
from ..bag.reader import skipped_lines as skipped_message_lines


def main(argv=None):
    """Write the figures and report.md of a bag; return 0, or 1 when it is not a bag."""
    parser = argparse.ArgumentParser(prog='report', description=__doc__.split('\n')[1].strip())
    parser.add_argument('bag', nargs='?', default=os.path.join('bags', 'latest'),
                        help='bag directory (rosbag2 layout; default: bags/latest)')
    parser.add_argument('--out', help='folder for the figures and report.md (default: BAG_DIR)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    started = time.monotonic()
    if not is_bag(args.bag):
        print(f'report: {args.bag} is not a bag directory (no metadata.yaml)', file=sys.stderr)
        return 1
    try:
        data = load_data(args.bag)
    except (OSError, KeyError, ValueError, McapError) as error:
        print(f'report: cannot read the bag {args.bag}: {error}', file=sys.stderr)
        return 1
    folder = args.out or args.bag
    os.makedirs(folder, exist_ok=True)
    if data.bag.parameter_note:
        print(f'report: {data.bag.parameter_note}', file=sys.stderr)
    for line in coverage_lines(data):
        print(f'report: missing: {line}', file=sys.stderr)
    written, skipped, unfit = write_outputs(data, folder)
    for line in skipped_lines(skipped, data, unfit):
        print(f'report: {line}', file=sys.stderr)
    for line in skipped_message_lines(data.bag):
        print(f'report: skipped {line}', file=sys.stderr)
    path = os.path.join(folder, 'report.md')
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(report_markdown(data, written, skipped, time.monotonic() - started,
                                     unfit))
    print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())
