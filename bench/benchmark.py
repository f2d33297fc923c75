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
The performance benchmark: ten figures, each beside a reference measured in the same run.

:usage: ``./scripts/benchmark.sh [--duration S]`` (set-up, MuJoCo, then this script)

1. Plant right-hand side [µs per evaluation]: the compiled flexible model against MuJoCo's
   ``mj_forward`` of the equivalent model (bench.mujoco_reference).
2. Offline maneuver [s of wall time for the paper's 10 s]: the fastest integrator method
   that keeps the joint angles within 1e-5 rad of a tight-tolerance run, against the MuJoCo
   model (RK4 at 100 µs) under the same PID and trajectory at 1 ms; the largest joint-angle
   difference between the two models is printed too.
3. Closed loop over DDS [control steps per s]: the lockstep node set (plant, trajectory,
   two PIDs, separate processes) against an rclpy ping-pong between two processes with the
   same messages, QoS and executor (bench.dds_pingpong); also its real-time factor.
4. Free-running mode [share of periods within ±10 % of 1 ms]: the plant's timer in the
   running node set against a bare timer of the same executor in an otherwise idle process,
   and a plain sleep-until-deadline loop under SCHED_FIFO without ROS (the machine's own
   limit); the rate, p50 / p99 periods, command ages and CPU per node are printed beside.
5. Recorder [messages per s with 0 drops]: the recorder alone against the rate the node
   set produces when it is recorded (bench.recorder_throughput).
6. Realtime, recorded as launch.sh records it [real-time factor, max tracking error]: the
   paced realtime mode and the free-running one, calm and beside a CPU-bound process at
   normal priority, against lockstep's tracking error (the offline loop's).
7. CPU per control step summed over the node set's processes [ms], in the calm recorded
   realtime runs, against one control period.
8. Right-hand side of an N-joint 3-D URDF arm (bench.chain_scaling) [µs per joint]: at
   N = 12 against N = 2 (aim: linear in N, a ratio near 1); the whole table and the
   least-squares line a + b·N are printed beside.
9. Offline 10 s closed loop of the six-joint 3-D test arm [s]: DOPRI5 at the default
   tolerances against the equivalent MuJoCo model (bench.mujoco_compliant) at the fastest
   integrator and timestep within 1e-5 rad of our tight-tolerance run; their agreement is
   printed too.
10. Studies [s of wall time]: a Monte Carlo sweep of the 10 s maneuver (1000 samples) on the
    Dask engine with one worker per core, against the same sweep of the MuJoCo model
    through the same engine (bench.sweep_bench).

Prints figures; never asserts on time (the machine is noisy: only the ratios of one run
count). Loopback discovery only, ROS_DOMAIN_ID 200 … 219.
"""

import argparse
import statistics

from bench import bench_core, chain_scaling, dds_pingpong, mujoco_compliant, mujoco_reference
from bench import node_set_bench, recorder_throughput, sweep_bench
import numpy as np
from planar2dof_sim import assembly, closed_loop, params

#: Methods tried for the offline maneuver (METHOD or METHOD@max_step); the fastest within
#: bench_core.ANGLE_BOUND of the tight run wins. RK4's default max_step is 1.25e-4 s.
MANEUVER_METHODS = ('DOPRI5', 'RK4', 'RK4@1e-4')

#: Runs of each offline measurement: the shortest maneuver counts (the others met a busier
#: machine).
REPEATS = 3
#: Runs of each node-set measurement and its reference, alternated: the median counts. The
#: lockstep rate alone ranged 0.45–0.58 of the ping-pong over three pairs of about 20 s.
NODE_SET_REPEATS = 5
#: Runs of each recorded realtime measurement: the median real-time factor counts.
REALTIME_REPEATS = 3


class Table:
    """Rows of figure, project, reference, ratio, target; printed at the end."""

    def __init__(self):
        self.rows = []
        self.notes = []

    def add(self, figure, project, reference, ratio, target):
        """Add one row (numbers already formatted)."""
        self.rows.append((figure, project, reference, ratio, target))
        print(f'  {figure}: {project} vs {reference} → {ratio} (target {target})', flush=True)

    def note(self, text):
        """Add a line printed under the table."""
        self.notes.append(text)
        print(f'  {text}', flush=True)

    def markdown(self):
        """Return the table as Markdown (the README's Performance table)."""
        lines = ['| figure | planar2dof_sim | reference | ratio | target |',
                 '|---|---|---|---|---|']
        lines += ['| ' + ' | '.join(row) + ' |' for row in self.rows]
        return '\n'.join(lines + [''] + [f'- {note}' for note in self.notes])


def offline(values, table):
    """Figures 1 and 2: right-hand side and offline maneuver against MuJoCo."""
    arm = mujoco_reference.build_model(values)
    ours_us, compiled_us = bench_core.rhs_microseconds(values)
    mujoco_us = mujoco_reference.rhs_microseconds(arm)
    table.add('1. right-hand side [µs/eval], called from Python', f'{ours_us:.2f}',
              f'{mujoco_us:.2f} (MuJoCo mj_forward)', f'{ours_us / mujoco_us:.2f}', 'none set')
    stage_us = mujoco_reference.rk4_stage_microseconds(arm)
    table.add('1. right-hand side [µs/eval], inside the integrator', f'{compiled_us:.2f}',
              f'{stage_us:.2f} (MuJoCo RK4 stage)', f'{compiled_us / stage_us:.2f}', 'none set')
    reference = bench_core.reference_values(values, 'compiled')
    _, reference_q = bench_core.flexible_maneuver(reference)
    best = None
    for spec in MANEUVER_METHODS:
        runs = [bench_core.flexible_maneuver(bench_core.method_values(values, spec))
                for _ in range(REPEATS)]
        wall, q = min(run[0] for run in runs), runs[0][1]  # reruns are bit-identical
        error = float(np.max(np.abs(q - reference_q)))
        table.note(f'offline {spec}: {wall:.3f} s, max |Δθ| {error:.1e} rad against '
                   f'{reference["integrator.method"]} rtol {reference["integrator.rtol"]:g}')
        if error < bench_core.ANGLE_BOUND and (best is None or wall < best[1]):
            best = (spec, wall, error, q)
    mujoco_runs = [mujoco_reference.run_maneuver(values, arm) for _ in range(REPEATS)]
    mujoco_wall = min(run[0] for run in mujoco_runs)
    difference = float(np.max(np.abs(mujoco_runs[0][2] - reference_q)))
    if best is None:
        table.add('2. offline maneuver [s]', 'no method within 1e-5 rad', f'{mujoco_wall:.3f}',
                  '-', '≤ 0.5')
        return
    spec, wall, error, _ = best
    table.add(f'2. offline {values["run_duration"]:g} s maneuver [s]',
              f'{wall:.3f} ({spec}, {error:.0e} rad)', f'{mujoco_wall:.3f} (MuJoCo RK4 100 µs)',
              f'{wall / mujoco_wall:.2f}', '≤ 0.5')
    table.note(f'MuJoCo and flexible model joint angles differ by at most {difference:.1e} rad')


def urdf_arms(values, table):
    """Figures 8 and 9: the right-hand side against N, a 6-joint 3-D arm against MuJoCo."""
    rows = chain_scaling.measure()
    first, last = rows[0], rows[-1]
    ratio = chain_scaling.per_joint_ratios(rows)[-1]
    table.add(f'8. right-hand side of an N-joint 3-D URDF arm [µs/joint], N = {last[0]}',
              f'{last[1] / last[0]:.3f}', f'{first[1] / first[0]:.3f} (N = {first[0]})',
              f'{ratio:.2f}', '≈ 1 (linear in N)')
    a, b = chain_scaling.linear_fit(rows)
    table.note('right-hand side [µs per call] at N = '
               + ', '.join(f'{n}: {compiled:.3f}' for n, compiled, _ in rows)
               + f'; least-squares fit {a:.3f} + {b:.3f}·N µs')
    duration = values['run_duration']
    result = mujoco_compliant.compare(duration=duration)
    for line in mujoco_compliant.candidate_lines(result):
        table.note(f'6-joint arm, MuJoCo {line} against our DOPRI5 rtol '
                   f'{mujoco_compliant.TIGHT["integrator.rtol"]:g}')
    if result['mujoco'] is None:
        table.add(f'9. offline {duration:g} s, 6-joint 3-D arm [s]', f'{result["ours_wall"]:.3f}',
                  f'no MuJoCo candidate within {bench_core.ANGLE_BOUND:g} rad', '-', '≤ 0.5')
        return
    integrator, timestep = result['mujoco']
    table.add(f'9. offline {duration:g} s, 6-joint 3-D arm [s]',
              f'{result["ours_wall"]:.3f} (DOPRI5, {result["ours_error"]:.0e} rad)',
              f'{result["mujoco_wall"]:.3f} (MuJoCo {integrator} {timestep * 1e6:g} µs)',
              f'{result["ours_wall"] / result["mujoco_wall"]:.2f}', '≤ 0.5')
    cpu_ratio = result['ours_cpu'] / result['mujoco_cpu']
    table.note(f'6-joint arm: CPU time ours {result["ours_cpu"]:.3f} s, MuJoCo '
               f'{result["mujoco_cpu"]:.3f} s: ratio {cpu_ratio:.2f}')
    table.note(f'6-joint arm: MuJoCo and flexible model joint angles differ by at most '
               f'{result["agreement"]:.1e} rad')
    integrator, timestep, wall, _, error = result['accurate']
    table.note(f'6-joint arm at equal accuracy: MuJoCo {integrator} {timestep * 1e6:g} µs '
               f'({error:.1e} rad) {wall:.3f} s, ratio {result["ours_wall"] / wall:.2f}')


def closed_loop_over_dds(values, table):
    """Figures 3 to 5: lockstep, realtime and recorder."""
    duration = values['run_duration']
    # Alternated, so that a busy spell of the shared machine hits project and reference alike;
    # medians over the runs.
    pingpongs, lockstep_runs = [], []
    for _ in range(NODE_SET_REPEATS):
        pingpongs.append(dds_pingpong.round_trips_per_second('events'))
        lockstep_runs.append(node_set_bench.run('lockstep', duration))
    pingpong = statistics.median(pingpongs)
    lockstep = sorted(lockstep_runs,
                      key=lambda run: run['steps_per_second'])[NODE_SET_REPEATS // 2]
    rates = ', '.join(f'{run["steps_per_second"]:.0f}' for run in lockstep_runs)
    table.add('3. lockstep closed loop [steps/s]', f'{lockstep["steps_per_second"]:.0f}',
              f'{pingpong:.0f} (ping-pong round trips/s)',
              f'{lockstep["steps_per_second"] / pingpong:.2f}', '≥ 0.5')
    table.add('3. lockstep real-time factor', f'{lockstep["real_time_factor"]:.2f}', '1',
              f'{lockstep["real_time_factor"]:.2f}', '≥ 1')
    table.note(f'lockstep runs: {rates} steps/s; ping-pong runs: '
               + ', '.join(f'{rate:.0f}' for rate in pingpongs) + ' round trips/s (medians '
               'in the table)')
    cpu = ', '.join(f'{node} {share:.0f} %' for node, share in lockstep['cpu_percent'].items())
    table.note(f'lockstep CPU per node (% of one core, median run): {cpu}')

    bare_runs, sleep_runs, realtime_runs = [], [], []
    for _ in range(NODE_SET_REPEATS):
        bare_runs.append(node_set_bench.timer_reference())
        sleep_runs.append(node_set_bench.sleep_loop_reference())
        realtime_runs.append(node_set_bench.run('free_running', duration,
                                                domain_id=node_set_bench.DOMAIN_REALTIME))
    share = statistics.median(node_set_bench.within_share(run['periods'])
                              for run in realtime_runs)
    bare = statistics.median(node_set_bench.within_share(line) for line in bare_runs)
    table.add('4. free-running periods within ±10 % of 1 ms [%]', f'{share:.1f}',
              f'{bare:.1f} (bare EventsExecutor timer)', f'{share / max(bare, 1e-9):.2f}',
              '≥ 99 %')
    for run in realtime_runs:
        table.note(f'free-running plant: {run["periods"]}; {run["command_ages"]}')
    for line in bare_runs:
        table.note(f'bare timer: {line}')
    for line in sleep_runs:
        table.note(f'sleep loop without ROS: {line}')
    sleep = statistics.median(node_set_bench.within_share(line) for line in sleep_runs)
    table.note(f'periods within ±10 %, medians: plant {share:.1f} %, bare EventsExecutor timer '
               f'{bare:.1f} %, sleep loop without ROS {sleep:.1f} % (the limit of the machine)')
    cpu = ', '.join(f'{node} {share:.0f} %'
                    for node, share in realtime_runs[0]['cpu_percent'].items())
    table.note(f'free-running CPU per node (% of one core, first run): {cpu}')

    recorded = node_set_bench.run('lockstep', duration, record=True,
                                  domain_id=node_set_bench.DOMAIN_RECORDED)
    wall = assembly.step_count(values) / recorded['steps_per_second']
    produced = recorded['messages'] / wall
    sustained, _ = recorder_throughput.max_sustained_rate(start=4000.0)
    table.add('5. recorder [messages/s, 0 drops]', f'{sustained:.0f}',
              f'{produced:.0f} (node set recorded, {recorded["steps_per_second"]:.0f} steps/s)',
              f'{sustained / produced:.1f}', '≥ 5')
    realtime_modes(values, table)


def realtime_modes(values, table):
    """Figures 6 and 7: the realtime modes recorded, calm and beside a busy core; CPU."""
    duration = values['run_duration']
    lockstep_error = np.degrees(closed_loop.run(values).tracking_error()[0])
    reference = ' / '.join(f'{e:.4f}°' for e in lockstep_error)
    calm_cpu = []
    for mode, hog, target in (('realtime', False, '≥ 0.95'), ('realtime', True, '≥ 0.6'),
                              ('free_running', False, 'none set'),
                              ('free_running', True, 'none set')):
        runs = [node_set_bench.run(mode, duration, record=True, hog=hog,
                                   domain_id=node_set_bench.DOMAIN_REALTIME)
                for _ in range(REALTIME_REPEATS)]
        run = sorted(runs, key=lambda r: r['real_time_factor'])[REALTIME_REPEATS // 2]
        where = 'beside a busy core' if hog else 'calm'
        error = ' / '.join(f'{e:.4f}°' for e in run['max_error_deg'])
        table.add(f'6. {mode} recorded, {where}: real-time factor; max error θ1 / θ2',
                  f'{run["real_time_factor"]:.2f}; {error}', f'1; {reference} (lockstep)',
                  f'{run["real_time_factor"]:.2f}', target)
        table.note(f'{mode} {where}: real-time factors '
                   + ', '.join(f'{r["real_time_factor"]:.3f}' for r in runs)
                   + '; max errors ' + ', '.join(
                       '/'.join(f'{e:.3f}' for e in r['max_error_deg']) for r in runs)
                   + ' deg' + (f'; {run["command_ages"]}' if run['command_ages'] else ''))
        if mode == 'realtime' and not hog:
            calm_cpu = runs
    cpu = statistics.median(run['cpu_ms_per_step'] for run in calm_cpu)
    period_ms = values['control_period'] * 1e3
    table.add('7. CPU per control step, all processes [ms]', f'{cpu:.2f}',
              f'{period_ms:g} (one control period)', f'{cpu / period_ms:.2f}', '≤ 0.5')
    shares = ', '.join(f'{node} {share:.0f} %'
                       for node, share in calm_cpu[0]['cpu_percent'].items())
    table.note(f'recorded realtime CPU per node (% of one core, first calm run): {shares}')


def studies(samples, table):
    """Figure 10: the sweep of ``samples`` maneuvers on the engine, ours and MuJoCo's."""
    figures = sweep_bench.measure(samples)
    table.add(f'10. sweep of {samples} × 10 s maneuvers, {figures["workers"]} workers [s]',
              f'{figures["ours"]:.1f}', f'{figures["mujoco"]:.1f} (MuJoCo, same engine)',
              f'{figures["ours"] / figures["mujoco"]:.3f}',
              f'≤ {sweep_bench.GOAL_RATIO:g}; ≤ {sweep_bench.GOAL_SECONDS:g} s')
    for line in sweep_bench.lines(figures)[4:]:
        table.note('sweep: ' + line.strip())


def main():
    """Run every figure and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--duration', type=float, default=10.0,
                        help='simulated time of every run [s] (the paper: 10)')
    parser.add_argument('--sweep-samples', type=int, default=1000,
                        help='samples of the studies figure (10)')
    args = parser.parse_args()
    values = params.load(overrides={'run_duration': args.duration})
    table = Table()
    print('offline (one process, no DDS)', flush=True)
    offline(values, table)
    print('studies (Dask engine, local cluster)', flush=True)
    studies(args.sweep_samples, table)
    print('node set over DDS (separate processes)', flush=True)
    closed_loop_over_dds(values, table)
    print('URDF arms (one process, no DDS)', flush=True)
    urdf_arms(values, table)
    print()
    print(table.markdown())


if __name__ == '__main__':
    main()
