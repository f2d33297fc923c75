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
A URDF arm with compliant joints against an equivalent MuJoCo model (issue 13).

:usage: ``python -m bench.mujoco_compliant [--urdf FILE] [--duration S] [--repeats N]``
    (needs bench/requirements.txt; default: test/urdf/six_joint_arm.urdf, 10 s)

The MJCF is generated from the :class:`~planar2dof_sim.description.arm.ArmDescription` and
its compliance (:func:`build_mjcf`), the way :mod:`bench.mujoco_reference` mirrors the
paper's arm, and mirrors :func:`~planar2dof_sim.description.compliant_chain.compliant_chain`:

- each URDF body is a MuJoCo body whose frame is the child port of its joint (the URDF link
  frame turned so that z is the joint axis), at rest where the URDF puts the joint origin
  (the parent's port frame plus the spring gap along its z), with the body's mass, centre of
  mass and full inertia tensor (``fullinertia``) in that frame;
- each joint is six MuJoCo joints anchored at the body frame's origin, in this order: slides
  along the joint frame's x, y, z with the compliance's translational stiffness and damping
  (their qpos is exactly our spring displacement d in the joint frame, so ``springref`` is
  0: the gap is in the rest position), the hinge about the joint axis z (the motor: no
  spring, a ``motor`` actuator of gear 1), then hinges about the child's x and y with the
  tilt stiffness and damping. Tilts after the z hinge, as in bench.mujoco_reference: ours
  act on the tilt of the child's z axis, unchanged by a turn about z; with the default
  compliance the tilt springs and dampers are the same about x and y, so which x and y
  they act about does not matter either;
- gravity on, contacts off, no limits (the run checks that no joint reaches its URDF limit,
  where our end stops would act), no armature, no friction loss.

The two models differ at second order in the tilt (projected tilt angles and a swing-twist
encoder in ours, successive hinge angles in MuJoCo's): MuJoCo's RK4 at 8 µs, converged,
stays within 3.3e-8 rad of our tight run over the 10 s of the six-joint arm.

Equal work: both models run the same 10 s closed loop, the project's PIDs (tuned by
:func:`~planar2dof_sim.description.arm_parameters.arm_values`) and a cubic plan from the home
pose through :data:`VIA_OFFSETS` at half time to :data:`FINAL_OFFSETS`, the efforts held over
each 1 ms control period (:func:`bench.mujoco_reference.run_maneuver`). A closed loop rather
than recorded torques replayed open loop: the motor axes have no spring, so a replay lets
the two models drift apart from the smallest difference on (the torques of our tight run
replayed on MuJoCo's RK4 at 8 µs: 1e-5 rad off at 1 s, 0.4 rad at 2 s, then the arm spins
away), and the comparison would measure that drift; with the loop closed, as the paper's
arm is compared in bench.mujoco_reference, both models stay where the same law puts them.

Ours: :class:`~planar2dof_sim.integrator.PlantIntegrator` DOPRI5 at the default tolerances.
MuJoCo: the cheapest of :data:`CANDIDATES` whose joint angles stay within
:data:`bench.bench_core.ANGLE_BOUND` of our tight-tolerance run over the whole run (the
bound the offline benchmark holds the project's methods to). The joint dampers need no
small step in MuJoCo (its Euler and implicit integrators take joint damping implicitly),
but they are first order: the error is about 1 rad/s times the timestep here, so 1e-5 rad
takes a step of under 10 µs; RK4 integrates the dampers explicitly and goes unstable
between 8 and 10 µs on the default compliance (the tilt damper of the light wrist link,
c/J ~ 3·10⁵ 1/s), the mode that also bounds our explicit DOPRI5 to steps of about 8.5 µs.
"""

import argparse
from pathlib import Path
import time

from bench import mujoco_reference
from bench.bench_core import ANGLE_BOUND
import mujoco
import numpy as np
from planar2dof_sim import closed_loop, params
from planar2dof_sim.description.arm_parameters import arm_values
from planar2dof_sim.description.compliance import read_compliance, read_compliance_file
from planar2dof_sim.description.compliant_chain import axis_frame, damping_from_ratio
from planar2dof_sim.description.urdf_reader import read_urdf_file
from scipy.spatial.transform import Rotation

#: The arm compared by default: six revolute joints, non-parallel axes, offsets, full
#: inertias (read as a data file, not imported).
SIX_JOINT_ARM = Path(__file__).resolve().parents[1] / 'test' / 'urdf' / 'six_joint_arm.urdf'
#: The plan's via point at half time and its end, offsets from the home pose [rad], cycled.
VIA_OFFSETS = (0.6, -0.5, 0.7, -0.6, 0.5, 0.9)
FINAL_OFFSETS = (-0.3, 0.3, -0.4, 0.4, -0.3, -0.5)
#: MuJoCo (integrator, timestep [s]) tried; each timestep divides the 1 ms control period.
CANDIDATES = (('Euler', 1e-5), ('Euler', 8e-6), ('Euler', 5e-6), ('implicitfast', 8e-6),
              ('RK4', 8e-6))
#: Timed runs of ours and of the chosen MuJoCo model (the shortest counts).
REPEATS = 3
#: Tolerances of our reference run.
TIGHT = {'integrator.rtol': 1e-11, 'integrator.atol': 1e-14}
#: Flexible MuJoCo joints of every URDF joint: (suffix, type, axis, compliance field, index).
SLIDES = (('x', 'slide', '1 0 0', 0), ('y', 'slide', '0 1 0', 1), ('z', 'slide', '0 0 1', 2))
TILTS = (('tilt_x', 'hinge', '1 0 0', 0), ('tilt_y', 'hinge', '0 1 0', 1))


def _numbers(values):
    """Return numbers as the shortest text that reads back as the same doubles."""
    return ' '.join(repr(float(value)) for value in np.ravel(values))


def _joint_xml(name, kind, axis, stiffness=0.0, damping=0.0):
    return (f'<joint name="{name}" type="{kind}" axis="{axis}" pos="0 0 0" '
            f'stiffness="{_numbers(stiffness)}" damping="{_numbers(damping)}" springref="0" '
            'armature="0" frictionloss="0" limited="false"/>')


def build_mjcf(description, compliance, gravity, integrator='Euler', timestep=1e-5):
    """
    Return the MJCF text of a URDF arm with compliant joints.

    :param description: :class:`~planar2dof_sim.description.arm.ArmDescription`
    :param compliance: one :class:`~planar2dof_sim.description.compliance.JointCompliance`
        per joint, base first
    :param gravity: gravitational acceleration along −z of the root link's frame [m/s²]
    :param integrator: MuJoCo's ``option/integrator``
    :param timestep: MuJoCo's timestep [s]
    """
    bodies, actuators = [], []
    parent_axes = np.eye(3)   # the parent MuJoCo frame in the parent link frame
    for joint, body, joint_compliance in zip(description.joints, description.bodies,
                                             compliance):
        axes = axis_frame(joint.axis)           # the port frame in the body's link frame
        position = parent_axes.T @ joint.position
        x, y, z, w = Rotation.from_matrix(parent_axes.T @ joint.rotation @ axes).as_quat()
        inertia = axes.T @ body.inertia @ axes
        damping, tilt_damping = damping_from_ratio(joint_compliance, body, joint.axis)
        lines = [f'<body name="{body.name}" pos="{_numbers(position)}" '
                 f'quat="{_numbers((w, x, y, z))}">',
                 f'<inertial pos="{_numbers(axes.T @ body.com)}" mass="{_numbers(body.mass)}" '
                 'fullinertia="' + _numbers([inertia[0, 0], inertia[1, 1], inertia[2, 2],
                                             inertia[0, 1], inertia[0, 2], inertia[1, 2]])
                 + '"/>']
        for suffix, kind, axis, k in SLIDES:
            lines.append(_joint_xml(f'{joint.name}_{suffix}', kind, axis,
                                    joint_compliance.stiffness[k], damping[k]))
        lines.append(_joint_xml(joint.name, 'hinge', '0 0 1'))
        for suffix, kind, axis, k in TILTS:
            lines.append(_joint_xml(f'{joint.name}_{suffix}', kind, axis,
                                    joint_compliance.tilt_stiffness[k], tilt_damping[k]))
        bodies.append('\n'.join(lines))
        actuators.append(f'<motor name="{joint.name}_motor" joint="{joint.name}" gear="1" '
                         'ctrllimited="false"/>')
        parent_axes = axes
    return '\n'.join([
        f'<mujoco model="{description.name}_compliant">',
        '<compiler angle="radian" autolimits="false" inertiafromgeom="false"/>',
        f'<option integrator="{integrator}" timestep="{timestep!r}" '
        f'gravity="0 0 {_numbers(-gravity)}">',
        '<flag contact="disable"/>',
        '</option>',
        '<worldbody>', *bodies, *['</body>'] * len(bodies), '</worldbody>',
        '<actuator>', *actuators, '</actuator>',
        '</mujoco>', ''])


class CompliantArm:
    """
    The compiled MuJoCo model with the addresses of the motor hinges.

    The interface :func:`bench.mujoco_reference.run_maneuver` drives.

    :ivar model: ``mujoco.MjModel``; :ivar data: ``mujoco.MjData``
    :ivar qpos: qpos address of each motor hinge; :ivar dof: its qvel address
    """

    def __init__(self, description, compliance, gravity, integrator, timestep):
        self.model = mujoco.MjModel.from_xml_string(
            build_mjcf(description, compliance, gravity, integrator, timestep))
        self.data = mujoco.MjData(self.model)
        joints = [self.model.joint(name) for name in description.joint_names]
        self.qpos = np.array([int(joint.qposadr[0]) for joint in joints])
        self.dof = np.array([int(joint.dofadr[0]) for joint in joints])

    def reset(self, joint_angles):
        """Put the arm at rest at the given joint angles, springs undeflected."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self.qpos] = joint_angles
        mujoco.mj_forward(self.model, self.data)


def maneuver_values(description, urdf_path, compliance_path='', duration=10.0):
    """
    Return the run's parameters: :func:`arm_values` with a plan that moves every joint.

    Home → home + :data:`VIA_OFFSETS` at half of trajectory.duration → home +
    :data:`FINAL_OFFSETS` (cycled over the joints).
    """
    values = arm_values(description, urdf_path, compliance_path)
    home = np.array(values['initial_positions'])
    n = len(home)
    via = home + np.resize(VIA_OFFSETS, n)
    final = home + np.resize(FINAL_OFFSETS, n)
    return params.validate(dict(values, run_duration=duration,
                                **{'trajectory.via': list(via), 'trajectory.final': list(final)}))


def _check_inside_limits(description, q):
    """Refuse a run whose joints reach a URDF limit: the MuJoCo model has no end stops."""
    for i, joint in enumerate(description.joints):
        lower = -np.inf if joint.lower is None else joint.lower
        upper = np.inf if joint.upper is None else joint.upper
        if q[:, i].min() <= lower or q[:, i].max() >= upper:
            raise ValueError(f'{joint.name} reaches its limit [{lower}, {upper}] rad: the '
                             'MuJoCo model has no end stops, the comparison would not hold')


def _timed_ours(values):
    """Return (wall [s], CPU time [s]) of one closed_loop.run and its joint angles [rad]."""
    wall, cpu = time.perf_counter(), time.process_time()
    record = closed_loop.run(values)
    return time.perf_counter() - wall, time.process_time() - cpu, record.q


def _timed_mujoco(values, arm):
    """Return (wall [s], CPU time [s]) of the loop on the MuJoCo model and its angles [rad]."""
    cpu = time.process_time()
    wall, _, q = mujoco_reference.run_maneuver(values, arm)
    return wall, time.process_time() - cpu, q


def compare(urdf_path=SIX_JOINT_ARM, compliance_path='', duration=10.0, repeats=REPEATS,
            candidates=CANDIDATES):
    """
    Run the offline closed loop on our model and on the equivalent MuJoCo model.

    Each candidate runs once; the chosen one is the one of least CPU time (not disturbed by
    other processes as wall time is) within :data:`ANGLE_BOUND` of our tight run. Then ours
    and the chosen MuJoCo model run ``repeats`` times each, alternated so that a busy spell
    of the machine hits both alike; the shortest run of each counts.

    :return: dict: ``ours_wall``, ``ours_cpu`` [s], ``ours_error`` (max |Δθ| of ours against
        our tight run [rad]), ``candidates`` ((integrator, timestep, wall [s], CPU time [s],
        max |Δθ| against our tight run [rad]) each; wall, CPU and error None when the
        candidate went unstable), ``mujoco`` ((integrator, timestep) chosen, or None when
        no candidate is within :data:`ANGLE_BOUND`), ``mujoco_wall``, ``mujoco_cpu`` [s],
        ``agreement`` (max |Δθ| MuJoCo − ours at default tolerances [rad]),
        ``agreement_per_joint``, ``agreement_tight`` (against our tight run), ``dofs``
        (MuJoCo's), ``accurate`` (the candidate of smallest error, a row of ``candidates``)
    """
    description = read_urdf_file(urdf_path)
    compliance = (read_compliance_file(compliance_path, description.joint_names)
                  if compliance_path else read_compliance('', description.joint_names))
    values = maneuver_values(description, urdf_path, compliance_path, duration)
    closed_loop.run(dict(values, run_duration=values['control_period']))  # compiled code
    tight_q = closed_loop.run(params.validate(dict(values, **TIGHT))).q
    _check_inside_limits(description, tight_q)
    tried, best = [], None
    for integrator, timestep in candidates:
        arm = CompliantArm(description, compliance, values['gravity'], integrator, timestep)
        try:
            wall, cpu, q = _timed_mujoco(values, arm)
        except RuntimeError:
            tried.append((integrator, timestep, None, None, None))
            continue
        error = float(np.max(np.abs(q - tight_q)))
        tried.append((integrator, timestep, wall, cpu, error))
        if error < ANGLE_BOUND and (best is None or cpu < best[2]):
            best = (arm, (wall, cpu), cpu, q, (integrator, timestep))
    stable = [row for row in tried if row[2] is not None]
    ours_runs, mujoco_runs = [], [best[1]] if best else []
    for k in range(repeats):
        *timing, ours_q = _timed_ours(values)   # reruns are bit-identical
        ours_runs.append(timing)
        if best is not None and k:
            mujoco_runs.append(_timed_mujoco(values, best[0])[:2])
    result = {'ours_wall': min(run[0] for run in ours_runs),
              'ours_cpu': min(run[1] for run in ours_runs),
              'ours_error': float(np.max(np.abs(ours_q - tight_q))), 'candidates': tried,
              'mujoco': None, 'dofs': None,
              'accurate': min(stable, key=lambda row: row[4]) if stable else None}
    if best is None:
        return result
    arm, _, _, q, chosen = best
    difference = np.abs(q - ours_q)
    result.update(mujoco=chosen, mujoco_wall=min(run[0] for run in mujoco_runs),
                  mujoco_cpu=min(run[1] for run in mujoco_runs), dofs=arm.model.nv,
                  agreement=float(difference.max()), agreement_per_joint=difference.max(axis=0),
                  agreement_tight=float(np.max(np.abs(q - tight_q))))
    return result


def candidate_lines(result):
    """Return one line per MuJoCo candidate of :func:`compare`: times and error."""
    return [f'{integrator} {timestep * 1e6:g} µs: ' + (
        'unstable' if wall is None else
        f'{wall:.2f} s wall, {cpu:.2f} s CPU, max |Δθ| {error:.2e} rad')
        for integrator, timestep, wall, cpu, error in result['candidates']]


def summary_lines(result, duration):
    """Return the printed figures of :func:`compare`, one string per line."""
    lines = [f'MuJoCo {mujoco.__version__} candidates, {duration:g} s closed loop, one run '
             f'each (max |Δθ| against our DOPRI5 rtol {TIGHT["integrator.rtol"]:g}; bound '
             f'{ANGLE_BOUND:g} rad):']
    lines += [f'  {line}' for line in candidate_lines(result)]
    lines.append(f'ours (DOPRI5, default tolerances): {result["ours_wall"]:.2f} s wall, '
                 f'{result["ours_cpu"]:.2f} s CPU, max |Δθ| {result["ours_error"]:.1e} rad '
                 'against the tight run')
    if result['mujoco'] is None:
        lines.append(f'no MuJoCo candidate within {ANGLE_BOUND:g} rad')
        return lines
    integrator, timestep = result['mujoco']
    lines += [f'MuJoCo ({result["dofs"]} DOFs, {integrator} at {timestep * 1e6:g} µs): '
              f'{result["mujoco_wall"]:.2f} s wall, {result["mujoco_cpu"]:.2f} s CPU',
              f'ratio ours / MuJoCo: {result["ours_wall"] / result["mujoco_wall"]:.2f} wall, '
              f'{result["ours_cpu"] / result["mujoco_cpu"]:.2f} CPU (aim ≤ 0.5)',
              f'agreement: MuJoCo and our joint angles differ by at most '
              f'{result["agreement"]:.1e} rad (per joint '
              + ', '.join(f'{d:.1e}' for d in result['agreement_per_joint'])
              + f'; {result["agreement_tight"]:.1e} rad against our tight run)']
    integrator, timestep, wall, cpu, error = result['accurate']
    lines.append(f'at equal accuracy (MuJoCo {integrator} {timestep * 1e6:g} µs, {error:.1e} '
                 f'rad, one run: {wall:.2f} s wall, {cpu:.2f} s CPU): ratio '
                 f'{result["ours_wall"] / wall:.2f} wall, {result["ours_cpu"] / cpu:.2f} CPU')
    return lines


def main():
    """Print the offline run of a URDF arm on both models and their agreement."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--urdf', default=str(SIX_JOINT_ARM), help='URDF of a serial arm')
    parser.add_argument('--compliance', default='', help='compliance YAML of its joints')
    parser.add_argument('--duration', type=float, default=10.0, help='simulated time [s]')
    parser.add_argument('--repeats', type=int, default=REPEATS,
                        help='timed runs of ours and of the chosen MuJoCo model')
    args = parser.parse_args()
    result = compare(args.urdf, args.compliance, args.duration, args.repeats)
    print('\n'.join(summary_lines(result, args.duration)))


if __name__ == '__main__':
    main()
