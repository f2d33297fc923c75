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
The node set measured in both layouts: step rate, real-time factor, jitter, CPU, per-step budget.

:usage: ``source scripts/env.sh && python -m bench.node_set_bench [--duration S] [--profile]``

Runs the installed plant, trajectory and two PIDs with the recorder the way the tests do
(harness.node_set), once composed in one process (``container``, launch.sh's default) and
once one process per node (``--separate-processes``), reads the plant's run-complete line
(control steps per wall-clock second, real-time factor) and, in realtime mode, its period
statistics line, and samples every process's CPU time from /proc while the run lasts.

Each target of the issue is printed beside its reference measured in the same run: recorded
lockstep against the round trips per second of the two-process EventsExecutor ping-pong
(bench.dds_pingpong), the realtime factor against 1, the CPU per control step summed over
every process against 0.3 ms. The realtime references are a bare EventsExecutor timer at
the control period in a process of its own (the jitter the executor itself allows on this
machine) and a plain sleep-until-deadline loop under SCHED_FIFO without ROS.

``--profile`` also attaches py-spy to every process of a recorded realtime run and prints the
per-step budget: each process's CPU per step split by where its samples fell (integrator,
message building, DDS write, executor: take, deserialise and wake-up in native code, the
Python of the callbacks, the recorder's bag write). Prints figures, never asserts on time.
Loopback discovery only, ROS_DOMAIN_ID 216 … 220.
"""

import argparse
from pathlib import Path
import re
import subprocess
import sys
import tempfile
import threading
import time

from bench.recorder_throughput import cpu_seconds
from harness.node_set import joint_states, max_error_deg, node_environment, run_node_set
from planar2dof_sim import params
from planar2dof_sim.plant_node import STEPS_PER_SECOND

DOMAIN_LOCKSTEP, DOMAIN_RECORDED, DOMAIN_REALTIME, DOMAIN_TIMER, DOMAIN_PINGPONG = (
    216, 217, 218, 219, 220)


class CpuSampler:
    """
    CPU time each process used from start() until it exited or stop() [s].

    A process's last reading stays once it is gone, so the plant's own count survives its
    exit at the end of the run.
    """

    def __init__(self, processes, period=0.05):
        self.processes = processes
        self.period = period
        self.first, self.last = {}, {}
        self.started = self.stopped = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)

    def start(self):
        """Take the first readings and sample on a thread until stop()."""
        self.started = time.monotonic()
        self._read(self.first)
        self._thread.start()

    def _read(self, into):
        for name, process in list(self.processes.items()):
            try:
                into[name] = cpu_seconds(process.pid)[0]
            except (OSError, IndexError, ValueError):
                pass  # exited: the last reading stands

    def _sample(self):
        while not self._stop.wait(self.period):
            self._read(self.last)

    def stop(self):
        """End sampling; return {name: CPU share of one core over the run [%]}."""
        self._stop.set()
        self._thread.join()
        self.stopped = time.monotonic()
        wall = self.stopped - self.started
        return {name: 100.0 * (self.last.get(name, start) - start) / wall
                for name, start in self.first.items()}


def run(mode='lockstep', duration=10.0, record=False, domain_id=DOMAIN_LOCKSTEP, hog=False,
        composed=False, profile=None):
    """
    Run the node set once; return its figures.

    :param mode: plant.mode: 'lockstep', 'realtime' or 'free_running'
    :param duration: simulated time [s]
    :param record: also run the recorder (every topic)
    :param hog: run a CPU-bound process at normal priority beside the node set
    :param composed: plant, trajectory and PIDs in one process (launch.sh's default)
    :param profile: a :class:`Profiler` to attach to every process once the run started
    :return: dict: steps_per_second, real_time_factor, cpu_percent {node: % of one core},
        cpu_ms_per_step (summed over the node set's processes), periods (realtime modes:
        the plant's period statistics line), command_ages (free_running), and when
        recorded: messages, max_error_deg (max |q_des − q| per joint over the bag)
    :raises RuntimeError: a node failed or the plant did not complete the run
    """
    samplers = []
    hogs = []

    def sample(processes, _common, _env, _logs):
        if hog:
            hogs.append(subprocess.Popen([sys.executable, '-c', 'while True: pass']))
        samplers.append(CpuSampler(processes))
        samplers[0].start()
        if profile is not None:
            profile.start(processes)

    with tempfile.TemporaryDirectory(prefix='node_set_bench_') as tmp:
        try:
            bag, codes, logs = run_node_set(
                Path(tmp), domain_id, ['-p', f'run_duration:={duration}', '-p',
                                       f'plant.mode:={mode}'],
                during=sample, timeout=60.0 + 200.0 * duration, record=record,
                composed=composed)
        finally:
            for process in hogs:
                process.kill()
                process.wait()
        cpu = samplers[0].stop() if samplers else {}
        plant_log = (logs / 'plant.log').read_text()
        if any(codes.values()) or 'run complete' not in plant_log:
            raise RuntimeError(f'node set failed: exit codes {codes}\n{plant_log[-2000:]}')
        figures = {'cpu_percent': cpu, 'codes': codes}
        rate = re.search(STEPS_PER_SECOND + r' ([\d.]+), real-time factor ([\d.]+)', plant_log)
        figures['steps_per_second'] = float(rate.group(1))
        figures['real_time_factor'] = float(rate.group(2))
        wall = samplers[0].stopped - samplers[0].started
        figures['wall'] = wall
        steps = round(duration / params.SCHEMA['control_period'].default)
        figures['cpu_ms_per_step'] = sum(cpu.values()) / 100.0 * wall / steps * 1e3
        periods = re.search(r'realtime periods: .*', plant_log)
        figures['periods'] = periods.group(0) if periods else None
        ages = re.search(r'command age \[control periods\]: .*', plant_log)
        figures['command_ages'] = ages.group(0) if ages else None
        if record:
            summary = re.search(r'recorded (\d+) messages', (logs / 'recorder.log').read_text())
            figures['messages'] = int(summary.group(1))
            figures['max_error_deg'] = max_error_deg(joint_states(bag),
                                                     params.load(overrides={
                                                         'run_duration': duration}))
    return figures


TIMER_SCRIPT = """
import sys
import time

import rclpy
from planar2dof_sim.node_main import make_executor
from planar2dof_sim.pacing import PeriodStatistics
period, count = float(sys.argv[1]), int(sys.argv[2])
rclpy.init()
node = rclpy.create_node('timer_reference')
clock = PeriodStatistics(count)
node.create_timer(period, lambda: clock.tick(time.monotonic()))
executor = make_executor()
executor.add_node(node)
while clock.count < count + 1:
    executor.spin_once(timeout_sec=0.1)
print(clock.summary(period))
"""


def timer_reference(period=1e-3, seconds=5.0, domain_id=DOMAIN_TIMER):
    """
    Return the period statistics line of a bare EventsExecutor timer (its own process).

    :param period: timer period [s]
    :param seconds: how long to measure [s]
    """
    return _period_line(TIMER_SCRIPT, period, seconds, env=node_environment(domain_id))


SLEEP_LOOP_SCRIPT = """
import os
import sys
import time

from planar2dof_sim.pacing import PeriodStatistics
period, count, priority = float(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
try:
    os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    policy = f'SCHED_FIFO {priority}'
except OSError:
    policy = 'normal scheduler (SCHED_FIFO refused)'
clock = PeriodStatistics(count)
deadline = time.monotonic()
while clock.count < count + 1:
    delay = deadline - time.monotonic()
    if delay > 0:
        time.sleep(delay)
    clock.tick(time.monotonic())
    deadline += period
print(clock.summary(period) + f' ({policy})')
"""


def sleep_loop_reference(period=1e-3, seconds=5.0, priority=50):
    """
    Return the period statistics line of a plain sleep-until-deadline loop (no ROS at all).

    The machine's own wake-up jitter: a thread under SCHED_FIFO ``priority`` that sleeps to
    absolute deadlines ``period`` apart, as a cyclictest-style loop does.

    :param period: loop period [s]
    :param seconds: how long to measure [s]
    """
    return _period_line(SLEEP_LOOP_SCRIPT, period, seconds, str(priority))


def _period_line(script, period, seconds, *arguments, env=None):
    """Run a reference script (argv: period, count, arguments); return its first line."""
    count = int(round(seconds / period))
    out = subprocess.run([sys.executable, '-c', script, str(period), str(count), *arguments],
                         env=env, capture_output=True, text=True,
                         timeout=60.0 + 3.0 * seconds, check=True).stdout
    return out.splitlines()[0]


def within_share(line):
    """Return the share of periods within ±10 % [%] from a period statistics line."""
    return float(re.search(r'([\d.]+) % within', line).group(1))


#: Where a py-spy sample fell, first match wins: (budget line, patterns in its stack).
CATEGORIES = (
    ('integrator', ('planar2dof_sim/integrator/',)),
    ('message building', ('planar2dof_sim/messages.py', 'planar2dof_sim/markers.py',
                          'planar2dof_sim/cdr.py', 'ChainOutputs', 'outputs (')),
    ('DDS write (publish)', ('Publisher.publish',)),
    ('recorder: bag write', ('planar2dof_sim/bag/writer.py',)),
    ('recorder: take pending', ('_take_pending',)),
)
#: Samples whose innermost frame is the spin loop itself: native executor work.
EXECUTOR = 'executor (native: wait, take, deserialise, dispatch)'


class Profiler:
    """
    py-spy on every process of a run; :meth:`budget` splits their CPU by :data:`CATEGORIES`.

    :param seconds: how long each process is sampled [s of wall time]
    :param rate: samples per second (low: py-spy itself takes CPU on a 2-core machine)
    """

    def __init__(self, folder, seconds=5.0, rate=100):
        self.folder = Path(folder)
        self.seconds, self.rate = seconds, rate
        self._spies = {}

    def start(self, processes):
        """Attach py-spy to each process (idle samples left out: CPU time only)."""
        for name, process in processes.items():
            self._spies[name] = subprocess.Popen(
                ['py-spy', 'record', '--pid', str(process.pid), '--rate', str(self.rate),
                 '--duration', str(self.seconds), '--format', 'raw', '--nonblocking',
                 '-o', str(self.folder / f'{name}.txt')],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

    def shares(self):
        """Return {process: {category: share of its samples}} once every py-spy ended."""
        result = {}
        for name, spy in self._spies.items():
            spy.wait(timeout=60.0 + self.seconds)
            counts, total = {}, 0
            path = self.folder / f'{name}.txt'
            for line in path.read_text().splitlines() if path.exists() else ():
                stack, _, count = line.rpartition(' ')
                category = next((label for label, patterns in CATEGORIES
                                 if any(pattern in stack for pattern in patterns)), None)
                if category is None:
                    innermost = stack.rsplit(';', 1)[-1]
                    category = (EXECUTOR if innermost.startswith('bounded_spin') else
                                'Python of the callbacks')
                counts[category] = counts.get(category, 0) + int(count)
                total += int(count)
            result[name] = {label: n / total for label, n in counts.items()} if total else {}
        return result


def budget_lines(figures, shares, steps):
    """
    Return the per-step budget table: each process's CPU per step, split by category [µs].

    :param figures: a :func:`run` result (its cpu_percent and wall time per step)
    :param shares: :meth:`Profiler.shares`
    :param steps: control steps of the run
    """
    wall = figures['wall']
    lines = ['| process | CPU per step [µs] | where it goes (py-spy samples) |', '|---|---|---|']
    for name, percent in figures['cpu_percent'].items():
        per_step = percent / 100.0 * wall / steps * 1e6
        split = ', '.join(f'{label} {share * per_step:.0f}' for label, share in sorted(
            shares.get(name, {}).items(), key=lambda item: -item[1]))
        lines.append(f'| {name} | {per_step:.0f} | {split} |')
    lines.append(f'| all | {figures["cpu_ms_per_step"] * 1e3:.0f} | |')
    return lines


def figure_line(name, figures):
    """Return one run's figures as a line, with its tracking error and period statistics."""
    cpu = ', '.join(f'{node} {share:.0f} %' for node, share in figures['cpu_percent'].items())
    lines = [f'{name}: {figures["steps_per_second"]:.0f} steps/s, real-time factor '
             f'{figures["real_time_factor"]:.3f}; CPU {cpu}, '
             f'{figures["cpu_ms_per_step"]:.3f} ms per step summed']
    if 'max_error_deg' in figures:
        lines.append('  max tracking error ' + ' / '.join(f'{e:.4f}°'
                                                          for e in figures['max_error_deg']))
    lines += [f'  {line}' for line in (figures['periods'], figures['command_ages']) if line]
    return '\n'.join(lines)


def main():
    """Print the node set's figures in both layouts, calm and beside a busy core, vs targets."""
    from bench.dds_pingpong import round_trips_per_second
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--duration', type=float, default=10.0, help='simulated time [s]')
    parser.add_argument('--profile', action='store_true',
                        help='also the per-step budget of a recorded realtime run (py-spy)')
    args = parser.parse_args()
    steps = round(args.duration / params.SCHEMA['control_period'].default)
    pingpong = round_trips_per_second('events', domain_id=DOMAIN_PINGPONG)
    print(f'reference: two-process EventsExecutor ping-pong {pingpong:.0f} round trips/s')
    targets = []
    for layout, composed in (('composed', True), ('separate processes', False)):
        lockstep = run(record=True, domain_id=DOMAIN_RECORDED, composed=composed,
                       duration=args.duration)
        print(figure_line(f'{layout}, lockstep + recorder', lockstep))
        calm = run(mode='realtime', record=True, domain_id=DOMAIN_REALTIME, composed=composed,
                   duration=args.duration)
        print(figure_line(f'{layout}, realtime + recorder', calm))
        busy = run(mode='realtime', record=True, hog=True, domain_id=DOMAIN_REALTIME,
                   composed=composed, duration=args.duration)
        print(figure_line(f'{layout}, realtime + recorder, busy core', busy))
        targets += [
            (f'{layout}: lockstep recorded / ping-pong', lockstep['steps_per_second'] / pingpong,
             '>= 1.0'),
            (f'{layout}: lockstep recorded [steps/s]', lockstep['steps_per_second'], '>= 3000'),
            (f'{layout}: realtime factor, calm', calm['real_time_factor'], '>= 0.99'),
            (f'{layout}: realtime factor, busy core', busy['real_time_factor'], '>= 0.95'),
            (f'{layout}: steps within ±10 % of deadline, busy core [%]',
             within_share(busy['periods']), '>= 99'),
            (f'{layout}: CPU per step, all processes, realtime [ms]', calm['cpu_ms_per_step'],
             '<= 0.3')]
    print('\n| figure | measured | target |\n|---|---|---|')
    for figure, value, target in targets:
        print(f'| {figure} | {value:.3g} | {target} |')
    if args.profile:
        with tempfile.TemporaryDirectory(prefix='node_set_profile_') as folder:
            profiler = Profiler(folder, seconds=min(5.0, 0.5 * args.duration))
            figures = run(mode='realtime', record=True, domain_id=DOMAIN_REALTIME,
                          composed=True, duration=args.duration, profile=profiler)
            print(f'\nper-step budget, composed, realtime + recorder '
                  f'(real-time factor {figures["real_time_factor"]:.3f}):')
            print('\n'.join(budget_lines(figures, profiler.shares(), steps)))
    print(f'bare EventsExecutor timer: {timer_reference()}')
    print(f'sleep loop, no ROS: {sleep_loop_reference()}')


if __name__ == '__main__':
    main()
