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
Physics tests of the compliant chain assembled from a URDF (issue 13, item 5).

They would catch a wrong assembly of test/urdf/six_joint_arm.urdf (six joints with
non-parallel axes, offset and rotated joint origins, non-diagonal inertias, a fixed sensor
link merged into link3): a lever arm, a port frame, a joint axis, an inertia or a
compliance given to the wrong joint. Every expected value comes from outside the code under
test: the rigid-body motion from MuJoCo, which reads the same URDF itself; the static
wrench of every joint from rigid forward kinematics written here from the description's
joint origins, axes and the bodies' masses and centres of mass; the end stop from its
spring law. MuJoCo is the reference of the rigid limit only.

:func:`mujoco_model` (the MuJoCo model of a URDF, with the compiler options that keep its
bodies as the URDF has them) is wanted by the benchmark too; it lives here for now.
"""

import math
from pathlib import Path

import mujoco
import numpy as np
from planar2dof_sim.description.compliance import read_compliance
from planar2dof_sim.description.compliant_chain import compliant_chain
from planar2dof_sim.description.urdf_reader import read_urdf, read_urdf_file
from planar2dof_sim.integrator import PlantIntegrator
import pytest
from scipy.optimize import root
from scipy.spatial.transform import Rotation
import yaml

URDF = Path(__file__).resolve().parent / 'urdf' / 'six_joint_arm.urdf'
GRAVITY = 9.81
E_Z = np.array([0.0, 0.0, 1.0])
STATE = 13  # states per link: r_w(3), quaternion wxyz(4), p_w(3), h_b(3)
POS, QUAT, MOM, ANG = slice(0, 3), slice(3, 7), slice(7, 10), slice(10, 13)
#: A pose away from singularities and limits (joint1 … joint6) [rad].
POSE = np.array([0.3, 0.6, -0.9, 0.4, 1.2, 0.2])
#: MuJoCo's URDF compiler: no visual geoms (the URDF has meshes MuJoCo cannot find), fixed
#: links kept as bodies of their own (not fused into their parents), inertias as written.
MUJOCO_COMPILER = ('<mujoco><compiler discardvisual="true" fusestatic="false" '
                   'balanceinertia="false"/></mujoco>')


def mujoco_model(urdf_text, timestep):
    """
    Return the MuJoCo model of a URDF for a rigid-body reference run.

    The compiler options of :data:`MUJOCO_COMPILER` go into ``<robot>``; the integrator is
    RK4 with the given time step [s]. A URDF has no joint damping, armature or friction
    unless it says so in ``<dynamics>``; gravity is MuJoCo's default (0, 0, −9.81); the
    URDF's position limits become MuJoCo joint ranges (a run must stay inside them to be
    compared with the compliant arm's end stops).
    """
    head, tail = urdf_text.rsplit('</robot>', 1)
    model = mujoco.MjModel.from_xml_string(head + MUJOCO_COMPILER + '</robot>' + tail)
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    model.opt.timestep = timestep
    return model


def compliance(default, joints=None, names=None):
    """Return the compliance of every joint from a default section and per-joint entries."""
    text = yaml.safe_dump({'default': default, 'joints': joints or {}})
    return read_compliance(text, names)


def wrapped(angle):
    """Return an angle difference in [−π, π) (a continuous joint may turn past ±π)."""
    return (np.asarray(angle) + math.pi) % (2.0 * math.pi) - math.pi


def axis_turn(axis):
    """
    Return the joint frame's axes in its URDF joint frame: z turned onto the joint axis.

    The documented convention of the assembly (compliant_chain: the smallest rotation
    taking z to the axis), here from scipy's shortest-arc alignment of one vector pair.
    """
    turn, _ = Rotation.align_vectors([axis], [E_Z])
    return turn.as_matrix()


def rigid_pose(description, angles):
    """
    Return the rigid arm at joint angles: per joint, (joint point, joint frame, link frame).

    Forward kinematics from the description alone: joint i's URDF frame sits at
    ``position`` with axes ``rotation`` in its parent's link frame (the world for joint 1),
    the child's link frame is that frame turned by the joint angle about ``axis``. The joint
    frame of the springs is the URDF joint frame turned by :func:`axis_turn` (z the axis).

    :return: list of (point (3,), joint frame (3, 3), (link rotation (3, 3), link origin (3,)))
        in the world frame
    """
    rotation, origin = np.eye(3), np.zeros(3)
    pose = []
    for joint, angle in zip(description.joints, angles):
        point = origin + rotation @ joint.position
        urdf_frame = rotation @ joint.rotation
        rotation = urdf_frame @ Rotation.from_rotvec(angle * joint.axis).as_matrix()
        origin = point
        pose.append((point, urdf_frame @ axis_turn(joint.axis), (rotation, origin)))
    return pose


def static_wrenches(description, angles, gravity=GRAVITY):
    """
    Return, per joint, the force and moment it exerts on its child, in its joint frame.

    Statics of the rigid arm at rest: joint i holds everything outboard of it, so its force
    on the child is minus the weight of links i … n and its moment about the joint point is
    minus the moment of those weights about that point.

    :return: (forces (n, 3) [N], moments (n, 3) [N·m]); moments[:, 2] are the holding torques
    """
    pose = rigid_pose(description, angles)
    centres = [link_origin + link_rotation @ body.com
               for (_, _, (link_rotation, link_origin)), body in zip(pose, description.bodies)]
    weights = [-gravity * body.mass * E_Z for body in description.bodies]
    forces, moments = [], []
    for i, (point, frame, _) in enumerate(pose):
        force = -sum(weights[i:])
        moment = -sum(np.cross(c - point, w) for c, w in zip(centres[i:], weights[i:]))
        forces.append(frame.T @ force)
        moments.append(frame.T @ moment)
    return np.array(forces), np.array(moments)


def mujoco_holding_torques(model, names, angles):
    """Return MuJoCo's gravity torques at rest at ``angles`` (what holds the pose) [N·m]."""
    data = mujoco.MjData(model)
    data.qpos[[model.joint(name).qposadr[0] for name in names]] = angles
    mujoco.mj_forward(model, data)
    return data.qfrc_bias[[model.joint(name).dofadr[0] for name in names]].copy()


def run_mujoco(model, names, angles, torque, duration, period):
    """Return the joint angles of MuJoCo's run, sampled every control period, t = 0 first."""
    data = mujoco.MjData(model)
    qpos = [model.joint(name).qposadr[0] for name in names]
    dofs = [model.joint(name).dofadr[0] for name in names]
    data.qpos[qpos] = angles
    substeps = round(period / model.opt.timestep)
    samples = [data.qpos[qpos].copy()]
    for k in range(round(duration / period)):
        data.qfrc_applied[dofs] = torque(k * period)    # held over the period, as the plant
        for _ in range(substeps):
            mujoco.mj_step(model, data)
        samples.append(data.qpos[qpos].copy())
    return np.array(samples)


def run_chain(chain, x, torque, duration, period, rtol, atol):
    """Return the states of a plant run (DOPRI5, torques held), every period from t = 0."""
    integrator = PlantIntegrator(chain, 'DOPRI5', rtol, atol)
    states = [x]
    for k in range(round(duration / period)):
        x = integrator.step(x, torque(k * period), k * period, period)
        states.append(x)
    return np.array(states)


def test_mujoco_reads_the_arm_as_the_description_does():
    """
    The MuJoCo model of the URDF has the description's bodies, joints, no extra dynamics.

    At q = 0 the mass, centre of mass and inertia tensor (world frame) of every description
    body equal those of its MuJoCo bodies combined (link3 with the fixed sensor_link, by the
    parallel-axis theorem; MuJoCo stores principal axes): to 1e-9. The joint axes agree in
    the world, gravity is (0, 0, −9.81) and MuJoCo adds no damping, armature or friction,
    so the rigid-limit test compares the same rigid body system.
    """
    description = read_urdf_file(URDF)
    model = mujoco_model(URDF.read_text(encoding='utf-8'), 1e-4)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert np.array_equal(model.opt.gravity, [0.0, 0.0, -GRAVITY])
    assert model.nv == len(description.joints) == 6
    assert not np.any(model.dof_damping) and not np.any(model.dof_armature)
    assert not np.any(model.dof_frictionloss)

    # Each MuJoCo body belongs to the nearest ancestor (itself included) with a joint.
    owner = {}
    for b in range(1, model.nbody):
        a = b
        while model.body_jntnum[a] == 0 and a != 0:
            a = model.body_parentid[a]
        owner.setdefault(model.body(a).name, []).append(b)
    pose = rigid_pose(description, np.zeros(6))
    for body, joint, (point, frame, (link_rotation, link_origin)) in zip(
            description.bodies, description.joints, pose):
        members = owner[body.name]
        mass = sum(model.body_mass[b] for b in members)
        centre = sum(model.body_mass[b] * data.xipos[b] for b in members) / mass
        inertia = np.zeros((3, 3))
        for b in members:
            axes = data.ximat[b].reshape(3, 3)
            lever = data.xipos[b] - centre
            inertia += axes @ np.diag(model.body_inertia[b]) @ axes.T + model.body_mass[b] * (
                lever @ lever * np.eye(3) - np.outer(lever, lever))
        assert mass == pytest.approx(body.mass, rel=1e-12)
        assert np.allclose(centre, link_origin + link_rotation @ body.com, rtol=0, atol=1e-12)
        expected = link_rotation @ body.inertia @ link_rotation.T
        assert np.allclose(inertia, expected, rtol=0, atol=1e-9 * np.abs(expected).max())
        j = model.joint(joint.name).id
        assert np.allclose(data.xanchor[j], point, atol=1e-12)
        assert np.allclose(data.xaxis[j], frame[:, 2], atol=1e-12)


def rigid_limit_error(description, reference, scale, base, torque, period):
    """
    Return the largest joint-angle deviation [rad] of the compliant arm from a rigid run.

    All joints get the base stiffnesses ×``scale`` and critical damping (ζ = 1) for the
    lightest body on them (link6, 0.3 kg and 6.25e-5 kg·m²), so damping grows as √scale
    and the damping ratio of every mode stays what it is at the base; end stops default (the
    motion stays inside the limits).

    :param reference: the rigid run's joint angles sampled every period from t = 0 [rad]
    :param torque: the torques [N·m] as a function of the period's start time [s]
    """
    k, k_tilt = base['stiffness'] * scale, base['tilt_stiffness'] * scale
    c, c_tilt = 2.0 * math.sqrt(k * 0.3), 2.0 * math.sqrt(k_tilt * 6.25e-5)
    chain = compliant_chain(description, compliance(
        {'stiffness': [k] * 3, 'damping': [c] * 3, 'tilt_stiffness': [k_tilt] * 2,
         'tilt_damping': [c_tilt] * 2}, names=description.joint_names), GRAVITY)
    states = run_chain(chain, chain.initial_state(POSE), torque,
                       (len(reference) - 1) * period, period, rtol=1e-9, atol=1e-12)
    angles = np.array([chain.joint_angles(x)[0] for x in states])
    return np.max(np.abs(wrapped(angles - reference)))


def test_rigid_limit_converges_to_mujoco():
    """
    As every joint stiffens, the compliant arm moves like MuJoCo's rigid arm, the error ∝ 1/k.

    Gravity on; from rest at :data:`POSE` one torque profile for both, held over 1 ms
    periods: the torques that hold the pose against gravity (from the statics of
    :func:`static_wrenches`, which equal MuJoCo's gravity torques there) plus a sinusoid of
    a different amplitude, frequency and phase per joint (3 N·m on joint1 down to 1 mN·m
    on joint6), 0.4 s, in which the joints turn by 0.1 to 2.3 rad. MuJoCo: RK4 at 0.1 ms.
    The compliant arm: DOPRI5 (rtol 1e-9) with stiffnesses 1e5 N/m and 1e3 N·m/rad ×10,
    ×100, ×1000. The largest joint-angle error shrinks at least 7× per decade (it is the
    compliance, vanishing as 1/k, not a modelling difference) and is below 1e-3 rad at
    ×1000 (1e8 N/m, 1e6 N·m/rad).
    """
    description = read_urdf_file(URDF)
    model = mujoco_model(URDF.read_text(encoding='utf-8'), 1e-4)
    names = description.joint_names
    holding = static_wrenches(description, POSE)[1][:, 2]
    assert np.allclose(holding, mujoco_holding_torques(model, names, POSE), atol=1e-10)
    amplitude = np.array([3.0, 4.0, 1.5, 0.1, 0.06, 0.001])
    frequency = np.array([2.0, 3.0, 2.5, 4.0, 3.5, 5.0])

    def torque(t):
        return holding + amplitude * np.sin(2.0 * math.pi * frequency * t + np.arange(6))

    reference = run_mujoco(model, names, POSE, torque, 0.4, 1e-3)
    assert np.min(np.ptp(reference, axis=0)) > 0.1     # every joint really moves
    assert np.all(np.abs(reference[:, [0, 1, 2, 4]]) < 2.4)   # inside the limits
    base = {'stiffness': 1e5, 'tilt_stiffness': 1e3}
    errors = [rigid_limit_error(description, reference, scale, base, torque, 1e-3)
              for scale in (10.0, 100.0, 1000.0)]
    assert errors[1] < errors[0] / 7.0 and errors[2] < errors[1] / 7.0, errors
    assert errors[2] < 1e-3, errors


def held_equilibrium(chain, angles):
    """
    Return (state, motor torques) of the compliant arm at rest at joint angles, by root finding.

    Unknowns per link: the shift of its centre of mass and a small rotation (body frame) from
    the rigid pose ``chain.initial_state(angles)``, and the motor torque of its joint;
    equations: ṗ = 0 and ḣ = 0 of every link (momenta zero) and every joint angle at its
    target. Unknowns and residuals are scaled to order one (µm, 10 µrad, N·m).
    """
    n = chain.n_links
    x0 = chain.initial_state(np.asarray(angles, dtype=float))
    rotations = [Rotation.from_quat(x0[STATE * i:][QUAT], scalar_first=True) for i in range(n)]

    def state(z):
        x = x0.copy()
        for i in range(n):
            s = x[STATE * i:STATE * (i + 1)]
            s[POS] += 1e-6 * z[6 * i:6 * i + 3]
            turned = rotations[i] * Rotation.from_rotvec(1e-5 * z[6 * i + 3:6 * i + 6])
            s[QUAT] = turned.as_quat(scalar_first=True)
        return x

    def residual(z):
        x, torques = state(z), 10.0 * z[6 * n:]
        xdot = chain.derivative(x, torques)
        rates = [xdot[STATE * i:STATE * (i + 1)] for i in range(n)]
        return np.concatenate([np.concatenate([r[MOM] / 10.0, r[ANG]]) for r in rates]
                              + [(chain.joint_angles(x)[0] - angles) / 1e-5])

    solution = root(residual, np.zeros(7 * n), method='hybr', options={'xtol': 1e-13})
    assert np.max(np.abs(solution.fun)) < 1e-6, solution.message
    return state(solution.x), 10.0 * solution.x[6 * n:]


#: Stiff, anisotropic springs, different at every joint (joint i: ×(1 + i/4)): deflections of
#: about a micrometre and tilts of about 10 µrad, so that the first-order statics hold to
#: 1e-4 and a compliance given to the wrong joint or axis is seen.
SAG_STIFFNESS = np.array([1.0e8, 2.0e8, 4.0e8])
SAG_TILT_STIFFNESS = np.array([1.0e6, 2.0e6])


def test_static_sag_matches_first_order_statics():
    """
    Held at a pose under gravity, every joint spring deflects as statics says, by axis.

    The compliant arm at rest at :data:`POSE` under gravity, its joint angles held by motor
    torques (equilibrium by root finding on the chain's ẋ = 0). The statics of
    :func:`static_wrenches` (the weight of everything outboard and its moment about the
    joint point, in the joint frame) gives, per joint: the reaction force F on the child and
    the displacement d = −F/k per axis (the spring pulls the child back with −k d), the tilt
    (α, β) = −(M_x/k_x, M_y/k_y) (the tilt spring's torque −k·tilt carries M), and the
    holding torque M_z. The model's reaction forces and torques, joint displacements, tilt
    angles and motor torques agree to 1e-4 of each joint's largest component (the second-
    order terms are about the tilt, 1e-5).
    """
    description = read_urdf_file(URDF)
    names = description.joint_names
    factors = 1.0 + np.arange(6) / 4.0
    joints = {name: {'stiffness': (f * SAG_STIFFNESS).tolist(),
                     'tilt_stiffness': (f * SAG_TILT_STIFFNESS).tolist()}
              for name, f in zip(names, factors)}
    chain = compliant_chain(description, compliance({}, joints, names), GRAVITY)
    x, torques = held_equilibrium(chain, POSE)
    out = chain.outputs(x, torques)
    forces, moments = static_wrenches(description, POSE)
    stiffness = factors[:, None] * SAG_STIFFNESS
    tilt_stiffness = factors[:, None] * SAG_TILT_STIFFNESS
    expected = {
        'reaction_forces': (out.reaction_forces, forces),
        'reaction_torques': (out.reaction_torques, moments),
        'joint_displacements': (out.joint_displacements, -forces / stiffness),
        'tilt_angles': (out.tilt_angles, -moments[:, :2] / tilt_stiffness),
    }
    for what, (model, statics) in expected.items():
        for i in range(6):
            scale = np.max(np.abs(statics[i]))
            assert np.max(np.abs(model[i] - statics[i])) < 1e-4 * scale, (
                what, names[i], model[i], statics[i])
    for i in range(6):
        assert abs(torques[i] - moments[i, 2]) < 1e-4 * np.max(np.abs(moments[i])), names[i]
    assert np.max(np.abs(out.joint_angles - POSE)) < 1e-9


#: Springs of the undamped fall: anisotropic, soft enough that the fall excites them
#: visibly; every damper off (translational, tilt, end stop).
FALL_COMPLIANCE = {'stiffness': [2e5, 3e5, 4e5], 'damping': [0.0] * 3,
                   'tilt_stiffness': [2e3, 3e3], 'tilt_damping': [0.0] * 2,
                   'end_stop_damping': 0.0}


def undamped_fall(duration):
    """
    Return (description, chain, states every 1 ms) of the arm falling freely from POSE.

    :data:`FALL_COMPLIANCE` at every joint, gravity on, no motor torque; DOPRI5 at
    rtol 1e-10, atol 1e-12. The arm starts at rest with its springs at rest length, out of
    equilibrium both as a rigid arm and in its springs.
    """
    description = read_urdf_file(URDF)
    chain = compliant_chain(description, compliance(FALL_COMPLIANCE,
                                                    names=description.joint_names), GRAVITY)
    states = run_chain(chain, chain.initial_state(POSE), lambda _t: np.zeros(6), duration,
                       1e-3, rtol=1e-10, atol=1e-12)
    return description, chain, states


def hand_energy(description, x, out):
    """
    Return the stored energy [J] of :func:`undamped_fall`'s arm at state x (outputs ``out``).

    Kinetic p·p/2m + ½ hᵀJ⁻¹h (J the description's inertia, body axes = link axes) and
    gravity m g z of each centre of mass by hand from the state; the springs
    ½ Σ k_a d_a² + ½ Σ k_t (α² + β²) of :data:`FALL_COMPLIANCE` from the reported
    displacements and tilts (no end stop engaged).
    """
    stiffness = np.array(FALL_COMPLIANCE['stiffness'])
    tilt_stiffness = np.array(FALL_COMPLIANCE['tilt_stiffness'])
    energy = 0.0
    for i, body in enumerate(description.bodies):
        s = x[STATE * i:STATE * (i + 1)]
        energy += s[MOM] @ s[MOM] / (2.0 * body.mass)
        energy += 0.5 * s[ANG] @ np.linalg.solve(body.inertia, s[ANG])
        energy += body.mass * GRAVITY * s[POS][2]
        energy += 0.5 * np.sum(stiffness * out.joint_displacements[i] ** 2)
        energy += 0.5 * np.sum(tilt_stiffness * out.tilt_angles[i] ** 2)
    return energy


def test_energy_conserved_without_dampers():
    """
    With every damper off, the falling arm's stored energy is constant to the integrator's.

    :func:`undamped_fall` over 0.5 s: the joints turn by 1 to 3.8 rad and the springs store
    up to 1.7 J while kinetic energy rises to about 19 J. The stored energy (kinetic +
    spring + gravity) stays within 1e-9 × the peak kinetic energy of its start (rtol 1e-10
    allows this): an effort routed inconsistently (a reaction on the wrong body, a moment
    missing) would break it by orders of magnitude. A misplaced port or a wrong inertia
    makes another, still conservative arm: the start's energy, Σ m g z of the centres of
    mass from the rigid forward kinematics of the description, and the stored energy by
    hand (:func:`hand_energy`) catch those. The dissipated energy and actuator work stay 0.
    No joint reaches its limits (end stops: see
    test_energy_conserved_through_an_end_stop).
    """
    description, chain, states = undamped_fall(0.5)
    outputs = [chain.outputs(x, np.zeros(6)) for x in states]
    stored = np.array([out.stored_energy for out in outputs])
    peak_kinetic = max(out.kinetic_energy for out in outputs)
    assert peak_kinetic > 10.0 and max(out.spring_energy for out in outputs) > 1.0
    assert np.max(np.abs(stored - stored[0])) < 1e-9 * peak_kinetic
    pose = rigid_pose(description, POSE)
    start = sum(body.mass * GRAVITY * (origin + rotation @ body.com)[2]
                for body, (_, _, (rotation, origin)) in zip(description.bodies, pose))
    assert stored[0] == pytest.approx(start, rel=1e-12)
    for x, out in zip(states[::25], outputs[::25]):
        assert out.stored_energy == pytest.approx(hand_energy(description, x, out), rel=1e-12)
    assert all(out.dissipated_energy == 0.0 and out.actuator_work == 0.0 for out in outputs)
    angles = np.array([out.joint_angles for out in outputs])
    assert np.max(np.ptp(angles, axis=0)) > 2.0
    for joint, column in zip(description.joints, angles.T):
        if joint.upper is not None:
            assert joint.lower < column.min() and column.max() < joint.upper, joint.name


def test_energy_conserved_through_an_end_stop():
    """
    The end stops' springs are conservative too: 1 s of the undamped fall, joint2 in its stop.

    As :func:`test_energy_conserved_without_dampers`, 1 s: from t ≈ 0.54 s joint2 is past its
    upper limit (2.5 rad) by up to 0.1 rad, its end-stop spring (1e3 N·m/rad, undamped)
    storing its energy with the others, its torque along the twist angle's own direction on
    a tilted joint. The stored energy stays within 1e-8 of the peak kinetic energy: ten
    times the smooth fall's bound, for the steps across the stop's switch at the limit
    (a kink in the force the adaptive step resolves only to its tolerance: 1e-9 relative at
    rtol 1e-11). A stop acting about joint z alone drifts by 4e-3 J (2e-4 relative) here.
    """
    description, chain, states = undamped_fall(1.0)
    outputs = [chain.outputs(x, np.zeros(6)) for x in states]
    angles = np.array([out.joint_angles for out in outputs])
    assert angles[:, 1].max() > description.joints[1].upper + 0.05
    stored = np.array([out.stored_energy for out in outputs])
    peak_kinetic = max(out.kinetic_energy for out in outputs)
    assert np.max(np.abs(stored - stored[0])) < 1e-8 * peak_kinetic


#: A turntable for the end-stop test: one revolute joint about the vertical, with limits;
#: the link's centre of mass off the axis, its inertia rotated (non-diagonal).
TURNTABLE = """<?xml version="1.0"?>
<robot name="turntable">
  <link name="base"/>
  <joint name="turntable_joint" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.8" effort="20" velocity="3"/>
  </joint>
  <link name="arm">
    <inertial>
      <origin xyz="0.2 0.05 0.03" rpy="0.1 0.2 0.3"/>
      <mass value="2.0"/>
      <inertia ixx="0.004" ixy="0.0005" ixz="0.0002" iyy="0.02" iyz="0.0001" izz="0.021"/>
    </inertial>
  </link>
</robot>
"""


@pytest.mark.parametrize('torque', [6.0, -6.0])
def test_end_stop_holds_a_constant_torque(torque):
    """
    Driven into an end stop by a constant torque, the joint settles at limit + τ/k_s.

    The turntable of :data:`TURNTABLE` (limits −0.5 and 0.8 rad, vertical axis: gravity
    has no moment about it) under gravity, end stop k_s = 2000 N·m/rad and c_s = 40
    N·m·s/rad, tilt springs 1e6 N·m/rad (their torque's leak about the axis, second order
    in the tilt, stays below 1e-8 rad here): from rest at 0, ±6 N·m held for 0.8 s. The
    joint comes to rest (rate below 1e-6 rad/s) at the limit it is driven to plus
    τ/k_s = ±3 mrad, within 1e-5 of that overshoot.
    """
    description = read_urdf(TURNTABLE)
    joint = description.joints[0]
    k_s = 2000.0
    chain = compliant_chain(description, compliance(
        {'tilt_stiffness': [1e6, 1e6], 'end_stop_stiffness': k_s, 'end_stop_damping': 40.0},
        names=description.joint_names), GRAVITY)
    states = run_chain(chain, chain.initial_state([0.0]), lambda _t: np.array([torque]),
                       0.8, 1e-3, rtol=1e-9, atol=1e-12)
    angle, rate = chain.joint_angles(states[-1])
    limit = joint.upper if torque > 0.0 else joint.lower
    assert abs(rate[0]) < 1e-6
    assert abs(angle[0] - (limit + torque / k_s)) < 1e-5 * abs(torque / k_s)
