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
report.md of a run: its parameters, Table 3, tracking errors, energy balance, the figures.

Made of the same :class:`.data.RunData` the figures are, so its numbers are theirs; the
sections a bag lacks the topics for are left out, and what was skipped is listed. What the
bag lacks of the run (steps before its first, gaps, a cut end, topics it does not have) is
named per topic with the times it covers. The arm is named (the URDF's robot name, its
joints) and every table row is a joint of the run.
"""

import math
import os

import numpy as np

from .data import coverage, energy_terms
from .figures import JS, SETTLE_BAND_DEG, SP
from .. import assembly, interface
from ..metrics import degrees_minutes, PAPER_ACHIEVED_DEG, tracking_errors
from ..pid import GAIN_FIELDS

#: The runs of missing steps a line of report.md lists one by one; the rest are counted.
LISTED_GAPS = 4


def arm_rows(data):
    """Return the Run table's rows naming the arm: robot name, joints, where it was read."""
    v = data.bag.values
    name = data.arm.name if data.arm is not None else 'unknown'
    kind = "the paper's planar arm, of link.* and joint.*" if data.paper_arm else 'a URDF arm'
    rows = [f'| arm | `{name}` ({kind}), {len(data.joints)} joints: '
            f'{", ".join(f"`{j}`" for j in data.joints)} |']
    if v['robot_description_file']:
        rows.append(f'| robot_description_file | `{v["robot_description_file"]}` |')
    rows.append(f'| arm read from | {data.bag.arm_source} |')
    return rows


def run_section(data):
    """Return the run metadata lines of report.md."""
    v = data.bag.values
    lines = ['## Run', '', '| item | value |', '|---|---|', f'| bag | `{data.bag.path}` |',
             f'| namespace | `{data.bag.namespace}` |'] + arm_rows(data) + [
             f'| plant mode | {v["plant.mode"]} |',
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
                         f'between the first and last {data.bag.topic(JS)} receive times, '
                         f'{wall:.2f} s) |')
    lines += ['', '| joint | ' + ' | '.join(f'{name} [{spec.unit}]' if spec.unit else name
                                            for name, spec in GAIN_FIELDS.items()) + ' |',
              '|---' * (len(GAIN_FIELDS) + 1) + '|']
    for j, joint in enumerate(data.joints):
        gains = assembly.pid_gains(v, j)
        lines.append(f'| {joint} | ' + ' | '.join(
            f'{getattr(gains, name):g}' if isinstance(getattr(gains, name), float)
            else str(getattr(gains, name)) for name in GAIN_FIELDS) + ' |')
    if data.bag.parameter_note:
        lines += ['', f'**Parameters:** {data.bag.parameter_note}.']
    return lines


def step_time(data, step):
    """Return the sim time [s] of a control step as report.md prints it, e.g. '0.25'."""
    return f'{round(step * data.period, 9)}'


def steps_text(data, first, last):
    """Return 't = A s (1 step)' or 't = A–B s (n steps)' of the control steps first … last."""
    count = last - first + 1
    times = step_time(data, first) + ('' if first == last else f'–{step_time(data, last)}')
    return f't = {times} s ({count} step{"" if count == 1 else "s"})'


def coverage_lines(data):
    """
    Return what the bag lacks of the run, one line each; none for a whole bag.

    A line per per-step topic short of steps (its gaps with their times: the first ones and
    the last, LISTED_GAPS in all, the others counted), and one when the bag has no
    /run_complete.
    """
    last, _source, covered = coverage(data)
    lines = []
    for item in covered:
        name = data.bag.topic(item.topic)
        if item.reason is not None:
            lines.append(f'{name}: no step of the run ({item.reason})')
        elif item.missing:
            gaps = [steps_text(data, first, end) + (
                ' at the start' if first == 0 else ' at the end' if end == last else '')
                for first, end in item.missing]
            if len(gaps) > LISTED_GAPS:  # the last is kept: it may be a cut end
                rest = item.missing[LISTED_GAPS - 1:-1]
                gaps[LISTED_GAPS - 1:-1] = [f'{len(rest)} more gaps of '
                                            f'{sum(b - a + 1 for a, b in rest)} steps']
            held = (f'at t = {step_time(data, item.steps[0])} s' if len(item.steps) == 1 else
                    f'from t = {step_time(data, item.steps[0])} to '
                    f'{step_time(data, item.steps[-1])} s')
            lines.append(f'{name}: {len(item.steps)} of the {last + 1} steps, {held}; missing '
                         f'{"; ".join(gaps)}')
    if interface.RUN_COMPLETE.name not in data.bag.seen:
        lines.append(f'{data.bag.topic(interface.RUN_COMPLETE.name)} is not in the bag: the run '
                     'did not finish, or its recording ended before it did')
    return lines


def coverage_section(data):
    """Return the lines of report.md on the steps of the run the bag holds, and what it lacks."""
    last, source, _covered = coverage(data)
    lines = coverage_lines(data)
    head = (f'The run is the control steps 0–{last}, t = 0–{step_time(data, last)} s every '
            f'{data.period * 1e3:g} ms ({source}).')
    if not lines:
        return ['## Recorded data', '', f'{head} The bag holds every one on every per-step '
                f'topic, and {data.bag.topic(interface.RUN_COMPLETE.name)}.']
    return ['## Recorded data', '', f'{head} The bag lacks some of it, as listed; the figures '
            'and tables are made of the steps it holds, and the curves are broken at the gaps.',
            ''] + [f'- {line}' for line in lines]


def table3_section(data):
    """Return Table 3 of report.md: initial, set, achieved angle per joint, the paper's beside."""
    v, achieved = data.bag.values, data.run['q'][-1]
    lines = ['## Table 3: initial and final joint angles', '',
             '| joint | initial | set | achieved (this run) | achieved [deg] | '
             'achieved (paper) |', '|---|---|---|---|---|---|']
    for j, angle in enumerate(achieved):
        paper = (degrees_minutes(math.radians(PAPER_ACHIEVED_DEG[j]))
                 if data.paper_arm and len(achieved) == len(PAPER_ACHIEVED_DEG) else '-')
        lines.append(f'| {data.angle(j)} | {degrees_minutes(v["trajectory.start"][j])} | '
                     f'{degrees_minutes(v["trajectory.final"][j])} | '
                     f'{degrees_minutes(angle)} | {math.degrees(angle):.4f} | {paper} |')
    note = f'Achieved = last {JS} position, at t = {data.end_time:g} s'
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
        lines.append(f'| {data.angle(j)} | {math.degrees(peak[j]):.4f} | '
                     f'{math.degrees(rms[j]):.4f} | '
                     f'{error[-1, j]:+.4f} | {"never" if last is None else f"{last:.3f}"} |')
    return lines + ['', f'Over {len(t)} steps matched by stamp. The run ends at T, so instead '
                    f'of a settling time the table gives the final error and the last time '
                    f'|e| exceeded {band} (a time equal to the end means it was still outside).']


def energy_section(data):
    """Return the energy-balance lines of report.md: the residual at the end, relative."""
    terms = energy_terms(data.bag.streams[interface.ENERGY.name])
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


def skipped_lines(skipped, data, unfit=()):
    """
    Return the lines of what was not drawn: per missing topic, then per output unfit.

    A missing topic's line names it and the outputs skipped for it; an output that cannot
    be drawn for the run's arm has 'skipped NAME: REASON'.
    """
    return [f'{data.bag.topic(topic)} {data.reason(topic)}: {", ".join(o.name for o in items)} '
            'skipped'
            for topic, items in skipped.items()] + [
        f'skipped {output.name}: {reason}' for output, reason in unfit]


def skipped_messages_section(data):
    """Return the table of report.md of the messages left out: topic, reason, count."""
    return ['## Messages skipped', '',
            'Messages in the bag without the shape the node set gives them (another '
            'publisher, e.g. `ros2 topic pub`) and repeats of a stamp (a step the plant '
            're-sent, and the answers to it) are left out of the tables and figures above.',
            '', '| topic | reason | messages |', '|---|---|---|'] + [
        f'| {data.bag.topic(topic)} | {reason} | {count} |'
        for (topic, reason), count in data.bag.skipped.items()] + ['']


def arm_line(data):
    """Return the line under report.md's title: which arm ran."""
    if data.paper_arm:
        return ('Two-link planar arm after Chhillar & Narwal (2018), recorded by the '
                'planar2dof_sim node set.')
    name = f'`{data.arm.name}`' if data.arm is not None else '(name unknown)'
    return (f'Serial arm {name} from its URDF, {len(data.joints)} joints '
            f'({", ".join(data.joints)}), recorded by the planar2dof_sim node set; the '
            "figures follow the paper's, the arm drawn from joint to joint in the x–y and x–z "
            'planes.')


def report_markdown(data, written, skipped, seconds, unfit=()):
    """
    Return the text of report.md.

    :param unfit: [(Output, reason)] not drawn for the run's arm
    """
    lines = [f'# Run report: {os.path.basename(data.bag.path)}', '', arm_line(data), '']
    sections = [run_section, coverage_section]
    if data.run is not None:
        sections.append(table3_section)
    if data.available(SP):
        sections.append(tracking_section)
    if data.available(interface.ENERGY.name):
        sections.append(energy_section)
    for section in sections:
        lines += section(data) + ['']
    lines += figures_section(written)
    if data.bag.skipped:
        lines += skipped_messages_section(data)
    if skipped or unfit:
        lines += ['## Skipped', ''] + [f'- {line}'
                                       for line in skipped_lines(skipped, data, unfit)]
        lines.append('')
    lines.append(f'Report written in {seconds:.1f} s.')
    return '\n'.join(lines) + '\n'
