# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Install darkstore_sim: modules and the sim node executable under lib/."""

from setuptools import find_packages, setup

package_name = 'darkstore_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='darkstore developers',
    maintainer_email='dev@darkstore.invalid',
    description=(
        'The darkstore store geometry, routers, Gymnasium environment and the '
        'digital-twin sim node.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim_node = darkstore_sim.sim_node:main',
            'lifecycle_manager = darkstore_sim.lifecycle_manager:main',
            'fake_hardware_node = darkstore_sim.fake_hardware_node:main',
            'fleet_sim_node = darkstore_sim.fleet_sim_node:main',
        ],
    },
)
