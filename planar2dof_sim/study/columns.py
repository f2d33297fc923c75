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
The columns of a study's table, named once for the sampler, the rows, the store and plots.

A row holds the sample's index, its parameter values (one column per swept key, named as
the spec names it, e.g. ``pid.kp[1]``), its options, then the metrics below; per-joint
metrics end in ``_jN`` (joint N, from 1) and their unit.
"""

#: Column of the sample's index: the row's key (resume and deduplication go by it).
SAMPLE = 'sample'
#: Option columns: the measurement delay [control periods] and the integrator method.
OPTIONS = ('command_delay', 'integrator')
#: Whole-run metrics: worst max |e| over the joints [rad], share of steps with a joint at
#: pid.effort_limit, relative energy-balance residual, stable flag, wall time [s], and the
#: failure text of a run that stopped (empty when it finished).
RUN_METRICS = ('max_error_rad', 'saturated_share', 'energy_residual', 'stable', 'wall_time_s',
               'failure')
#: Per-joint metrics, each column name with ``{j}`` the joint number from 1.
JOINT_METRICS = ('max_error_j{j}_rad', 'rms_error_j{j}_rad', 'final_error_j{j}_rad',
                 'peak_torque_j{j}_Nm')


def joint_metric_names(n_joints):
    """Return the per-joint metric columns, joint by joint, e.g. ``max_error_j1_rad``."""
    return [name.format(j=j) for j in range(1, n_joints + 1) for name in JOINT_METRICS]


def metric_names(n_joints):
    """Return every metric column of an arm with ``n_joints`` joints, per-joint ones first."""
    return joint_metric_names(n_joints) + list(RUN_METRICS)


def numeric_metric_names(n_joints):
    """Return the metric columns that hold numbers (a heat map or a tuner may use them)."""
    return [name for name in metric_names(n_joints) if name not in ('stable', 'failure')]
