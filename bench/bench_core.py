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
Benchmark of the physics core: prints figures, never asserts on time.

:usage: ``python -m bench.bench_core [--duration S] [--methods DOPRI5,RK4,RK4@5e-5,...]``
    (``METHOD@STEP`` sets integrator.max_step; ``--reference scipy`` for a DOP853 reference)

1. µs per evaluation of the compiled right-hand side: called from Python through
   ``SerialChain.derivative`` and inside a compiled loop (what the integrators pay);
2. µs of CPU per control period of the plant step alone (``PlantIntegrator.step`` under
   the maneuver's efforts), what a ROS plant node pays per 1 ms step;
3. wall time of the closed-loop maneuver in the offline loop per integrator method, with
   the largest joint-angle error against a tight-tolerance run with the same control
   timing, and the fastest method under 1e-5 rad;
4. the same closed loop on an independent rigid two-link Lagrangian model (the one the
   physics tests use), and the ratio flexible / rigid.
"""

import argparse
import statistics
import time

from harness.references import lagrangian_two_link
from numba import njit
import numpy as np
from planar2dof_sim import assembly, closed_loop, params
from planar2dof_sim.model.chain import chain_derivative
from scipy.integrate import solve_ivp

ANGLE_BOUND = 1e-5  # rad: the accuracy a method must keep to count as a candidate
DEFAULT_METHODS = 'DOPRI5,ROSW,RK4,RK4@1.25e-4,RK4@5e-5,RK45,DOP853,LSODA'


@njit
def _evaluate(x, tau, links, joints, xdot, calls):
    """Call the compiled right-hand side ``calls`` times (the state creeps, so none is elided)."""
    total = 0.0
    for _ in range(calls):
        x[0] += 1e-15
        chain_derivative(x, tau, links, joints, xdot)
        total += xdot[7]
    return total


def median_microseconds(function, calls, repeats=5):
    """Return the median over ``repeats`` of the µs per call of ``function()``."""
    function()
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            function()
        samples.append((time.perf_counter() - start) / calls * 1e6)
    return statistics.median(samples)


def rhs_microseconds(values, calls=20000, repeats=5):
    """Return (Python call, compiled loop) µs per right-hand side at a moving state."""
    chain, _, x = assembly.build_plant(values)
    x = x + 1e-3 * np.random.default_rng(1).standard_normal(x.size)
    tau = np.array([0.1, 0.01] + [0.0] * (chain.n_links - 2))[:chain.n_links]
    python_call = median_microseconds(lambda: chain.derivative(x, tau), calls, repeats)
    xdot = np.empty_like(x)
    links, joints = chain.link_parameters, chain.joint_parameters
    _evaluate(x, tau, links, joints, xdot, 10)
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        _evaluate(x, tau, links, joints, xdot, 10 * calls)
        samples.append((time.perf_counter() - start) / (10 * calls) * 1e6)
    return python_call, statistics.median(samples)


def method_values(values, spec):
    """Return the parameters for ``METHOD`` or ``METHOD@MAX_STEP``."""
    method, _, step = spec.partition('@')
    overrides = {'integrator.method': method}
    if step:
        overrides['integrator.max_step'] = float(step)
    return params.validate(dict(values, **overrides))


def step_microseconds(values):
    """
    Return (CPU µs per plant step, RHS evaluations per step) along the closed-loop maneuver.

    The efforts of the offline closed loop replayed through ``PlantIntegrator.step`` from
    Python, period by period: what a plant node pays per step on this run.
    """
    efforts = closed_loop.run(values).tau
    chain, plant, x = assembly.build_plant(values)
    dt = values['control_period']
    periods = len(efforts) - 1
    start = time.process_time()
    for k in range(periods):
        x = plant.step(x, efforts[k], k * dt, dt)
    return (time.process_time() - start) / periods * 1e6, plant.evaluations / periods


def flexible_maneuver(values):
    """Return (wall time [s], joint angles [rad] of every control instant)."""
    closed_loop.run(dict(values, run_duration=values['control_period']))  # load compiled code
    start = time.perf_counter()
    record = closed_loop.run(values)
    return time.perf_counter() - start, record.q


def rigid_maneuver(values):
    """Return (wall time [s], final angles [rad]) of the same loop on the rigid model."""
    trajectory = assembly.build_trajectory(values)
    controllers = assembly.build_controllers(values)
    dt = values['control_period']
    state = np.array(list(values['initial_positions']) + [0.0, 0.0])
    start = time.perf_counter()
    for k in range(assembly.step_count(values)):
        q_des, qd_des, _ = trajectory.sample(k * dt)
        tau = np.array(closed_loop.control_efforts(controllers, q_des, qd_des, state[:2],
                                                   state[2:]))
        rhs = lagrangian_two_link(values, lambda _t, held=tau: held)
        state = solve_ivp(rhs, (k * dt, (k + 1) * dt), state, method='RK45',
                          rtol=values['integrator.rtol'], atol=values['integrator.atol']).y[:, -1]
    return time.perf_counter() - start, state[:2]


def reference_values(values, kind):
    """Return the parameters of the tight-tolerance reference run."""
    if kind == 'scipy':
        overrides = {'integrator.method': 'DOP853', 'integrator.rtol': 1e-11,
                     'integrator.atol': 1e-14}
    else:
        overrides = {'integrator.method': 'DOPRI5', 'integrator.rtol': 1e-11,
                     'integrator.atol': 1e-14}
    return params.validate(dict(values, **overrides))


def main():
    """Print the benchmark figures."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--duration', type=float, default=10.0, help='simulated time [s]')
    parser.add_argument('--methods', default=DEFAULT_METHODS,
                        help='comma-separated METHOD or METHOD@MAX_STEP')
    parser.add_argument('--reference', choices=('compiled', 'scipy'), default='compiled',
                        help='tight run: compiled DOPRI5 or scipy DOP853, rtol 1e-11')
    parser.add_argument('--no-rigid', action='store_true', help='skip the rigid model')
    args = parser.parse_args()
    values = params.load(overrides={'run_duration': args.duration})
    python_call, compiled = rhs_microseconds(values)
    print(f'right-hand side: {compiled:.3f} µs per evaluation in compiled code, '
          f'{python_call:.2f} µs per SerialChain.derivative call from Python')
    ref = reference_values(values, args.reference)
    ref_time, ref_q = flexible_maneuver(ref)
    print(f'{args.duration:g} s closed loop, control period {values["control_period"] * 1e3:g} '
          f'ms, default rtol {values["integrator.rtol"]:g}, atol {values["integrator.atol"]:g}'
          f'; reference {ref["integrator.method"]} rtol {ref["integrator.rtol"]:g} '
          f'({ref_time:.2f} s wall)')
    rigid_time = None
    if not args.no_rigid:
        rigid_time, rigid_q = rigid_maneuver(values)
    print(f'{"model / method":<24}{"wall [s]":>10}{"RTF":>9}{"step [µs]":>11}'
          f'{"RHS/step":>10}{"max |Δθ| [rad]":>16}{"final θ1 [°]":>14}{"final θ2 [°]":>14}')
    if rigid_time is not None:
        print(f'{"rigid Lagrangian RK45":<24}{rigid_time:>10.3f}{args.duration / rigid_time:>9.2f}'
              f'{"":>11}{"":>10}{"":>16}{np.degrees(rigid_q[0]):>14.4f}'
              f'{np.degrees(rigid_q[1]):>14.4f}')
    fastest = None
    for spec in args.methods.split(','):
        run_values = method_values(values, spec)
        wall, q = flexible_maneuver(run_values)
        step_us, evaluations = step_microseconds(run_values)
        error = float(np.max(np.abs(q - ref_q)))
        print(f'{"flexible " + spec:<24}{wall:>10.3f}{args.duration / wall:>9.2f}'
              f'{step_us:>11.1f}{evaluations:>10.1f}{error:>16.2e}'
              f'{np.degrees(q[-1, 0]):>14.4f}{np.degrees(q[-1, 1]):>14.4f}')
        if error < ANGLE_BOUND and (fastest is None or wall < fastest[1]):
            fastest = (spec, wall)
    if fastest is not None:
        print(f'fastest method under {ANGLE_BOUND:g} rad: {fastest[0]} ({fastest[1]:.3f} s)')
    else:
        print(f'no method stays under {ANGLE_BOUND:g} rad')
    if rigid_time is not None and fastest is not None:
        print(f'flexible {fastest[0]} / rigid Lagrangian RK45: {fastest[1] / rigid_time:.2f}')


if __name__ == '__main__':
    main()
