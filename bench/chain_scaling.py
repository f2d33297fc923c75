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
Cost of the right-hand side against the number of joints (issue 13: cost grows linearly).

:usage: ``python -m bench.chain_scaling [--joints 2,4,6,8,12]``

For each N an N-joint 3-D serial arm is written as URDF text (:func:`arm_urdf`), read with
:func:`~planar2dof_sim.description.urdf_reader.read_urdf` and assembled with
:func:`~planar2dof_sim.description.compliant_chain.compliant_chain` and the default
compliance, so what is timed is the generic path of a URDF arm: port frames turned off the
link axes, full inertia tensors, end stops. The arm extends the pattern of
test/urdf/six_joint_arm.urdf: revolute joints whose axes cycle through z, y, (0 1 1)/√2, x,
y, (1 0 1)/√2 (no two neighbours parallel), joint origins offset in x, y and z and turned,
inertials offset and turned, each with a full (non-diagonal) tensor: a box's principal
moments turned by a rotation. Every joint has position limits, so every joint does the
same work (the end-stop check reads the joint angle of a limited joint).

The figure is the one of :func:`bench.bench_core.rhs_microseconds`: the median µs of one
:func:`~planar2dof_sim.model.chain.chain_derivative` call inside a compiled loop (what the
integrators pay; bench_core's loop), at a moving state, after a warm-up, over several
repeats of many calls; the µs of a ``SerialChain.derivative`` call from Python are printed
beside it. Unlike bench_core, the repeats go round the joint counts and count the process's
CPU time (:func:`measure`), so that the ratios between joint counts hold on a busy machine. The
recursion visits each joint once, so the aim is a cost linear in N: µs per joint at N over
µs per joint at N = 2 near 1 (below 1 where a fixed cost is shared out), and the
least-squares line cost ≈ a + b·N. Prints figures; never asserts on time.
"""

import argparse
import math
import statistics
import time

from bench.bench_core import _evaluate
import numpy as np
from planar2dof_sim.description.compliance import read_compliance
from planar2dof_sim.description.compliant_chain import compliant_chain
from planar2dof_sim.description.urdf_reader import read_urdf
from scipy.spatial.transform import Rotation

#: Joint counts timed.
JOINT_COUNTS = (2, 4, 6, 8, 12)
#: Joint axes, cycled (joint frame): no two neighbours parallel, the last not the first.
AXES = ('0 0 1', '0 1 0', '0 1 1', '1 0 0', '0 1 0', '1 0 1')
#: Compiled-loop calls per repeat, and repeats (bench_core's 10 × 20000 and 5).
CALLS, REPEATS = 200000, 5
#: Calls from Python per repeat.
PYTHON_CALLS = 20000
#: Gravity [m/s²].
GRAVITY = 9.81

HEADER = """<?xml version="1.0"?>
<robot name="{name}">
  <link name="world"/>
  <joint name="world_joint" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>
  <link name="base_link"/>"""

JOINT = """  <joint name="joint{k}" type="revolute">
    <parent link="{parent}"/>
    <child link="link{k}"/>
    <origin xyz="{xyz}" rpy="{rpy}"/>
    <axis xyz="{axis}"/>
    <limit lower="-2.5" upper="2.5" effort="{effort}" velocity="3"/>
  </joint>
  <link name="link{k}">
    <inertial>
      <origin xyz="{com}" rpy="{inertial_rpy}"/>
      <mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>
    </inertial>
  </link>"""

FOOTER = """  <joint name="tool0_joint" type="fixed">
    <parent link="link{n}"/>
    <child link="tool0"/>
    <origin xyz="0.01 0 0.05" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
"""


def _text(values):
    return ' '.join(f'{value:.6g}' for value in values)


def arm_urdf(n_joints):
    """
    Return the URDF text of an ``n_joints``-joint 3-D serial arm (deterministic).

    Link k (1-based) is a box of 0.25 × 0.06 × 0.05 m scaled by 0.9^(k−1), of mass
    3 kg · 0.85^(k−1); its joint origin sits about one link length along the parent's x
    with offsets in y and z and a small turn.
    """
    parts = [HEADER.format(name=f'arm_{n_joints}_joints')]
    for k in range(1, n_joints + 1):
        scale, mass = 0.9 ** (k - 1), 3.0 * 0.85 ** (k - 1)
        edges = scale * np.array([0.25, 0.06, 0.05])
        moments = mass / 12.0 * np.array([edges[1] ** 2 + edges[2] ** 2,
                                          edges[0] ** 2 + edges[2] ** 2,
                                          edges[0] ** 2 + edges[1] ** 2])
        turn = Rotation.from_euler('xyz', (0.3 * k, -0.2 * k, 0.5 + 0.1 * k)).as_matrix()
        tensor = turn @ np.diag(moments) @ turn.T
        length = 0.0 if k == 1 else 0.25 * 0.9 ** (k - 2)
        phase = 2.0 * math.pi * k / 5.0
        parts.append(JOINT.format(
            k=k, parent='base_link' if k == 1 else f'link{k - 1}',
            xyz=_text((length, 0.03 * math.cos(phase), 0.1 if k == 1 else 0.04 * math.sin(phase))),
            rpy=_text((0.1 * math.sin(phase), 0.15 * math.cos(phase), 0.2 * ((k % 3) - 1))),
            axis=AXES[(k - 1) % len(AXES)], effort=f'{50.0 * scale:.6g}',
            com=_text((0.5 * edges[0], 0.01 * scale, -0.005 * scale)),
            inertial_rpy=_text((0.2, -0.1 if k % 2 else 0.0, 0.3)), mass=f'{mass:.6g}',
            ixx=f'{tensor[0, 0]:.9g}', ixy=f'{tensor[0, 1]:.9g}', ixz=f'{tensor[0, 2]:.9g}',
            iyy=f'{tensor[1, 1]:.9g}', iyz=f'{tensor[1, 2]:.9g}', izz=f'{tensor[2, 2]:.9g}'))
    parts.append(FOOTER.format(n=n_joints))
    return '\n'.join(parts)


def arm_chain(n_joints):
    """Return the :class:`~planar2dof_sim.model.chain.SerialChain` of :func:`arm_urdf`."""
    description = read_urdf(arm_urdf(n_joints), source=f'chain_scaling N={n_joints}')
    return compliant_chain(description, read_compliance('', description.joint_names), GRAVITY)


class _Timed:
    """One chain at a moving state, warmed up, and its right-hand side timed in samples."""

    def __init__(self, n_joints):
        self.n = n_joints
        self.chain = arm_chain(n_joints)
        x = self.chain.initial_state(np.zeros(n_joints))
        self.x = x + 1e-3 * np.random.default_rng(1).standard_normal(x.size)
        self.tau = np.zeros(n_joints)
        self.tau[:2] = (0.1, 0.01)[:n_joints]
        self.xdot = np.empty_like(self.x)
        self.compiled, self.python = [], []
        self.sample(10, 10)   # warm-up: compiled code loaded, caches filled

    def sample(self, calls, python_calls):
        """Add one sample of each figure: CPU µs per call, compiled loop and from Python."""
        chain = self.chain
        start = time.process_time()
        _evaluate(self.x, self.tau, chain.link_parameters, chain.joint_parameters, self.xdot,
                  calls)
        self.compiled.append((time.process_time() - start) / calls * 1e6)
        start = time.process_time()
        for _ in range(python_calls):
            chain.derivative(self.x, self.tau)
        self.python.append((time.process_time() - start) / python_calls * 1e6)


def measure(joint_counts=JOINT_COUNTS, calls=CALLS, repeats=REPEATS,
            python_calls=PYTHON_CALLS):
    """
    Return one row per joint count: (N, compiled µs per call, Python µs per call), medians.

    The samples go round the joint counts ``repeats`` times, so that a busy spell of the
    machine is shared out among them, and count CPU time, not wall time (a wall clock would
    count the time the process spent descheduled on a shared machine).

    :param joint_counts: the N timed, the first one the reference of the ratios
    :param calls: compiled-loop calls per sample; :param python_calls: Python calls per sample
    """
    timed = [_Timed(n) for n in joint_counts]
    for _ in range(repeats):
        for one in timed:
            one.sample(calls, python_calls)
    return [(one.n, statistics.median(one.compiled), statistics.median(one.python))
            for one in timed]


def linear_fit(rows):
    """Return (a, b) [µs] of the least-squares line compiled µs ≈ a + b·N."""
    slope, intercept = np.polyfit([row[0] for row in rows], [row[1] for row in rows], 1)
    return float(intercept), float(slope)


def per_joint_ratios(rows):
    """Return µs per joint at each N over µs per joint at the first N."""
    first = rows[0][1] / rows[0][0]
    return [row[1] / row[0] / first for row in rows]


def table_lines(rows):
    """Return the printed table (Markdown) and the fit, one string per line."""
    reference = rows[0][0]
    lines = [f'| N | µs per call | µs per joint | µs/joint ÷ µs/joint at N = {reference} '
             '| µs per call from Python |', '|---|---|---|---|---|']
    for (n, compiled, python_call), ratio in zip(rows, per_joint_ratios(rows)):
        lines.append(f'| {n} | {compiled:.3f} | {compiled / n:.3f} | {ratio:.2f} '
                     f'| {python_call:.2f} |')
    a, b = linear_fit(rows)
    worst = max(abs(row[1] - (a + b * row[0])) / row[1] for row in rows)
    lines.append('')
    lines.append(f'least-squares fit: cost ≈ {a:.3f} + {b:.3f}·N µs (largest residual '
                 f'{100 * worst:.1f} % of a measured cost); aim: linear in N')
    return lines


def main():
    """Print the table of right-hand-side cost against N."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--joints', default=','.join(map(str, JOINT_COUNTS)),
                        help='comma-separated joint counts (the first is the reference)')
    args = parser.parse_args()
    rows = measure(tuple(int(n) for n in args.joints.split(',')))
    print('right-hand side of an N-joint 3-D URDF arm (default compliance), median µs per '
          'chain_derivative call in a compiled loop; aim: linear in N')
    print('\n'.join(table_lines(rows)))


if __name__ == '__main__':
    main()
