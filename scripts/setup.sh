#!/usr/bin/env bash
# Copyright 2026 The planar2dof_sim Authors
# SPDX-License-Identifier: Apache-2.0
#
# Idempotent set-up: a project-local venv with the pinned requirements (skipped when a
# system ROS 2 Jazzy is sourced), then `colcon build` into install/. Re-running it when
# nothing changed only re-checks a stamp and lets colcon find nothing to rebuild.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

if [ "${ROS_DISTRO:-}" = "jazzy" ] && python3 -c 'import rclpy' 2>/dev/null; then
  echo "[setup] using the sourced system ROS 2 Jazzy"
  python3 -c 'import mcap, numba, scipy, yaml, dask, distributed, pyarrow, optuna, tqdm, hypothesis' 2>/dev/null \
    || python3 -m pip install -q -r requirements-system.txt
else
  stamp=.venv/.requirements.sha256
  want=$(sha256sum requirements.txt | cut -d' ' -f1)
  if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "[setup] creating .venv with pinned requirements (first run takes a minute)"
    python3 -m venv .venv
    .venv/bin/python -m pip install -q -r requirements.txt 2>&1 | { grep -v 'is ignored: it is neither' || true; }
    [ "${PIPESTATUS[0]}" -eq 0 ] || { echo '[setup] pip install failed' >&2; exit 1; }
    echo "$want" > "$stamp"
  fi
  # shellcheck disable=SC1091
  source .venv/bin/activate
  export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
fi

mkdir -p log
# colcon takes seconds to find nothing to do; a launch should not. Rebuild only when a file
# it installs (or a folder: one added or removed) is newer than the last build.
inputs=(planar2dof_sim config urdf rviz foxglove resource package.xml setup.py setup.cfg)
if [ ! -f log/build.stamp ] || [ ! -d install/planar2dof_sim ] \
    || [ -n "$(find "${inputs[@]}" -name __pycache__ -prune -o -newer log/build.stamp -print -quit)" ]; then
  touch log/build.stamp.next  # before the build: a file edited during it is seen next time
  colcon build --base-paths . > log/last_build.txt 2>&1 \
    || { cat log/last_build.txt 2>/dev/null; echo "[setup] colcon build failed" >&2; exit 1; }
  mv log/build.stamp.next log/build.stamp
fi
# Compile the numba model and integrators into the caches (__pycache__) of the installed and
# the source package, so that the first node or simulate run loads machine code instead of
# compiling it (about ten seconds). From / the installed package is imported, from the
# root the source tree.
warm='from planar2dof_sim.closed_loop import warm_up; warm_up()'
# numba checks a cached function against its own file only: chain_derivative compiled
# before joint.py changed would still run the old joint law. Any change to the compiled
# sources drops every cache, source tree and install alike.
# compiled_loop's kernel holds the machine code of the PID law, the integrator and the model;
# the integrator's method codes come from integration_methods.
compiled=$(cat planar2dof_sim/model/*.py planar2dof_sim/integration_methods.py \
  planar2dof_sim/integrator/*.py planar2dof_sim/pid_law.py planar2dof_sim/compiled_loop.py \
  | sha256sum | cut -d' ' -f1)
if [ "$(cat log/numba_sources.sha256 2>/dev/null)" != "$compiled" ]; then
  find planar2dof_sim install -name '*.nbi' -delete -o -name '*.nbc' -delete 2>/dev/null || true
  rm -f log/numba_warm.sha256
  echo "$compiled" > log/numba_sources.sha256
fi
# Warm once per change of the compiled sources (each warm-up loads numba: seconds), again
# only if a cache folder was emptied (install/ or __pycache__ removed).
cached() { compgen -G "$1/model/__pycache__/*.nbi" > /dev/null; }
if [ "$(cat log/numba_warm.sha256 2>/dev/null)" != "$compiled" ] || ! cached planar2dof_sim \
    || ! cached "$(echo install/planar2dof_sim/lib/python3*/site-packages/planar2dof_sim)"; then
  ( set +u; source install/setup.bash; cd / && python3 -c "$warm" ) \
    || { echo "[setup] numba warm-up of install/ failed" >&2; exit 1; }
  python3 -c "$warm" || { echo "[setup] numba warm-up of the source tree failed" >&2; exit 1; }
  echo "$compiled" > log/numba_warm.sha256
fi
echo "[setup] built: install/planar2dof_sim/lib/planar2dof_sim/"
