# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Test harness for real nodes: isolated DDS domains, node processes that always stop.

* :func:`isolated_env` gives a process environment on its own ``ROS_DOMAIN_ID``
  with localhost-only discovery.
* :class:`NodeProcesses` starts executables (``lib/<pkg>/<exe>``) or Python
  scripts as separate processes, each in its own process group, and stops all
  of them (SIGTERM, then SIGKILL) however the test ends.
* :class:`RosClient` is the test's own rclpy node in a private context on the
  same domain, with helpers to wait for messages.
"""

from __future__ import annotations

import itertools
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Any, Callable

ROOT = Path(__file__).resolve().parents[1]
_DOMAINS = itertools.count()


class LostReplyError(Exception):
    """Raised by a test's service callback after taking a request: no reply goes out.

    The way tests lose a DDS reply on purpose (Fast DDS drops one when the server's
    reply writer has not matched the client yet); their spin loops catch it.
    """


SETTLE_S = 1.0
"""Seconds a client waits after discovering a server before its first request: the
server's reply writer matches this client a moment after the client sees the server."""

_CLAIMS: list[tuple[int, Any]] = []   # (domain id, open lock file) this process holds


def next_domain_id() -> int:
    """Return a domain id that no other test here or in a parallel run on this machine uses.

    Each id is claimed with an exclusive ``flock`` on ``/tmp/darkstore-ros-domain-<id>.lock``
    (released when the process ends); a process keeps its last two claims (a test may
    hold a client's domain and a console graph's) and gives the older ones back.
    Two suites at once once picked the same id from the old pid arithmetic.
    """
    import fcntl

    start = os.getpid() * 7 + next(_DOMAINS)
    for k in range(100):
        domain = 1 + (start + k) % 100
        if any(d == domain for d, _ in _CLAIMS):
            continue
        f = open(f'/tmp/darkstore-ros-domain-{domain}.lock', 'a')
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            f.close()
            continue
        _CLAIMS.append((domain, f))
        while len(_CLAIMS) > 2:
            _, old = _CLAIMS.pop(0)
            old.close()
        return domain
    raise RuntimeError('every ROS domain id 1..100 is claimed by another test run')


def isolated_env(domain_id: int, ros_home: Path | None = None, **extra: str) -> dict[str, str]:
    """Return the environment for processes on ``domain_id``, discovery on this machine.

    ``ros_home`` (ROS_HOME: logs, the picker's journal) keeps a test's files its own.
    """
    env = dict(os.environ)
    if ros_home is not None:
        env['ROS_HOME'] = str(ros_home)
    env.update({'ROS_DOMAIN_ID': str(domain_id), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                'PYTHONUNBUFFERED': '1', 'RCUTILS_COLORIZED_OUTPUT': '0'})
    env.pop('ROS_LOCALHOST_ONLY', None)
    env.update(extra)
    return env


def executable(package: str, name: str) -> Path:
    """Return the path of an installed node executable, as ``ros2 run`` finds it."""
    from ament_index_python.packages import get_package_prefix

    return Path(get_package_prefix(package)) / 'lib' / package / name


class NodeProcesses:
    """Processes of one test; :meth:`stop_all` ends every one of them."""

    def __init__(self, domain_id: int, log_dir: Path) -> None:
        self.domain_id = domain_id
        self.log_dir = log_dir
        self.procs: dict[str, subprocess.Popen] = {}

    def start_node(self, package: str, name: str, *ros_args: str, label: str | None = None,
                   args: tuple[str, ...] = ()) -> subprocess.Popen:
        """Start ``lib/<package>/<name>`` with ``--ros-args`` (``-p k:=v``, ``-r ...``)."""
        cmd = [sys.executable, str(executable(package, name)), *args]
        if ros_args:
            cmd += ['--ros-args', *ros_args]
        return self.start(cmd, label or name)

    def start(self, cmd: list[str], label: str) -> subprocess.Popen:
        """Start any command in its own process group on this test's domain."""
        if label in self.procs:
            raise ValueError(f'a process labelled {label!r} is already running')
        log = open(self.log_dir / f'{label}.log', 'w')  # noqa: SIM115 - closed by the OS
        proc = subprocess.Popen(cmd, env=isolated_env(self.domain_id, self.log_dir / 'ros_home'),
                                stdout=log,
                                stderr=subprocess.STDOUT, start_new_session=True, cwd=ROOT)
        self.procs[label] = proc
        return proc

    def log(self, label: str) -> str:
        """Return everything the process wrote so far."""
        return (self.log_dir / f'{label}.log').read_text(errors='replace')

    def kill(self, label: str, sig: int = signal.SIGKILL) -> None:
        """Send ``sig`` to the process group of one process and reap it."""
        proc = self.procs.pop(label)
        self._signal(proc, sig)
        proc.wait(timeout=10)

    @staticmethod
    def _signal(proc: subprocess.Popen, sig: int) -> None:
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            pass

    def stop_all(self, timeout: float = 5.0) -> None:
        """SIGTERM every process group, SIGKILL what is left after ``timeout``."""
        for proc in self.procs.values():
            self._signal(proc, signal.SIGTERM)
        deadline = time.monotonic() + timeout
        for proc in self.procs.values():
            try:
                proc.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                self._signal(proc, signal.SIGKILL)
                proc.wait(timeout=5)
        self.procs.clear()


class RosClient:
    """The test's rclpy node on the test's domain (its own context, nothing global)."""

    def __init__(self, domain_id: int, name: str = 'test_client') -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_until(self, predicate: Callable[[], bool], timeout: float) -> bool:
        """Spin until ``predicate()`` holds or ``timeout`` seconds pass; return the predicate."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return True
            self.executor.spin_once(timeout_sec=0.05)
        return predicate()

    def call(self, srv_type: Any, name: str, request: Any, timeout: float = 60.0,
             idempotent: bool = True, attempt: float = 10.0) -> Any:
        """Call a service and return its response; fail the test with the reason.

        ``service_is_ready`` turns true when the server's request reader has matched, which
        can be before its response writer matches this client; a request sent in that gap is
        answered into the void (seen in CI on a loaded machine). So the call waits a moment
        after discovery and, for an ``idempotent`` request (a query), re-sends every
        ``attempt`` seconds until ``timeout``. A state-changing request is sent once.
        """
        cli = self.node.create_client(srv_type, name)
        try:
            assert self.spin_until(cli.service_is_ready, timeout=timeout), f'{name} not offered'
            self.spin_until(lambda: False, timeout=SETTLE_S)
            deadline = time.monotonic() + timeout
            while True:
                left = deadline - time.monotonic()
                fut = cli.call_async(request)
                wait = min(attempt, left) if idempotent else left
                if self.spin_until(fut.done, timeout=max(wait, 0.0)):
                    return fut.result()
                cli.remove_pending_request(fut)
                assert idempotent and time.monotonic() < deadline, f'{name} did not answer'
        finally:
            self.node.destroy_client(cli)

    def wait_action_server(self, client: Any, timeout: float) -> bool:
        """Wait until ``client``'s action server is discovered, then :data:`SETTLE_S` more.

        A goal is a service request: sent the moment ``server_is_ready`` turns true, its
        answer can be lost the same way as a service's (see :meth:`call`), and a goal is
        never re-sent. CI saw ``send_goal_async`` never complete in such a gap.
        """
        if not self.spin_until(client.server_is_ready, timeout=timeout):
            return False
        self.spin_until(lambda: False, timeout=SETTLE_S)
        return True

    def collect(self, msg_type: Any, topic: str, qos: Any = 10) -> list:
        """Subscribe and return the (growing) list of received messages."""
        box: list = []
        self.node.create_subscription(msg_type, topic, box.append, qos)
        return box

    def close(self) -> None:
        """Destroy the node and shut the context down."""
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()


def latched_qos() -> Any:
    """Return TRANSIENT_LOCAL + RELIABLE + depth 1, as the layout and map topics use."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    return QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def spinner(executor: Any, tolerate: tuple[type[BaseException], ...] = ()) -> Any:
    """Return ``spin(seconds, until=None)`` for in-process tests of nodes on ``executor``.

    It spins for ``seconds`` or until ``until()`` holds and returns ``until()`` (``True``
    without one); exceptions of the ``tolerate`` types raised by a callback are ignored
    (e.g. :class:`LostReplyError`, a reply the test made lose).
    """
    def spin(seconds: float, until: Any = None) -> bool:
        end = time.monotonic() + seconds
        while time.monotonic() < end and not (until and until()):
            try:
                executor.spin_once(timeout_sec=0.02)
            except tolerate:
                pass
        return until() if until else True
    return spin
