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
``report``: the paper's Figs. 4–12, diagnostic plots, an arm animation and report.md of a run.

Reads a bag of the node set (rosbag2 layout, MCAP storage) once, through
:mod:`planar2dof_sim.bag.reader`, and writes the PNGs (800 × 500 px), ``arm.gif`` and
``report.md`` into one folder. A topic the bag lacks skips the figures that need it, with one
line on stderr; messages the reader skipped (another shape than the node set's, repeated
stamps) are listed in report.md and on stderr, and the rest makes the figures and tables.

:usage: ``report [BAG_DIR] [--out DIR]`` (BAG_DIR: ``bags/latest``; DIR: BAG_DIR itself)
"""

import argparse
from dataclasses import dataclass
import functools
import math
import os
import sys
import time

from matplotlib import colormaps
from matplotlib.animation import PillowWriter
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from mcap.exceptions import McapError
import numpy as np
from scipy.spatial.transform import Rotation

from . import assembly, interface
from .bag.reader import read_run, skipped_lines as skipped_message_lines
from .kinematics import chain_points, planar_forward_kinematics
from .metrics import degrees_minutes, PAPER_ACHIEVED_DEG, tracking_errors
from .pid import GAIN_FIELDS
from .run_summary import run_arrays

#: Size of every PNG figure [in]; at :data:`DPI` it is 800 × 500 px.
FIGURE_SIZE = (8.0, 5.0)
#: Resolution of the PNG figures [dots per inch].
DPI = 100
#: Animated GIF: frame count, size [in], resolution [dpi] and playback rate [frames/s].
GIF_FRAMES = 50
GIF_SIZE = (6.0, 4.5)
GIF_DPI = 80
GIF_FPS = 10
#: Tracking-error band of the settling figure [deg].
SETTLE_BAND_DEG = 0.1
#: Interval between the arm drawings of the stroboscopic figure [s] (runs of 4 s or more).
STROBE_PERIOD = 0.5
#: Colours of joint 1, joint 2 (and x, y, z components).
COLOURS = ('tab:blue', 'tab:orange', 'tab:green')
#: Line widths of the links in the arm drawings [pt].
LINK_WIDTHS = (8.0, 5.0)


@dataclass
class RunData:
    """
    Everything the figures and report.md are made of.

    :ivar path: bag directory
    :ivar values: validated flat run parameters
    :ivar parameter_note: why the parameters may not be the run's own (None: they are)
    :ivar run: :func:`planar2dof_sim.run_summary.run_arrays` result (None without usable
        /joint_states): angles [rad], times [s]
    :ivar streams: {topic: :class:`planar2dof_sim.bag.reader.Stream`} of the per-step topics
    :ivar unusable: {topic: reason} of topics present but not usable
    :ivar seen: every topic with messages in the bag
    :ivar skipped: {(topic, reason): count} of the messages the bag reader left out
    :ivar namespace: the run's namespace ('/' or e.g. '/arm1'); topics above are keyed by
        their relative names, :meth:`topic` gives the names in the bag
    """

    path: str
    values: dict
    parameter_note: object
    run: object
    streams: dict
    unusable: dict
    seen: set
    skipped: dict
    namespace: str = '/'

    def topic(self, name):
        """Return the name in the bag of a relative topic name, e.g. /arm1/joint_states."""
        return interface.resolve(name, self.namespace)

    def available(self, topic):
        """Return whether the data of ``topic`` is there to plot."""
        if topic == interface.JOINT_STATES.name:
            return self.run is not None
        if topic == interface.SETPOINT.name:
            return self.run is not None and len(self.run['t_matched']) > 0
        return topic in self.streams

    def reason(self, topic):
        """Return why ``topic`` cannot be used, e.g. 'not in the bag'."""
        if topic in self.unusable:
            return self.unusable[topic]
        if topic == interface.SETPOINT.name and topic in self.seen:
            return f'has no stamp in common with {self.topic(interface.JOINT_STATES.name)}'
        return 'not in the bag'

    @property
    def lengths(self):
        """Return the link lengths [m]."""
        return np.array(self.values['link.length'])

    @property
    def end_time(self):
        """Return the last sim time of the run [s]."""
        return float(self.run['t'][-1])

    def matched(self):
        """Return t [s], desired and achieved angles [rad] at the stamps both have."""
        return self.run['t_matched'], self.run['q_des'], self.run['q_matched']


def is_bag(path):
    """Return whether ``path`` is a bag directory (it holds a metadata.yaml)."""
    return os.path.isfile(os.path.join(path, 'metadata.yaml'))


def load_data(path):
    """
    Read a bag into a :class:`RunData`, in one pass (:func:`planar2dof_sim.bag.reader.read_run`).

    :raises OSError, ValueError, KeyError, McapError: the bag cannot be read
    """
    bag = read_run(path)
    if len(bag.values['link.mass']) != len(bag.joints):
        raise ValueError(f'{bag.parameter_note}; the figures need the parameters of the run')
    try:
        run = run_arrays(bag)
    except LookupError:
        run = None
    return RunData(bag.path, bag.values, bag.parameter_note, run, bag.streams, bag.unusable,
                   bag.seen, bag.skipped, bag.namespace)


# --- geometry ---------------------------------------------------------------------------

def _nearest(t, instant):
    """Return the index of the sample of ``t`` [s] nearest to ``instant`` [s]."""
    return int(np.argmin(np.abs(np.asarray(t) - instant)))


def arm_points(data):
    """
    Return (t [s], points (n, 3, 2) [m], source): joint 1, joint 2 and tip in the x–y plane.

    From the measured centre-of-mass poses when the bag has /link_poses (the proximal end of
    link 1 is CM₁ − R₁·(L₁/2, 0, 0), joint k + 1 is CMₖ + Rₖ·(Lₖ/2, 0, 0)), else from forward
    kinematics of the measured joint angles.
    """
    if not data.available(interface.LINK_POSES.name):
        return data.run['t'], chain_points(data.run['q'], data.lengths), 'FK of /joint_states'
    stream = data.streams[interface.LINK_POSES.name]
    poses = stream.rows.reshape(len(stream.t), -1, 7)
    ends = []
    for k in range(poses.shape[1]):
        half = np.array([data.lengths[k] / 2.0, 0.0, 0.0])
        ends.append(Rotation.from_quat(poses[:, k, 3:]).apply(half))
    points = [poses[:, 0, :3] - ends[0]] + [poses[:, k, :3] + ends[k] for k in range(len(ends))]
    return stream.t, np.stack(points, axis=1)[:, :, :2], data.topic(interface.LINK_POSES.name)


def arm_limits(points, margin=0.02):
    """Return (x limits, y limits) [m] holding every arm point and the base, plus a margin."""
    xy = np.concatenate([points.reshape(-1, 2), np.zeros((1, 2))])
    low, high = xy.min(axis=0) - margin, xy.max(axis=0) + margin
    return (low[0], high[0]), (low[1], high[1])


def snapshot_times(data):
    """
    Return {instant: (time [s], description)} of Figs. 9–11: start, via point, end of run.

    The via instant is the first via time of the trajectory, or mid-run when the run ends
    before it.
    """
    via = data.values['trajectory.via_times'][0]
    end = data.end_time
    via_text = 'via point'
    if via > end:
        via, via_text = end / 2.0, f'mid-run; via time {via:g} s not reached'
    return {'start': (float(data.run['t'][0]), 'initial position'),
            'via': (via, via_text), 'final': (end, 'final position')}


def desired_knots(data):
    """
    Return [(label, time [s], setpoint angles [rad])] at t = 0, the via times and the end.

    The setpoint recorded at that time when the run reached it, else the plan of the run
    parameters sampled there (labelled 'planned, not reached').
    """
    t, q_des, _ = data.matched() if data.available(interface.SETPOINT.name) else ([], [], [])
    plan = assembly.build_trajectory(data.values)
    times = [('start', 0.0)] + [('via', v) for v in data.values['trajectory.via_times']]
    times.append(('final', data.values['trajectory.duration']))
    knots = []
    for label, instant in times:
        index = _nearest(t, instant) if len(t) else None
        if index is not None and abs(t[index] - instant) <= data.values['control_period'] / 2.0:
            knots.append((label, instant, q_des[index]))
        else:
            knots.append((f'{label} (planned, not reached)', instant, plan.sample(instant)[0]))
    return knots


# --- drawing helpers --------------------------------------------------------------------

def new_figure(size=FIGURE_SIZE, dpi=DPI):
    """Return a matplotlib Figure (no pyplot, no global state) of ``size`` [in]."""
    return Figure(figsize=size, dpi=dpi, layout='constrained')


def label_axes(ax, xlabel, ylabel, title=None, legend='best'):
    """
    Label an axes with units, add a grid and a legend; ``title`` goes on top.

    :param legend: a matplotlib legend location, or 'outside' (right of the axes)
    """
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if legend == 'outside':
        ax.legend(loc='upper left', bbox_to_anchor=(1.02, 1.0), fontsize='small')
    else:
        ax.legend(loc=legend, fontsize='small')


def plot_desired_actual(ax, t, desired, actual, name, colour):
    """
    Plot one quantity vs time: achieved as a solid line, desired dashed on top.

    :param t: time [s]; :param desired: desired values; :param actual: achieved values
    :param name: quantity name for the legend; :param colour: line colour
    """
    ax.plot(t, actual, '-', color=colour, lw=2.2, alpha=0.6, label=f'{name} achieved')
    ax.plot(t, desired, '--', color=colour, lw=1.2, label=f'{name} desired')


def plot_components(fig, t, columns, names, unit, title, desired=None):
    """
    Plot vector components vs time in stacked axes sharing the time axis.

    :param t: time [s]; :param columns: values, one column per component
    :param names: component names; :param unit: unit of the values, e.g. 'm'
    :param desired: optional (t [s], columns) of the desired values, drawn dashed
    """
    axes = fig.subplots(len(names), 1, sharex=True)
    for i, (ax, name) in enumerate(zip(axes, names)):
        if desired is None:
            ax.plot(t, columns[:, i], color=COLOURS[i], label=f'{name} measured')
        else:
            plot_desired_actual(ax, desired[0], desired[1][:, i], np.interp(
                desired[0], t, columns[:, i]), name, COLOURS[i])
        label_axes(ax, '', f'{name} [{unit}]')
    axes[-1].set_xlabel('time [s]')
    fig.suptitle(title)


def draw_base(ax):
    """Draw the fixed base (joint 1 at the origin) as a ground symbol."""
    ax.plot([0.0], [0.0], marker='^', ms=16, color='dimgray', ls='', zorder=1,
            label='base (joint 1)')


def draw_arm(ax, points, colour='black', alpha=1.0, labels=('link 1', 'link 2'), dashed=False):
    """
    Draw the arm as thick link lines between its joint points, joints as rings.

    :param points: joint 1, joint 2, tip (3, 2) [m]
    :param labels: legend labels of the links (None entries: no legend entry)
    :param dashed: draw thin dashed links (the desired arm)
    """
    for k in range(len(points) - 1):
        width = 1.5 if dashed else LINK_WIDTHS[k]
        ax.plot(points[k:k + 2, 0], points[k:k + 2, 1], '--' if dashed else '-', lw=width,
                color=colour if dashed else (colour or COLOURS[k]), alpha=alpha,
                solid_capstyle='round', label=labels[k], zorder=5 if dashed else 3)
    if not dashed:
        ax.plot(points[1:-1, 0], points[1:-1, 1], 'o', ms=6, mfc='white', mec='black',
                alpha=alpha, zorder=4)
        ax.plot(points[-1:, 0], points[-1:, 1], 'o', ms=4, color='black', alpha=alpha, zorder=4)


def xy_axes(fig, limits, title):
    """Return one equal-scale x–y axes [m] with the given (x, y) limits and title."""
    ax = fig.subplots()
    # Data limits, not fixed limits: the equal aspect may then widen either axis.
    ax.update_datalim([(limits[0][0], limits[1][0]), (limits[0][1], limits[1][1])])
    ax.margins(0.0)
    ax.set_aspect('equal', adjustable='datalim')
    ax.set_title(title)
    return ax


# --- the figures ------------------------------------------------------------------------

def fig04_theta1(fig, data):
    """Draw Fig. 4: θ1 desired and achieved vs time [deg, s]."""
    t, q_des, q = data.matched()
    ax = fig.subplots()
    plot_desired_actual(ax, t, np.degrees(q_des[:, 0]), np.degrees(q[:, 0]), 'θ1', COLOURS[0])
    label_axes(ax, 'time [s]', 'θ1 [deg]', 'Fig. 4: rotation of link 1 vs time')


def fig05_link1_cm(fig, data):
    """Draw Fig. 5: link 1 centre of mass x, y, z vs time [m], rigid-arm value at the setpoint."""
    stream = data.streams[interface.LINK_POSES.name]
    desired = None
    if data.available(interface.SETPOINT.name):
        t, q_des, _ = data.matched()
        half = data.lengths[0] / 2.0
        desired = (t, np.column_stack([half * np.cos(q_des[:, 0]), half * np.sin(q_des[:, 0]),
                                       np.zeros(len(t))]))
    plot_components(fig, stream.t, stream.rows[:, :3], ('x', 'y', 'z'), 'm',
                    'Fig. 5: centre of mass of link 1 (desired: rigid arm at the setpoint)',
                    desired)


def fig06_link1_momentum(fig, data):
    """Draw Fig. 6: link 1 translational momentum px, py, pz vs time [kg·m/s]."""
    stream = data.streams[interface.LINK_MOMENTA.name]
    desired = None
    if data.available(interface.SETPOINT.name):
        t, q_des, _ = data.matched()
        half, mass = data.lengths[0] / 2.0, data.values['link.mass'][0]
        rate = np.gradient(q_des[:, 0], t)
        desired = (t, mass * half * np.column_stack([-np.sin(q_des[:, 0]) * rate,
                                                     np.cos(q_des[:, 0]) * rate,
                                                     np.zeros(len(t))]))
    plot_components(fig, stream.t, stream.rows[:, :3], ('px', 'py', 'pz'), 'kg·m/s',
                    'Fig. 6: translational momentum of link 1 (desired: rigid arm)', desired)


def fig07_joint_angles(fig, data):
    """Draw Fig. 7: θ1 and θ2 desired and achieved vs time [deg, s]."""
    t, q_des, q = data.matched()
    ax = fig.subplots()
    for j in range(q.shape[1]):
        plot_desired_actual(ax, t, np.degrees(q_des[:, j]), np.degrees(q[:, j]), f'θ{j + 1}',
                            COLOURS[j])
    label_axes(ax, 'time [s]', 'joint angle [deg]',
               'Fig. 7: trajectory control of the joint angles θ1, θ2')


def fig08_end_effector_path(fig, data):
    """Draw Fig. 8: the end-effector path in the x–y plane [m], desired path and knots marked."""
    tip = data.streams[interface.END_EFFECTOR.name].rows
    ax = fig.subplots()
    ax.plot(tip[:, 0], tip[:, 1], '-', color=COLOURS[0], lw=2.2, alpha=0.7,
            label='achieved (/end_effector)')
    if data.available(interface.SETPOINT.name):
        _, q_des, _ = data.matched()
        x, y = planar_forward_kinematics(q_des[:, 0], q_des[:, 1], *data.lengths[:2])
        ax.plot(x, y, '--', color='black', lw=1.2, label='desired (FK of /setpoint)')
    for (label, _, q), marker in zip(desired_knots(data), 'osD^v<>'):
        x, y = planar_forward_kinematics(q[0], q[1], *data.lengths[:2])
        ax.plot(x, y, marker, ms=9, mfc='none', mew=2, ls='', label=label)
    ax.plot(tip[-1:, 0], tip[-1:, 1], 'x', ms=10, mew=2, color='red', ls='',
            label=f'achieved at t = {data.streams[interface.END_EFFECTOR.name].t[-1]:g} s')
    ax.set_aspect('equal', adjustable='datalim')
    label_axes(ax, 'x [m]', 'y [m]', 'Fig. 8: trajectory of the end effector')


def fig_arm_snapshot(fig, data, instant, number):
    """Draw Figs. 9–11: the arm at one instant ('start', 'via' or 'final'), setpoint arm dashed."""
    t, points, source = arm_points(data)
    moment, text = snapshot_times(data)[instant]
    index = _nearest(t, moment)
    ax = xy_axes(fig, arm_limits(points), f'Fig. {number}: arm at t = {t[index]:.3g} s ({text})')
    draw_base(ax)
    if data.available(interface.SETPOINT.name):
        t_des, q_des, _ = data.matched()
        desired = chain_points(q_des[_nearest(t_des, moment)], data.lengths)[0]
        draw_arm(ax, desired, 'black', labels=('desired (setpoint)', None), dashed=True)
    draw_arm(ax, points[index], None, labels=(f'link 1 (from {source})', 'link 2'))
    q = data.run['q'][_nearest(data.run['t'], moment)]
    ax.text(0.02, 0.96, f'θ1 = {math.degrees(q[0]):.2f}°\nθ2 = {math.degrees(q[1]):.2f}°',
            transform=ax.transAxes, va='top', fontsize='small',
            bbox={'facecolor': 'white', 'alpha': 0.8, 'edgecolor': 'lightgray'})
    label_axes(ax, 'x [m]', 'y [m]', legend='outside')


def fig12_stroboscopic(fig, data):
    """Draw Fig. 12: the arm at regular instants, colour fading with time, and the tip path [m]."""
    t, points, _ = arm_points(data)
    span = t[-1] - t[0]
    period = STROBE_PERIOD if span >= 4.0 else span / 8.0
    instants = np.arange(t[0], t[-1] + period / 2.0, period)
    norm = Normalize(t[0], t[-1])
    cmap = colormaps['viridis']
    ax = xy_axes(fig, arm_limits(points),
                 f'Fig. 12: positions of the arm every {period:.3g} s, and the end-effector path')
    draw_base(ax)
    ax.plot(points[:, -1, 0], points[:, -1, 1], '-', color='black', lw=1.0,
            label='end-effector path')
    for n, instant in enumerate(instants):
        index = _nearest(t, instant)
        alpha = 0.35 + 0.65 * (instant - t[0]) / span if span > 0 else 1.0
        draw_arm(ax, points[index], cmap(norm(instant)), alpha,
                 labels=(f'arm every {period:.3g} s', None) if n == 0 else (None, None))
    fig.colorbar(ScalarMappable(norm, cmap), ax=ax, label='time [s]', shrink=0.8)
    label_axes(ax, 'x [m]', 'y [m]')


def tracking_error(fig, data):
    """Draw the tracking error e = θ desired − θ achieved per joint vs time [deg]."""
    t, q_des, q = data.matched()
    error = np.degrees(q_des - q)
    ax = fig.subplots()
    title = 'Tracking error per joint'
    if np.max(np.abs(error)) > 0.3 * SETTLE_BAND_DEG:
        ax.axhspan(-SETTLE_BAND_DEG, SETTLE_BAND_DEG, color='gray', alpha=0.2,
                   label=f'±{SETTLE_BAND_DEG:g}° band')
    else:
        title += f' (inside ±{SETTLE_BAND_DEG:g}° throughout)'
    for j in range(error.shape[1]):
        ax.plot(t, error[:, j], color=COLOURS[j], label=f'e{j + 1} = θ{j + 1} desired − achieved')
    ax.axhline(0.0, color='black', lw=0.6)
    label_axes(ax, 'time [s]', 'tracking error [deg]', title)


def torques(fig, data):
    """Draw the torque applied at each joint vs time [N·m] (/joint_states effort)."""
    stream = data.streams[interface.JOINT_STATES.name]
    effort = stream.rows[:, 2]
    axes = fig.subplots(effort.shape[1], 1, sharex=True)
    for j, ax in enumerate(axes):
        ax.plot(stream.t, effort[:, j], color=COLOURS[j], label=f'τ{j + 1} applied')
        limit = assembly.pid_gains(data.values, j).effort_limit
        if np.max(np.abs(effort[:, j])) > 0.5 * limit:
            for sign in (1.0, -1.0):
                ax.axhline(sign * limit, color='gray', ls=':',
                           label=f'effort limit ±{limit:g} N·m' if sign > 0 else None)
        label_axes(ax, '', f'τ{j + 1} [N·m]')
    axes[-1].set_xlabel('time [s]')
    fig.suptitle('Joint torques applied by the PID controllers')


def reaction_forces(fig, data):
    """Draw the reaction force of each joint on its child link vs time [N], joint frame."""
    topics = reaction_topics(data)
    axes = fig.subplots(2, len(topics), sharex=True, squeeze=False)
    for j, topic in enumerate(topics):
        stream = data.streams[topic]
        for row, components in enumerate(('xy', 'z')):
            ax = axes[row, j]
            for axis in components:
                i = 'xyz'.index(axis)
                ax.plot(stream.t, stream.rows[:, i], color=COLOURS[i], label=f'F{axis}')
            label_axes(ax, 'time [s]' if row else '', 'in-plane force [N]' if row == 0
                       else 'vertical force [N]', None if row else f'joint {j + 1} ({topic})')
    fig.suptitle('Joint reaction forces on the child links (joint frames)')


def energy(fig, data):
    """Draw the energy balance vs time [J]: ΔE stored, W actuator, E dissipated, residual."""
    stream = data.streams[interface.ENERGY.name]
    terms = energy_terms(stream)
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    top.plot(stream.t, terms['stored'], color=COLOURS[0], lw=2.2, alpha=0.6,
             label='ΔE stored (kinetic + spring + gravity)')
    top.plot(stream.t, terms['work'], color=COLOURS[1], label='W actuator work')
    top.plot(stream.t, terms['dissipated'], color=COLOURS[2], label='E dissipated')
    top.plot(stream.t, terms['work'] - terms['dissipated'], '--', color='black', lw=1.0,
             label='W − E dissipated')
    label_axes(top, '', 'energy [J]', 'Energy balance of the arm (from /energy)', 'right')
    bottom.plot(stream.t, terms['residual'], color='tab:red',
                label='residual ΔE − (W − E dissipated)')
    label_axes(bottom, 'time [s]', 'residual [J]')


def write_gif(data, path):
    """Write an animated GIF of the arm (GIF_FRAMES frames, end-effector path traced)."""
    t, points, _ = arm_points(data)
    fig = Figure(figsize=GIF_SIZE, dpi=GIF_DPI)  # fixed layout: the frames do not jitter
    fig.subplots_adjust(left=0.14, right=0.97, bottom=0.25, top=0.92)
    ax = xy_axes(fig, arm_limits(points), 'Two-link arm (sim time)')
    draw_base(ax)
    trace, = ax.plot([], [], '-', color='black', lw=1.0, label='end-effector path')
    links = [ax.plot([], [], '-', lw=LINK_WIDTHS[k], color=COLOURS[k], solid_capstyle='round',
                     label=f'link {k + 1}')[0] for k in range(points.shape[1] - 1)]
    clock = ax.text(0.02, 0.96, '', transform=ax.transAxes, va='top')
    label_axes(ax, 'x [m]', 'y [m]')
    ax.legend(loc='upper center', bbox_to_anchor=(0.5, -0.14), ncol=4, fontsize='small')
    writer = PillowWriter(fps=GIF_FPS)
    with writer.saving(fig, path, GIF_DPI):
        for index in np.linspace(0, len(t) - 1, GIF_FRAMES).round().astype(int):
            for k, line in enumerate(links):
                line.set_data(points[index, k:k + 2, 0], points[index, k:k + 2, 1])
            trace.set_data(points[:index + 1, -1, 0], points[:index + 1, -1, 1])
            clock.set_text(f't = {t[index]:.2f} s')
            writer.grab_frame()


def reaction_topics(data):
    """Return the reaction-wrench topics of the run's joints."""
    return [interface.reaction_topic(j).name
            for j in interface.joint_names(len(data.values['link.mass']))]


def energy_terms(stream):
    """
    Return the energy-balance terms of an /energy stream, each from its first sample [J].

    :return: {'stored': ΔE_stored, 'work': W_actuator, 'dissipated': E_dissipated,
        'residual': ΔE − (W − E_dissipated)}, arrays over the stream's times
    """
    column = {name: stream.rows[:, i] for i, name in enumerate(interface.ENERGY_FIELDS)}
    terms = {key: column[name] - column[name][0] for key, name in (
        ('stored', 'stored_energy'), ('work', 'actuator_work'),
        ('dissipated', 'dissipated_energy'))}
    terms['residual'] = terms['stored'] - (terms['work'] - terms['dissipated'])
    return terms


# --- the outputs ------------------------------------------------------------------------

@dataclass(frozen=True)
class Output:
    """
    One file the report writes.

    :ivar name: file name
    :ivar needs: topics it cannot do without
    :ivar write: function(data, path) writing it
    :ivar caption: what it shows, one line
    """

    name: str
    needs: tuple
    write: object
    caption: str


def png(draw):
    """Return a writer(data, path) saving ``draw(figure, data)`` as an 800 × 500 px PNG."""
    def write(data, path):
        fig = new_figure()
        draw(fig, data)
        fig.savefig(path, dpi=DPI)
    return write


_JS, _SP = interface.JOINT_STATES.name, interface.SETPOINT.name


def outputs(n_joints=2):
    """Return every :class:`Output` of a report, in report.md order."""
    snapshot = functools.partial
    reactions = tuple(interface.reaction_topic(j).name for j in interface.joint_names(n_joints))
    return (
        Output('fig04_theta1.png', (_JS, _SP), png(fig04_theta1),
               'θ1 desired (dashed) and achieved vs time [deg] (paper Fig. 4).'),
        Output('fig05_link1_cm.png', (interface.LINK_POSES.name,), png(fig05_link1_cm),
               'link 1 centre of mass x, y, z vs time [m], measured and rigid-arm desired '
               '(paper Fig. 5).'),
        Output('fig06_link1_momentum.png', (interface.LINK_MOMENTA.name,),
               png(fig06_link1_momentum),
               'link 1 translational momentum px, py, pz vs time [kg·m/s] (paper Fig. 6).'),
        Output('fig07_joint_angles.png', (_JS, _SP), png(fig07_joint_angles),
               'θ1 and θ2 desired (dashed) and achieved vs time [deg] (paper Fig. 7).'),
        Output('fig08_end_effector_path.png', (interface.END_EFFECTOR.name,),
               png(fig08_end_effector_path),
               'end-effector path in the x–y plane [m], desired path (FK of the setpoints), '
               'start, via and final points marked (paper Fig. 8).'),
        Output('fig09_arm_t0.png', (_JS,), png(snapshot(fig_arm_snapshot, instant='start',
                                                        number=9)),
               'the arm at t = 0, setpoint arm dashed (paper Fig. 9).'),
        Output('fig10_arm_via.png', (_JS,), png(snapshot(fig_arm_snapshot, instant='via',
                                                         number=10)),
               'the arm at the via time T/2 (paper Fig. 10).'),
        Output('fig11_arm_final.png', (_JS,), png(snapshot(fig_arm_snapshot, instant='final',
                                                           number=11)),
               'the arm at the end of the run T (paper Fig. 11).'),
        Output('fig12_stroboscopic.png', (_JS,), png(fig12_stroboscopic),
               'the arm at regular instants, colour by time, with the end-effector path '
               '(paper Fig. 12).'),
        Output('tracking_error.png', (_JS, _SP), png(tracking_error),
               'tracking error θ desired − θ achieved per joint vs time [deg].'),
        Output('torques.png', (_JS,), png(torques),
               'torque applied at each joint (/joint_states effort) vs time [N·m].'),
        Output('reaction_forces.png', reactions, png(reaction_forces),
               'reaction force components of each joint on its child link vs time [N].'),
        Output('energy.png', (interface.ENERGY.name,), png(energy),
               'stored-energy change, actuator work, dissipated energy and the balance '
               'residual vs time [J].'),
        Output('arm.gif', (_JS,), write_gif,
               f'animation of the arm, {GIF_FRAMES} frames at {GIF_FPS} frames/s.'),
    )


def write_outputs(data, folder):
    """
    Write every output whose topics the bag has.

    :return: (written [Output], skipped {missing topic: [Output]}), in report.md order
    """
    written, skipped = [], {}
    for output in outputs(len(data.values['link.mass'])):
        missing = [topic for topic in output.needs if not data.available(topic)]
        for topic in missing:
            skipped.setdefault(topic, []).append(output)
        if not missing:
            output.write(data, os.path.join(folder, output.name))
            written.append(output)
    return written, skipped


# --- report.md --------------------------------------------------------------------------

def run_section(data):
    """Return the run metadata lines of report.md."""
    v = data.values
    lines = ['## Run', '', '| item | value |', '|---|---|', f'| bag | `{data.path}` |',
             f'| namespace | `{data.namespace}` |', f'| plant mode | {v["plant.mode"]} |',
             f'| control period | {v["control_period"] * 1e3:g} ms |',
             f'| integrator | {v["integrator.method"]} (rtol {v["integrator.rtol"]:g}, '
             f'atol {v["integrator.atol"]:g}) |',
             f'| gravity | {v["gravity"]:g} m/s² |',
             f'| run duration (parameter) | {v["run_duration"]:g} s |',
             f'| trajectory | {v["trajectory.duration"]:g} s, via at '
             f'{", ".join(f"{x:g}" for x in v["trajectory.via_times"])} s |']
    if data.run is not None:
        simulated = data.end_time - data.run['t'][0]
        wall = data.run['wall'][1] - data.run['wall'][0]
        lines.append(f'| recorded sim time | {simulated:.3f} s ({len(data.run["t"])} steps) |')
        if wall > 0:
            lines.append(f'| real-time factor | {simulated / wall:.3f} (sim time / wall time '
                         f'between the first and last {data.topic(_JS)} receive times, '
                         f'{wall:.2f} s) |')
    lines += ['', '| joint | ' + ' | '.join(f'{name} [{spec.unit}]' if spec.unit else name
                                            for name, spec in GAIN_FIELDS.items()) + ' |',
              '|---' * (len(GAIN_FIELDS) + 1) + '|']
    for j in range(len(v['link.mass'])):
        gains = assembly.pid_gains(v, j)
        lines.append(f'| joint{j + 1} | ' + ' | '.join(
            f'{getattr(gains, name):g}' if isinstance(getattr(gains, name), float)
            else str(getattr(gains, name)) for name in GAIN_FIELDS) + ' |')
    if data.parameter_note:
        lines += ['', f'**Parameters:** {data.parameter_note}.']
    return lines


def table3_section(data):
    """Return Table 3 of report.md: initial, set, achieved angle per joint, the paper's beside."""
    v, achieved = data.values, data.run['q'][-1]
    lines = ['## Table 3: initial and final joint angles', '',
             '| joint | initial | set | achieved (this run) | achieved [deg] | '
             'achieved (paper) |', '|---|---|---|---|---|---|']
    for j, angle in enumerate(achieved):
        paper = (degrees_minutes(math.radians(PAPER_ACHIEVED_DEG[j]))
                 if len(achieved) == len(PAPER_ACHIEVED_DEG) else '-')
        lines.append(f'| θ{j + 1} | {degrees_minutes(v["trajectory.start"][j])} | '
                     f'{degrees_minutes(v["trajectory.final"][j])} | '
                     f'{degrees_minutes(angle)} | {math.degrees(angle):.4f} | {paper} |')
    note = f'Achieved = last {_JS} position, at t = {data.end_time:g} s'
    if data.end_time < v['trajectory.duration']:
        note += f', before the trajectory ends (T = {v["trajectory.duration"]:g} s)'
    return lines + ['', note + '.']


def last_exceedance(t, error_deg, band=SETTLE_BAND_DEG):
    """Return the last time [s] at which |e| > band [deg], or None if it never was."""
    outside = np.flatnonzero(np.abs(error_deg) > band)
    return float(t[outside[-1]]) if len(outside) else None


def tracking_section(data):
    """Return the tracking-error table of report.md (max, RMS, final, last time outside band)."""
    t, q_des, q = data.matched()
    peak, rms = tracking_errors(q_des, q)
    error = np.degrees(q_des - q)
    band = f'{SETTLE_BAND_DEG:g}°'
    lines = ['## Tracking error e = θ desired − θ achieved', '',
             f'| joint | max abs error [deg] | RMS error [deg] | final error [deg] | '
             f'last time abs error > {band} [s] |', '|---|---|---|---|---|']
    for j in range(len(peak)):
        last = last_exceedance(t, error[:, j])
        lines.append(f'| θ{j + 1} | {math.degrees(peak[j]):.4f} | {math.degrees(rms[j]):.4f} | '
                     f'{error[-1, j]:+.4f} | {"never" if last is None else f"{last:.3f}"} |')
    return lines + ['', f'Over {len(t)} steps matched by stamp. The run ends at T, so instead '
                    f'of a settling time the table gives the final error and the last time '
                    f'|e| exceeded {band} (a time equal to the end means it was still outside).']


def energy_section(data):
    """Return the energy-balance lines of report.md: the residual at the end, relative."""
    terms = energy_terms(data.streams[interface.ENERGY.name])
    final = {key: value[-1] for key, value in terms.items()}
    scale = max(abs(final['stored']), abs(final['work']), abs(final['dissipated']))
    relative = final['residual'] / scale if scale > 0 else 0.0
    return ['## Energy balance', '',
            f'ΔE stored = {final["stored"]:.6g} J, actuator work W = {final["work"]:.6g} J, '
            f'dissipated = {final["dissipated"]:.6g} J; residual ΔE − (W − E dissipated) = '
            f'{final["residual"]:.3e} J, relative {relative:.3e} (of the largest term).']


def figures_section(written):
    """Return the figure list of report.md: an image link and one line per figure."""
    lines = ['## Figures', '']
    for output in written:
        lines += [f'**{output.name}**: {output.caption}', '',
                  f'![{output.name}]({output.name})', '']
    return lines


def skipped_lines(skipped, data):
    """Return one line per missing topic naming it and the outputs skipped for it."""
    return [f'{data.topic(topic)} {data.reason(topic)}: {", ".join(o.name for o in items)} '
            'skipped'
            for topic, items in skipped.items()]


def skipped_messages_section(data):
    """Return the table of report.md of the messages left out: topic, reason, count."""
    return ['## Messages skipped', '',
            'Messages in the bag without the shape the node set gives them (another '
            'publisher, e.g. `ros2 topic pub`) and repeats of a stamp (a step the plant '
            're-sent, and the answers to it) are left out of the tables and figures above.',
            '', '| topic | reason | messages |', '|---|---|---|'] + [
        f'| {data.topic(topic)} | {reason} | {count} |'
        for (topic, reason), count in data.skipped.items()] + ['']


def report_markdown(data, written, skipped, seconds):
    """Return the text of report.md."""
    lines = [f'# Run report: {os.path.basename(data.path)}', '',
             'Two-link planar arm after Chhillar & Narwal (2018), recorded by the planar2dof_sim '
             'node set.', '']
    sections = [run_section]
    if data.run is not None:
        sections.append(table3_section)
    if data.available(_SP):
        sections.append(tracking_section)
    if data.available(interface.ENERGY.name):
        sections.append(energy_section)
    for section in sections:
        lines += section(data) + ['']
    lines += figures_section(written)
    if data.skipped:
        lines += skipped_messages_section(data)
    if skipped:
        lines += ['## Skipped', ''] + [f'- {line}' for line in skipped_lines(skipped, data)]
        lines.append('')
    lines.append(f'Report written in {seconds:.1f} s.')
    return '\n'.join(lines) + '\n'


def main(argv=None):
    """Write the figures and report.md of a bag; return 0, or 1 when it is not a bag."""
    parser = argparse.ArgumentParser(prog='report', description=__doc__.split('\n')[1].strip())
    parser.add_argument('bag', nargs='?', default=os.path.join('bags', 'latest'),
                        help='bag directory (rosbag2 layout; default: bags/latest)')
    parser.add_argument('--out', help='folder for the figures and report.md (default: BAG_DIR)')
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    started = time.monotonic()
    if not is_bag(args.bag):
        print(f'report: {args.bag} is not a bag directory (no metadata.yaml)', file=sys.stderr)
        return 1
    try:
        data = load_data(args.bag)
    except (OSError, KeyError, ValueError, McapError) as error:
        print(f'report: cannot read the bag {args.bag}: {error}', file=sys.stderr)
        return 1
    folder = args.out or args.bag
    os.makedirs(folder, exist_ok=True)
    if data.parameter_note:
        print(f'report: {data.parameter_note}', file=sys.stderr)
    written, skipped = write_outputs(data, folder)
    for line in skipped_lines(skipped, data):
        print(f'report: {line}', file=sys.stderr)
    for line in skipped_message_lines(data):
        print(f'report: skipped {line}', file=sys.stderr)
    path = os.path.join(folder, 'report.md')
    with open(path, 'w', encoding='utf-8') as stream:
        stream.write(report_markdown(data, written, skipped, time.monotonic() - started))
    print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())
