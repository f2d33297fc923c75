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
The example of a user's controller (examples/computed_torque_controller.py) in place of the PIDs.

The control law is checked against the rigid arm's dynamics derived here from the kinetic
energy of the two solid cylinders (inertias by quadrature over the cylinder, velocities by
differentiating the centres' positions, Lagrange's equations by differentiating the energy),
and against the closed-form Lagrangian two-link model of harness.references. The node then
runs in place of the PIDs with real processes (recorder, trajectory, plant), in lockstep and
in paced realtime, and the bag's joint angles are compared with the same law in the offline
loop (closed_loop.run with a controller).

Domains 50–51 belong to this file.
"""

import math
from pathlib import Path
import subprocess
import sys

# examples/ is on pytest's pythonpath (setup.cfg), as the example's own folder is on its path.
from computed_torque import ComputedTorqueLaw, RigidTwoLinkArm
from computed_torque_controller import GAINS
from harness.node_set import joint_states, run_node_set
from harness.references import lagrangian_two_link
import numpy as np
from planar2dof_sim import assembly, closed_loop, params
import pytest
from scipy.integrate import tplquad

EXAMPLES = Path(__file__).resolve().parents[1] / 'examples'

PAPER_RUN = 10.0  # [s] of sim time: the whole maneuver


def example_law(values, effort_limit=None):
    """Return the example's law with its default gains for the run's links [SI units]."""
    arm = RigidTwoLinkArm(tuple(values['link.mass']), tuple(values['link.length']),
                          tuple(values['link.radius']))
    return ComputedTorqueLaw(arm, GAINS['computed_torque.kp'][0],
                             GAINS['computed_torque.kd'][0],
                             effort_limit or values['pid.effort_limit'])


def cylinder_moment_about_z(mass, length, radius):
    """
    Return a solid cylinder's moment about a transverse axis (body z) through its centre.

    By quadrature of ρ (x² + y²) over the volume, the axis along body x [kg·m²].
    """
    density = mass / (math.pi * radius ** 2 * length)
    # Cylindrical coordinates about body x: y = ρ cos φ, the volume element ρ dρ dφ dx.
    value, _ = tplquad(lambda rho, phi, x: (x * x + (rho * math.cos(phi)) ** 2) * rho,
                       -0.5 * length, 0.5 * length, 0.0, 2.0 * math.pi, 0.0, radius,
                       epsabs=0.0, epsrel=1e-12)
    return density * value


class RigidArmEnergy:
    """Kinetic energy of the two rigid cylinders on the plane, θ2 relative to link 1."""

    def __init__(self, values):
        self.mass = values['link.mass']
        self.length = values['link.length']
        self.moments = [cylinder_moment_about_z(m, length, r) for m, length, r in
                        zip(self.mass, self.length, values['link.radius'])]

    def centres(self, q):
        """Return the centres of mass of the links [m], at half their length, frame world."""
        l1, l2 = self.length
        along = np.array([np.cos(q[0]), np.sin(q[0])])
        return 0.5 * l1 * along, l1 * along + 0.5 * l2 * np.array([np.cos(q[0] + q[1]),
                                                                  np.sin(q[0] + q[1])])

    def kinetic(self, q, qd, h=1e-20):
        """
        Return T(q, q̇) [J], the centres' velocities by complex-step differentiation.

        Im p(q + i h q̇) / h is dp/dt to rounding (no difference of close numbers), so M and
        its finite differences in :meth:`bias` stay accurate.
        """
        moving = self.centres(np.asarray(q, dtype=complex) + 1j * h * np.asarray(qd))
        rates = (qd[0], qd[0] + qd[1])  # the links turn about z at θ̇1 and θ̇1 + θ̇2
        return sum(0.5 * m * np.sum((centre.imag / h) ** 2) + 0.5 * moment * w * w
                   for m, centre, moment, w in zip(self.mass, moving, self.moments, rates))

    def mass_matrix(self, q):
        """Return M(q) [kg·m²] from T = ½ q̇ᵀ M q̇ (polarisation on the unit rates)."""
        e = np.eye(2)
        t = [[self.kinetic(q, e[i] + e[j]) for j in range(2)] for i in range(2)]
        return np.array([[2.0 * self.kinetic(q, e[i]) if i == j
                          else t[i][j] - self.kinetic(q, e[i]) - self.kinetic(q, e[j])
                          for j in range(2)] for i in range(2)])

    def bias(self, q, qd, h=1e-5):
        """
        Return C(q, q̇) q̇ [N·m] from Lagrange's equations at q̈ = 0.

        d/dt ∂T/∂q̇ − ∂T/∂q = Ṁ q̇ − ½ q̇ᵀ (∂M/∂q) q̇, with ∂M/∂q_k by central differences.
        """
        e = np.eye(2)
        d_m = [(self.mass_matrix(q + h * e[k]) - self.mass_matrix(q - h * e[k])) / (2 * h)
               for k in range(2)]
        m_dot = d_m[0] * qd[0] + d_m[1] * qd[1]
        return m_dot @ qd - 0.5 * np.array([qd @ d_m[k] @ qd for k in range(2)])


def random_cases(rng, count):
    """Yield (q, q̇, q_des, q̇_des, q̈_des) around the maneuver's range [rad, rad/s, rad/s²]."""
    for _ in range(count):
        q = rng.uniform(-math.pi, math.pi, 2)
        qd = rng.uniform(-2.0, 2.0, 2)
        yield (q, qd, q + rng.uniform(-0.05, 0.05, 2), qd + rng.uniform(-0.5, 0.5, 2),
               rng.uniform(-3.0, 3.0, 2))


def test_law_is_computed_torque_of_the_rigid_arm():
    """
    Prove τ = M(q)(q̈_des + Kp e + Kd ė) + C(q, q̇)q̇ against the energy of the cylinders.

    M and C q̇ come from the kinetic energy computed here (quadrature for the inertias,
    finite differences for velocities and Lagrange's equations), on the Table 1 links and
    on links of other sizes; no effort limit is reached (limits of 1e6 N·m).
    """
    rng = np.random.default_rng(16)
    kp, kd = (np.array(GAINS[f'computed_torque.{name}'][0]) for name in ('kp', 'kd'))
    for overrides in ({}, {'link.mass': [2.0, 0.7], 'link.length': [0.3, 0.2],
                           'link.radius': [0.02, 0.01]}):
        values = params.load(overrides=overrides)
        law = example_law(values, effort_limit=(1e6, 1e6))
        energy = RigidArmEnergy(values)
        for q, qd, q_des, qd_des, qdd_des in random_cases(rng, 20):
            wanted = qdd_des + kp * (q_des - q) + kd * (qd_des - qd)
            expected = energy.mass_matrix(q) @ wanted + energy.bias(q, qd)
            tau = np.array(law(q, qd, q_des, qd_des, qdd_des))
            assert tau == pytest.approx(expected, rel=1e-8, abs=1e-9 * np.max(np.abs(expected)))


def test_rigid_arm_under_the_law_has_the_commanded_acceleration():
    """
    Prove the law's torque gives the rigid arm q̈ = q̈_des + Kp e + Kd ė (closed-form model).

    harness.references' Lagrangian two-link arm is driven by the law's torque at random states:
    its acceleration is the commanded one, so the error dynamics are ë + Kd ė + Kp e = 0.
    """
    rng = np.random.default_rng(2)
    values = params.load()
    law = example_law(values, effort_limit=(1e6, 1e6))
    kp, kd = (np.array(GAINS[f'computed_torque.{name}'][0]) for name in ('kp', 'kd'))
    for q, qd, q_des, qd_des, qdd_des in random_cases(rng, 50):
        tau = np.array(law(q, qd, q_des, qd_des, qdd_des))
        acceleration = lagrangian_two_link(values, lambda t: tau)(0.0, [*q, *qd])[2:]
        wanted = qdd_des + kp * (q_des - q) + kd * (qd_des - qd)
        assert acceleration == pytest.approx(wanted, rel=1e-9, abs=1e-9)


def test_law_saturates_at_the_effort_limit():
    """Prove an error far beyond the maneuver's gives exactly ±pid.effort_limit."""
    values = params.load()
    law = example_law(values)
    limits = values['pid.effort_limit']
    # An elbow error of 2 rad: the effort asked of both joints is beyond their limits.
    case = ((0.0, 0.0), (0.0, 0.0), (0.0, -2.0), (0.0, 0.0), (0.0, 0.0))
    tau = law(*case)
    unsaturated = example_law(values, effort_limit=(1e6, 1e6))(*case)
    assert all(abs(u) > limit for u, limit in zip(unsaturated, limits))
    assert [abs(t) for t in tau] == limits
    assert [math.copysign(1.0, t) for t in tau] == [math.copysign(1.0, u) for u in unsaturated]


def start_example(common, env, logs):
    """Start the example as a user does, ``python examples/...py --ros-args ...``."""
    log = open(logs / 'computed_torque.log', 'w')
    process = subprocess.Popen(
        [sys.executable, str(EXAMPLES / 'computed_torque_controller.py'), '--ros-args']
        + common, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    return {'computed_torque': process}


def tracking(states, values):
    """Return (steps, q [rad], q_des [rad]) of a run's /joint_states, q_des from the plan."""
    plan = assembly.build_trajectory(values)
    steps = sorted(states)
    q = np.array([states[k][0] for k in steps])
    q_des = np.array([plan.sample(k * values['control_period'])[0] for k in steps])
    return steps, q, q_des


@pytest.fixture(scope='module')
def offline():
    """Return the offline loop's record of the example's law over the paper's maneuver."""
    values = params.load(overrides={'run_duration': PAPER_RUN})
    law = example_law(values)
    return values, closed_loop.run(
        values, controller=lambda t, q, qd, q_des, qd_des, qdd_des: law(q, qd, q_des, qd_des,
                                                                        qdd_des))


@pytest.mark.parametrize('mode, domain', [('lockstep', 50), ('realtime', 51)])
def test_example_in_place_of_the_pids_equals_the_offline_loop(tmp_path, offline, mode,
                                                              domain):
    """
    Prove the example node, in place of the PIDs, runs the loop the offline one computes.

    Real processes (recorder, trajectory, plant with wait_for_controllers, the example
    started as a user starts it), the paper's 10 s maneuver: every step is in the bag, its
    joint angles and applied efforts equal the offline loop with the same law to 1e-9
    (lockstep is deterministic; paced realtime waits for the command of each step and,
    while no watchdog fires, applies no other), and every process exits 0.
    """
    values, record = offline
    bag, codes, logs = run_node_set(
        tmp_path, domain, ['-p', f'plant.mode:={mode}', '-p', f'run_duration:={PAPER_RUN}'],
        controllers=start_example, timeout=60.0)
    plant_log = (logs / 'plant.log').read_text()
    assert all(code == 0 for code in codes.values()), (
        codes, plant_log[-2000:], (logs / 'computed_torque.log').read_text()[-2000:])
    assert set(codes) == {'recorder', 'trajectory', 'computed_torque', 'plant'}
    assert 'no command from' not in plant_log, 'the watchdog fired'
    states = joint_states(bag)
    assert sorted(states) == list(range(assembly.step_count(values) + 1))
    steps, q, q_des = tracking(states, values)
    # A state's effort is the torque applied over the period before it: step k holds the
    # command that answered step k − 1.
    effort = np.array([states[k][2] for k in steps])
    angle_difference = np.max(np.abs(q - record.q))
    effort_difference = np.max(np.abs(effort[1:] - record.tau[:-1]))
    error = np.degrees(np.max(np.abs(q_des - q), axis=0))
    rms = np.degrees(np.sqrt(np.mean((q_des - q) ** 2, axis=0)))
    print(f'{mode}: max tracking error {error[0]:.4f}° / {error[1]:.4f}° (RMS {rms[0]:.4f}° / '
          f'{rms[1]:.4f}°); against the offline loop max |Δθ| {angle_difference:.3g} rad, '
          f'max |Δτ| {effort_difference:.3g} N·m; '
          f'{"bit-equal" if angle_difference == 0.0 else "not bit-equal"}')
    if mode == 'realtime':
        print(f'realtime: real-time factor {plant_log.split("real-time factor ")[-1].split()[0]}')
    assert angle_difference <= 1e-9
    assert effort_difference <= 1e-9
