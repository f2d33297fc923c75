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
An equivalent MuJoCo model of the flexible arm: the benchmark's reference (issue 6).

:usage: ``python -m bench.mujoco_reference [--duration S]`` (needs bench/requirements.txt)

The MJCF is generated from the validated flat parameters (:func:`planar2dof_sim.params.load`)
and mirrors planar2dof_sim/model:

- each link is a body whose frame sits at its centre of mass, x along the link, with the
  Table 1 mass and the solid-cylinder principal moments of
  :func:`~planar2dof_sim.model.rigid_link.cylinder_principal_moments`;
- joint i is anchored at the parent's distal port plus ``gap`` along the parent's z (at
  the world origin plus ``gap`` for joint 1), in this order: slides x, y, z along the
  parent's axes (qpos is exactly our spring displacement d in the joint frame), the
  actuated hinge z about the parent's z (qpos is θ_i, joint 2 relative to link 1), then
  hinges x, y about the child's own axes (the tilt). Tilts after the z hinge, not before:
  our tilt spring and damper act on the tilt of the child's z axis and on the x, y part
  of ω_child − ω_parent, both unchanged by a turn about z; tilt coordinates placed before
  the z hinge would swing with θ_i and their damper would brake a steadily turning,
  sagging link, which ours does not;
- every flexible DOF has the Table 2 ``stiffness`` and ``damping``, ``springref`` 0 (the
  springs at rest in the initial configuration, as
  :meth:`~planar2dof_sim.model.chain.SerialChain.initial_state`), no limits, no
  armature, no friction loss; contacts are off;
- the motors are ``motor`` actuators on the z hinges, gear 1, no control range;
- ``integrator="RK4"`` with a 100 µs step; the PID runs every ``control_period`` with the
  effort held (``mj_step`` with nstep = control_period / timestep).

The two models differ only at second order in the tilt (joint 2 sags 49 mrad): ours uses
the projected angles atan2(−u_y, u_z), atan2(u_x, u_z) of the child z axis u as tilt
coordinates, MuJoCo two successive hinge angles; our encoder reads the swing-twist angle of
the relative orientation, MuJoCo the z hinge's qpos. ``__main__`` prints the difference.

Right-hand-side figure: the µs of one ``mj_forward`` called from Python (kinematics, mass
matrix and its factorisation, passive and actuator forces, qacc) — one evaluation of
ẋ = f(x, τ), called the way solve_ivp calls our model's. Printed beside it: one RK4 stage
inside C, ``mj_step`` time / 4 over a block of steps (no Python call per evaluation).
"""

import argparse
import math
import statistics
import time

from bench.bench_core import median_microseconds
from harness.references import static_equilibrium
import mujoco
import numpy as np
from planar2dof_sim import assembly, closed_loop, params
from planar2dof_sim.model.rigid_link import cylinder_principal_moments

#: MuJoCo integration step [s]. On the default parameters RK4 is unstable at
#: 200 µs (the joint 1 tilt damper, c_tilt / J ~ 10⁴ 1/s, is the stiffest term) and at
#: 100 µs already converged (the 10 s maneuver's angles change by 3e-13 rad at 50 µs).
TIMESTEP = 1e-4
#: Flexible DOFs of every joint in kinematic order: (suffix, type, axis, parameter names).
FLEX_BEFORE = (('x', 'slide', '1 0 0', 'joint.k_xy', 'joint.c_xy'),
               ('y', 'slide', '0 1 0', 'joint.k_xy', 'joint.c_xy'),
               ('z', 'slide', '0 0 1', 'joint.k_z', 'joint.c_z'))
FLEX_AFTER = (('tilt_x', 'hinge', '1 0 0', 'joint.k_tilt', 'joint.c_tilt'),
              ('tilt_y', 'hinge', '0 1 0', 'joint.k_tilt', 'joint.c_tilt'))


def _num(value):
    """Return a number as the shortest text that reads back as the same double."""
    return repr(float(value))


def _joint_xml(name, kind, axis, anchor, stiffness=0.0, damping=0.0):
    return (f'<joint name="{name}" type="{kind}" axis="{axis}" pos="{_num(anchor)} 0 0" '
            f'stiffness="{_num(stiffness)}" damping="{_num(damping)}" springref="0" '
            'armature="0" frictionloss="0" limited="false"/>')


def build_mjcf(values):
    """
    Return the MJCF text of the arm the flat parameters describe.

    :param values: validated flat parameters (:func:`planar2dof_sim.params.load`)
    """
    n_links = len(values['link.mass'])
    body_open, body_close, actuators = [], [], []
    for i in range(n_links):
        mass, length, radius = (values[k][i] for k in ('link.mass', 'link.length',
                                                       'link.radius'))
        moments = cylinder_principal_moments(mass, length, radius)
        # Body origin at the centre of mass with every joint qpos 0: on the parent's x axis
        # (the proximal end at the parent's distal port), the gap above it.
        offset = 0.5 * length + (0.5 * values['link.length'][i - 1] if i else 0.0)
        anchor = -0.5 * length
        gap = values['joint.gap'][i]
        lines = [f'<body name="link{i + 1}" pos="{_num(offset)} 0 {_num(gap)}">',
                 f'<inertial pos="0 0 0" mass="{_num(mass)}" diaginertia="{_num(moments[0])} '
                 f'{_num(moments[1])} {_num(moments[2])}"/>']
        for suffix, kind, axis, k_name, c_name in FLEX_BEFORE:
            lines.append(_joint_xml(f'joint{i + 1}_{suffix}', kind, axis, anchor,
                                    values[k_name][i], values[c_name][i]))
        lines.append(_joint_xml(f'joint{i + 1}', 'hinge', '0 0 1', anchor))
        for suffix, kind, axis, k_name, c_name in FLEX_AFTER:
            lines.append(_joint_xml(f'joint{i + 1}_{suffix}', kind, axis, anchor,
                                    values[k_name][i], values[c_name][i]))
        body_open.append('\n'.join(lines))
        body_close.append('</body>')
        actuators.append(f'<motor name="motor{i + 1}" joint="joint{i + 1}" gear="1" '
                         'ctrllimited="false"/>')
    return '\n'.join([
        '<mujoco model="planar2dof_flexible">',
        '<compiler angle="radian" autolimits="false" inertiafromgeom="false"/>',
        f'<option integrator="RK4" timestep="{TIMESTEP:g}" '
        f'gravity="0 0 {_num(-values["gravity"])}">',
        '<flag contact="disable"/>',
        '</option>',
        '<worldbody>', *body_open, *reversed(body_close), '</worldbody>',
        '<actuator>', *actuators, '</actuator>',
        '</mujoco>', ''])


class Arm:
    """
    The compiled MuJoCo model with the addresses of the actuated hinges.

    :ivar model: ``mujoco.MjModel``; :ivar data: ``mujoco.MjData``
    :ivar qpos: qpos address of each z hinge; :ivar dof: qvel address of each z hinge
    """

    def __init__(self, values):
        self.model = mujoco.MjModel.from_xml_string(build_mjcf(values))
        self.data = mujoco.MjData(self.model)
        joints = [self.model.joint(f'joint{i + 1}') for i in range(len(values['link.mass']))]
        self.qpos = np.array([int(j.qposadr[0]) for j in joints])
        self.dof = np.array([int(j.dofadr[0]) for j in joints])
        self.reset(values['initial_positions'])

    def reset(self, joint_angles):
        """Put the arm at rest, flat, springs undeflected, at the given joint angles."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self.qpos] = joint_angles
        mujoco.mj_forward(self.model, self.data)

    def joint_state(self):
        """Return the z hinge angles [rad] and rates [rad/s] (copies)."""
        return self.data.qpos[self.qpos].copy(), self.data.qvel[self.dof].copy()

    def flexible(self, i):
        """Return (slide x, y, z [m], tilt x, y [rad]) of joint i (0-based)."""
        names = [f'joint{i + 1}_{s[0]}' for s in FLEX_BEFORE + FLEX_AFTER]
        return np.array([self.data.qpos[self.model.joint(n).qposadr[0]] for n in names])


def build_model(values):
    """Return the compiled :class:`Arm` (MjModel, MjData) at the initial configuration."""
    return Arm(values)


def steps_per_period(values, timestep=TIMESTEP):
    """Return the MuJoCo steps in one control period (control_period must be a multiple)."""
    steps = int(round(values['control_period'] / timestep))
    if steps < 1 or abs(steps * timestep - values['control_period']) > 1e-12:
        raise ValueError(f'control_period = {values["control_period"]} s is not a whole '
                         f'number of {timestep} s MuJoCo steps')
    return steps


def run_maneuver(values, arm=None):
    """
    Run the closed loop of :func:`planar2dof_sim.closed_loop.run` on the MuJoCo model.

    At t_k = k·dt the PID reads the z hinges and the setpoint for t_k; its efforts are held
    over [t_k, t_k + dt) (``nstep`` MuJoCo steps). The wall time covers the loop only.

    :param values: validated flat parameters
    :param arm: a built :class:`Arm` to reuse (reset here), or None
    :return: (wall time [s], t [s] of the N + 1 instants, q [rad] there, one row each)
    """
    arm = arm or Arm(values)
    arm.reset(values['initial_positions'])
    model, data = arm.model, arm.data
    trajectory = assembly.build_trajectory(values)
    controllers = assembly.build_controllers(values)
    dt = values['control_period']
    n_steps = assembly.step_count(values)
    nstep = steps_per_period(values, model.opt.timestep)
    q = np.empty((n_steps + 1, len(arm.qpos)))
    start = time.perf_counter()
    for k in range(n_steps + 1):
        angles = data.qpos[arm.qpos]
        q[k] = angles
        q_des, qd_des, _ = trajectory.sample(k * dt)
        tau = closed_loop.control_efforts(controllers, q_des, qd_des, angles,
                                          data.qvel[arm.dof])
        if k < n_steps:
            data.ctrl[:] = tau
            mujoco.mj_step(model, data, nstep=nstep)
    wall = time.perf_counter() - start
    unstable = [w for w in (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
                            mujoco.mjtWarning.mjWARN_BADQACC) if data.warning[w].number]
    if unstable:
        # MuJoCo resets the state and carries on; a run that needed it is no reference.
        raise RuntimeError(f'MuJoCo went unstable (t = {data.time:.4f} s, warnings '
                           f'{[str(w) for w in unstable]}): reduce the timestep')
    return wall, np.arange(n_steps + 1) * dt, q


def deflect(arm, seed=1):
    """Put the arm in a moving, deflected state (every qpos and qvel perturbed)."""
    rng = np.random.default_rng(seed)
    arm.data.qpos[:] += 1e-3 * rng.standard_normal(arm.model.nq)
    arm.data.qvel[:] = 1e-2 * rng.standard_normal(arm.model.nv)
    arm.data.ctrl[:] = 0.1 * 0.1 ** np.arange(arm.model.nu)   # 0.1, 0.01 N·m as bench_core


def rhs_microseconds(arm, calls=20000, repeats=5):
    """
    Return the median µs of one ``mj_forward`` at a moving, deflected state.

    :param arm: :class:`Arm` (its state is perturbed, then restored)
    """
    model, data = arm.model, arm.data
    saved = data.qpos.copy(), data.qvel.copy(), data.ctrl.copy()
    deflect(arm)
    try:
        return median_microseconds(lambda: mujoco.mj_forward(model, data), calls, repeats)
    finally:
        data.qpos[:], data.qvel[:], data.ctrl[:] = saved
        mujoco.mj_forward(model, data)


def rk4_stage_microseconds(arm, steps=5000, repeats=5):
    """
    Return the median µs of one RK4 stage: ``mj_step`` time / 4, steps taken inside C.

    One ``mj_step(nstep=steps)`` call per repeat, so the Python call costs nothing; the
    state is perturbed first and restored after.
    """
    model, data = arm.model, arm.data
    saved = data.qpos.copy(), data.qvel.copy(), data.ctrl.copy(), data.time
    samples = []
    for _ in range(repeats):
        deflect(arm)
        start = time.perf_counter()
        mujoco.mj_step(model, data, nstep=steps)
        samples.append((time.perf_counter() - start) / steps / 4.0 * 1e6)
        data.qpos[:], data.qvel[:], data.ctrl[:], data.time = saved
    mujoco.mj_forward(model, data)
    return statistics.median(samples)


def settle(values, duration=3.0):
    """
    Return the MuJoCo arm at rest under gravity, the PIDs holding the initial angles.

    :param duration: simulated settling time [s]
    """
    arm = Arm(values)
    controllers = assembly.build_controllers(values)
    hold = np.array(values['initial_positions'])
    nstep = steps_per_period(values)
    for _ in range(int(round(duration / values['control_period']))):
        angles, rates = arm.joint_state()
        arm.data.ctrl[:] = closed_loop.control_efforts(controllers, hold, 0.0 * hold, angles,
                                                       rates)
        mujoco.mj_step(arm.model, arm.data, nstep=nstep)
    return arm


def static_sag(values):
    """
    Return (ours, MuJoCo) rows per joint: spring displacement x, y, z [m] and tilt [rad].

    Ours: the tests' root-found equilibrium (holding torques at the initial angles);
    MuJoCo: :func:`settle`. The displacement is in the joint (parent) frame in both.
    """
    chain, _, _ = assembly.build_plant(values)
    x, holding = static_equilibrium(chain, values['initial_positions'])
    out = chain.outputs(x, holding)
    ours = np.column_stack([out.joint_displacements,
                            np.hypot(out.tilt_angles[:, 0], out.tilt_angles[:, 1])])
    arm = settle(values)
    theirs = []
    for i in range(chain.n_links):
        flex = arm.flexible(i)
        # Angle between the parent's and the child's z axes (the tests' tilt measure).
        parent = np.eye(3) if i == 0 else arm.data.xmat[i].reshape(3, 3)
        child = arm.data.xmat[i + 1].reshape(3, 3)
        tilt = math.acos(min(1.0, float(parent[:, 2] @ child[:, 2])))
        theirs.append(list(flex[:3]) + [tilt])
    return ours, np.array(theirs), out.cm_positions[:, 2], arm.data.xipos[1:, 2].copy()


def main():
    """Print the MuJoCo reference figures and its agreement with our model."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--duration', type=float, default=10.0,
                        help='simulated time of the maneuver [s]')
    parser.add_argument('--compare-duration', type=float, default=None,
                        help='simulated time of the agreement run with our model [s] '
                        '(default: --duration)')
    parser.add_argument('--repeats', type=int, default=3,
                        help='timed runs of the MuJoCo maneuver (the best is printed)')
    args = parser.parse_args()
    values = params.load(overrides={'run_duration': args.duration})
    arm = Arm(values)
    print(f'MuJoCo {mujoco.__version__}: {arm.model.nq} DOFs, RK4, timestep '
          f'{arm.model.opt.timestep * 1e6:g} µs')
    print(f'right-hand side (mj_forward from Python): {rhs_microseconds(arm):.2f} µs per '
          f'evaluation (mj_step / 4 in C: {rk4_stage_microseconds(arm):.2f} µs per RK4 stage)')
    walls = []
    for _ in range(args.repeats):
        wall, _, q_mj = run_maneuver(values, arm)
        walls.append(wall)
    print(f'{args.duration:g} s maneuver: {min(walls):.3f} s wall, best of {args.repeats} '
          f'(median {statistics.median(walls):.3f} s; {args.duration / min(walls):.1f}× real '
          f'time), final θ = {np.degrees(q_mj[-1][0]):.4f}°, {np.degrees(q_mj[-1][1]):.4f}°')

    ours, theirs, z_ours, z_mj = static_sag(values)
    print('static sag at the initial angles (joint frame) [mm], tilt [mrad]:')
    print(f'{"joint":<7}{"model":<8}{"d_x":>10}{"d_y":>10}{"d_z":>10}{"tilt":>10}')
    for i, (a, b) in enumerate(zip(ours, theirs)):
        for name, row in (('ours', a), ('MuJoCo', b)):
            print(f'{i + 1:<7}{name:<8}{row[0] * 1e3:>10.5f}{row[1] * 1e3:>10.5f}'
                  f'{row[2] * 1e3:>10.5f}{row[3] * 1e3:>10.4f}')
    print('centre-of-mass z, ours - MuJoCo [µm]: '
          + ', '.join(f'{d * 1e6:.3f}' for d in z_ours - z_mj))

    duration = args.compare_duration or args.duration
    compare = params.load(overrides={'run_duration': duration})
    start = time.perf_counter()
    record = closed_loop.run(compare)
    ours_wall = time.perf_counter() - start
    _, t_mj, q_mj = run_maneuver(compare, arm)
    assert np.allclose(t_mj, record.t)
    difference = np.abs(q_mj - record.q)
    worst = np.unravel_index(np.argmax(difference), difference.shape)
    print(f'{duration:g} s closed loop, ours (closed_loop.run, {ours_wall:.1f} s wall) vs '
          f'MuJoCo: max |Δq| = {difference.max():.3e} rad (joint {worst[1] + 1}, '
          f't = {t_mj[worst[0]]:.3f} s); per joint '
          + ', '.join(f'{d:.3e}' for d in difference.max(axis=0)))
    print(f'final θ [°]: ours {np.degrees(record.q[-1][0]):.4f}, '
          f'{np.degrees(record.q[-1][1]):.4f}; MuJoCo {np.degrees(q_mj[-1][0]):.4f}, '
          f'{np.degrees(q_mj[-1][1]):.4f}')


if __name__ == '__main__':
    main()
