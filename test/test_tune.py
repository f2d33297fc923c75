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
``tune``: 10 Optuna trials on Dask; its parameter file runs the node set and tracks better.

The search covers the proportional and integral gains of both joints over the node-set
test's run (harness.node_set.RUN_DURATION of the maneuver), each trial also run 5 control
periods late. The written file is run as a lockstep node set (ROS_DOMAIN_ID 180) beside the
defaults (181); the bags' max errors are compared, and the tuned bag's against the offline
loop of the same file.
"""

from harness.node_set import joint_states, max_error_deg, RUN_DURATION, run_node_set
import numpy as np
from planar2dof_sim import closed_loop, params
from planar2dof_sim.study import tune
import yaml

SPEC = {'name': 'tune10', 'seed': 1, 'trials': 10, 'delay': 5,
        'fixed': {'run_duration': RUN_DURATION},
        'parameters': {'pid.kp[0]': {'uniform': {'low': 0.5, 'high': 3.0}},
                       'pid.kp[1]': {'uniform': {'low': 0.2, 'high': 1.2}},
                       'pid.ki[0]': {'uniform': {'low': 1.0, 'high': 8.0}},
                       'pid.ki[1]': {'uniform': {'low': 1.0, 'high': 8.0}}}}


def test_a_tuned_file_runs_the_node_set_and_tracks_better_than_the_defaults(tmp_path, capsys):
    """Prove tune's file launches as is and its bag's max errors beat the defaults' bag."""
    spec = tmp_path / 'tune.yaml'
    spec.write_text(yaml.safe_dump(SPEC, sort_keys=False))
    out = tmp_path / 'tuned.yaml'
    assert tune.main([str(spec), '--out', str(out), '--workers', '2']) == 0
    printed = capsys.readouterr().out
    assert printed.count('\ntrial ') == 10 and 'defaults' in printed and 'tuned' in printed
    tuned_values = params.load(str(out))
    assert tuned_values['pid.kp'] != params.SCHEMA['pid.kp'].default
    # Trials ran the studies' ROSW; the launched plant keeps the run's own integrator.
    assert tuned_values['integrator.method'] == params.SCHEMA['integrator.method'].default
    runs = {}
    # The harness puts the file first: its own -p (lockstep, the recorder waited for) win.
    for domain, (name, extra) in enumerate((('tuned', ['--params-file', str(out)]),
                                            ('defaults', [])),
                                           start=180):
        folder = tmp_path / name
        folder.mkdir()
        bag, codes, _ = run_node_set(folder, domain, extra)
        assert codes['plant'] == 0, codes
        runs[name] = max_error_deg(joint_states(bag), tuned_values if name == 'tuned'
                                   else params.load(overrides={'run_duration': RUN_DURATION}))
    offline, _ = closed_loop.run(tuned_values).tracking_error()
    np.testing.assert_allclose(runs['tuned'], np.degrees(offline), rtol=0, atol=1e-7)
    print(f'max error [deg]: tuned {runs["tuned"]}, defaults {runs["defaults"]}')
    assert np.sum(runs['tuned']) < np.sum(runs['defaults'])
    assert np.all(runs['tuned'] <= runs['defaults'])
