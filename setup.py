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

"""Packaging for planar2dof_sim (ament_python)."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'planar2dof_sim'

setup(
    name=PACKAGE,
    version='0.1.0',
    # Only the package: harness/ and bench/ (the tests' and benchmarks') stay in the repository.
    packages=find_packages(include=[PACKAGE, PACKAGE + '.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        ('share/' + PACKAGE + '/config', glob('config/*.yaml') + glob('config/*.xml')),
        ('share/' + PACKAGE + '/urdf', glob('urdf/*.urdf')),
        ('share/' + PACKAGE + '/rviz', glob('rviz/*.rviz')),
        ('share/' + PACKAGE + '/foxglove', glob('foxglove/*.json')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='The planar2dof_sim Authors',
    maintainer_email='planar2dof-sim@example.com',
    description='Two-link planar robot arm (multibond-graph model) as a virtual ROS 2 device.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'simulate = planar2dof_sim.simulate:main',
            'plant = planar2dof_sim.plant_node:main',
            'trajectory = planar2dof_sim.trajectory_node:main',
            'pid = planar2dof_sim.pid_node:main',
            'container = planar2dof_sim.container:main',
            'run_summary = planar2dof_sim.run_summary:main',
            'recorder = planar2dof_sim.recorder_node:main',
            'bag_repair = planar2dof_sim.bag.repair:main',
            'report = planar2dof_sim.report.cli:main',
            'sweep = planar2dof_sim.study.sweep:main',
            'tune = planar2dof_sim.study.tune:main',
        ],
    },
)
