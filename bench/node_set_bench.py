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
The node set as separate processes, measured: step rate, real-time factor, jitter, CPU.

:usage: ``source scripts/env.sh && python -m bench.node_set_bench [--duration S]``

Runs the installed plant, trajectory and two PIDs (and optionally the recorder) the way the
tests do (harness.node_set), reads the plant's run-complete line (control steps per
wall-clock second, real-time factor) and, in realtime mode, its period statistics line, and
samples every process's CPU time from /proc while the run lasts. The realtime references
are a bare EventsExecutor timer at the control period in a process of its own (the jitter
the executor itself allows on this machine) and a plain sleep-until-deadline loop under
SCHED_FIFO without ROS (the machine's own wake-up jitter). Prints figures, never asserts
on time. Loopback discovery only, ROS_DOMAIN_ID 216 … 219.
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

DOMAIN_LOCKSTEP, DOMAIN_RECORDED, DOMAIN_REALTIME, DOMAIN_TIMER = 216, 217, 218, 219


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


def run(mode='lockstep', duration=10.0, record=False, domain_id=DOMAIN_LOCKSTEP, hog=False):
    """
    Run the node set once; return its figures.

    :param mode: plant.mode: 'lockstep', 'realtime' or 'free_running'
    :param duration: simulated time [s]
    :param record: also run the recorder (every topic)
    :param hog: run a CPU-bound process at normal priority beside the node set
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

    with tempfile.TemporaryDirectory(prefix='node_set_bench_') as tmp:
        try:
            bag, codes, logs = run_node_set(
                Path(tmp), domain_id, ['-p', f'run_duration:={duration}', '-p',
                                       f'plant.mode:={mode}'],
                during=sample, timeout=60.0 + 200.0 * duration, record=record)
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


def main():
    """Print the node set's figures in each mode, calm and beside a busy core."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--duration', type=float, default=10.0, help='simulated time [s]')
    args = parser.parse_args()
    for name, kwargs in (('lockstep', {}),
                         ('lockstep + recorder', {'record': True,
                                                  'domain_id': DOMAIN_RECORDED}),
                         ('realtime + recorder', {'mode': 'realtime', 'record': True,
                                                  'domain_id': DOMAIN_REALTIME}),
                         ('realtime + recorder, busy core', {
                             'mode': 'realtime', 'record': True, 'hog': True,
                             'domain_id': DOMAIN_REALTIME}),
                         ('free_running + recorder', {'mode': 'free_running', 'record': True,
                                                      'domain_id': DOMAIN_REALTIME})):
        figures = run(duration=args.duration, **kwargs)
        cpu = ', '.join(f'{node} {share:.0f} %' for node, share in figures['cpu_percent'].items())
        print(f'{name}: {figures["steps_per_second"]:.0f} steps/s, real-time factor '
              f'{figures["real_time_factor"]:.3f}; CPU {cpu}, '
              f'{figures["cpu_ms_per_step"]:.2f} ms per step summed')
        if 'max_error_deg' in figures:
            print('  max tracking error ' + ' / '.join(f'{e:.4f}°'
                                                       for e in figures['max_error_deg']))
        for line in (figures['periods'], figures['command_ages']):
            if line:
                print(f'  {line}')
    print(f'bare EventsExecutor timer: {timer_reference()}')
    print(f'sleep loop, no ROS: {sleep_loop_reference()}')


if __name__ == '__main__':
    main()
