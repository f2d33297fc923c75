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

Every joint of the run has its curve, named by its joint in the legend. The paper's arm is
drawn in the x–y plane; a URDF arm's drawings (Figs. 8–12, the GIF) show its links from
joint to joint side by side in the x–y and x–z planes, its desired pose and path by the
URDF's rigid forward kinematics at the setpoints, and Figs. 5 and 6 follow its first link.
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

from .data import (arm_limits, arm_points, arm_topic, AXIS_NAMES, desired_knots, desired_points,
                   energy_terms, nearest, rigid_centre_of_mass, rigid_points, snapshot_times,
                   strobe_indices)
from .. import assembly, interface
from ..kinematics import planar_forward_kinematics

#: Size of every PNG figure [in]; at :data:`DPI` it is 800 × 500 px.
FIGURE_SIZE = (8.0, 5.0)
#: Resolution of the PNG figures [dots per inch].
DPI = 100
#: Animated GIF: frame count, size [in] (one plane, two planes), resolution [dpi] and
#: playback rate [frames/s].
GIF_FRAMES = 50
GIF_SIZE = (6.0, 4.5)
GIF_SIZE_TWO_PLANES = (8.0, 4.5)
GIF_DPI = 80
GIF_FPS = 10
#: Tracking-error band of the settling figure and of report.md's table [deg].
SETTLE_BAND_DEG = 0.1
#: Interval between the arm drawings of the stroboscopic figure [s] (runs of 4 s or more).
STROBE_PERIOD = 0.5
#: Colours of joint 1, joint 2 (and x, y, z components); further joints take tab10's.
COLOURS = ('tab:blue', 'tab:orange', 'tab:green')
#: Line widths of the links in the arm drawings [pt]; further links are thinner.
LINK_WIDTHS = (8.0, 5.0)
#: Joints above which a figure's legend goes beside its axes, and its panels in a grid.
MANY_JOINTS = 3


def joint_colour(j):
    """Return the colour of joint j (0-based): COLOURS, then the tab10 cycle."""
    return COLOURS[j] if j < len(COLOURS) else colormaps['tab10'](j % 10)


def link_width(k):
    """Return the line width of link k (0-based) in the arm drawings [pt]."""
    return LINK_WIDTHS[k] if k < len(LINK_WIDTHS) else max(2.0, LINK_WIDTHS[-1] - (k - 1))


def new_figure(size=FIGURE_SIZE, dpi=DPI):
    """Return a matplotlib Figure (no pyplot, no global state) of ``size`` [in]."""
    return Figure(figsize=size, dpi=dpi, layout='constrained')


def label_axes(ax, xlabel, ylabel, title=None, legend='best'):
    """
    Label an axes with units, add a grid and a legend; ``title`` goes on top.

    :param legend: a matplotlib legend location, 'outside' (right of the axes) or None (no
        legend)
    """
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if legend == 'outside':
        ax.legend(loc='upper left', bbox_to_anchor=(1.02, 1.0), fontsize='small')
    elif legend is not None:
        ax.legend(loc=legend, fontsize='small')


def joint_legend(data):
    """Return where the legend of a figure with a curve per joint goes."""
    return 'outside' if len(data.joints) > MANY_JOINTS else 'best'


def broken(t, values, period):
    """
    Return (t [s], values) with a NaN row after each gap of more than one control period.

    A curve is then drawn from the steps the bag holds, broken where steps are missing,
    not a straight line across them.

    :param values: one row per time; :param period: the control period [s]
    """
    after = np.flatnonzero(np.diff(t) > 1.5 * period) + 1
    return np.insert(np.asarray(t, dtype=float), after, np.nan), np.insert(
        np.asarray(values, dtype=float), after, np.nan, axis=0)


def plot_desired_actual(ax, desired, actual, name, colour, period):
    """
    Plot one quantity vs time: achieved as a solid line, desired dashed on top.

    Each at its own steps (they may come from topics that lack different steps).

    :param desired: (time [s], desired values); :param actual: (time [s], achieved values)
    :param name: quantity name for the legend; :param colour: line colour
    :param period: the control period [s]
    """
    ax.plot(*broken(*actual, period), '-', color=colour, lw=2.2, alpha=0.6,
            label=f'{name} achieved')
    ax.plot(*broken(*desired, period), '--', color=colour, lw=1.2, label=f'{name} desired')


def plot_components(fig, t, columns, names, unit, title, period, desired=None):
    """
    Plot vector components vs time in stacked axes sharing the time axis.

    :param t: time [s]; :param columns: values, one column per component
    :param names: component names; :param unit: unit of the values, e.g. 'm'
    :param period: the control period [s]
    :param desired: optional (t [s], columns) of the desired values, drawn dashed
    """
    axes = fig.subplots(len(names), 1, sharex=True)
    for i, (ax, name) in enumerate(zip(axes, names)):
        if desired is None:
            ax.plot(*broken(t, columns[:, i], period), color=COLOURS[i],
                    label=f'{name} measured')
        else:
            plot_desired_actual(ax, (desired[0], desired[1][:, i]), (t, columns[:, i]), name,
                                COLOURS[i], period)
        label_axes(ax, '', f'{name} [{unit}]')
    axes[-1].set_xlabel('time [s]')
    fig.suptitle(title)


def draw_base(ax, joint1=None):
    """
    Draw the fixed base (the world origin) as a ground symbol.

    :param joint1: the projected point of joint 1 [m] when it is not at the origin (a URDF
        arm's): the ground is drawn up to it
    """
    if joint1 is not None:
        ax.plot([0.0, joint1[0]], [0.0, joint1[1]], '-', lw=3.0, color='dimgray', zorder=1)
    ax.plot([0.0], [0.0], marker='^', ms=16, color='dimgray', ls='', zorder=1,
            label='base (joint 1)' if joint1 is None else 'base (root link)')


def draw_arm(ax, points, colour=None, alpha=1.0, labels=('link 1', 'link 2'), dashed=False):
    """
    Draw the arm as thick link lines between its joint points, joints as rings.

    :param points: each joint's point and the tip, projected on the plane (links + 1, 2) [m]
    :param colour: one colour for every link, or None: each link its own
    :param labels: legend labels of the links (missing or None entries: no legend entry)
    :param dashed: draw thin dashed links (the desired arm)
    """
    for k in range(len(points) - 1):
        width = 1.5 if dashed else link_width(k)
        ax.plot(points[k:k + 2, 0], points[k:k + 2, 1], '--' if dashed else '-', lw=width,
                color=colour if dashed else (colour or joint_colour(k)), alpha=alpha,
                solid_capstyle='round', label=labels[k] if k < len(labels) else None,
                zorder=5 if dashed else 3)
    if not dashed:
        ax.plot(points[1:-1, 0], points[1:-1, 1], 'o', ms=6, mfc='white', mec='black',
                alpha=alpha, zorder=4)
        ax.plot(points[-1:, 0], points[-1:, 1], 'o', ms=4, color='black', alpha=alpha, zorder=4)


def plane_axes(ax, limits):
    """Give an axes equal scale [m] and the (horizontal, vertical) limits."""
    # Data limits, not fixed limits: the equal aspect may then widen either axis.
    ax.update_datalim([(limits[0][0], limits[1][0]), (limits[0][1], limits[1][1])])
    ax.margins(0.0)
    ax.set_aspect('equal', adjustable='datalim')


def xy_axes(fig, limits, title):
    """Return one equal-scale x–y axes [m] with the given (x, y) limits and title."""
    ax = fig.subplots()
    plane_axes(ax, limits)
    ax.set_title(title)
    return ax


def arm_axes(fig, data, points, title):
    """
    Return one equal-scale axes per plane the arm is drawn in (data.views), titled.

    :param points: arm points (..., 3) [m] the axes must hold
    """
    if len(data.views) == 1:
        return [xy_axes(fig, arm_limits(points[..., data.views[0]]), title)]
    axes = fig.subplots(1, len(data.views), squeeze=False)[0]
    for ax, view in zip(axes, data.views):
        plane_axes(ax, arm_limits(points[..., view]))
        ax.set_title(f'{AXIS_NAMES[view[0]]}–{AXIS_NAMES[view[1]]} plane')
    fig.suptitle(title)
    return list(axes)


def label_planes(axes, data, legend='best'):
    """Label the arm axes in metres; the legend on the last one only."""
    for i, (ax, view) in enumerate(zip(axes, data.views)):
        label_axes(ax, f'{AXIS_NAMES[view[0]]} [m]', f'{AXIS_NAMES[view[1]]} [m]',
                   legend=legend if i == len(axes) - 1 else None)


def base_point(data, points, view):
    """Return joint 1's projected point when the base is to be drawn up to it, else None."""
    return None if data.paper_arm else points[0, view]


def link_labels(data, source):
    """Return the legend labels of the measured arm's links."""
    if data.paper_arm:
        return (f'link 1 (from {source})', 'link 2')
    if data.arm is None:
        return ()
    names = [body.name for body in data.arm.bodies]
    return [f'{names[0]} (from {source})'] + names[1:]


def fig04_theta1(fig, data):
    """Draw Fig. 4: θ1 desired and achieved vs time [deg, s]."""
    t, q_des, q = data.matched()
    ax = fig.subplots()
    plot_desired_actual(ax, (t, np.degrees(q_des[:, 0])), (t, np.degrees(q[:, 0])),
                        data.angle(0), COLOURS[0], data.period)
    label_axes(ax, 'time [s]', 'θ1 [deg]', 'Fig. 4: rotation of link 1 vs time')


def first_link(data):
    """Return the name of the first link: 'link 1', or the URDF's first body."""
    return 'link 1' if data.paper_arm or data.arm is None else data.arm.bodies[0].name


def fig05_link1_cm(fig, data):
    """Draw Fig. 5: link 1 centre of mass x, y, z vs time [m], rigid-arm value at the setpoint."""
    stream = data.bag.streams[interface.LINK_POSES.name]
    desired = None
    if data.available(interface.SETPOINT.name) and data.paper_arm:
        t, q_des, _ = data.matched()
        half = data.lengths[0] / 2.0
        desired = (t, np.column_stack([half * np.cos(q_des[:, 0]), half * np.sin(q_des[:, 0]),
                                       np.zeros(len(t))]))
    elif data.available(interface.SETPOINT.name) and data.arm is not None:
        t, q_des, _ = data.matched()
        desired = (t, rigid_centre_of_mass(data.arm, q_des))
    plot_components(fig, stream.t, stream.rows[:, :3], ('x', 'y', 'z'), 'm',
                    f'Fig. 5: centre of mass of {first_link(data)} (desired: rigid arm at the '
                    'setpoint)', data.period, desired)


def fig06_link1_momentum(fig, data):
    """Draw Fig. 6: link 1 translational momentum px, py, pz vs time [kg·m/s]."""
    stream = data.bag.streams[interface.LINK_MOMENTA.name]
    desired = None
    # The desired momentum is a rate of the setpoints: it needs two of them.
    if data.samples(interface.SETPOINT.name) > 1 and data.paper_arm:
        t, q_des, _ = data.matched()
        half, mass = data.lengths[0] / 2.0, data.bag.values['link.mass'][0]
        rate = np.gradient(q_des[:, 0], t)
        desired = (t, mass * half * np.column_stack([-np.sin(q_des[:, 0]) * rate,
                                                     np.cos(q_des[:, 0]) * rate,
                                                     np.zeros(len(t))]))
    elif data.samples(interface.SETPOINT.name) > 1 and data.arm is not None:
        t, q_des, _ = data.matched()
        desired = (t, data.arm.bodies[0].mass * np.gradient(
            rigid_centre_of_mass(data.arm, q_des), t, axis=0))
    plot_components(fig, stream.t, stream.rows[:, :3], ('px', 'py', 'pz'), 'kg·m/s',
                    f'Fig. 6: translational momentum of {first_link(data)} (desired: rigid '
                    'arm)', data.period, desired)


def angle_list(data):
    """Return the joints' angle names as text: 'θ1, θ2' (θ1 … θN)."""
    return ', '.join(f'θ{j + 1}' for j in range(len(data.joints)))


def fig07_joint_angles(fig, data):
    """Draw Fig. 7: every joint angle desired and achieved vs time [deg, s]."""
    t, q_des, q = data.matched()
    ax = fig.subplots()
    for j in range(q.shape[1]):
        plot_desired_actual(ax, (t, np.degrees(q_des[:, j])), (t, np.degrees(q[:, j])),
                            data.angle(j), joint_colour(j), data.period)
    label_axes(ax, 'time [s]', 'joint angle [deg]',
               f'Fig. 7: trajectory control of the joint angles {angle_list(data)}',
               joint_legend(data))


def fig08_end_effector_path(fig, data):
    """Draw Fig. 8: the end-effector path in the x–y plane [m], desired path and knots marked."""
    if not data.paper_arm:
        return fig08_urdf_end_effector_path(fig, data)
    stream = data.bag.streams[interface.END_EFFECTOR.name]
    tip, path = stream.rows, broken(stream.t, stream.rows, data.period)[1]
    ax = fig.subplots()
    ax.plot(path[:, 0], path[:, 1], '-', color=COLOURS[0], lw=2.2, alpha=0.7,
            label='achieved (/end_effector)')
    if data.available(interface.SETPOINT.name):
        t, q_des, _ = data.matched()
        xy = broken(t, np.column_stack(planar_forward_kinematics(
            q_des[:, 0], q_des[:, 1], *data.lengths[:2])), data.period)[1]
        ax.plot(xy[:, 0], xy[:, 1], '--', color='black', lw=1.2, label='desired (FK of /setpoint)')
    for (label, _, q), marker in zip(desired_knots(data), 'osD^v<>'):
        x, y = planar_forward_kinematics(q[0], q[1], *data.lengths[:2])
        ax.plot(x, y, marker, ms=9, mfc='none', mew=2, ls='', label=label)
    ax.plot(tip[-1:, 0], tip[-1:, 1], 'x', ms=10, mew=2, color='red', ls='',
            label=f'achieved at t = {stream.t[-1]:g} s')
    ax.set_aspect('equal', adjustable='datalim')
    label_axes(ax, 'x [m]', 'y [m]', 'Fig. 8: trajectory of the end effector')


def fig08_urdf_end_effector_path(fig, data):
    """Draw Fig. 8 of a URDF arm: the tip path in the x–y and x–z planes [m]."""
    stream = data.bag.streams[interface.END_EFFECTOR.name]
    tip, arm = stream.rows, data.arm
    path = broken(stream.t, tip, data.period)[1]
    desired, knots = None, []
    if arm is not None:
        if data.available(interface.SETPOINT.name):
            t, q_des, _ = data.matched()
            desired = broken(t, rigid_points(arm, q_des)[:, -1], data.period)[1]
        knots = [(label, rigid_points(arm, q)[0, -1]) for label, _, q in desired_knots(data)]
    axes = fig.subplots(1, len(data.views), squeeze=False)[0]
    for ax, view in zip(axes, data.views):
        ax.plot(path[:, view[0]], path[:, view[1]], '-', color=COLOURS[0], lw=2.2, alpha=0.7,
                label='achieved (/end_effector)')
        if desired is not None:
            ax.plot(desired[:, view[0]], desired[:, view[1]], '--', color='black', lw=1.2,
                    label='desired (rigid FK of /setpoint)')
        for (label, point), marker in zip(knots, 'osD^v<>'):
            ax.plot(point[view[0]], point[view[1]], marker, ms=9, mfc='none', mew=2, ls='',
                    label=label)
        ax.plot(tip[-1:, view[0]], tip[-1:, view[1]], 'x', ms=10, mew=2, color='red', ls='',
                label=f'achieved at t = {stream.t[-1]:g} s')
        ax.set_aspect('equal', adjustable='datalim')
        ax.set_title(f'{AXIS_NAMES[view[0]]}–{AXIS_NAMES[view[1]]} plane')
    label_planes(axes, data, 'outside')
    fig.suptitle(f'Fig. 8: trajectory of the end effector ({arm_name(data)})')


def arm_name(data):
    """Return the arm's name for the titles: the URDF's robot name."""
    return data.arm.name if data.arm is not None else 'URDF arm'


def angles_text(data, q):
    """Return the joint angles as text lines, 'θ1 = 12.34°' [deg]."""
    return '\n'.join(f'θ{j + 1} = {math.degrees(angle):.2f}°' for j, angle in enumerate(q))


def fig_arm_snapshot(fig, data, instant, number):
    """Draw Figs. 9–11: the arm at one instant ('start', 'via' or 'final'), setpoint arm dashed."""
    t, points, source = arm_points(data)
    moment, text = snapshot_times(data)[instant]
    index = nearest(t, moment)
    axes = arm_axes(fig, data, points,
                    f'Fig. {number}: arm at t = {t[index]:.3g} s ({text})')
    desired = None
    if data.available(interface.SETPOINT.name):
        t_des, q_des, _ = data.matched()
        desired = desired_points(data, q_des[nearest(t_des, moment)])
    for ax, view in zip(axes, data.views):
        draw_base(ax, base_point(data, points[index], view))
        if desired is not None:
            draw_arm(ax, desired[:, view], 'black',
                     labels=('desired (setpoint)' if data.paper_arm
                             else 'desired (rigid FK of the setpoint)', None), dashed=True)
        draw_arm(ax, points[index][:, view], None, labels=link_labels(data, source))
    q = data.run['q'][nearest(data.run['t'], moment)]
    axes[0].text(0.02, 0.96, angles_text(data, q), transform=axes[0].transAxes, va='top',
                 fontsize='small',
                 bbox={'facecolor': 'white', 'alpha': 0.8, 'edgecolor': 'lightgray'})
    label_planes(axes, data, 'outside')


def fig12_stroboscopic(fig, data):
    """Draw Fig. 12: the arm at regular instants, colour fading with time, and the tip path [m]."""
    t, points, _ = arm_points(data)
    span = t[-1] - t[0]  # > 0: the figure is drawn from two steps or more (Output.over_time)
    every = STROBE_PERIOD if span >= 4.0 else span / 8.0
    norm = Normalize(t[0], t[-1])
    cmap = colormaps['viridis']
    path = broken(t, points[:, -1], data.period)[1]
    axes = arm_axes(fig, data, points, f'Fig. 12: positions of the arm every {every:.3g} s, '
                    'and the end-effector path')
    for ax, view in zip(axes, data.views):
        draw_base(ax, base_point(data, points[0], view))
        ax.plot(path[:, view[0]], path[:, view[1]], '-', color='black', lw=1.0,
                label='end-effector path')
        for n, index in enumerate(strobe_indices(t, every)):
            # Recorded instants only, so the opacity runs from 0.35 to 1 and no further.
            alpha = float(np.interp(t[index], (t[0], t[-1]), (0.35, 1.0)))
            draw_arm(ax, points[index][:, view], cmap(norm(t[index])), alpha,
                     labels=(f'arm every {every:.3g} s', None) if n == 0 else (None, None))
    fig.colorbar(ScalarMappable(norm, cmap), ax=axes if len(axes) > 1 else axes[0],
                 label='time [s]', shrink=0.8)
    label_planes(axes, data)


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
        name = '' if data.paper_arm else f' ({data.joints[j]})'
        ax.plot(*broken(t, error[:, j], data.period), color=joint_colour(j),
                label=f'e{j + 1}{name} = θ{j + 1} desired − achieved')
    ax.axhline(0.0, color='black', lw=0.6)
    label_axes(ax, 'time [s]', 'tracking error [deg]', title, joint_legend(data))


def torques(fig, data):
    """Draw the torque applied at each joint vs time [N·m] (/joint_states effort)."""
    stream = data.bag.streams[interface.JOINT_STATES.name]
    effort = stream.rows[:, 2]
    n = effort.shape[1]
    columns = 1 if n <= MANY_JOINTS else 2
    axes = fig.subplots(-(-n // columns), columns, sharex=True, squeeze=False)
    for j, ax in enumerate(axes.flat):
        if j >= n:
            ax.set_visible(False)
            continue
        name = 'applied' if data.paper_arm else f'{data.joints[j]} applied'
        ax.plot(*broken(stream.t, effort[:, j], data.period), color=joint_colour(j),
                label=f'τ{j + 1} {name}')
        limit = assembly.pid_gains(data.bag.values, j).effort_limit
        if np.max(np.abs(effort[:, j])) > 0.5 * limit:
            for sign in (1.0, -1.0):
                ax.axhline(sign * limit, color='gray', ls=':',
                           label=f'effort limit ±{limit:g} N·m' if sign > 0 else None)
        label_axes(ax, '', f'τ{j + 1} [N·m]')
    for ax in axes[-1]:
        ax.set_xlabel('time [s]')
    fig.suptitle('Joint torques applied by the PID controllers')


def reaction_forces(fig, data):
    """Draw the reaction force of each joint on its child link vs time [N], joint frame."""
    topics = reaction_topics(data)
    if not data.paper_arm:
        return reaction_forces_grid(fig, data, topics)
    axes = fig.subplots(2, len(topics), sharex=True, squeeze=False)
    for j, topic in enumerate(topics):
        stream = data.bag.streams[topic]
        for row, components in enumerate(('xy', 'z')):
            ax = axes[row, j]
            for axis in components:
                i = 'xyz'.index(axis)
                ax.plot(*broken(stream.t, stream.rows[:, i], data.period), color=COLOURS[i],
                        label=f'F{axis}')
            label_axes(ax, 'time [s]' if row else '', 'in-plane force [N]' if row == 0
                       else 'vertical force [N]', None if row else f'joint {j + 1} ({topic})')
    fig.suptitle('Joint reaction forces on the child links (joint frames)')


def reaction_forces_grid(fig, data, topics):
    """Draw a URDF arm's reaction forces: one axes per joint, Fx, Fy and Fz (along its axis)."""
    columns = min(len(topics), MANY_JOINTS)
    axes = fig.subplots(-(-len(topics) // columns), columns, sharex=True, squeeze=False)
    for j, ax in enumerate(axes.flat):
        if j >= len(topics):
            ax.set_visible(False)
            continue
        stream = data.bag.streams[topics[j]]
        for i, axis in enumerate('xyz'):
            ax.plot(*broken(stream.t, stream.rows[:, i], data.period), color=COLOURS[i],
                    label=f'F{axis}' + (' (along the axis)' if axis == 'z' else ''))
        label_axes(ax, 'time [s]' if j >= len(topics) - columns else '',
                   'force [N]' if j % columns == 0 else '', data.joints[j],
                   'best' if j == 0 else None)
    fig.suptitle('Joint reaction forces on the child links (joint frames, z along the joint '
                 'axis)')


def energy(fig, data):
    """Draw the energy balance vs time [J]: ΔE stored, W actuator, E dissipated, residual."""
    stream = data.bag.streams[interface.ENERGY.name]
    terms = energy_terms(stream)

    def curve(values):
        return broken(stream.t, values, data.period)

    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2, 1))
    top.plot(*curve(terms['stored']), color=COLOURS[0], lw=2.2, alpha=0.6,
             label='ΔE stored (kinetic + spring + gravity)')
    top.plot(*curve(terms['work']), color=COLOURS[1], label='W actuator work')
    top.plot(*curve(terms['dissipated']), color=COLOURS[2], label='E dissipated')
    top.plot(*curve(terms['work'] - terms['dissipated']), '--', color='black', lw=1.0,
             label='W − E dissipated')
    label_axes(top, '', 'energy [J]', 'Energy balance of the arm (from /energy)', 'right')
    bottom.plot(*curve(terms['residual']), color='tab:red',
                label='residual ΔE − (W − E dissipated)')
    label_axes(bottom, 'time [s]', 'residual [J]')


def write_gif(data, path):
    """Write an animated GIF of the arm (GIF_FRAMES frames, end-effector path traced)."""
    t, points, _ = arm_points(data)
    two = len(data.views) > 1
    # Fixed layout: the frames do not jitter.
    fig = Figure(figsize=GIF_SIZE_TWO_PLANES if two else GIF_SIZE, dpi=GIF_DPI)
    if two:
        fig.subplots_adjust(left=0.09, right=0.97, bottom=0.25, top=0.84, wspace=0.3)
    else:
        fig.subplots_adjust(left=0.14, right=0.97, bottom=0.25, top=0.92)
    if two:
        axes = arm_axes(fig, data, points, f'{arm_name(data)} (sim time)')
    else:
        axes = [xy_axes(fig, arm_limits(points[..., data.views[0]]), 'Two-link arm (sim time)')]
    traces, links = [], []
    for ax, view in zip(axes, data.views):
        draw_base(ax, base_point(data, points[0], view))
        traces.append(ax.plot([], [], '-', color='black', lw=1.0, label='end-effector path')[0])
        links.append([ax.plot([], [], '-', lw=link_width(k), color=joint_colour(k),
                              solid_capstyle='round', label=label)[0]
                      for k, label in enumerate(gif_labels(data, points.shape[1] - 1))])
        label_axes(ax, f'{AXIS_NAMES[view[0]]} [m]', f'{AXIS_NAMES[view[1]]} [m]')
    clock = axes[0].text(0.02, 0.96, '', transform=axes[0].transAxes, va='top')
    if two:
        for ax in axes:
            ax.get_legend().remove()
        fig.legend(*axes[-1].get_legend_handles_labels(), loc='lower center', ncol=4,
                   fontsize='small')
    else:
        axes[0].legend(loc='upper center', bbox_to_anchor=(0.5, -0.14), ncol=4,
                       fontsize='small')
    writer = PillowWriter(fps=GIF_FPS)
    with writer.saving(fig, path, GIF_DPI):
        for index in np.linspace(0, len(t) - 1, GIF_FRAMES).round().astype(int):
            for view, trace, lines in zip(data.views, traces, links):
                for k, line in enumerate(lines):
                    line.set_data(points[index, k:k + 2, view[0]], points[index, k:k + 2, view[1]])
                trace.set_data(points[:index + 1, -1, view[0]], points[:index + 1, -1, view[1]])
            clock.set_text(f't = {t[index]:.2f} s')
            writer.grab_frame()


def gif_labels(data, n_links):
    """Return the GIF's link labels: 'link 1' …, or the URDF's link names."""
    if data.paper_arm or data.arm is None:
        return [f'link {k + 1}' for k in range(n_links)]
    return [body.name for body in data.arm.bodies]


def reaction_topics(data):
    """Return the reaction-wrench topics of the run's joints."""
    return [interface.reaction_topic(j).name for j in data.joints]


@dataclass(frozen=True)
class Output:
    """
    One file the report writes.

    :ivar name: file name
    :ivar needs: topics it cannot do without
    :ivar write: function(data, path) writing it
    :ivar caption: what it shows, one line
    :ivar needs_arm: it draws the arm's links, which for a URDF arm needs the arm's
        description (the bag's /robot_description, or its robot_description_file)
    :ivar over_time: it draws curves over time or the arm's motion, from two steps or more
        of each topic it draws from (``needs``, or the arm's, :func:`.data.arm_topic`)
    """

    name: str
    needs: tuple
    write: object
    caption: str
    needs_arm: bool = False
    over_time: bool = False


def png(draw):
    """Return a writer(data, path) saving ``draw(figure, data)`` as an 800 × 500 px PNG."""
    def write(data, path):
        fig = new_figure()
        draw(fig, data)
        fig.savefig(path, dpi=DPI)
    return write


#: The relative names of the two topics most figures need.
JS, SP = interface.JOINT_STATES.name, interface.SETPOINT.name


def spoken_list(items):
    """Return 'a', 'a and b' or 'a, b and c'."""
    items = list(items)
    return ' and '.join(items) if len(items) < 3 else ', '.join(items[:-1]) + ' and ' + items[-1]


def outputs(joints=2, paper=True):
    """
    Return every :class:`Output` of a report, in report.md order.

    :param joints: the joints' names, or their number for joint1 … jointN
    :param paper: the arm is the paper's (drawn in x–y), else a URDF's (x–y and x–z)
    """
    snapshot = functools.partial
    names = interface.joint_names(joints) if isinstance(joints, int) else list(joints)
    reactions = tuple(interface.reaction_topic(j).name for j in names)
    angles = spoken_list(f'θ{j + 1}' for j in range(len(names)))
    planes = '' if paper else ', projected on the x–y and x–z planes, links from joint to joint'
    return (
        Output('fig04_theta1.png', (JS, SP), png(fig04_theta1),
               'θ1 desired (dashed) and achieved vs time [deg] (paper Fig. 4).',
               over_time=True),
        Output('fig05_link1_cm.png', (interface.LINK_POSES.name,), png(fig05_link1_cm),
               'link 1 centre of mass x, y, z vs time [m], measured and rigid-arm desired '
               '(paper Fig. 5).', over_time=True),
        Output('fig06_link1_momentum.png', (interface.LINK_MOMENTA.name,),
               png(fig06_link1_momentum),
               'link 1 translational momentum px, py, pz vs time [kg·m/s] (paper Fig. 6).',
               over_time=True),
        Output('fig07_joint_angles.png', (JS, SP), png(fig07_joint_angles),
               f'{angles} desired (dashed) and achieved vs time [deg] (paper Fig. 7).',
               over_time=True),
        Output('fig08_end_effector_path.png', (interface.END_EFFECTOR.name,),
               png(fig08_end_effector_path),
               ('end-effector path in the x–y plane [m], desired path (FK of the setpoints), '
                if paper else 'end-effector path in the x–y and x–z planes [m], desired path '
                '(rigid FK of the URDF at the setpoints), ')
               + 'start, via and final points marked (paper Fig. 8).'),
        Output('fig09_arm_t0.png', (JS,),
               png(snapshot(fig_arm_snapshot, instant='start', number=9)),
               f'the arm at the start, t = 0 (or the first step recorded){planes}, setpoint '
               'arm dashed (paper Fig. 9).', True),
        Output('fig10_arm_via.png', (JS,),
               png(snapshot(fig_arm_snapshot, instant='via', number=10)),
               f'the arm at the via time T/2{planes} (paper Fig. 10).', True),
        Output('fig11_arm_final.png', (JS,),
               png(snapshot(fig_arm_snapshot, instant='final', number=11)),
               f'the arm at the end of the run T{planes} (paper Fig. 11).', True),
        Output('fig12_stroboscopic.png', (JS,), png(fig12_stroboscopic),
               f'the arm at regular instants{planes}, colour by time, with the end-effector '
               'path (paper Fig. 12).', True, True),
        Output('tracking_error.png', (JS, SP), png(tracking_error),
               'tracking error θ desired − θ achieved per joint vs time [deg].',
               over_time=True),
        Output('torques.png', (JS,), png(torques),
               'torque applied at each joint (/joint_states effort) vs time [N·m].',
               over_time=True),
        Output('reaction_forces.png', reactions, png(reaction_forces),
               'reaction force components of each joint on its child link vs time [N].',
               over_time=True),
        Output('energy.png', (interface.ENERGY.name,), png(energy),
               'stored-energy change, actuator work, dissipated energy and the balance '
               'residual vs time [J].', over_time=True),
        Output('arm.gif', (JS,), write_gif,
               f'animation of the arm{planes}, {GIF_FRAMES} frames at {GIF_FPS} frames/s.',
               True, True),
    )


def unfit_reason(output, data):
    """Return why ``output`` cannot be drawn from the bag for the run's arm, or None."""
    if output.needs_arm and not data.paper_arm and data.arm is None:
        return f"the URDF arm's links are unknown ({data.bag.arm_source})"
    if output.over_time:
        # An arm drawing draws from the arm's topic alone, a curve from every topic it needs.
        drawn_from = (arm_topic(data),) if output.needs_arm else output.needs
        single = [data.bag.topic(topic) + (f' at the stamps of {data.bag.topic(JS)}'
                                           if topic == SP else '')
                  for topic in drawn_from if data.samples(topic) < 2]
        if single:
            return (f'drawn over time, it needs two steps or more, and the bag holds one of '
                    f'{spoken_list(single)}')
    return None


def write_outputs(data, folder):
    """
    Write every output whose topics the bag has and that can be drawn from them, for the run's arm.

    :return: (written [Output], skipped {missing topic: [Output]}, unfit [(Output, reason)]),
        in report.md order
    """
    written, skipped, unfit = [], {}, []
    for output in outputs(data.joints, data.paper_arm):
        missing = [topic for topic in output.needs if not data.available(topic)]
        for topic in missing:
            skipped.setdefault(topic, []).append(output)
        reason = None if missing else unfit_reason(output, data)
        if reason is not None:
            unfit.append((output, reason))
        if not missing and reason is None:
            output.write(data, os.path.join(folder, output.name))
            written.append(output)
    return written, skipped, unfit
