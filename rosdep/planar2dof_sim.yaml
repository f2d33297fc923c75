# Copyright 2026 The planar2dof_sim Authors
# SPDX-License-Identifier: Apache-2.0
#
# rosdep rules for the keys of package.xml that rosdistro's rosdep/python.yaml lacks: the
# PyPI-only libraries (named python3-<name>-pip, rosdistro's convention for pip rules) and
# python3-numba, whose rosdistro rule covers Debian and Ubuntu bionic/focal but not noble
# (Jazzy's Ubuntu). Use it before the default sources:
#   echo "yaml file://$PWD/rosdep/planar2dof_sim.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/10-planar2dof_sim.list
#   rosdep update && rosdep install --from-paths src --ignore-src -y
python3-mcap-pip:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-mcap-ros2-support-pip:
  debian:
    pip:
      packages: [mcap-ros2-support]
  ubuntu:
    pip:
      packages: [mcap-ros2-support]
python3-numba:
  debian: [python3-numba]
  ubuntu: [python3-numba]
python3-rosbags-pip:
  debian:
    pip:
      packages: [rosbags]
  ubuntu:
    pip:
      packages: [rosbags]
python3-dask-pip:
  debian:
    pip:
      packages: [dask]
  ubuntu:
    pip:
      packages: [dask]
python3-distributed-pip:
  debian:
    pip:
      packages: [distributed]
  ubuntu:
    pip:
      packages: [distributed]
python3-mujoco-pip:
  debian:
    pip:
      packages: [mujoco]
  ubuntu:
    pip:
      packages: [mujoco]
python3-optuna-pip:
  debian:
    pip:
      packages: [optuna]
  ubuntu:
    pip:
      packages: [optuna]
python3-pyarrow-pip:
  debian:
    pip:
      packages: [pyarrow]
  ubuntu:
    pip:
      packages: [pyarrow]
python3-tqdm-pip:
  debian:
    pip:
      packages: [tqdm]
  ubuntu:
    pip:
      packages: [tqdm]
