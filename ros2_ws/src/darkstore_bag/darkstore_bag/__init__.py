# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""darkstore_bag: recording runs to rosbag2 MCAP bags, reading them back, analysing them."""
