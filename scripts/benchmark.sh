#!/usr/bin/env bash
# Copyright 2026 The planar2dof_sim Authors
# SPDX-License-Identifier: Apache-2.0
#
# The performance benchmark (README, Performance): set-up, the benchmark-only dependencies
# (MuJoCo, bench/requirements.txt), then `python -m bench.benchmark` from the repository root
# with loopback-only discovery.
# Prints the figures and their references; a few minutes on 2 cores.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
./scripts/setup.sh
# shellcheck disable=SC1091
source scripts/env.sh
python -c 'import mujoco' 2>/dev/null \
  || python -m pip install -q -r bench/requirements.txt 2>&1 | { grep -v 'is ignored: it is neither' || true; }
python -m bench.benchmark "$@"
