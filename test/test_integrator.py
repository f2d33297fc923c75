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
Tests of the plant integrators: the compiled DOPRI5, RK4 and ROSW against scipy and by hand.

References are independent of the code under test: scipy's solve_ivp (RK45 with the same
tolerances, DOP853 at tight tolerance, Radau on a stiff model) on the model's right-hand
side, a classic RK4 written out here in numpy, and the order conditions of Rosenbrock
methods (Hairer & Wanner, Solving ODEs II, IV.7, Table 7.1) for ROSW's tableau.
"""

import math
import subprocess
import sys

import numpy as np
from planar2dof_sim import closed_loop, integration_methods, params
from planar2dof_sim.assembly import ModelParameters
from planar2dof_sim.integrator import (NonFiniteStateError, PlantIntegrator, rosenbrock,
                                       step_control)
from planar2dof_sim.model.chain import SerialChain
from planar2dof_sim.params import ParameterError
import pytest
from scipy.integrate import solve_ivp

DT = 1e-3
TIGHT = {'rtol': 1e-12, 'atol': 1e-14}
#: The accuracy the compiled methods must keep on the joint angles (issue 6).
ANGLE_BOUND = 1e-5  # rad


def build(overrides=None):
    """Return the chain of the defaults plus ``overrides``."""
    values = params.load(overrides=overrides or {})
    return SerialChain.from_parameters(ModelParameters.from_values(values))


def moving_state(chain):
    """Return a deflected, moving state (every spring and damper active)."""
    x = chain.initial_state([math.pi / 6, math.pi / 6])
    return x + 1e-4 * np.random.default_rng(7).standard_normal(x.size)


def reference_period(chain, x, torques):
    """Return the state after one control period by scipy's DOP853 at tight tolerance."""
    solution = solve_ivp(lambda _t, y: chain.derivative(y, torques), (0.0, DT), x,
                         method='DOP853', **TIGHT)
    assert solution.success, solution.message
    return chain.normalise(solution.y[:, -1].copy())


def test_method_lists_agree_with_the_schema():
    """Prove the schema's integrator.method choices are exactly the integrator's methods."""
    assert params.SCHEMA['integrator.method'].choices == integration_methods.METHODS
    assert set(integration_methods.METHODS) == (set(integration_methods.SCIPY_METHODS)
                                                | set(integration_methods.COMPILED_METHODS))


def test_dopri5_takes_the_steps_of_scipy_rk45():
    """
    Prove DOPRI5's rtol/atol mean what they mean for scipy's RK45.

    One period from a moving state, both starting with their own initial-step search: the
    compiled pair evaluates the right-hand side exactly as often as scipy (same initial step,
    same accepted and rejected steps), and the end states agree to rounding.
    """
    chain = build()
    x = moving_state(chain)
    torques = np.array([0.2, -0.05])
    for rtol, atol in ((1e-6, 1e-9), (1e-9, 1e-12), (1e-3, 1e-6)):
        solution = solve_ivp(lambda _t, y: chain.derivative(y, torques), (0.0, DT), x,
                             method='RK45', rtol=rtol, atol=atol)
        compiled = PlantIntegrator(chain, 'DOPRI5', rtol, atol)
        end = compiled.step(x, torques, 0.0, DT)
        assert compiled.evaluations == solution.nfev, (rtol, compiled.evaluations)
        expected = chain.normalise(solution.y[:, -1].copy())
        assert np.allclose(end, expected, rtol=1e-10, atol=1e-13), rtol


@pytest.mark.parametrize('method, options, bound', [
    ('DOPRI5', {'rtol': 1e-6, 'atol': 1e-9}, 1e-8),
    ('DOPRI5', {'rtol': 1e-10, 'atol': 1e-13}, 1e-12),
    ('RK4', {'max_step': 1e-4}, 1e-6),
    ('RK4', {'max_step': 2.5e-5}, 4e-9),
    ('ROSW', {'rtol': 1e-6, 'atol': 1e-9}, 1e-7),
    ('ROSW', {'rtol': 1e-10, 'atol': 1e-13}, 1e-11),
])
def test_compiled_period_matches_tight_scipy(method, options, bound):
    """
    Prove one compiled period lands where scipy's DOP853 at rtol 1e-12 does.

    The start state carries random momenta, so the stiff tilt-damper transient (about
    −1.6e4 1/s) is fully excited; the bound is on the largest state difference (SI units,
    the dissipated-energy account [J] is the most sensitive) and shrinks with the tolerance
    (DOPRI5, ROSW) and the sub-step (RK4).
    """
    chain = build()
    x = moving_state(chain)
    torques = np.array([0.2, -0.05])
    expected = reference_period(chain, x, torques)
    end = PlantIntegrator(chain, method, **options).step(x, torques, 0.0, DT)
    assert np.max(np.abs(end - expected)) < bound


def test_rk4_converges_at_fourth_order():
    """Prove halving RK4's sub-step divides the error of a period by about 2⁴ = 16."""
    chain = build()
    x = moving_state(chain)
    torques = np.array([0.2, -0.05])
    expected = reference_period(chain, x, torques)
    errors = [np.max(np.abs(PlantIntegrator(chain, 'RK4', max_step=h).step(
        x, torques, 0.0, DT) - expected)) for h in (5e-5, 2.5e-5)]
    assert 10.0 < errors[0] / errors[1] < 25.0, errors


def test_rk4_is_the_classic_scheme_with_max_step_substeps():
    """Prove RK4 takes control_period / max_step classic steps (numpy RK4 written here)."""
    chain = build()
    x = moving_state(chain)
    torques = np.array([0.1, 0.02])
    y = x.copy()
    h = DT / 8

    def f(state):
        return chain.derivative(state, torques)
    for _ in range(8):
        k1 = f(y)
        k2 = f(y + 0.5 * h * k1)
        k3 = f(y + 0.5 * h * k2)
        k4 = f(y + h * k3)
        y = y + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    compiled = PlantIntegrator(chain, 'RK4', max_step=DT / 8)
    end = compiled.step(x, torques, 0.0, DT)
    assert compiled.evaluations == 32
    assert np.allclose(end, chain.normalise(y), rtol=1e-12, atol=1e-15)


def maneuver(method, duration, **overrides):
    """Return the joint angles of the paper's closed loop over ``duration`` seconds."""
    values = params.load(overrides={'run_duration': duration, 'integrator.method': method,
                                    **overrides})
    return closed_loop.run(values).q


@pytest.fixture(scope='module')
def tight_maneuver():
    """Return the first 0.4 s of the closed loop integrated by scipy RK45 at rtol 1e-10."""
    return maneuver('RK45', 0.4, **{'integrator.rtol': 1e-10, 'integrator.atol': 1e-13})


@pytest.mark.parametrize('method', ['DOPRI5', 'RK4', 'ROSW'])
def test_compiled_closed_loop_keeps_the_angle_bound(method, tight_maneuver):
    """
    Prove the compiled methods at their defaults keep the joint angles within 1e-5 rad.

    The reference is the same closed loop (same control timing) with scipy RK45 at rtol
    1e-10; the start of the paper's maneuver holds the sag transient of the stiff tilt
    modes and the start of the motion.
    """
    q = maneuver(method, 0.4)
    assert q.shape == tight_maneuver.shape
    error = np.max(np.abs(q - tight_maneuver))
    assert error < ANGLE_BOUND, error


def test_rosw_keeps_the_whole_paper_maneuver_near_the_tight_run():
    """
    Prove ROSW, the studies' method, keeps the paper's 10 s maneuver within 1e-7 rad.

    Against the same closed loop by DOPRI5 at rtol 1e-11 (the benchmarks' tight run): a
    hundredth of the 1e-5 rad the compiled methods must keep (about 1e-9 rad measured),
    through the sag transient, the motion and the stop, with the Jacobian renewed by age
    and by turn.
    """
    tight = maneuver('DOPRI5', 10.0, **{'integrator.rtol': 1e-11, 'integrator.atol': 1e-14})
    error = np.max(np.abs(maneuver('ROSW', 10.0) - tight))
    assert error < ANGLE_BOUND / 100, error


@pytest.mark.parametrize('method', ['DOPRI5', 'RK4', 'ROSW'])
def test_compiled_methods_are_bit_reproducible(method):
    """Prove reruns with fresh integrators give bit-identical states, N = 3 links too."""
    for overrides in ({}, THREE_LINK_CHAIN):
        chain = build(overrides)
        x0 = chain.initial_state(np.full(chain.n_links, 0.4))
        runs = []
        for _ in range(2):
            x = x0.copy()
            plant = PlantIntegrator(chain, method)
            for k in range(100):
                x = plant.step(x, np.full(chain.n_links, 0.05 * math.sin(k)), k * DT, DT)
            runs.append(x)
        assert runs[0].tobytes() == runs[1].tobytes()


THREE_LINK_CHAIN = {
    'link.mass': [1.0, 0.3, 0.1], 'link.length': [0.1, 0.1, 0.1],
    'link.radius': [0.05, 0.03, 0.02], 'joint.k_xy': [1000.0] * 3,
    'joint.k_z': [5000.0, 2000.0, 1000.0], 'joint.c_xy': [20.0] * 3,
    'joint.c_z': [100.0, 40.0, 20.0], 'joint.k_tilt': [100.0, 20.0, 1.0],
    'joint.c_tilt': [20.0, 0.2, 0.01], 'joint.gap': [0.0] * 3,
    'initial_positions': [0.5, 0.5, -0.7], 'trajectory.start': [0.5, 0.5, -0.7],
    'trajectory.via': [0.7, 0.6, -0.4], 'trajectory.final': [1.0, 0.8, 0.0],
    'pid.kp': [3.0, 1.0, 0.5], 'pid.ki': [0.0] * 3, 'pid.kd': [0.1, 0.05, 0.02],
    'pid.derivative_filter_tau': [0.0] * 3, 'pid.effort_limit': [5.0, 2.0, 1.0],
    'pid.tracking_time_constant': [0.1] * 3,
}

_SUBPROCESS = """
import numpy as np
from planar2dof_sim import closed_loop, params
from planar2dof_sim.integration_methods import COMPILED_METHODS
for method in COMPILED_METHODS:
    values = params.load(overrides={'run_duration': 0.05, 'integrator.method': method})
    record = closed_loop.run(values)
    print(np.ascontiguousarray(record.q).tobytes().hex())
"""


def test_compiled_methods_are_bit_identical_across_processes():
    """Prove a fresh interpreter (its own compiled-code cache load) gives the same bits."""
    here = []
    for method in integration_methods.COMPILED_METHODS:
        q = maneuver(method, 0.05)
        here.append(np.ascontiguousarray(q).tobytes().hex())
    result = subprocess.run([sys.executable, '-c', _SUBPROCESS], capture_output=True,
                            text=True, check=True, timeout=600)
    assert result.stdout.split() == here


@pytest.mark.parametrize('method', ['DOPRI5', 'RK4', 'ROSW'])
def test_non_finite_state_raises(method):
    """Prove a NaN in the state stops a compiled step with NonFiniteStateError."""
    chain = build()
    x = chain.initial_state([0.1, 0.2])
    x[8] = math.nan
    with np.errstate(invalid='ignore'):
        with pytest.raises(NonFiniteStateError, match='state is not finite'):
            PlantIntegrator(chain, method).step(x, [0.0, 0.0], 0.0, DT)


@pytest.mark.parametrize('method', ['DOPRI5', 'RK4', 'ROSW', 'RK45'])
def test_absurd_parameters_raise_non_finite(method):
    """Prove gravity = 1e300 m/s² (the fault test's absurd model) raises, not returns NaN."""
    chain = build({'gravity': 1e300})
    plant = PlantIntegrator(chain, method)
    x = chain.initial_state([0.1, 0.2])
    with pytest.raises(NonFiniteStateError, match='integration failed at t = .*not finite'):
        for k in range(100):
            x = plant.step(x, [0.0, 0.0], k * DT, DT)
            assert np.all(np.isfinite(x))


@pytest.mark.parametrize('overrides, pattern', [
    ({'integrator.max_step': 0.0}, r'integrator\.max_step = 0\.0 is out of range'),
    ({'integrator.max_step': 0.5}, r'integrator\.max_step = 0\.5 is out of range'),
    ({'integrator.max_step': 'fast'}, r'integrator\.max_step'),
    ({'integrator.method': 'RK4', 'integrator.max_step': 3e-4},
     r'integrator\.max_step = 0\.0003 s must divide control_period = 0\.001 s'),
    ({'integrator.method': 'RK4', 'integrator.max_step': 2e-3},
     r'integrator\.max_step = 0\.002 s must divide'),
])
def test_max_step_validation_names_the_field(overrides, pattern):
    """Prove a bad integrator.max_step is refused with its name and the rule."""
    with pytest.raises(ParameterError, match=pattern):
        params.load(overrides=overrides)


def test_max_step_accepted_values():
    """Prove dividing sub-steps pass, and the adaptive methods do not need one that divides."""
    assert params.load(overrides={'integrator.method': 'RK4',
                                  'integrator.max_step': 2.5e-4})['integrator.max_step'] == 2.5e-4
    params.load(overrides={'integrator.method': 'DOPRI5', 'integrator.max_step': 3e-4})
    assert params.fixed_substeps(1e-3, 1e-4) == 10
    assert params.fixed_substeps(1e-3, 1e-3) == 1


def test_plant_integrator_refuses_unknown_method():
    """Prove the constructor names integrator.method and lists the methods."""
    with pytest.raises(ValueError, match=r"integrator\.method = 'Euler' .*DOPRI5"):
        PlantIntegrator(build(), 'Euler')


@pytest.mark.parametrize('weights, order', [('b', 3), ('b_embedded', 2)])
def test_rosw_tableau_meets_the_rosenbrock_order_conditions(weights, order):
    """
    Prove ROSW's coefficients satisfy the order conditions of a Rosenbrock method.

    Hairer & Wanner IV.7 Table 7.1, with β_ij = α_ij + γ_ij, α_i = Σ_j α_ij, β'_i = Σ_{j<i}
    β_ij and γ the diagonal: order 1 Σ b_i = 1; order 2 Σ b_i β'_i = 1/2 − γ; order 3
    Σ b_i α_i² = 1/3 and Σ b_i β_ik β'_k = 1/6 − γ + γ². The solution is third order, its
    embedded companion second. The tableau is read back from the transformed one the code
    uses (u = Γ k), so a slip in either form fails here.
    """
    gamma_inverse = np.eye(4) / rosenbrock.ROSW_GAMMA - rosenbrock.ROSW_C
    gamma_matrix = np.linalg.inv(gamma_inverse)
    alpha = rosenbrock.ROSW_A @ gamma_matrix
    b = (rosenbrock.ROSW_M if weights == 'b' else rosenbrock.ROSW_M_EMBEDDED) @ gamma_matrix
    gamma = gamma_matrix[0, 0]
    assert np.allclose(np.diag(gamma_matrix), gamma)
    beta = np.tril(alpha + gamma_matrix, -1)
    beta_sums = beta.sum(axis=1)
    alpha_sums = alpha.sum(axis=1)
    conditions = [(b.sum(), 1.0), (b @ beta_sums, 0.5 - gamma)]
    if order == 3:
        conditions += [(b @ alpha_sums ** 2, 1.0 / 3.0),
                       (b @ beta @ beta_sums, 1.0 / 6.0 - gamma + gamma ** 2)]
    for value, expected in conditions:
        assert value == pytest.approx(expected, abs=1e-14)
    if order == 2:
        # Second order only: the embedded weights miss a third-order condition.
        assert abs(b @ alpha_sums ** 2 - 1.0 / 3.0) > 1e-3


def test_rosw_local_error_is_fourth_order_in_the_step():
    """
    Prove one ROSW step of h has a local error ∝ h⁴ (third-order method) on the chain.

    Loose tolerances make each period of length h a single accepted step; against scipy's
    DOP853 at rtol 1e-12, halving h divides the error by about 2⁴ = 16. The steps are
    short against the stiff tilt mode (h·|λ| ≤ 0.3), where the classical order holds.
    """
    chain = build()
    x = moving_state(chain)
    torques = np.array([0.2, -0.05])
    errors = []
    for h in (2e-5, 1e-5):
        solution = solve_ivp(lambda _t, y: chain.derivative(y, torques), (0.0, h), x,
                             method='DOP853', **TIGHT)
        expected = chain.normalise(solution.y[:, -1].copy())
        plant = PlantIntegrator(chain, 'ROSW', rtol=1.0, atol=1.0)
        plant.workspace(h).memory[step_control.MEMORY_STEP] = h
        errors.append(np.max(np.abs(plant.step(x, torques, 0.0, h) - expected)))
        assert plant.evaluations == 4 + chain.state_size, 'one step and one Jacobian'
    assert 12.0 < errors[0] / errors[1] < 20.0, errors


def test_rosw_takes_a_stiff_damper_in_one_step_per_period():
    """
    Prove ROSW is what it is for: a joint-1 tilt damper 100× Table 2's (|λ| ≈ 1.6e6 1/s).

    Under slowly changing torques (what a controller sends), DOPRI5 is held at its
    stability limit (steps of about 0.3 µs, thousands of right-hand sides per 1 ms period);
    ROSW, once the start transient has decayed, takes one or two steps per period (four
    right-hand sides each, its accuracy sets the count, not the damper; a Jacobian every
    10 periods), and its joint angles stay within 1e-5 rad of scipy's
    Radau at rtol 1e-12 (about 1e-6 rad on joint 2, whose tilt spring is barely damped
    here: the default rtol 1e-6 per step, summed over 200 steps).
    """
    chain = build({'joint.c_tilt': [2000.0, 0.01]})
    x0 = chain.initial_state([math.pi / 6, math.pi / 6])
    periods = 200
    torques = [np.array([0.2 * math.sin(0.01 * k), 0.02]) for k in range(periods)]
    y = x0.copy()
    for k, tau in enumerate(torques):
        solution = solve_ivp(lambda _t, state: chain.derivative(state, tau),
                             (k * DT, (k + 1) * DT), y, method='Radau', **TIGHT)
        y = chain.normalise(solution.y[:, -1].copy())
    counts = {}
    for method in ('ROSW', 'DOPRI5'):
        plant = PlantIntegrator(chain, method)
        x = x0.copy()
        for k, tau in enumerate(torques):
            if k == periods // 2:
                settled = plant.evaluations
            x = plant.step(x, tau, k * DT, DT)
        counts[method] = (plant.evaluations - settled) / (periods - periods // 2)
        if method == 'ROSW':
            angle_error = np.abs(chain.joint_angles(x)[0] - chain.joint_angles(y)[0])
            assert np.max(angle_error) < ANGLE_BOUND, angle_error
    assert counts['ROSW'] < 12 and counts['DOPRI5'] > 1000, counts


def count_renewals(chain, plant, x, torques, first, periods):
    """Step ``periods`` periods from period ``first``; return (Jacobians made, end state)."""
    renewals = 0
    for k in range(first, first + periods):
        before = plant.evaluations
        x = plant.step(x, torques, k * DT, DT)
        renewals += plant.evaluations - before >= chain.state_size
    return renewals, x


def test_rosw_renews_a_stale_jacobian():
    """
    Prove ROSW renews its Jacobian once it is older than its lifetime or has turned too far.

    Counted in right-hand sides (a Jacobian costs one per state entry): at rest, once per
    lifetime; with link 2 spun up to about 30 rad/s by a steady 0.05 N·m, about once per
    ROSW_JACOBIAN_TURN of its turn, many times per lifetime.
    """
    chain = build()
    plant = PlantIntegrator(chain, 'ROSW')
    lifetime = round(rosenbrock.ROSW_JACOBIAN_LIFETIME / DT)
    at_rest, _ = count_renewals(chain, plant, chain.initial_state([0.3, 0.2]),
                                np.zeros(2), 0, 3 * lifetime)
    assert at_rest == 3
    torques = np.full(2, 0.05)
    _, x = count_renewals(chain, plant, chain.initial_state([0.3, 0.2]), torques, 0, 1500)
    rate = abs(sum(chain.joint_angles(x)[1]))  # link 2 about the world z axis [rad/s]
    spinning, _ = count_renewals(chain, plant, x, torques, 1500, lifetime)
    turns = rate * lifetime * DT / rosenbrock.ROSW_JACOBIAN_TURN
    assert rate > 20.0 and 0.5 * turns <= spinning <= 2.0 * turns + 1, (rate, spinning, turns)
