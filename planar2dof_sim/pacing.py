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
Wall-clock pacing of the plant and what it measures (no ROS).

A paced plant (``plant.mode`` realtime) may take step k → k + 1 once it holds every live
joint's command for step k and the wall-clock deadline of step k + 1 has passed
(:class:`StepClock`). A plant that fell behind (the node set answered late)
may catch up at most :data:`CATCH_UP_STEPS` steps as fast as the answers come; past that
the lost wall time stays lost, so sim time falls behind wall time (real-time factor
below 1) instead of the plant bursting to make it up.
"""

import numpy as np

#: Missed deadlines a paced plant may still catch up on [control steps]: enough to absorb
#: one late wake-up of a few periods, few enough that no burst of steps follows a stall.
CATCH_UP_STEPS = 20


class StepClock:
    """
    The wall-clock deadlines of a paced plant, with a bounded catch-up.

    The deadline of step k is ``start + k · period``. A timer wakes the plant about then,
    but the deadlines come from the clock, not from counting the timer's callbacks: a
    callback that comes late, or one the timer skipped, loses no step.

    :param start: wall time of step 0 [s]
    :param period: wall time per control step [s]
    :param catch_up_steps: missed deadlines that may still be caught up [control steps]
    """

    #: Share of a period a deadline may be met early (the timer's wake-up granularity).
    EARLY = 0.02

    def __init__(self, start, period, catch_up_steps=CATCH_UP_STEPS):
        self.start = start
        self.period = period
        self.catch_up_steps = catch_up_steps
        self.forgiven = 0.0

    def due(self, step, now):
        """
        Return whether step ``step`` → ``step`` + 1 may be taken at wall time ``now`` [s].

        A plant more than :attr:`catch_up_steps` periods behind the deadline has the excess
        forgiven (added to :attr:`forgiven` [s]): it goes on from now at the same pace.
        """
        late = now - (self.start + (step + 1 - self.EARLY) * self.period)
        if late < 0.0:
            return False
        excess = late - self.catch_up_steps * self.period
        if excess > 0.0:
            self.start += excess
            self.forgiven += excess
        return True


class RateMeter:
    """
    Real-time factor of a run: sim time per wall time, overall and over the last interval.

    :param start: wall time the run's stepping started [s]
    """

    def __init__(self, start):
        self.start = start
        self._mark = (start, 0.0)

    def overall(self, now, sim_time):
        """Return sim time / wall time since the start [s/s]."""
        wall = now - self.start
        return sim_time / wall if wall > 0.0 else 0.0

    def recent(self, now, sim_time):
        """Return sim time / wall time since the previous call (or the start) [s/s]."""
        wall0, sim0 = self._mark
        self._mark = (now, sim_time)
        return (sim_time - sim0) / (now - wall0) if now > wall0 else 0.0


class PeriodStatistics:
    """
    Wall-clock start of every paced or free-running step, for the period and its jitter.

    :param capacity: most steps recorded (preallocated: nothing is allocated per step)
    """

    def __init__(self, capacity):
        self._starts = np.empty(capacity + 1)
        self.count = 0

    def tick(self, now):
        """Note the start of one step at monotonic time ``now`` [s]."""
        if self.count < self._starts.size:
            self._starts[self.count] = now
            self.count += 1

    def periods(self):
        """Return the wall time between consecutive step starts [s]."""
        return np.diff(self._starts[:self.count])

    def summary(self, period):
        """
        Return one line: achieved rate, period p50 / p99 and the share within ±10 %.

        :param period: the wall-clock period the plant aims at [s]
        """
        periods = self.periods()
        if periods.size == 0:
            return 'realtime periods: none measured'
        p50, p99 = np.percentile(periods, [50, 99])
        within = np.mean(np.abs(periods - period) <= 0.1 * period) * 100.0
        return (f'realtime periods: {periods.size} measured, rate {1.0 / periods.mean():.1f} Hz, '
                f'p50 {p50 * 1e3:.3f} ms, p99 {p99 * 1e3:.3f} ms, {within:.1f} % within '
                f'±10 % of {period * 1e3:g} ms')


class CommandAges:
    """
    Age of every applied command of a free-running plant, per joint [control steps].

    The age of a command applied over step k is k minus the step of the state it answered
    (0: it answered the state just before; -1: the joint had no command yet).

    :param capacity: most steps recorded (preallocated)
    :param joint_names: joints in chain order
    """

    def __init__(self, capacity, joint_names):
        self.joint_names = list(joint_names)
        self._ages = np.empty((capacity, len(self.joint_names)), dtype=np.int64)
        self.count = 0

    def note(self, ages):
        """Record the ages of one step's commands [control steps]."""
        if self.count < self._ages.shape[0]:
            self._ages[self.count] = ages
            self.count += 1

    def statistics(self):
        """Return {joint: (mean, p99, max)} of the ages of commands received [steps]."""
        stats = {}
        for j, name in enumerate(self.joint_names):
            ages = self._ages[:self.count, j]
            ages = ages[ages >= 0]
            stats[name] = ((float(ages.mean()), float(np.percentile(ages, 99)), int(ages.max()))
                           if ages.size else (None, None, None))
        return stats

    def summary(self):
        """Return one line: mean, p99 and max command age per joint [control periods]."""
        parts = [f'{name} mean {mean:.2f}, p99 {p99:g}, max {top}' if mean is not None
                 else f'{name} no command' for name, (mean, p99, top)
                 in self.statistics().items()]
        return 'command age [control periods]: ' + '; '.join(parts)
