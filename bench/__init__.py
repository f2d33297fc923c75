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
The benchmarks: figures of the physics core, the node set, DDS, the recorder, the studies.

Run from the repository root as modules, after ``source scripts/env.sh``:
``python -m bench.benchmark`` (all eight figures; ``scripts/benchmark.sh`` installs MuJoCo
first), or one part: ``bench.bench_core``, ``bench.mujoco_reference``, ``bench.dds_pingpong``,
``bench.node_set_bench``, ``bench.recorder_throughput``, ``bench.sweep_bench`` (a study's
sweep on Dask beside MuJoCo's), ``bench.engine_overhead`` (Dask's or Ray's start-up and
per-task overhead); ``bench.delay_margin`` and
``bench.reliability`` print README's delay-margin and Reliability tables. The root on
``sys.path`` gives them each other, :mod:`harness`, and the working tree's planar2dof_sim
ahead of an installed copy; the nodes they start are the installed executables. Not
installed (setup.py).
"""
