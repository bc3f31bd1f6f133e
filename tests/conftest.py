# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Shared pytest set-up: the source tree on ``sys.path`` and the ROS process fixtures."""

import os
from pathlib import Path
import sys

ROOT = Path(__file__).resolve().parents[1]
for pkg in ('darkstore_sim', 'darkstore_slotting', 'darkstore_picker', 'darkstore_bag'):
    src = str(ROOT / 'ros2_ws' / 'src' / pkg)
    if src not in sys.path:
        sys.path.insert(0, src)
for extra in (ROOT, ROOT / 'cli', ROOT / 'tests'):
    if str(extra) not in sys.path:
        sys.path.insert(0, str(extra))

import pytest  # noqa: E402
from ros_harness import next_domain_id, NodeProcesses, RosClient  # noqa: E402


def _ros_available() -> bool:
    try:
        import darkstore_msgs.msg  # noqa: F401
        import rclpy  # noqa: F401
    except ImportError:
        return False
    return True


@pytest.fixture
def ros_domain() -> int:
    """Give this test a fresh ROS_DOMAIN_ID."""
    if not _ros_available():
        if os.environ.get('DARKSTORE_ROS_ENV'):
            pytest.fail('rclpy/darkstore_msgs do not import in the ROS environment')
        pytest.skip('rclpy/darkstore_msgs not importable: run through `darkstore test`')
    return next_domain_id()


@pytest.fixture
def nodes(ros_domain: int, tmp_path):
    """Start node processes on the test's domain; all are stopped when the test ends."""
    procs = NodeProcesses(ros_domain, tmp_path)
    try:
        yield procs
    finally:
        procs.stop_all()


@pytest.fixture
def ros_client(ros_domain: int):
    """Give the test its own rclpy node on the test's domain."""
    client = RosClient(ros_domain)
    try:
        yield client
    finally:
        client.close()
