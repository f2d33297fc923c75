#!/usr/bin/env bash
# Copyright 2026 The planar2dof_sim Authors
# SPDX-License-Identifier: Apache-2.0
#
# The test command: set-up if needed, then `colcon test` over every test (unit, physics,
# ROS processes, linters); exits non-zero when any test fails.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
cd "$root"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
# Tests pick their own ROS_DOMAIN_IDs from this base; keep stray nodes of the user's away.
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-61}"
./scripts/setup.sh
# shellcheck disable=SC1091
source scripts/env.sh
status=0
colcon test --base-paths . --return-code-on-test-failure --event-handlers console_direct+ \
  --pytest-args -q -p no:cacheprovider "$@" || status=$?
colcon test-result --all --verbose || true
exit "$status"
