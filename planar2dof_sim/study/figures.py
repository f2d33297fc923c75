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
The pictures of a study: a heat map over two grid axes, the spread of the errors.

Each draws on a matplotlib Figure of its own (Agg canvas, no pyplot, no global state), as
the report does. Angles are drawn in degrees (the table holds radians: ``_rad`` columns).
"""

import math

from matplotlib.colors import LogNorm
from matplotlib.figure import Figure
import numpy as np


def _label(metric):
    """Return a metric's axis label and the factor from the table's unit to the drawn one."""
    if metric.endswith('_rad'):
        return metric[:-len('_rad')] + ' [°]', math.degrees(1.0)
    return metric, 1.0


def heatmap(table, x, y, metric, path):
    """
    Draw the mean of ``metric`` over each (x, y) grid point as a heat map; save it to path.

    The colours are logarithmic when the cells span more than a factor of ten.

    :param table: the study's rows (pyarrow Table); x, y: two grid axes' columns
    """
    xs, ys, zs = (np.asarray(table[c].to_pylist(), dtype=float) for c in (x, y, metric))
    x_values, y_values = np.unique(xs), np.unique(ys)
    grid = np.full((len(y_values), len(x_values)), np.nan)
    label, factor = _label(metric)
    for i, y_value in enumerate(y_values):
        for j, x_value in enumerate(x_values):
            cell = zs[(xs == x_value) & (ys == y_value)]
            if len(cell):
                grid[i, j] = np.nanmean(cell) * factor if np.any(np.isfinite(cell)) else np.nan
    figure = Figure(figsize=(6.4, 4.8), dpi=80)
    axes = figure.subplots()
    finite = grid[np.isfinite(grid)]
    # A colour scale in decades where the cells span more than one (an unstable corner).
    spread = finite.size and finite.min() > 0.0 and finite.max() > 10.0 * finite.min()
    image = axes.imshow(grid, origin='lower', aspect='auto', cmap='viridis',
                        norm=LogNorm() if spread else None)
    axes.set_xticks(range(len(x_values)), [f'{v:.3g}' for v in x_values])
    axes.set_yticks(range(len(y_values)), [f'{v:.3g}' for v in y_values])
    for i in range(len(y_values)):
        for j in range(len(x_values)):
            if np.isfinite(grid[i, j]):
                red, green, blue, _ = image.cmap(image.norm(grid[i, j]))
                dark = 0.299 * red + 0.587 * green + 0.114 * blue < 0.5
                axes.text(j, i, f'{grid[i, j]:.3g}', ha='center', va='center', fontsize=7,
                          color='white' if dark else 'black')
    axes.set_xlabel(x)
    axes.set_ylabel(y)
    figure.colorbar(image, label=label)
    axes.set_title(f'{label} over {x} and {y}')
    figure.tight_layout()
    figure.savefig(path)
    return path


def error_distributions(table, n_joints, path):
    """
    Draw histogram and empirical CDF of the final and max error per joint; save to path.

    One column of panels per joint, the final error (signed) above the max |e|; rows of
    runs that stopped (NaN) are left out and counted in the title.
    """
    figure = Figure(figsize=(4.0 * n_joints, 6.0), dpi=80)
    grid = figure.subplots(2, n_joints, squeeze=False)
    stopped = 0
    for j in range(1, n_joints + 1):
        for row, name in enumerate((f'final_error_j{j}_rad', f'max_error_j{j}_rad')):
            values = np.asarray(table[name].to_pylist(), dtype=float)
            stopped = max(stopped, int(np.sum(~np.isfinite(values))))
            values = np.sort(values[np.isfinite(values)]) * math.degrees(1.0)
            axes = grid[row, j - 1]
            axes.hist(values, bins=30, color='tab:blue', alpha=0.6)
            axes.set_ylabel('runs', color='tab:blue')
            cdf = axes.twinx()
            cdf.plot(values, np.arange(1, len(values) + 1) / max(len(values), 1),
                     color='tab:red')
            cdf.set_ylim(0.0, 1.0)
            cdf.set_ylabel('CDF', color='tab:red')
            axes.set_xlabel(('final error' if row == 0 else 'max |error|') + f' joint {j} [°]')
    figure.suptitle(f'{len(table)} runs' + (f', {stopped} stopped' if stopped else ''))
    figure.tight_layout()
    figure.savefig(path)
    return path
