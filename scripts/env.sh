# Copyright 2026 The planar2dof_sim Authors
# SPDX-License-Identifier: Apache-2.0
#
# Source after scripts/setup.sh: puts the venv (or the system ROS 2), the built package, its
# executables (on PATH) and loopback-only discovery into the current shell.
_p2d_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if [ -x "$_p2d_root/.venv/bin/python" ] && ! { [ "${ROS_DISTRO:-}" = "jazzy" ] && python3 -c 'import rclpy' 2>/dev/null; }; then
  # shellcheck disable=SC1091
  source "$_p2d_root/.venv/bin/activate"
  case ":${AMENT_PREFIX_PATH:-}:" in
    *":$VIRTUAL_ENV:"*) ;;
    *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
  esac
fi
# colcon's setup scripts read unset variables; callers may run under `set -u`.
case $- in *u*) _p2d_nounset=1; set +u ;; *) _p2d_nounset= ;; esac
# shellcheck disable=SC1091
source "$_p2d_root/install/setup.bash"
[ -n "$_p2d_nounset" ] && set -u
# The package's executables (simulate, plant, report, ...) as commands, as `ros2 run` finds them.
case ":$PATH:" in
  *":$_p2d_root/install/planar2dof_sim/lib/planar2dof_sim:"*) ;;
  *) export PATH="$_p2d_root/install/planar2dof_sim/lib/planar2dof_sim:$PATH" ;;
esac
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
# Writers' heartbeats every 100 ms, not 3 s: a dropped sample is repaired at once (the file
# says why). A profile of the user's own is kept.
export FASTRTPS_DEFAULT_PROFILES_FILE="${FASTRTPS_DEFAULT_PROFILES_FILE:-$_p2d_root/config/fastdds_profile.xml}"
export ROS_LOG_DIR="${ROS_LOG_DIR:-$_p2d_root/log/ros}"
unset _p2d_root _p2d_nounset
