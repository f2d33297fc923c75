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
Print README's delay-margin table: the paper's maneuver under a command delay, old and new gains.

:usage: ``source scripts/env.sh && python -m bench.delay_margin`` (about 10 s)

Offline (``closed_loop.run(..., command_delay=N)``, DOPRI5 at the default tolerances, 10 s):
per delay, the max tracking error of each joint [°] and the share of control steps where a
joint's effort is at its pid.effort_limit, for the old default gains beside the current
ones. The last column is the delay floor max |q_des(t) − q_des(t + τ)|: a loop that tracks
what it sees, q(t − τ), runs τ ahead of the plan, so no gains get below it.
"""

import sys

import numpy as np
from planar2dof_sim import assembly, closed_loop, metrics, params

#: The defaults before issue 11 (kp, ki, kd per joint; no derivative filter).
OLD_GAINS = {'pid.kp': [3.0, 0.6], 'pid.ki': [6.0, 1.2], 'pid.kd': [0.25, 0.05],
             'pid.derivative_filter_tau': [0.0, 0.0]}
DELAYS_MS = (0, 2, 5, 10, 15, 20)


def measure(values, periods):
    """
    Return (max error per joint [°], saturated share) of one delayed run.

    :param values: validated flat parameters; :param periods: delay [control periods]
    """
    record = closed_loop.run(values, command_delay=periods)
    peak, _ = record.tracking_error()
    share, _ = metrics.saturation(record.tau, values['pid.effort_limit'])
    return np.degrees(peak), share


def delay_floor(values, periods):
    """Return max over t of |q_des(t) − q_des(t + N·dt)| per joint [°]."""
    trajectory = assembly.build_trajectory(values)
    dt = values['control_period']
    q_des = np.array([trajectory.sample(k * dt)[0]
                      for k in range(assembly.step_count(values) + 1)])
    return np.degrees(np.max(np.abs(q_des[periods:] - q_des[:len(q_des) - periods]), axis=0))


def main():
    """Run old and new gains at every delay and print the Markdown table."""
    new = params.load()
    old = params.load(overrides=OLD_GAINS)
    dt_ms = new['control_period'] * 1e3
    print(f'new gains: kp {new["pid.kp"]}, ki {new["pid.ki"]}, kd {new["pid.kd"]}, '
          f'derivative_filter_tau {new["pid.derivative_filter_tau"]}')
    print('\n| delay [ms] | old: max error θ1 / θ2 [°] | old: at limit | '
          'new: max error θ1 / θ2 [°] | new: at limit | floor θ1 / θ2 [°] |')
    print('|---|---|---|---|---|---|')
    for delay in DELAYS_MS:
        periods = int(round(delay / dt_ms))
        cells = []
        for values in (old, new):
            peak, share = measure(values, periods)
            cells += [f'{peak[0]:.4f} / {peak[1]:.4f}', f'{share:.1%}']
        floor = delay_floor(new, periods)
        print(f'| {delay} | ' + ' | '.join(cells) + f' | {floor[0]:.4f} / {floor[1]:.4f} |',
              flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
