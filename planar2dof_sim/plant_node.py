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
``plant``: owns the model state and the simulation clock; publishes what the arm does.

Three ways to step (``plant.mode``; the README's modes table says what each guarantees):

- lockstep: the plant publishes the state of step k, waits until it holds the effort
  command of every joint stamped for step k, integrates one control period with those
  efforts held, and publishes step k + 1, as fast as the node set answers.
- realtime (the default): lockstep paced by the wall clock. Step k → k + 1 waits for the
  command of every live joint for step k and for the deadline of step k + 1 (one control
  period / ``plant.real_time_factor`` of wall time after the last one). When the node set
  is late, sim time falls behind wall time instead of the physics running on stale
  commands. A joint without a controller (none yet, or one silent for
  ``plant.command_timeout``) gets the safe torque; a controller joins with its first answer
  to the current step. So the plant alone is a device that steps and publishes at once.
- free_running: a wall-clock timer steps the model every period with the newest command of
  each joint, whatever state it answered (zero-order hold); each command's age is measured.

A run's ``run_duration`` ends with /run_complete (and the plant's exit, unless
``plant.exit_when_done`` is false).
"""

import math
import os
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from std_msgs.msg import Bool, String
import yaml

from . import assembly, interface, lockstep, params
from .commands import CommandGate, SAFE_TORQUE
from .integrator import NonFiniteStateError
from .markers import ArmMarkers
from .messages import StepMessages
from .node_main import bounded_spin, counted_publisher, run, Throttle
from .pacing import CommandAges, PeriodStatistics, RateMeter, StepClock
from .ros_params import NodeParameters, run_values
from .subscriber_gate import REPORT_AFTER, SubscriberGate

#: Words before the achieved step rate in the run-complete line (benchmarks read it).
STEPS_PER_SECOND = 'control steps per wall-clock second'

#: Wall time without an answer after which the plant sends the current step again [s].
RESEND_PERIOD = 0.25
#: Period of the watch timer: re-sends and the watchdog of a plant that waits [s].
WATCH_PERIOD = 0.05
#: A paced plant below this share of its real-time factor target says so (WARN).
BEHIND_SHARE = 0.9
#: Steps a recorder may fall behind before the plant waits for it: a tenth of the history
#: its reliable writers keep, so that none of them overwrites a message the recorder lacks,
#: also one the transport dropped and resends only at the next heartbeat.
RECORDER_LAG = interface.STREAM_QOS.depth // 10
#: Wall time a recorder that far behind may write nothing before the plant stops waiting
#: for it (a dead one must not stall the run for good; a busy one catches up sooner) [s].
RECORDER_TIMEOUT = 5.0


class Plant(Node):
    """The simulated arm as a ROS node (see the module docstring for the timing)."""

    def __init__(self, args=None, **node_options):
        """
        Declare and check the parameters, build the model, set up the topics.

        :param args: the process's arguments (None: ``sys.argv``), read for the run's values
        :param node_options: keywords of ``rclpy.node.Node`` (``context``)
        """
        super().__init__('plant', **node_options)
        # Its own parameters, then every value of the run (the other nodes' from the same
        # parameter file and -p list): /run_parameters, the URDF and the effort limits.
        own = NodeParameters(self, params.NODE_PARAMETERS['plant']).values
        self.values = run_values(self, own, args)
        self.urdf, description = assembly.robot_description(self.values)
        self.chain, self.integrator, self.state = assembly.build_plant(self.values, description)
        self.joint_names = [joint.name for joint in self.chain.joints]
        self.dt = self.values['control_period']
        self.n_steps = assembly.step_count(self.values)
        self.step = 0
        self.applied = [SAFE_TORQUE] * self.chain.n_links
        mode = self.values['plant.mode']
        self.lockstep = mode == 'lockstep'
        self.free_running = mode == 'free_running'
        # Lockstep waits for every joint from the start; the other modes for what joins.
        # The actuator's limit: the URDF's, and never above the controllers' own saturation.
        effort_limits = [min(joint.effort_limit, limit) for joint, limit in
                         zip(self.chain.joints, self.values['pid.effort_limit'])]
        self.gate = CommandGate(self.joint_names, effort_limits,
                                self.values['plant.command_timeout'],
                                stepped=not self.free_running,
                                live=self.joint_names if self.lockstep else ())
        self.controllers = self.values['plant.wait_for_controllers']
        self.wait_for_controllers = self.lockstep or self.controllers > 0
        # Wall time per control step of the realtime modes [s].
        self.period = self.dt / self.values['plant.real_time_factor']
        self.silent = []
        self._throttle = Throttle()
        self._age_throttle = Throttle()
        self.done = False
        self.markers = ArmMarkers(self.chain, [body.visuals for body in description.bodies])
        self.messages = StepMessages(self.joint_names)
        self.marker_every = max(1, round(self.values['plant.marker_period'] / self.dt))
        self.marker_step = None
        self.marker_arrays = 0
        self.exit_code = 0
        self.started = False
        self.stepping = False  # lockstep: True from the start; else once the clock runs
        self.published = 0
        # Subscribers matched per topic, kept by the middleware's matched events: the step
        # asks a dict instead of the middleware (a call into rcl per topic, every step).
        own_topics = self._own_topics()
        self._matched = {topic.name: 0 for topic in own_topics}
        self._topic_publishers = {
            topic.name: counted_publisher(self, topic, event_callbacks=PublisherEventCallbacks(
                matched=lambda info, name=topic.name: self._on_matched(name, info)))
            for topic in own_topics}
        # A recorded run publishes every topic from step 0 on, whatever the matched events
        # said so far: they reach the executor after the middleware matched, and a plant
        # that trusted them at step 0 sent the recorder no step 0 of /link_poses & co.
        self._publish_all = self.values['wait_for_recorder']
        self._reaction_names = [interface.reaction_topic(name).name for name in self.joint_names]
        # The device's description, latched from the start: a viewer needs no run to see it.
        self._topic_publishers[interface.ROBOT_DESCRIPTION.name].publish(
            String(data=self.urdf))
        self.create_subscription(interface.EFFORT_COMMANDS.type, interface.EFFORT_COMMANDS.name,
                                 self._on_command, interface.EFFORT_COMMANDS.qos)
        # The newest step the recorder wrote, and when it last moved (wall time [s]).
        self.recorded_step, self._recorder_moved = 0, None
        self.recorder_ignored = not self.values['wait_for_recorder']
        # The recorder's own count of the publishers its readers matched, once it reported.
        self._recorder_matched = None
        if not self.recorder_ignored:
            self.create_subscription(
                interface.RECORDER_PROGRESS.type, interface.RECORDER_PROGRESS.name,
                self._on_recorder_progress, interface.RECORDER_PROGRESS.qos)
            self.create_subscription(
                interface.RECORDER_MATCHED.type, interface.RECORDER_MATCHED.name,
                self._on_recorder_matched, interface.RECORDER_MATCHED.qos)
        self._start_gates = self._gates()
        self._wait_report = Throttle(REPORT_AFTER, wait_first=True)
        self._start_timer = self.create_timer(WATCH_PERIOD, self._try_start)
        self._step_started = time.monotonic()
        self._watch_timer = None
        self._step_timer = None
        self.rate = None
        self.clock = None
        # Realtime modes only: the start of every step and (free running) every command's
        # age, preallocated for the whole run.
        self.period_clock = None if self.lockstep else PeriodStatistics(self.n_steps)
        self.ages = CommandAges(self.n_steps, self.joint_names) if self.free_running else None
        if not self.lockstep:
            self._raise_priority(self.values['plant.realtime_priority'])
        waits = 'waiting for the node set' if self.wait_for_controllers else (
            'stepping as soon as the recorder matched' if self.values['wait_for_recorder']
            else 'stepping at once; controllers join when they answer')
        self.get_logger().info(
            f'plant: {self.chain.n_links} links, mode {mode}, control period '
            f'{self.dt * 1e3:g} ms'
            + ('' if self.lockstep else
               f', real-time factor target {self.values["plant.real_time_factor"]:g}')
            + f', run {self.values["run_duration"]:g} s, integrator '
            f'{self.values["integrator.method"]}; {waits}')

    def _raise_priority(self, priority):
        """
        Put this thread under SCHED_FIFO at ``priority`` (0: leave the scheduler alone).

        Called before the executor exists: the executor's timer thread, created from this
        one, inherits the policy. Other processes on the same cores (the PIDs, the planner)
        then no longer delay a step by a time slice.
        """
        if priority == 0:
            return
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        except OSError as error:  # EPERM without CAP_SYS_NICE or an rtprio limit
            self.get_logger().warning(
                f'plant: plant.realtime_priority = {priority}: SCHED_FIFO refused '
                f'({error.strerror}); stepping under the normal scheduler (allow it with '
                'CAP_SYS_NICE or an rtprio limit in /etc/security/limits.conf, or set 0)')
            return
        self.get_logger().info(f'plant: stepping thread under SCHED_FIFO, priority {priority}')

    def _own_topics(self):
        return [interface.CLOCK, interface.JOINT_STATES, interface.LINK_POSES,
                interface.LINK_MOMENTA, interface.END_EFFECTOR, interface.ENERGY,
                interface.MARKERS,
                interface.RUN_COMPLETE, interface.RUN_PARAMETERS, interface.ROBOT_DESCRIPTION,
                interface.DIAGNOSTICS] + [
            interface.reaction_topic(name) for name in self.joint_names]

    def _gates(self):
        """Return a SubscriberGate per topic whose subscribers a run waits for."""
        recorder = self.values['wait_for_recorder']
        latched = (interface.RUN_COMPLETE.name, interface.RUN_PARAMETERS.name,
                   interface.ROBOT_DESCRIPTION.name, interface.DIAGNOSTICS.name)

        def others(topic_name):
            if topic_name == interface.JOINT_STATES.name:
                return self.controllers
            if topic_name == interface.CLOCK.name:
                return int(self.controllers > 0)  # the planner
            return 0

        return [SubscriberGate(self, publisher, others(name), recorder)
                for name, publisher in self._topic_publishers.items() if name not in latched]

    def _missing_for_start(self):
        """Return what the run still waits for before step 0, as words ('' for nothing)."""
        controllers = self.count_publishers(interface.EFFORT_COMMANDS.name)
        if self.controllers and controllers < self.controllers:
            return (f'{controllers} of {self.controllers} controller nodes publish '
                    f'{interface.EFFORT_COMMANDS.name} (plant.wait_for_controllers)')
        if self.controllers and self.count_publishers(interface.SETPOINT.name) < 1:
            return f'no planner publishes {interface.SETPOINT.name}'
        # Matched, not only discovered: a reliable writer delivers to a reader it matched.
        return next(filter(None, (gate.missing() for gate in self._start_gates)), '') or (
            self._recorder_lacks())

    def _recorder_lacks(self):
        """Return which publishers the recorder's readers still lack, as words ('' for none)."""
        if not self.values['wait_for_recorder']:
            return ''
        if self._recorder_matched is None:
            return f'no report from the recorder yet ({interface.RECORDER_MATCHED.name})'
        wanted = {gate.publisher.topic_name: 1 for gate in self._start_gates}
        if self.controllers:
            wanted[self.resolve_topic_name(interface.SETPOINT.name)] = 1
            wanted[self.resolve_topic_name(interface.EFFORT_COMMANDS.name)] = self.controllers
        for topic, count in wanted.items():
            matched = self._recorder_matched.get(topic, count)  # one it does not record: none
            if matched < count:
                return f'the recorder has matched {matched} of {count} publishers of {topic}'
        return ''

    def _try_start(self):
        # A run that waits for its controllers starts once they and the planner are there
        # (a controller node may drive one joint or all): a run that began before discovery
        # finished would spend its first seconds uncontrolled. Then it re-sends step 0 until
        # every joint has answered it.
        missing = self._missing_for_start()
        if missing:
            if self._wait_report.ready():
                self.get_logger().info(f'plant: waiting before step 0: {missing}')
            return
        self._start_timer.cancel()
        self.started = True
        self.get_logger().info('plant: node set matched, run starts' if self.wait_for_controllers
                               else 'plant: run starts')
        self._topic_publishers[interface.RUN_PARAMETERS.name].publish(
            String(data=params.ros_parameter_file(self.values)))
        self._publish_state()
        self._watch_timer = self.create_timer(WATCH_PERIOD, self._on_watch)
        if self.lockstep:
            self._start_stepping()
        elif not self.wait_for_controllers:
            self.get_logger().info(
                f'plant: no controller commands {", ".join(self.joint_names)} yet: safe torque '
                f'{SAFE_TORQUE:g} N·m until one answers')
            self._start_stepping()
        # Else the realtime modes wait, re-sending step 0, until every joint answered it once:
        # a controller matched but still discovering its own subscribers would otherwise
        # leave its joint at the safe torque for the first seconds.

    def _start_stepping(self):
        self.stepping = True
        now = time.monotonic()
        self.rate = RateMeter(now)
        if self.lockstep:
            return
        self.clock = StepClock(now, self.period)
        if self.wait_for_controllers:
            self.get_logger().info('plant: every joint commanding, realtime stepping starts')
        self._step_timer = self.create_timer(self.period, self._on_tick)

    def _on_command(self, msg):
        now = time.monotonic()
        live = len(self.gate.live)
        reasons = self.gate.offer(list(msg.name), list(msg.effort),
                                  lockstep.stamp_step(msg.header.stamp, self.dt),
                                  self.step if self.started else -1, now)
        if reasons:
            self._report()
        if len(self.gate.live) != live and self.stepping and not self.lockstep:
            joined = [name for name in msg.name if name in self.gate.live]
            self.get_logger().info(f'plant: controller of {", ".join(joined)} answers from step '
                                   f'{self.step} on')
        if self.done:
            return
        if not self.stepping:
            if self.started and len(self.gate.held) == len(self.joint_names):
                self._start_stepping()
        elif not self.free_running and self._may_step(now):
            self._advance(now)

    def _on_tick(self):
        """One wall-clock deadline of the realtime modes (timer at plant.real_time_factor)."""
        now = time.monotonic()
        if not self.done and self._may_step(now):
            self._advance(now)

    def _may_step(self, now):
        """Return whether step k → k + 1 may be taken now (the rules of plant.mode)."""
        return ((self.free_running or self.gate.ready(self.step))
                and (self.recorder_ignored or self.step - self.recorded_step < RECORDER_LAG)
                and (self.lockstep or self.clock.due(self.step, now)))

    def _on_recorder_matched(self, msg):
        try:
            report = yaml.safe_load(msg.data)
        except yaml.YAMLError:
            report = None
        if isinstance(report, dict):
            self._recorder_matched = report

    def _on_recorder_progress(self, msg):
        self.recorded_step = lockstep.stamp_step(msg.clock, self.dt)
        self._recorder_moved = time.monotonic()
        if self.stepping and not self.done and self._may_step(self._recorder_moved):
            self._advance(self._recorder_moved)

    def _watch_recorder(self, now):
        """Return whether the plant waits for the recorder; give up after RECORDER_TIMEOUT."""
        if self.recorder_ignored or self.step - self.recorded_step < RECORDER_LAG:
            return False
        if now - max(self._recorder_moved or 0.0, self._step_started) > RECORDER_TIMEOUT:
            self.recorder_ignored = True
            message = (f'the recorder wrote nothing for {RECORDER_TIMEOUT:g} s while '
                       f'{self.step - self.recorded_step} steps behind: no longer waiting for it')
            self.get_logger().error(f'plant: {message}')
            self._diagnose(DiagnosticStatus.ERROR, 'recorder', message)
            return False
        return True

    def _on_watch(self):
        """Re-send a step nobody answered, and watch the controllers of a waiting plant."""
        if self.done:
            return
        now = time.monotonic()
        if self.lockstep or not self.stepping:
            waiting = (self.gate.waiting(self.step) if self.lockstep else
                       [name for name in self.joint_names if name not in self.gate.held])
            self._watch([name for name in waiting
                         if name in self.gate.silent(now, since=self._step_started)],
                        f'lockstep waits at step {self.step}' if self.lockstep
                        else 'realtime stepping waits for its first command')
        elif not self.free_running:
            # Silent: live, without an answer to the current step, and nothing accepted for
            # longer than the timeout (a joint that answered waits for the next state).
            silent = [name for name in self.gate.waiting(self.step)
                      if name in self.gate.silent(now)]
            self.gate.drop(silent)
            dropped = [name for name in self.silent if name not in self.gate.live]
            self._watch(sorted(set(silent + dropped), key=self.joint_names.index),
                        f'applying the safe torque {SAFE_TORQUE:g} N·m')
        waiting_for_recorder = self._watch_recorder(now)
        if self.stepping and self._may_step(now):  # a joint dropped, or the recorder ignored
            self._advance(now)
        elif now - self._step_started >= RESEND_PERIOD and not waiting_for_recorder:
            self._publish_state()

    def _advance(self, now):
        if self.free_running:
            self.period_clock.tick(now)
            self.applied = self.gate.latest(now)
            self._note_ages(self.gate.ages(self.step))
            self._watch([name for name in self.gate.silent(now, since=self.rate.start)
                         if name in self.gate.held],
                        f'applying the safe torque {SAFE_TORQUE:g} N·m')
        else:
            if not self.lockstep:
                self.period_clock.tick(now)
            elif self.silent:  # every joint answered: say so now, the run may end first
                self._watch([], '')
            self.applied = self.gate.efforts(self.step)
        try:
            self.state = self.integrator.step(self.state, self.applied, self.step * self.dt,
                                              self.dt)
        except NonFiniteStateError as error:
            self.get_logger().error(f'plant: {error}; stopping')
            self._diagnose(DiagnosticStatus.ERROR, 'model', str(error))
            self.done, self.exit_code = True, 1
            return
        self.step += 1
        self._publish_state()
        if self.step % round(1.0 / self.dt) == 0:
            self._log_progress()
        if self.step == self.n_steps:
            self._finish()

    def _note_ages(self, ages):
        self.ages.note(ages)
        limit = self.values['plant.max_command_age']
        if max(ages) > limit and self._age_throttle.ready():
            old = ', '.join(f'{name} {age}' for name, age in zip(self.joint_names, ages)
                            if age > limit)
            message = (f'command older than plant.max_command_age = {limit} control periods '
                       f'applied at step {self.step}: {old}')
            self.get_logger().warning(f'plant: {message}')
            self._diagnose(DiagnosticStatus.WARN, 'command age', message)

    def _log_progress(self):
        now = time.monotonic()
        sim_time = self.step * self.dt
        overall = self.rate.overall(now, sim_time)
        recent = self.rate.recent(now, sim_time)
        self.get_logger().info(f'plant: t = {sim_time:.3f} s, real-time factor {overall:.3f}')
        values = {'sim_time': f'{sim_time:.3f}', 'real_time_factor': f'{overall:.3f}',
                  'real_time_factor_last_second': f'{recent:.3f}'}
        level, message = DiagnosticStatus.OK, f'real-time factor {overall:.3f}'
        if not self.lockstep:
            target = self.values['plant.real_time_factor']
            values['target'] = f'{target:g}'
            if recent < BEHIND_SHARE * target:
                level = DiagnosticStatus.WARN
                message = (f'sim time runs at {recent:.2f}× wall time (target {target:g}×): '
                           'the node set answers late')
        if self.free_running:
            for name, (mean, _p99, top) in self.ages.statistics().items():
                if mean is not None:
                    values[f'{name}_command_age_mean'] = f'{mean:.2f}'
                    values[f'{name}_command_age_max'] = str(top)
        self._diagnose(level, 'timing', message, values)

    def _watch(self, silent, action):
        """Say once when joints fall silent or come back (watchdog, plant.command_timeout)."""
        if silent == self.silent:
            return
        if silent:
            message = (f'no command from {", ".join(silent)} for more than '
                       f'{self.gate.timeout:g} s: {action}')
            self.get_logger().error(f'plant: {message}')
            self._diagnose(DiagnosticStatus.ERROR, 'command watchdog', message)
        else:
            self.get_logger().info(f'plant: commands from {", ".join(self.silent)} resumed')
            self._diagnose(DiagnosticStatus.OK, 'command watchdog', 'all joints commanding')
        self.silent = silent

    def _report(self):
        """Log and publish the rejection counts, at most once per REPORT_PERIOD."""
        faults = self.gate.faults()
        if not any(faults.values()) or not self._throttle.ready():
            return
        counts = self.gate.counts()
        message = 'rejected effort commands: ' + ', '.join(
            f'{reason} {count}' for reason, count in counts.items())
        self.get_logger().warning(f'plant: {message}')
        self._diagnose(DiagnosticStatus.WARN, 'effort commands', message, counts)

    def _diagnose(self, level, what, message, values=None):
        status = DiagnosticStatus(level=level, message=message,
                                  name=interface.diagnostic_name(self.get_namespace(),
                                                                 f'plant: {what}'),
                                  hardware_id='planar2dof_sim',
                                  values=[KeyValue(key=k, value=str(v))
                                          for k, v in (values or {}).items()])
        array = DiagnosticArray(status=[status])
        array.header.stamp = interface.step_stamp(self.step, self.dt)
        self._topic_publishers[interface.DIAGNOSTICS.name].publish(array)

    def _finish(self):
        self.done = self.values['plant.exit_when_done']
        self._topic_publishers[interface.RUN_COMPLETE.name].publish(Bool(data=True))
        self._throttle = Throttle()
        self._report()
        angles = ', '.join(f'{name} {math.degrees(a):.4f}°' for name, a in
                           zip(self.joint_names, self._last_outputs.joint_angles))
        now = time.monotonic()
        wall = now - self.rate.start
        self.get_logger().info(f'plant: run complete at t = {self.step * self.dt:.3f} s '
                               f'({self.step} steps): {angles}; published {self.published} '
                               f'states (re-sent ones included), {self.marker_arrays} '
                               'marker arrays; '
                               f'{STEPS_PER_SECOND} {self.step / wall:.1f}, real-time factor '
                               f'{self.rate.overall(now, self.step * self.dt):.3f}')
        if self.period_clock is not None:
            self.get_logger().info(f'plant: {self.period_clock.summary(self.period)}')
        if self.ages is not None:
            self.get_logger().info(f'plant: {self.ages.summary()}')
        if not self.done:
            self.get_logger().info('plant: plant.exit_when_done is false: stepping on until '
                                   'a signal')

    def _publish_state(self):
        sec, nanosec = lockstep.split_nanoseconds(round(self.step * self.dt * 1e9))
        out = self.chain.outputs(self.state, self.applied)
        self._last_outputs = out
        publish = self._topic_publishers
        build = self.messages
        # The state first: the PIDs compute while the rest is published.
        publish[interface.JOINT_STATES.name].publish(
            build.joint_state(sec, nanosec, out, self.applied))
        publish[interface.CLOCK.name].publish(build.clock(sec, nanosec))
        # A message nobody subscribes to is not built: without a recorder the lockstep loop
        # would spend most of the plant's step on them.
        if publisher := self._listened(interface.LINK_POSES.name):
            publisher.publish(build.link_poses(sec, nanosec, out))
        if publisher := self._listened(interface.LINK_MOMENTA.name):
            publisher.publish(build.link_momenta(out))
        if publisher := self._listened(interface.END_EFFECTOR.name):
            publisher.publish(build.end_effector(sec, nanosec, out))
        if publisher := self._listened(interface.ENERGY.name):
            publisher.publish(build.energy(out))
        for joint, topic_name in enumerate(self._reaction_names):
            if publisher := self._listened(topic_name):
                publisher.publish(build.reaction(joint, sec, nanosec, out))
        new_marker_step = self.step != self.marker_step and (
            self.step % self.marker_every == 0 or self.step == self.n_steps)
        if new_marker_step:  # a re-sent step would put its point in the trail twice
            if publisher := self._listened(interface.MARKERS.name):
                publisher.publish(self.markers.build(out, interface.step_stamp(self.step,
                                                                               self.dt)))
                self.marker_arrays += 1
            else:  # the trail stays whole for a viewer that subscribes later
                self.markers.note(out)
            self.marker_step = self.step
        self.published += 1
        self._step_started = time.monotonic()

    def _on_matched(self, topic_name, info):
        """Keep the subscriber count of one topic (a matched or unmatched reader)."""
        self._matched[topic_name] = info.current_count

    def _listened(self, topic_name):
        """
        Return the publisher of one of the plant's topics if its message is due, else None.

        Due in a recorded run always, else once a subscriber has matched (as far as the
        executor has told): a viewer that subscribes later misses what came before anyway.
        """
        if self._publish_all or self._matched[topic_name]:
            return self._topic_publishers[topic_name]
        return None

    def farewell(self):
        """Return the line printed at exit (the plant logs its own end of run)."""
        return ''


def spin_until_done(node):
    """Spin the plant until its run is complete; return its exit status."""
    bounded_spin(node, until=lambda: node.done)
    return node.exit_code


def main(args=None):
    """Run the plant until the run is complete (or a signal), then exit."""
    return run('plant', lambda: Plant(args), spin_until_done, args)


if __name__ == '__main__':
    sys.exit(main())
