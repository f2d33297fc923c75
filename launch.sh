#!/usr/bin/env bash
# Copyright 2026 The planar2dof_sim Authors
# SPDX-License-Identifier: Apache-2.0
#
# Main job: set-up if needed, then the paper's maneuver. Until the ROS node set lands this
# runs the offline closed loop and keeps its CSV in bags/<run-id>/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cd "$root"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
./scripts/setup.sh
# shellcheck disable=SC1091
source scripts/env.sh
run_id=${RUN_ID:-run_$(date +%Y%m%d_%H%M%S)}
mkdir -p "bags/$run_id"
simulate --csv "bags/$run_id/simulate.csv" "$@"
ln -sfn "$run_id" bags/latest
echo "run: bags/$run_id"
