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
The report's figures: the paper's Figs. 4–12, the diagnostic plots and the arm animation.

Each figure draws on a matplotlib Figure of its own (no pyplot, no global state) from a
:class:`.data.RunData`; :func:`outputs` lists every file with the topics it needs and its
caption, and :func:`write_outputs` writes those the bag has the topics for.
"""

from dataclasses import dataclass
import functools
import math
import os

from matplotlib import colormaps
from matplotlib.animation import PillowWriter
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
import numpy as np

from .data import arm_limits, arm_points, desired_knots, energy_terms, nearest, snapshot_times
from .. import assembly, interface
from ..kinematics import chain_points, planar_forward_kinematics

#: Size of every PNG figure [in]; at :data:`DPI` it is 800 × 500 px.
FIGURE_SIZE = (8.0, 5.0)
#: Resolution of the PNG figures [dots per inch].
DPI = 100
#: Animated GIF: frame count, size [in], resolution [dpi] and playback rate [frames/s].
GIF_FRAMES = 50
GIF_SIZE = (6.0, 4.5)
GIF_DPI = 80
GIF_FPS = 10
#: Tracking-error band of the settling figure and of report.md's table [deg].
SETTLE_BAND_DEG = 0.1
#: Interval between the arm drawings of the stroboscopic figure [s] (runs of 4 s or more).
STROBE_PERIOD = 0.5
#: Colours of joint 1, joint 2 (and x, y, z components).
COLOURS = ('tab:blue', 'tab:orange', 'tab:green')
#: Line widths of the links in the arm drawings [pt].
LINK_WIDTHS = (8.0, 5.0)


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


def fig04_theta1(fig, data):
    """Draw Fig. 4: θ1 desired and achieved vs time [deg, s]."""
    t, q_des, q = data.matched()
    ax = fig.subplots()
    plot_desired_actual(ax, t, np.degrees(q_des[:, 0]), np.degrees(q[:, 0]), 'θ1', COLOURS[0])
    label_axes(ax, 'time [s]', 'θ1 [deg]', 'Fig. 4: rotation of link 1 vs time')


def fig05_link1_cm(fig, data):
    """Draw Fig. 5: link 1 centre of mass x, y, z vs time [m], rigid-arm value at the setpoint."""
    stream = data.bag.streams[interface.LINK_POSES.name]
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
    stream = data.bag.streams[interface.LINK_MOMENTA.name]
    desired = None
    if data.available(interface.SETPOINT.name):
        t, q_des, _ = data.matched()
        half, mass = data.lengths[0] / 2.0, data.bag.values['link.mass'][0]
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
    tip = data.bag.streams[interface.END_EFFECTOR.name].rows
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
            label=f'achieved at t = {data.bag.streams[interface.END_EFFECTOR.name].t[-1]:g} s')
    ax.set_aspect('equal', adjustable='datalim')
    label_axes(ax, 'x [m]', 'y [m]', 'Fig. 8: trajectory of the end effector')


def fig_arm_snapshot(fig, data, instant, number):
    """Draw Figs. 9–11: the arm at one instant ('start', 'via' or 'final'), setpoint arm dashed."""
    t, points, source = arm_points(data)
    moment, text = snapshot_times(data)[instant]
    index = nearest(t, moment)
    ax = xy_axes(fig, arm_limits(points), f'Fig. {number}: arm at t = {t[index]:.3g} s ({text})')
    draw_base(ax)
    if data.available(interface.SETPOINT.name):
        t_des, q_des, _ = data.matched()
        desired = chain_points(q_des[nearest(t_des, moment)], data.lengths)[0]
        draw_arm(ax, desired, 'black', labels=('desired (setpoint)', None), dashed=True)
    draw_arm(ax, points[index], None, labels=(f'link 1 (from {source})', 'link 2'))
    q = data.run['q'][nearest(data.run['t'], moment)]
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
        index = nearest(t, instant)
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
    stream = data.bag.streams[interface.JOINT_STATES.name]
    effort = stream.rows[:, 2]
    axes = fig.subplots(effort.shape[1], 1, sharex=True)
    for j, ax in enumerate(axes):
        ax.plot(stream.t, effort[:, j], color=COLOURS[j], label=f'τ{j + 1} applied')
        limit = assembly.pid_gains(data.bag.values, j).effort_limit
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
        stream = data.bag.streams[topic]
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
    stream = data.bag.streams[interface.ENERGY.name]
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
            for j in interface.joint_names(len(data.bag.values['link.mass']))]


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


#: The relative names of the two topics most figures need.
JS, SP = interface.JOINT_STATES.name, interface.SETPOINT.name


def outputs(n_joints=2):
    """Return every :class:`Output` of a report, in report.md order."""
    snapshot = functools.partial
    reactions = tuple(interface.reaction_topic(j).name for j in interface.joint_names(n_joints))
    return (
        Output('fig04_theta1.png', (JS, SP), png(fig04_theta1),
               'θ1 desired (dashed) and achieved vs time [deg] (paper Fig. 4).'),
        Output('fig05_link1_cm.png', (interface.LINK_POSES.name,), png(fig05_link1_cm),
               'link 1 centre of mass x, y, z vs time [m], measured and rigid-arm desired '
               '(paper Fig. 5).'),
        Output('fig06_link1_momentum.png', (interface.LINK_MOMENTA.name,),
               png(fig06_link1_momentum),
               'link 1 translational momentum px, py, pz vs time [kg·m/s] (paper Fig. 6).'),
        Output('fig07_joint_angles.png', (JS, SP), png(fig07_joint_angles),
               'θ1 and θ2 desired (dashed) and achieved vs time [deg] (paper Fig. 7).'),
        Output('fig08_end_effector_path.png', (interface.END_EFFECTOR.name,),
               png(fig08_end_effector_path),
               'end-effector path in the x–y plane [m], desired path (FK of the setpoints), '
               'start, via and final points marked (paper Fig. 8).'),
        Output('fig09_arm_t0.png', (JS,),
               png(snapshot(fig_arm_snapshot, instant='start', number=9)),
               'the arm at t = 0, setpoint arm dashed (paper Fig. 9).'),
        Output('fig10_arm_via.png', (JS,),
               png(snapshot(fig_arm_snapshot, instant='via', number=10)),
               'the arm at the via time T/2 (paper Fig. 10).'),
        Output('fig11_arm_final.png', (JS,),
               png(snapshot(fig_arm_snapshot, instant='final', number=11)),
               'the arm at the end of the run T (paper Fig. 11).'),
        Output('fig12_stroboscopic.png', (JS,), png(fig12_stroboscopic),
               'the arm at regular instants, colour by time, with the end-effector path '
               '(paper Fig. 12).'),
        Output('tracking_error.png', (JS, SP), png(tracking_error),
               'tracking error θ desired − θ achieved per joint vs time [deg].'),
        Output('torques.png', (JS,), png(torques),
               'torque applied at each joint (/joint_states effort) vs time [N·m].'),
        Output('reaction_forces.png', reactions, png(reaction_forces),
               'reaction force components of each joint on its child link vs time [N].'),
        Output('energy.png', (interface.ENERGY.name,), png(energy),
               'stored-energy change, actuator work, dissipated energy and the balance '
               'residual vs time [J].'),
        Output('arm.gif', (JS,), write_gif,
               f'animation of the arm, {GIF_FRAMES} frames at {GIF_FPS} frames/s.'),
    )


def write_outputs(data, folder):
    """
    Write every output whose topics the bag has.

    :return: (written [Output], skipped {missing topic: [Output]}), in report.md order
    """
    written, skipped = [], {}
    for output in outputs(len(data.bag.values['link.mass'])):
        missing = [topic for topic in output.needs if not data.available(topic)]
        for topic in missing:
            skipped.setdefault(topic, []).append(output)
        if not missing:
            output.write(data, os.path.join(folder, output.name))
            written.append(output)
    return written, skipped
