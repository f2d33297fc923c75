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
Physics tests of the multibond-graph model of the flexible two-link (and N-link) arm.

Every expected value is computed independently of the code under test, here or in
harness.references: energies and powers from the state with scipy's rotations, static sag
and tilt from statics by hand, the rigid-joint motion from a closed-form Lagrangian two-link
model, quaternion algebra from scipy.spatial.transform.Rotation. The model is integrated
with scipy's solve_ivp directly.
"""

import math

from harness.references import (ANG, lagrangian_two_link, MOM, POS, QUAT, STATE,
                                static_equilibrium)
import numpy as np
from planar2dof_sim import params
from planar2dof_sim.assembly import ModelParameters
from planar2dof_sim.model import quaternion
from planar2dof_sim.model.chain import SerialChain
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

E_Z = np.array([0.0, 0.0, 1.0])
DAMPERS_OFF = {'joint.c_xy': [0.0, 0.0], 'joint.c_z': [0.0, 0.0], 'joint.c_tilt': [0.0, 0.0]}

# Three links: every per-link array of the schema needs three entries, the via points three.
THREE_LINKS = {
    'link.mass': [1.0, 0.3, 0.1],
    'link.length': [0.1, 0.1, 0.1],
    'link.radius': [0.05, 0.03, 0.02],
    'joint.k_xy': [1000.0, 1000.0, 1000.0],
    'joint.k_z': [5000.0, 2000.0, 1000.0],
    'joint.c_xy': [20.0, 20.0, 20.0],
    'joint.c_z': [100.0, 40.0, 20.0],
    'joint.k_tilt': [100.0, 20.0, 1.0],
    'joint.c_tilt': [20.0, 0.2, 0.01],
    'joint.gap': [0.0, 0.0, 0.0],
    'initial_positions': [0.5, 0.5, -0.7],
    'trajectory.start': [0.5, 0.5, -0.7],
    'trajectory.via': [0.7, 0.6, -0.4],
    'trajectory.final': [1.0, 0.8, 0.0],
    'pid.kp': [3.0, 1.0, 0.5],
    'pid.ki': [0.0, 0.0, 0.0],
    'pid.kd': [0.1, 0.05, 0.02],
    'pid.derivative_filter_tau': [0.0, 0.0, 0.0],
    'pid.effort_limit': [5.0, 2.0, 1.0],
    'pid.tracking_time_constant': [0.1, 0.1, 0.1],
}
THREE_LINKS_DAMPERS_OFF = {'joint.c_xy': [0.0] * 3, 'joint.c_z': [0.0] * 3,
                           'joint.c_tilt': [0.0] * 3}


def build(overrides=None):
    """Return (flat parameter values, chain) for the defaults plus ``overrides``."""
    values = params.load(overrides=overrides or {})
    return values, SerialChain.from_parameters(ModelParameters.from_values(values))


def link_rotation(x, i):
    """Return link i's rotation matrix (body to world) from its quaternion, by scipy."""
    return Rotation.from_quat(x[STATE * i:][QUAT], scalar_first=True).as_matrix()


def moments(values, i):
    """Return the principal moments of solid cylinder i: axial, transverse, transverse."""
    m, length, r = (values[k][i] for k in ('link.mass', 'link.length', 'link.radius'))
    transverse = m * (3.0 * r * r + length * length) / 12.0
    return np.array([0.5 * m * r * r, transverse, transverse])


def port_kinematics(values, x):
    """
    Yield, per joint, (parent port, child port) as dicts of position, velocity, R, ω.

    Written from the definitions (ports at ∓L/2 on body x; the joint frame is the parent's
    frame; the ground port sits at the origin at rest), independent of the model's code.
    """
    parent = {'r': np.zeros(3), 'v': np.zeros(3), 'R': np.eye(3), 'w': np.zeros(3)}
    for i in range(len(values['link.mass'])):
        s = x[STATE * i:STATE * (i + 1)]
        rot = link_rotation(x, i)
        v_cm = s[MOM] / values['link.mass'][i]
        omega_w = rot @ (s[ANG] / moments(values, i))
        half = 0.5 * values['link.length'][i] * rot[:, 0]
        child = {'r': s[POS] - half, 'v': v_cm + np.cross(omega_w, -half), 'R': rot,
                 'w': omega_w}
        yield parent, child
        parent = {'r': s[POS] + half, 'v': v_cm + np.cross(omega_w, half), 'R': rot,
                  'w': omega_w}


def independent_energy(values, x):
    """
    Return kinetic + spring + gravity energy [J] computed from the state by hand.

    Kinetic: p·p/2m + ½ Σ h_k²/J_k; gravity: m g z; translational springs: ½ Σ k d² with d the
    port separation in the joint frame minus the gap; tilt springs: ½ k (α² + β²) with the
    projected tilt angles of the child z axis in the joint frame.
    """
    g = values['gravity']
    energy = 0.0
    for i, (parent, child) in enumerate(port_kinematics(values, x)):
        s = x[STATE * i:STATE * (i + 1)]
        m = values['link.mass'][i]
        energy += s[MOM] @ s[MOM] / (2.0 * m) + 0.5 * np.sum(s[ANG] ** 2 / moments(values, i))
        energy += m * g * s[POS][2]
        d = parent['R'].T @ (child['r'] - parent['r']) - values['joint.gap'][i] * E_Z
        k_xy, k_z = values['joint.k_xy'][i], values['joint.k_z'][i]
        energy += 0.5 * (k_xy * (d[0] ** 2 + d[1] ** 2) + k_z * d[2] ** 2)
        u = parent['R'].T @ child['R'][:, 2]
        alpha, beta = math.atan2(-u[1], u[2]), math.atan2(u[0], u[2])
        energy += 0.5 * values['joint.k_tilt'][i] * (alpha ** 2 + beta ** 2)
    return energy


def independent_powers(values, x, torques):
    """
    Return (actuator power, damper dissipation) [W] computed from the state by hand.

    Motor power τ_i·ω_rel,z; dissipation c_xy(ḋx² + ḋy²) + c_z ḋz² + c_tilt(ω_rel,x² + ω_rel,y²)
    with ḋ = R_jᵀ(v_child − v_parent − ω_parent × Δ) and ω_rel = R_jᵀ(ω_child − ω_parent).
    """
    actuator, dissipated = 0.0, 0.0
    for i, (parent, child) in enumerate(port_kinematics(values, x)):
        frame = parent['R']
        separation = child['r'] - parent['r']
        d_rate = frame.T @ (child['v'] - parent['v'] - np.cross(parent['w'], separation))
        w_rel = frame.T @ (child['w'] - parent['w'])
        actuator += torques[i] * w_rel[2]
        dissipated += (values['joint.c_xy'][i] * (d_rate[0] ** 2 + d_rate[1] ** 2)
                       + values['joint.c_z'][i] * d_rate[2] ** 2
                       + values['joint.c_tilt'][i] * (w_rel[0] ** 2 + w_rel[1] ** 2))
    return actuator, dissipated


def tilt_between(rot_parent, rot_child):
    """Return the angle [rad] between the z axes of two frames."""
    return math.acos(min(1.0, float(rot_parent[:, 2] @ rot_child[:, 2])))


def moment_about(point, masses, positions, g):
    """Return |Σ (r_i − point) × m_i g| [N·m] for weights along −z (only horizontal levers)."""
    lever = sum(m * (r - point) for m, r in zip(masses, positions))
    return g * math.hypot(lever[0], lever[1])


def test_energy_conserved_without_dampers_and_gravity():
    """
    Stored energy is constant over 10 s when nothing dissipates and nothing drives.

    Dampers and gravity off, motors at zero torque; link 1 starts with a sideways momentum
    and a roll rate, link 2 with a spin about its z axis and a pitch rate, so that the
    translational springs, both tilt springs and the Euler gyroscopic coupling all exchange
    energy. The stored energy, computed by hand from the state, drifts by less than 1e-6
    relative over 10 s of DOP853 (rtol 1e-10); the model's own stored_energy agrees with it.
    """
    values, chain = build({**DAMPERS_OFF, 'gravity': 0.0})
    torques = np.zeros(2)
    x0 = chain.initial_state([math.pi / 6, math.pi / 6])
    link1, link2 = x0[:STATE], x0[STATE:2 * STATE]
    link1[MOM] = [0.0, 0.05 * values['link.mass'][0], 0.0]        # 5 cm/s sideways
    link1[ANG] = moments(values, 0) * [0.5, 0.0, 0.0]              # 0.5 rad/s roll
    link2[ANG] = moments(values, 1) * [0.0, 1.0, 2.0]              # pitch 1, spin 2 rad/s
    e0 = independent_energy(values, x0)
    solution = solve_ivp(lambda _t, y: chain.derivative(y, torques), (0.0, 10.0), x0,
                         method='DOP853', rtol=1e-10, atol=1e-12)
    assert solution.success, solution.message
    energies = np.array([independent_energy(values, y) for y in solution.y.T])
    drift = np.max(np.abs(energies - e0)) / e0
    assert drift < 1e-6, f'energy drift {drift:.3e} relative'

    # The motion really exchanges energy with the springs, and stays a small deflection.
    samples = solution.y[:, ::max(1, solution.y.shape[1] // 50)].T
    outputs = [chain.outputs(y, torques) for y in samples]
    assert max(o.spring_energy for o in outputs) > 0.01 * e0
    assert max(np.max(np.abs(o.joint_displacements)) for o in outputs) < 2e-3
    assert max(np.max(np.abs(o.tilt_angles)) for o in outputs) < 0.1
    for y, o in zip(samples, outputs):
        assert o.stored_energy == pytest.approx(independent_energy(values, y), rel=1e-12)


def test_energy_balance_with_dampers_gravity_and_torques():
    """
    ΔE_stored = actuator work − dissipated energy under gravity, dampers and motor torques.

    Default (Table 2) dampers, gravity on, piecewise-constant torques (the integration restarts
    at the switch, as under a zero-order hold). From rest at the undeflected flat pose the arm
    sags under gravity and turns under the motors; the change of the stored energy (computed
    by hand) equals the integrated actuator work minus the integrated damper dissipation to
    1e-6 relative, and the two integrated accounts are non-trivial.
    """
    values, chain = build()
    x = chain.initial_state([math.pi / 6, math.pi / 6])
    e0 = independent_energy(values, x)
    segments = [((0.0, 0.6), np.array([0.04, 0.01])), ((0.6, 1.2), np.array([-0.03, -0.008]))]
    for span, torques in segments:
        solution = solve_ivp(lambda _t, y, tau=torques: chain.derivative(y, tau), span, x,
                             method='Radau', rtol=1e-9, atol=1e-12)
        assert solution.success, solution.message
        x = solution.y[:, -1]
    out = chain.outputs(x, segments[-1][1])
    change = independent_energy(values, x) - e0
    scale = max(abs(out.actuator_work), out.dissipated_energy, abs(change))
    assert abs(out.actuator_work) > 1e-3 and out.dissipated_energy > 1e-3
    assert abs(change - (out.actuator_work - out.dissipated_energy)) < 1e-6 * scale


def random_state(chain, values, rng):
    """Return a random, physically small deflection of a random pose, with random momenta."""
    x = chain.initial_state(rng.uniform(-math.pi, math.pi, chain.n_links))
    for i in range(chain.n_links):
        s = x[STATE * i:STATE * (i + 1)]
        s[POS] += rng.normal(0.0, 1e-3, 3)
        rot = (Rotation.from_quat(s[QUAT], scalar_first=True)
               * Rotation.from_rotvec(rng.normal(0.0, 0.02, 3)))
        s[QUAT] = rot.as_quat(scalar_first=True)
        s[MOM] = rng.normal(0.0, 0.05, 3) * values['link.mass'][i]
        s[ANG] = rng.normal(0.0, 0.5, 3) * moments(values, i)
    return x


def test_power_balance_at_random_states():
    """
    d(stored energy)/dt along ẋ equals actuator power − dissipated power, state by state.

    At random deflected, moving states under random torques (default dampers, gravity on):
    the central finite differences of the hand-computed and of the model's stored energy along
    the model's ẋ match the model's actuator_power − dissipated_power, and both powers match
    the ones computed by hand from the port velocities. This checks every effort the junction
    structure routes (springs, dampers, gravity, motors, gyroscopic terms) for power balance.
    """
    values, chain = build()
    rng = np.random.default_rng(20260101)
    for _ in range(5):
        x = random_state(chain, values, rng)
        torques = rng.normal(0.0, 0.05, 2)
        xdot = chain.derivative(x, torques)
        out = chain.outputs(x, torques)
        eps = 1e-6
        rate = (independent_energy(values, x + eps * xdot)
                - independent_energy(values, x - eps * xdot)) / (2.0 * eps)
        actuator, dissipated = independent_powers(values, x, torques)
        scale = abs(actuator) + dissipated
        assert out.actuator_power == pytest.approx(actuator, rel=1e-10, abs=1e-14)
        assert out.dissipated_power == pytest.approx(dissipated, rel=1e-10)
        assert abs(rate - (out.actuator_power - out.dissipated_power)) < 1e-7 * scale
        model_rate = (chain.outputs(x + eps * xdot, torques).stored_energy
                      - chain.outputs(x - eps * xdot, torques).stored_energy) / (2.0 * eps)
        assert abs(model_rate - (out.actuator_power - out.dissipated_power)) < 1e-7 * scale


def test_static_sag_and_tilt_under_gravity():
    """
    At rest under gravity the joint springs carry the weights as statics says.

    Equilibrium found by root finding on ṗ = ḣ = 0 (default Table 1/2 parameters). Joint 1's
    z spring is compressed by (m1 + m2) g / k_z1, joint 2's by m2 g / k_z2 (within 1 %), both
    from the model's joint_displacements and from port positions computed here. Each tilt
    spring obeys k_tilt · tilt = moment of the weights it carries about the joint: link 2's
    weight m2 g (L2/2) cos(tilt of link 2) for joint 2, and the two weights on their
    horizontal levers from joint 1 for joint 1 (within 1 %).
    """
    values, chain = build()
    g = values['gravity']
    m1, m2 = values['link.mass']
    l1, l2 = values['link.length']
    q = (math.pi / 6, math.pi / 6)
    x, holding = static_equilibrium(chain, q)
    out = chain.outputs(x, holding)
    assert np.max(np.abs(holding)) < 1e-3   # the free joint rotations need almost nothing
    sag = [-(m1 + m2) * g / values['joint.k_z'][0], -m2 * g / values['joint.k_z'][1]]
    assert out.joint_displacements[0][2] == pytest.approx(sag[0], rel=0.01)
    assert out.joint_displacements[1][2] == pytest.approx(sag[1], rel=0.01)
    ports = list(port_kinematics(values, x))
    for i, (parent, child) in enumerate(ports):
        by_hand = parent['R'].T @ (child['r'] - parent['r'])
        assert by_hand[2] == pytest.approx(sag[i], rel=0.01)
        assert np.allclose(by_hand, out.joint_displacements[i], rtol=1e-9, atol=1e-15)

    rot1, rot2 = link_rotation(x, 0), link_rotation(x, 1)
    tilt1, tilt2 = tilt_between(np.eye(3), rot1), tilt_between(rot1, rot2)
    k_tilt1, k_tilt2 = values['joint.k_tilt']
    # Joint 2: link 2's weight on its half-length lever, foreshortened by link 2's own tilt.
    moment2 = m2 * g * 0.5 * l2 * math.cos(tilt_between(np.eye(3), rot2))
    assert k_tilt2 * tilt2 == pytest.approx(moment2, rel=0.01)
    assert abs(tilt2 - 0.049) < 0.002   # the SPEC's "joint 2 tilts about 49 mrad"
    # Joint 1: both weights on their horizontal levers from the origin (planar FK).
    e1 = np.array([math.cos(q[0]), math.sin(q[0]), 0.0])
    e12 = np.array([math.cos(q[0] + q[1]), math.sin(q[0] + q[1]), 0.0])
    moment1 = moment_about(np.zeros(3), (m1, m2), (0.5 * l1 * e1, l1 * e1 + 0.5 * l2 * e12), g)
    assert k_tilt1 * tilt1 == pytest.approx(moment1, rel=0.01)
    # The model's tilt coordinates describe the same tilts.
    for tilt, (alpha, beta) in zip((tilt1, tilt2), out.tilt_angles):
        assert math.hypot(alpha, beta) == pytest.approx(tilt, rel=0.01)


def test_reaction_forces_at_rest():
    """
    At static equilibrium the joint reaction forces carry the weights above each joint.

    Joint 1 pushes link 1 up with (m1 + m2) g and joint 2 pushes link 2 up with m2 g (z of
    reaction_forces, joint frames, within 1 %). The whole reaction wrench balances the weights
    it carries: force = Σ m g ẑ and torque = −Σ (r_cm − r_port) × m g (−ẑ), both rotated into
    the joint frame (vector agreement within 1 % of their size).
    """
    values, chain = build()
    g = values['gravity']
    masses = values['link.mass']
    m1, m2 = masses
    x, holding = static_equilibrium(chain, (math.pi / 6, math.pi / 6))
    out = chain.outputs(x, holding)
    assert out.reaction_forces[0][2] == pytest.approx((m1 + m2) * g, rel=0.01)
    assert out.reaction_forces[1][2] == pytest.approx(m2 * g, rel=0.01)
    assert np.hypot(*out.reaction_forces[0][:2]) < 1e-6 * g   # ground frame: purely vertical
    cms = out.cm_positions
    for i, (parent, child) in enumerate(port_kinematics(values, x)):
        weight = -g * sum(masses[i:]) * E_Z
        force = parent['R'].T @ -weight
        torque = parent['R'].T @ -sum(np.cross(r - child['r'], -g * m * E_Z)
                                      for m, r in zip(masses[i:], cms[i:]))
        assert np.allclose(out.reaction_forces[i], force, rtol=0.0,
                           atol=0.01 * np.linalg.norm(force))
        assert np.allclose(out.reaction_torques[i], torque, rtol=0.0,
                           atol=0.01 * np.linalg.norm(torque))
        assert np.linalg.norm(out.reaction_torques[i][:2]) == pytest.approx(
            moment_about(child['r'], masses[i:], cms[i:], g), rel=0.01)


def test_kinematic_outputs_are_consistent():
    """
    Momenta, end effector and joint angles follow from the state by plain kinematics.

    At random moving states, link_momenta equal mass × the finite-difference velocity of
    cm_positions along ẋ; end_effector equals link 2's CM plus R(q2)·(L2/2, 0, 0) with R from
    scipy. At initial_state(q) the joint angles read back q, for q in (−π, π) and also for
    |q| in (π, 1.9π) (not wrapped to ±π), the rates are zero and the end effector sits at the
    planar forward kinematics; a spin given to link 2 alone reads as joint-2 rate.
    """
    values, chain = build()
    rng = np.random.default_rng(7)
    masses = np.array(values['link.mass'])
    for _ in range(5):
        x = random_state(chain, values, rng)
        torques = rng.normal(0.0, 0.05, 2)
        xdot = chain.derivative(x, torques)
        out = chain.outputs(x, torques)
        eps = 1e-6
        velocity = (chain.outputs(x + eps * xdot, torques).cm_positions
                    - chain.outputs(x - eps * xdot, torques).cm_positions) / (2.0 * eps)
        assert np.allclose(out.link_momenta, masses[:, None] * velocity, rtol=1e-8, atol=1e-12)
        tip = x[STATE:][POS] + link_rotation(x, 1) @ [0.5 * values['link.length'][1], 0, 0]
        assert np.allclose(out.end_effector, tip, rtol=0.0, atol=1e-12)
        angles, rates = chain.joint_angles(x)
        assert np.allclose(angles, out.joint_angles, rtol=0.0, atol=1e-12)
        assert np.allclose(rates, out.joint_rates, rtol=0.0, atol=1e-12)

    l1, l2 = values['link.length']
    inner = rng.uniform(-math.pi, math.pi, (10, 2))
    outer = rng.uniform(math.pi, 1.9 * math.pi, (10, 2)) * rng.choice([-1.0, 1.0], (10, 2))
    for q in np.concatenate([inner, outer, [[1.9 * math.pi, 1.9 * math.pi],
                                            [-1.9 * math.pi, 1.9 * math.pi]]]):
        x = chain.initial_state(q)
        angles, rates = chain.joint_angles(x)
        assert np.allclose(angles, q, rtol=0.0, atol=1e-12), (angles, q)
        assert np.allclose(rates, 0.0, atol=1e-15)
        fk = [l1 * math.cos(q[0]) + l2 * math.cos(q[0] + q[1]),
              l1 * math.sin(q[0]) + l2 * math.sin(q[0] + q[1]), 0.0]
        assert np.allclose(chain.outputs(x, np.zeros(2)).end_effector, fk, atol=1e-12)

    x = chain.initial_state([0.3, -0.4])
    x[STATE:][ANG] = moments(values, 1) * [0.0, 0.0, 1.5]
    angles, rates = chain.joint_angles(x)
    assert np.allclose(rates, [0.0, 1.5], atol=1e-12)


def test_free_floating_pair_conserves_momentum():
    """
    Joint 2's wrenches and motor are internal: a free two-body system keeps P and L.

    Joint 1's springs and dampers set to zero cut link 1 loose from the ground; gravity off,
    joint 2 keeps its (default) springs and dampers, and its motor pushes with a constant
    torque. From a tumbling 3D initial state the total linear momentum Σ p_i and the total
    angular momentum about the origin Σ (r_i × p_i + R_i h_i) stay constant (1e-8 relative)
    over 2 s, the centre of mass moves uniformly, and energy is dissipated. This checks the
    action-reaction pairing of forces and moments (including the Δ × F moment and the motor
    reaction), the body-frame Euler equations and the quaternion kinematics in 3D.
    """
    values, chain = build({'gravity': 0.0, 'joint.k_xy': [0.0, 1000.0],
                           'joint.k_z': [0.0, 1000.0], 'joint.k_tilt': [0.0, 1.0],
                           'joint.c_xy': [0.0, 20.0], 'joint.c_z': [0.0, 20.0],
                           'joint.c_tilt': [0.0, 0.01]})
    torques = np.array([0.0, 0.003])
    masses = np.array(values['link.mass'])
    x0 = chain.initial_state([0.4, 0.9])
    x0[:STATE][MOM] = [0.02, -0.01, 0.005]
    x0[:STATE][ANG] = moments(values, 0) * [0.3, -0.2, 0.5]
    x0[STATE:2 * STATE][MOM] = [-0.003, 0.004, 0.001]
    x0[STATE:2 * STATE][ANG] = moments(values, 1) * [0.5, 1.0, -2.0]

    def momenta(x):
        linear = x[:STATE][MOM] + x[STATE:2 * STATE][MOM]
        angular = sum(np.cross(x[STATE * i:][POS], x[STATE * i:][MOM])
                      + link_rotation(x, i) @ x[STATE * i:][ANG] for i in range(2))
        centre = (masses[0] * x[:STATE][POS] + masses[1] * x[STATE:][POS]) / masses.sum()
        return linear, angular, centre

    p0, l0, c0 = momenta(x0)
    solution = solve_ivp(lambda _t, y: chain.derivative(y, torques), (0.0, 2.0), x0,
                         method='DOP853', rtol=1e-10, atol=1e-12)
    assert solution.success, solution.message
    for t, y in zip(solution.t[::10], solution.y.T[::10]):
        p, angular, centre = momenta(y)
        assert np.allclose(p, p0, rtol=0.0, atol=1e-8 * np.linalg.norm(p0))
        assert np.allclose(angular, l0, rtol=0.0, atol=1e-8 * np.linalg.norm(l0))
        assert np.allclose(centre, c0 + p0 / masses.sum() * t, rtol=0.0, atol=1e-9)
    out = chain.outputs(solution.y[:, -1], torques)
    assert out.dissipated_energy > 0.0 and abs(out.actuator_work) > 0.0


def test_gap_is_the_spring_rest_length():
    """
    A joint gap is the rest length of the springs along joint z, not a deflection.

    With gaps of 2 and 3 mm, initial_state places link i's proximal port the gap above the
    parent's port in the joint frame; the springs store nothing there and, gravity off and no
    torque, the arm is in equilibrium (ẋ = 0). With gravity the static sag below the gap is
    the same (m1 + m2) g / k_z1 and m2 g / k_z2 as without a gap.
    """
    gaps = {'joint.gap': [0.002, 0.003]}
    values, chain = build({**gaps, 'gravity': 0.0})
    x = chain.initial_state([0.2, -1.1])
    for gap, (parent, child) in zip(values['joint.gap'], port_kinematics(values, x)):
        assert np.allclose(parent['R'].T @ (child['r'] - parent['r']), gap * E_Z, atol=1e-15)
    assert independent_energy(values, x) < 1e-20
    assert chain.outputs(x, np.zeros(2)).spring_energy < 1e-20
    assert np.allclose(chain.derivative(x, np.zeros(2)), 0.0, atol=1e-12)

    values, chain = build(gaps)
    g = values['gravity']
    m1, m2 = values['link.mass']
    x, holding = static_equilibrium(chain, (0.2, -1.1))
    out = chain.outputs(x, holding)
    assert out.joint_displacements[0][2] == pytest.approx(
        -(m1 + m2) * g / values['joint.k_z'][0], rel=0.01)
    assert out.joint_displacements[1][2] == pytest.approx(
        -m2 * g / values['joint.k_z'][1], rel=0.01)


def rigid_limit_error(stiffness_factor, damping_factor):
    """Return max |θ_flexible − θ_rigid| per joint over 2 s under the test torque profile."""
    defaults = params.load()
    overrides = {'gravity': 0.0}
    for name in ('joint.k_xy', 'joint.k_z', 'joint.k_tilt'):
        overrides[name] = [stiffness_factor * v for v in defaults[name]]
    for name in ('joint.c_xy', 'joint.c_z', 'joint.c_tilt'):
        overrides[name] = [damping_factor * v for v in defaults[name]]
    values, chain = build(overrides)

    def torque(t):
        return np.array([0.01 * math.sin(2.0 * t), 0.0025 * math.cos(3.0 * t)])

    q0 = np.array([math.pi / 6, math.pi / 6])
    times = np.linspace(0.0, 2.0, 201)
    flexible = solve_ivp(lambda t, y: chain.derivative(y, torque(t)), (0.0, 2.0),
                         chain.initial_state(q0), method='Radau', rtol=1e-7, atol=1e-10,
                         t_eval=times)
    assert flexible.success, flexible.message
    rigid = solve_ivp(lagrangian_two_link(values, torque), (0.0, 2.0), [q0[0], q0[1], 0.0, 0.0],
                      method='DOP853', rtol=1e-11, atol=1e-12, t_eval=times)
    assert rigid.success, rigid.message
    angles = np.array([chain.joint_angles(y)[0] for y in flexible.y.T])
    assert np.ptp(rigid.y[0]) > 0.5 and np.ptp(rigid.y[1]) > 0.5   # a real motion
    return np.max(np.abs(angles - rigid.y[:2].T), axis=0)


# Radau's finite-difference Jacobian grows its step factor without bound for the two energy
# accounts, which no derivative depends on; scipy then warns of an overflow in that factor.
@pytest.mark.filterwarnings('ignore:overflow encountered:RuntimeWarning:scipy')
def test_rigid_limit_matches_lagrangian_two_link():
    """
    With stiff joints the flexible arm moves like the rigid planar two-link arm.

    Gravity off, all joint stiffnesses ×100 and dampers ×10, torques τ1 = 0.01 sin 2t,
    τ2 = 0.0025 cos 3t from rest at (π/6, π/6): both joint angles stay within 1e-3 rad of the
    closed-form Lagrangian model over 2 s, and with stiffnesses ×1000 (dampers ×√1000) the
    deviation shrinks about tenfold — it is the joint compliance, vanishing as 1/k, not a
    modelling difference.
    """
    error_100 = rigid_limit_error(100.0, 10.0)
    assert np.all(error_100 < 1e-3), error_100
    error_1000 = rigid_limit_error(1000.0, math.sqrt(1000.0))
    assert np.all(error_1000 < 0.2 * error_100), (error_100, error_1000)


def test_three_link_chain_conserves_energy():
    """
    A three-link chain (from the parameter schema) conserves energy like the two-link one.

    Dampers and gravity off, no torques, links 1 and 3 given momenta: the hand-computed
    stored energy drifts by less than 1e-6 relative over 10 s of DOP853 (rtol 1e-10).
    """
    values, chain = build({**THREE_LINKS, **THREE_LINKS_DAMPERS_OFF, 'gravity': 0.0})
    assert chain.n_links == 3 and chain.state_size == 3 * STATE + 2
    torques = np.zeros(3)
    x0 = chain.initial_state(THREE_LINKS['initial_positions'])
    x0[:STATE][MOM] = [0.0, 0.05 * values['link.mass'][0], 0.0]
    x0[2 * STATE:3 * STATE][ANG] = moments(values, 2) * [0.0, 1.0, 2.0]
    e0 = independent_energy(values, x0)
    solution = solve_ivp(lambda _t, y: chain.derivative(y, torques), (0.0, 10.0), x0,
                         method='DOP853', rtol=1e-10, atol=1e-12)
    assert solution.success, solution.message
    energies = np.array([independent_energy(values, y) for y in solution.y.T])
    drift = np.max(np.abs(energies - e0)) / e0
    assert drift < 1e-6, f'energy drift {drift:.3e} relative'
    spring = max(chain.outputs(y, torques).spring_energy for y in solution.y.T[::100])
    assert spring > 0.01 * e0


def test_three_link_static_sag():
    """
    Joint 1 of a three-link chain carries all three weights, joint k those beyond it.

    With gravity and dampers on, at static equilibrium joint 1's z spring is compressed by
    (m1 + m2 + m3) g / k_z1 (within 1 %), and each joint's reaction force carries the weight
    of the links it holds.
    """
    values, chain = build(THREE_LINKS)
    g = values['gravity']
    masses = values['link.mass']
    x, holding = static_equilibrium(chain, THREE_LINKS['initial_positions'])
    out = chain.outputs(x, holding)
    assert out.joint_displacements[0][2] == pytest.approx(
        -sum(masses) * g / values['joint.k_z'][0], rel=0.01)
    for i in range(3):
        assert out.reaction_forces[i][2] == pytest.approx(sum(masses[i:]) * g, rel=0.01)
        assert out.joint_displacements[i][2] == pytest.approx(
            -sum(masses[i:]) * g / values['joint.k_z'][i], rel=0.01)


def random_rotations(rng, count):
    """Return ``count`` random scipy rotations."""
    return Rotation.from_quat(rng.normal(size=(count, 4)))


def test_quaternion_helpers_match_scipy():
    """
    to_matrix, multiply, conjugate, about_z, rate and twist_angle agree with scipy.

    Quaternions are scalar-first (w, x, y, z) in the model, scalar-last in scipy by default.
    The twist of q = swing ⊗ twist_z(ψ) (and of twist_z(ψ) ⊗ swing) with a swing about a
    horizontal axis below 90° is ψ; about_z(ψ) reads back ψ in the whole (−2π, 2π).
    """
    rng = np.random.default_rng(3)
    for rot in random_rotations(rng, 50):
        q = rot.as_quat(scalar_first=True)
        assert np.allclose(quaternion.to_matrix(q), rot.as_matrix(), atol=1e-14)
        assert np.allclose(quaternion.to_matrix(3.7 * q), rot.as_matrix(), atol=1e-14)
        other = random_rotations(rng, 1)[0]
        product = quaternion.multiply(q, other.as_quat(scalar_first=True))
        expected = (rot * other).as_quat(scalar_first=True)
        assert np.allclose(product * np.sign(product @ expected), expected, atol=1e-14)
        assert np.allclose(quaternion.to_matrix(quaternion.conjugate(q)), rot.inv().as_matrix(),
                           atol=1e-14)
        omega_b = rng.normal(size=3)
        eps = 1e-6
        ahead = (rot * Rotation.from_rotvec(eps * omega_b)).as_quat(scalar_first=True)
        behind = (rot * Rotation.from_rotvec(-eps * omega_b)).as_quat(scalar_first=True)
        ahead, behind = ahead * np.sign(ahead @ q), behind * np.sign(behind @ q)
        assert np.allclose(quaternion.rate(q, omega_b), (ahead - behind) / (2 * eps),
                           atol=1e-8)

    for _ in range(50):
        psi = rng.uniform(-math.pi + 1e-3, math.pi - 1e-3)
        axis_angle = rng.uniform(0.0, 2.0 * math.pi)
        swing = Rotation.from_rotvec(rng.uniform(0.0, 1.5)
                                     * np.array([math.cos(axis_angle), math.sin(axis_angle), 0]))
        twist = Rotation.from_rotvec([0.0, 0.0, psi])
        assert np.allclose(quaternion.about_z(psi), twist.as_quat(scalar_first=True),
                           atol=1e-15)
        for rot in (swing * twist, twist * swing):
            assert quaternion.twist_angle(rot.as_quat(scalar_first=True)) == pytest.approx(
                psi, abs=1e-12)
    for psi in np.linspace(-1.99 * math.pi, 1.99 * math.pi, 41):
        assert quaternion.twist_angle(quaternion.about_z(psi)) == pytest.approx(psi, abs=1e-12)


@pytest.mark.parametrize('overrides', [{}, THREE_LINKS])
def test_compiled_views_agree_bit_for_bit(overrides):
    """
    The cheap encoder view, the batch outputs and the one-state outputs report the same bits.

    closed_loop.run reads joint_angles every step and the batch output_arrays afterwards,
    the ROS plant node reads outputs: the lockstep run is bit-equal to simulate only if
    these agree exactly. Also checks the compiled chain against N-link layouts and that the
    model is a pure function of its inputs (a second evaluation gives the same bits).
    """
    values, chain = build(overrides)
    rng = np.random.default_rng(11)
    states = np.array([random_state(chain, values, rng) for _ in range(5)])
    torques = rng.normal(0.0, 0.1, (5, chain.n_links))
    tables, totals = chain.output_arrays(states, torques)
    for x, tau, table, total in zip(states, torques, tables, totals):
        out = chain.outputs(x, tau)
        angles, rates = chain.joint_angles(x)
        assert angles.tobytes() == out.joint_angles.tobytes()
        assert rates.tobytes() == out.joint_rates.tobytes()
        assert table[:, 0].tobytes() == out.joint_angles.tobytes()
        assert total[:3].tobytes() == out.end_effector.tobytes()
        assert chain.derivative(x, tau).tobytes() == chain.derivative(x.copy(), tau).tobytes()
