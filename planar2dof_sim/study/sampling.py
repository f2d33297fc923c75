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
A study's samples: each one's parameter values, deterministic from the seed and its index.

Sample i sits at grid point i // count (the grid axes' Cartesian product, the first axis
slowest) and is draw i % count there. Its uniform and normal draws come from
``numpy.random.default_rng([seed, i])``, one per axis in the spec's order, so they depend on
the seed and the index alone; the Latin-hypercube axes share one design of every sample
(``scipy.stats.qmc.LatinHypercube(d, seed=seed)``), made here before anything runs. The
table is therefore the same whatever runs the samples, and in whatever order.
"""

from dataclasses import dataclass
import itertools

import numpy as np
from scipy.stats import qmc, truncnorm

from .spec import RANDOM, SpecError
from .. import params


@dataclass(frozen=True)
class Sample:
    """
    One run of a study.

    :ivar index: its index, 0 … n_samples − 1 (the row's key)
    :ivar point: ((spec key, value), …) of the swept keys, in the spec's order
    :ivar values: the validated flat parameters of the run
    :ivar command_delay: measurement delay [control periods]
    """

    index: int
    point: tuple
    values: dict
    command_delay: int


def _bounds(axis):
    """Return the (low, high) of a normal axis: its own, else the schema's range."""
    spec = params.SCHEMA[axis.name]
    low, high = axis.argument('low'), axis.argument('high')
    low = (spec.minimum if spec.minimum is not None else -np.inf) if low is None else low
    high = (spec.maximum if spec.maximum is not None else np.inf) if high is None else high
    return low, high


def draw(axis, u):
    """
    Return the value of a non-grid axis at the unit-interval draw ``u``.

    uniform and latin-hypercube: low + u·(high − low); normal: the quantile ``u`` of the
    normal (mean, std) truncated to its low, high (or the schema's range).
    """
    if axis.kind == 'normal':
        mean, std = axis.argument('mean'), axis.argument('std')
        low, high = _bounds(axis)
        return float(truncnorm.ppf(u, (low - mean) / std, (high - mean) / std, loc=mean,
                                   scale=std))
    low, high = axis.argument('low'), axis.argument('high')
    return float(low + u * (high - low))


def with_value(values, axis, value):
    """Set one axis's value in the flat parameters (an array entry in a copy of the array)."""
    if axis.index is None:
        values[axis.name] = value
    else:
        entries = list(values[axis.name])
        entries[axis.index] = value
        values[axis.name] = entries


def samples(spec):
    """
    Return every :class:`Sample` of a :class:`~planar2dof_sim.study.spec.StudySpec`.

    :raises SpecError: naming the sample and its first parameter the schema refuses (e.g.
        two swept entries that disagree in a check across parameters)
    """
    grid = list(itertools.product(*(axis.values for axis in spec.grid_axes)))
    lhs_axes = [axis for axis in spec.axes if axis.kind == 'latin-hypercube']
    random_axes = [axis for axis in spec.axes if axis.kind in RANDOM]
    design = (qmc.LatinHypercube(d=len(lhs_axes), seed=spec.seed).random(spec.n_samples)
              if lhs_axes else None)
    result = []
    for index in range(spec.n_samples):
        grid_values = dict(zip((a.key for a in spec.grid_axes), grid[index // spec.count]))
        draws = np.random.default_rng([spec.seed, index]).random(len(random_axes))
        drawn = {a.key: draw(a, u) for a, u in zip(random_axes, draws)}
        if design is not None:
            drawn.update({a.key: draw(a, u) for a, u in zip(lhs_axes, design[index])})
        values = dict(spec.base, **{'integrator.method': spec.integrator})
        point = []
        for axis in spec.axes:
            value = grid_values[axis.key] if axis.kind == 'grid' else drawn[axis.key]
            with_value(values, axis, value)
            point.append((axis.key, value))
        try:
            values = params.validate(values)
        except params.ParameterError as error:
            raise SpecError(f'sample {index} ({dict(point)}): {error}') from None
        result.append(Sample(index, tuple(point), values, spec.command_delay))
    return result
