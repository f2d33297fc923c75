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
What a run achieved: tracking errors, effort saturation and the paper's Table 3 (no ROS).

The offline ``simulate`` and ``run_summary`` of a recorded bag print these, and the report
tabulates them, so a run reads the same wherever it is summarised.
"""

import math

import numpy as np

#: Table 3 of the paper: the achieved final angles of its simulation [deg].
PAPER_ACHIEVED_DEG = (150.0 + 7.0 / 60.0, -(32.0 + 42.0 / 60.0))


def saturation(tau, limits):
    """
    Return (share of instants with any joint at its limit, peak |tau| per joint [N·m]).

    An instant counts as saturated when |tau| >= limit for at least one joint: the PID
    clips to exactly ±limit, so equality is the saturated case.

    :param tau: efforts, one row per instant [N·m]
    :param limits: effort limit per joint [N·m]
    """
    magnitude = np.abs(np.asarray(tau, dtype=float))
    at_limit = np.any(magnitude >= np.asarray(limits, dtype=float), axis=1)
    return float(np.mean(at_limit)), np.max(magnitude, axis=0)


def degrees_minutes(angle):
    """
    Format an angle as degrees and arc minutes, e.g. ``150°7′``.

    :param angle: angle [rad]
    """
    total = round(abs(math.degrees(angle)) * 60.0)
    sign = '-' if angle < 0 and total else ''
    return f'{sign}{total // 60}°{total % 60}′'


def tracking_errors(q_des, q):
    """
    Return (max |e|, RMS e) per joint [rad] of e = q_des − q.

    :param q_des: setpoint angles, one row per instant [rad]
    :param q: measured angles at the same instants [rad]
    """
    error = np.asarray(q_des) - np.asarray(q)
    return np.max(np.abs(error), axis=0), np.sqrt(np.mean(error ** 2, axis=0))


def table3_lines(title, start, final, achieved):
    """
    Return Table 3 as text: initial, set and achieved angle per joint, the paper's beside.

    :param title: first line
    :param start: initial angles [rad]; :param final: set angles [rad]
    :param achieved: final measured angles [rad]
    """
    paper = PAPER_ACHIEVED_DEG if len(achieved) == 2 else ()
    lines = [title, f'{"joint":<7}{"initial":>10}{"set":>10}{"achieved":>11}{"paper":>10}']
    for j, angle in enumerate(achieved):
        reference = degrees_minutes(math.radians(paper[j])) if j < len(paper) else '-'
        lines.append(f'θ{j + 1:<6}{degrees_minutes(start[j]):>10}'
                     f'{degrees_minutes(final[j]):>10}{degrees_minutes(angle):>11}'
                     f'{reference:>10}')
    return lines
