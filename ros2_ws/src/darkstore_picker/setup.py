# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Install darkstore_picker: modules, the picker node under lib/ and the shipped models."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'darkstore_picker'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/models', glob('models/*')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='darkstore developers',
    maintainer_email='dev@darkstore.invalid',
    description=(
        'Pick-list validation, the learned PPO picking policy and routers, and the '
        'picker node driving the robot.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'picker_node = darkstore_picker.picker_node:main',
            'fleet_dispatcher_node = darkstore_picker.fleet_dispatcher_node:main',
        ],
        # the learned fleet policy as a fleet planner of darkstore_sim (planner:=mappo)
        'darkstore.fleet_planners': [
            'mappo = darkstore_picker.fleet_policy:FleetPolicyPlanner',
        ],
    },
)
