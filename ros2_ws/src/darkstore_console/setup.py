# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Install darkstore_console: the console node under lib/; page and Foxglove layout in share/."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'darkstore_console'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/web', sorted(glob('web/*'))),
        ('share/' + package_name + '/foxglove', sorted(glob('foxglove/*.json'))),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='darkstore developers',
    maintainer_email='dev@darkstore.invalid',
    description=(
        'The web console of the darkstore graph (live store, queue, charts, roles, uploads, '
        'bag replay) and a Foxglove WebSocket server for its topics.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'console_node = darkstore_console.console_node:main',
        ],
    },
)
