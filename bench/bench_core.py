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
First benchmark of the physics core: prints figures, never asserts on time.

:usage: ``python bench/bench_core.py [--duration S] [--methods RK45,LSODA,...]``

1. µs per evaluation of the flexible model's right-hand side (median of repeats);
2. wall time of the closed-loop maneuver in the offline loop, per integrator method;
3. the same closed loop on an independent rigid two-link Lagrangian model (the one the
   physics tests use), in the same run, and the ratio flexible / rigid.
"""

import argparse
from pathlib import Path
import statistics
import sys
import time

import numpy as np
from planar2dof_sim import closed_loop, params
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test'))
from test_model import lagrangian_two_link  # noqa: E402  (the tests' rigid reference)


def rhs_microseconds(values, calls=2000, repeats=5):
    """Return the median µs per right-hand-side call at a moving, deflected state."""
    chain, _, x = closed_loop.build_plant(values)
    x = x + 1e-3 * np.random.default_rng(1).standard_normal(x.size)
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            chain.derivative(x, (0.1, 0.01))
        samples.append((time.perf_counter() - start) / calls * 1e6)
    return statistics.median(samples)


def flexible_maneuver(values):
    """Return (wall time [s], final angles [rad]) of the offline closed loop."""
    start = time.perf_counter()
    record = closed_loop.run(values)
    return time.perf_counter() - start, record.q[-1]


def rigid_maneuver(values):
    """Return (wall time [s], final angles [rad]) of the same loop on the rigid model."""
    trajectory = closed_loop.build_trajectory(values)
    controllers = closed_loop.build_controllers(values)
    dt = values['control_period']
    state = np.array(list(values['initial_positions']) + [0.0, 0.0])
    start = time.perf_counter()
    for k in range(closed_loop.step_count(values)):
        q_des, qd_des, _ = trajectory.sample(k * dt)
        tau = np.array(closed_loop.control_efforts(controllers, q_des, qd_des, state[:2],
                                                   state[2:]))
        rhs = lagrangian_two_link(values, lambda _t, held=tau: held)
        state = solve_ivp(rhs, (k * dt, (k + 1) * dt), state, method='RK45',
                          rtol=values['integrator.rtol'], atol=values['integrator.atol']).y[:, -1]
    return time.perf_counter() - start, state[:2]


def main():
    """Print the benchmark table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--duration', type=float, default=10.0, help='simulated time [s]')
    parser.add_argument('--methods', default='RK45,RK23,DOP853,LSODA,Radau,BDF')
    args = parser.parse_args()
    values = params.load(overrides={'run_duration': args.duration})
    print(f'right-hand side: {rhs_microseconds(values):.1f} µs per evaluation')
    rigid_time, rigid_q = rigid_maneuver(values)
    print(f'{args.duration:g} s closed loop, control period {values["control_period"] * 1e3:g} '
          f'ms, rtol {values["integrator.rtol"]:g}')
    print(f'{"model / method":<22}{"wall [s]":>10}{"RTF":>8}{"÷ rigid":>9}'
          f'{"final θ1 [°]":>14}{"final θ2 [°]":>14}')
    print(f'{"rigid Lagrangian RK45":<22}{rigid_time:>10.2f}{args.duration / rigid_time:>8.3f}'
          f'{1.0:>9.2f}{np.degrees(rigid_q[0]):>14.4f}{np.degrees(rigid_q[1]):>14.4f}')
    for method in args.methods.split(','):
        wall, q = flexible_maneuver(dict(values, **{'integrator.method': method}))
        print(f'{"flexible " + method:<22}{wall:>10.2f}{args.duration / wall:>8.3f}'
              f'{wall / rigid_time:>9.2f}{np.degrees(q[0]):>14.4f}{np.degrees(q[1]):>14.4f}')


if __name__ == '__main__':
    main()
