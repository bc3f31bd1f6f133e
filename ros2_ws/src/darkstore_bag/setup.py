# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Install darkstore_bag: bag I/O and analysis modules, the recorder node under lib/."""

from setuptools import find_packages, setup

package_name = 'darkstore_bag'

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
        'Recording darkstore runs to rosbag2 MCAP bags (the recorder node), reading, '
        'repairing and replaying them, and the per-run analysis and report.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'recorder_node = darkstore_bag.recorder_node:main',
        ],
    },
)
