# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Install darkstore_slotting: modules and the slotting and order-stream nodes under lib/."""

from setuptools import find_packages, setup

package_name = 'darkstore_slotting'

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
        'Transaction mining (ABC, Apriori) and ILP slotting of SKUs to shelf slots; the '
        'slotting node publishing the layout.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'slotting_node = darkstore_slotting.slotting_node:main',
            'order_stream_node = darkstore_slotting.order_stream_node:main',
        ],
    },
)
