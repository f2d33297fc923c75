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
One sample of a study: one offline closed loop (:func:`planar2dof_sim.closed_loop.run`) → one row.

The row holds the sample's index, its swept values, its options and the metrics of
:mod:`.columns`: per joint the max, RMS and final tracking error e = q_des − q [rad] and the
peak |τ| [N·m]; the worst max error over the joints, the share of steps with a joint at
``pid.effort_limit`` (:func:`planar2dof_sim.metrics.saturation`), the relative energy-balance
residual, the stable flag and the wall time [s].

Stable: the run finished with a finite state, its max tracking error stays within
:data:`STABLE_ERROR` and no joint is at its effort limit over the last :data:`SETTLE_SHARE`
of its steps. A loop that diverges or rings either ends up pinned at the limit (the old
gains beyond 5 ms of delay) or leaves the plan by more than that (joint 2 at kp 0.2, kd
0.005 and 5 ms: 97° after 8 s, never at its limit); the default gains stay within 0.013 rad
up to 20 ms of delay. A run that stops on a non-finite state is a row too: NaN metrics, not
stable, its error in ``failure``.
"""

import math
import time

import numpy as np

from . import columns
from .. import closed_loop, metrics
from ..integrator import NonFiniteStateError

#: Share of a run's last steps in which a stable run has no joint at the effort limit.
SETTLE_SHARE = 0.1
#: Max tracking error of a stable run [rad] (5.7°).
STABLE_ERROR = 0.1


def metric_values(record, values):
    """
    Return the metric columns of a finished run.

    :param record: the :class:`~planar2dof_sim.closed_loop.RunRecord`
    :param values: the run's flat parameters (effort limits)
    """
    peak, rms = record.tracking_error()
    final = record.q_des[-1] - record.q[-1]
    limits = values['pid.effort_limit']
    share, peak_tau = metrics.saturation(record.tau, limits)
    tail = max(1, int(round(SETTLE_SHARE * len(record.t))))
    tail_share, _ = metrics.saturation(record.tau[-tail:], limits)
    row = {}
    for j in range(len(peak)):
        row.update({f'max_error_j{j + 1}_rad': float(peak[j]),
                    f'rms_error_j{j + 1}_rad': float(rms[j]),
                    f'final_error_j{j + 1}_rad': float(final[j]),
                    f'peak_torque_j{j + 1}_Nm': float(peak_tau[j])})
    finite = bool(np.all(np.isfinite(record.q)))
    row.update(max_error_rad=float(np.max(peak)), saturated_share=share,
               energy_residual=float(record.energy_residual()),
               stable=finite and tail_share == 0.0 and float(np.max(peak)) <= STABLE_ERROR,
               failure='')
    return row


def failed_values(n_joints, error):
    """Return the metric columns of a run stopped by ``error``: NaN, not stable."""
    row = {name: math.nan for name in columns.numeric_metric_names(n_joints)}
    row.update(stable=False, failure=str(error).splitlines()[0])
    return row


def run_sample(sample):
    """
    Run one :class:`~planar2dof_sim.study.sampling.Sample`; return its row (a dict).

    Runs on a Dask worker; deterministic (the wall time aside).
    """
    start = time.perf_counter()
    try:
        record = closed_loop.run(sample.values, command_delay=sample.command_delay)
        row = metric_values(record, sample.values)
    except NonFiniteStateError as error:
        row = failed_values(len(sample.values['link.mass']), error)
    row['wall_time_s'] = time.perf_counter() - start
    head = {columns.SAMPLE: sample.index, **dict(sample.point),
            'command_delay': sample.command_delay,
            'integrator': sample.values['integrator.method']}
    return {**head, **row}
