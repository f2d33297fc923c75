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
A bag that lacks a published message says so, by topic and count, where it is checked.

The defect it guards against: a bag short of step 0 on seven topics was summarised as
"recorded 100619 messages", with no warning anywhere. The nodes' own reports of what they
sent (published_counts, recorded in the bag) are compared with the bag's index: by the
recorder as it closes the bag, by run_summary (exit 3) and so by launch.sh.
"""

import contextlib
import io

from harness.bag_checks import write_bag
from planar2dof_sim import run_summary
from planar2dof_sim.bag.completeness import bag_line
from planar2dof_sim.bag.writer import read_bag
from planar2dof_sim.published_counts import (completeness_line, CountsError, is_short,
                                             parse_report, report_text, shortfalls)
import pytest


def test_a_report_reads_back_as_written():
    """Prove report_text and parse_report are inverse, and a malformed report is refused."""
    counts = {'/joint_states': 10001, '/arm1/joint1/reaction': 3}
    assert parse_report(report_text('/arm1/plant', counts)) == ('/arm1/plant', counts)
    for text in ('[1, 2]', 'node: /plant', 'node: /plant\ntopics: {/clock: -1}', ': :'):
        with pytest.raises(CountsError):
            parse_report(text)


def test_short_topics_are_those_below_the_sum_of_their_publishers():
    """Prove the comparison: two PIDs on one topic add up; more recorded is no loss."""
    reports = {'/plant': {'/clock': 5, '/link_poses': 5, '/not_recorded': 9},
               '/pid_joint1': {'/effort_commands': 5}, '/pid_joint2': {'/effort_commands': 5}}
    recorded = {'/clock': 6, '/link_poses': 4, '/effort_commands': 9}
    assert shortfalls(reports, recorded) == {'/link_poses': (4, 5), '/effort_commands': (9, 10)}
    line = completeness_line(reports, recorded)
    assert is_short(line)
    assert '/link_poses 4 of 5 (1 missing)' in line
    assert '/effort_commands 9 of 10 (1 missing)' in line
    whole = completeness_line(reports, {'/clock': 5, '/link_poses': 5, '/effort_commands': 10})
    assert whole.startswith('bag complete: all 20 messages') and not is_short(whole)
    assert completeness_line({}, recorded).startswith('bag unchecked')


def summary(bag):
    """Run run_summary on a bag in this process; return (exit status, stdout)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        status = run_summary.main([str(bag)])
    return status, out.getvalue()


def test_run_summary_names_the_topic_a_bag_lacks_and_exits_3(two_runs, tmp_path):
    """Prove a recorded run's bag is complete, and the same bag less step 0 of one topic is not."""
    bag = two_runs[0][0]
    status, out = summary(bag)
    assert status == 0 and 'bag complete: ' in out, out
    records = list(read_bag(bag))
    first = next(i for i, record in enumerate(records) if record[0] == '/link_poses')
    short = write_bag(tmp_path / 'short', records[:first] + records[first + 1:])
    line = bag_line(short)
    assert is_short(line) and '/link_poses' in line and '(1 missing)' in line, line
    status, out = summary(short)
    assert status == run_summary.EXIT_SHORT_BAG == 3
    assert line in out
