# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The graph, a console node and headless Chromium (browser tests, benchmark, screenshot).

* :class:`ConsoleGraph` starts the darkstore graph (:class:`darkstore_cli.graph.Graph`) on
  an isolated DDS domain, creates one token per role, starts ``console_node`` as a process
  and waits until the page's API shows the layout and a robot.
* :func:`launch_chromium` starts Debian's ``/usr/bin/chromium`` through Playwright (no
  browser download); without it, it fails when ``CI`` is set and skips otherwise.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import socket
import subprocess
import sys
import time
from typing import Any
import urllib.error
import urllib.request

from ros_harness import executable, isolated_env, next_domain_id

CHROMIUM = '/usr/bin/chromium'
CHROMIUM_ARGS = ['--no-sandbox', '--headless', '--disable-gpu',
                 '--disable-background-networking', '--disable-component-update',
                 '--disable-sync', '--no-first-run']


def free_port() -> int:
    """Return a TCP port that was free a moment ago."""
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def launch_chromium(playwright: Any) -> Any:
    """Launch headless Debian Chromium; fail in CI, skip elsewhere, when it is missing."""
    if not os.access(CHROMIUM, os.X_OK):
        import pytest

        why = (f'{CHROMIUM} missing: apt-get install -y --no-install-recommends chromium '
               'chromium-driver')
        if os.environ.get('CI', '').lower() in ('1', 'true', 'yes'):
            pytest.fail(why)
        pytest.skip(why)
    return playwright.chromium.launch(executable_path=CHROMIUM, headless=True,
                                      args=CHROMIUM_ARGS)


class ConsoleGraph:
    """Slotting, sim, picker (and recorder) plus the console, on a domain of their own.

    The store is ``default_layout()``, or with ``slot_generated`` what the slotting
    node makes of generated orders (ABC classes and frequencies to look at).
    """

    def __init__(self, work: Path, policy: str = 'optimal', record: bool = True,
                 overrides: dict[str, dict[str, object]] | None = None,
                 console_params: dict[str, object] | None = None,
                 slot_generated: bool = False) -> None:
        from darkstore_console.auth import TokenStore

        from darkstore_cli.graph import Graph
        from darkstore_sim.env import default_layout

        self.work = Path(work)
        self.domain = next_domain_id()
        self.env = isolated_env(self.domain, self.work / 'ros_home')
        layout = default_layout()
        self.skus = layout.skus
        self.bag_dir = self.work / 'bags'
        self.bag = self.bag_dir / 'live'
        self.slot_generated = slot_generated
        slotting: dict[str, object] = {'time_limit': 2.0}
        if not slot_generated:  # else the parameter file's '' (slot generated orders)
            slotting['layout_file'] = str(layout.save(self.work / 'layout.json'))
        params = {'slotting_node': slotting,
                  'picker_node': {'policy': policy},
                  'recorder_node': {'bag_path': str(self.bag), 'flush_period': 0.2}}
        for node, values in (overrides or {}).items():
            params.setdefault(node, {}).update(values)
        self.graph = Graph(overrides=params, record=record, log_dir=self.work / 'logs',
                           env=self.env)
        self.state_dir = self.work / 'console'
        store = TokenStore(self.state_dir / 'tokens.json')
        self.tokens = {role: store.create(role, f'test-{role}')
                       for role in ('viewer', 'operator', 'admin')}
        self.port, self.foxglove_port = free_port(), free_port()
        self.console_params = {'port': self.port, 'foxglove_port': self.foxglove_port,
                               'state_dir': str(self.state_dir), 'bag_dir': str(self.bag_dir),
                               **(console_params or {})}
        self.console: subprocess.Popen | None = None

    @property
    def url(self) -> str:
        """The console's address."""
        return f'http://127.0.0.1:{self.port}'

    def start(self, timeout: float = 90.0) -> None:
        """Start the graph and the console; wait until the console shows layout and robot."""
        try:
            self._start(timeout)
        except BaseException:
            self.stop()
            raise

    def _start(self, timeout: float) -> None:
        self.graph.start()
        if not self.graph.wait_ready(timeout=timeout):
            raise RuntimeError(f'graph not ready; logs in {self.work / "logs"}')
        cmd = [sys.executable, str(executable('darkstore_console', 'console_node')),
               '--ros-args']
        for key, value in self.console_params.items():
            cmd += ['-p', f'{key}:={value}']
        log = open(self.work / 'logs' / 'console_node.log', 'w')  # noqa: SIM115
        self.console = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                        start_new_session=True)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.console.poll() is not None:
                raise RuntimeError(f'console exited: {self.log()[-2000:]}')
            try:
                state = self.get('/api/state')
            except (OSError, urllib.error.URLError):
                time.sleep(0.2)
                continue
            if state['layout_hash'] and state['robots']:
                if self.slot_generated:
                    self.skus = [s['sku'] for s in self.get('/api/layout')['slots']
                                 if s['sku'] is not None]
                return
            time.sleep(0.2)
        raise RuntimeError(f'console never showed layout and robot: {self.log()[-2000:]}')

    def log(self) -> str:
        """Return what the console node wrote."""
        return (self.work / 'logs' / 'console_node.log').read_text(errors='replace')

    def request(self, path: str, role: str = 'admin', body: Any = None) -> tuple[int, Any]:
        """Send one API request with ``role``'s token; return status and JSON body."""
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.url + path, data=data, method='POST' if data else 'GET',
                                     headers={'Authorization': f'Bearer {self.tokens[role]}',
                                              'Content-Type': 'application/json'})
        try:
            with urllib.request.urlopen(req, timeout=30) as res:
                return res.status, json.loads(res.read() or b'null')
        except urllib.error.HTTPError as exc:
            return exc.code, json.loads(exc.read() or b'null')

    def get(self, path: str, role: str = 'admin') -> Any:
        """Return the JSON of a GET that must succeed."""
        status, body = self.request(path, role)
        if status != 200:
            raise urllib.error.URLError(f'{path}: {status} {body}')
        return body

    def page_url(self, role: str) -> str:
        """Return the page address that signs in as ``role``."""
        return f'{self.url}/#token={self.tokens[role]}'

    def console_pid(self) -> int:
        """Return the console node's process id."""
        if self.console is None:
            raise RuntimeError('console not started')
        return self.console.pid

    def stop(self) -> None:
        """Stop the console, then the graph."""
        if self.console is not None and self.console.poll() is None:
            os.killpg(self.console.pid, 15)
            try:
                self.console.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(self.console.pid, 9)
                self.console.wait(timeout=5)
        self.graph.stop()


class Load:
    """Keeps ``outstanding`` random pick-lists (3-8 items) open on the picker."""

    def __init__(self, client: Any, skus: list[int], outstanding: int) -> None:
        from darkstore_msgs.msg import PickList, PickListStatus
        import numpy as np

        from darkstore_sim.qos import COMMANDS, STATUS

        self.final = (PickListStatus.STATE_REJECTED, PickListStatus.STATE_COMPLETED,
                      PickListStatus.STATE_FAILED, PickListStatus.STATE_CANCELLED)
        self.completed_state = PickListStatus.STATE_COMPLETED
        self.msg = PickList
        self.client = client
        self.skus = skus
        self.outstanding = outstanding
        self.open: set[str] = set()
        self.sent = self.completed = 0
        self.rng = np.random.default_rng(7)
        client.node.create_subscription(PickListStatus, 'pick_list_status', self.on_status,
                                        STATUS)
        self.pub = client.node.create_publisher(PickList, 'pick_list', COMMANDS)

    def on_status(self, msg: Any) -> None:
        """Close a pick-list at its final status."""
        if msg.state in self.final and msg.pick_list_id in self.open:
            self.open.discard(msg.pick_list_id)
            self.completed += msg.state == self.completed_state

    def top_up(self) -> None:
        """Publish pick-lists until ``outstanding`` are open."""
        while len(self.open) < self.outstanding:
            pid = f'bench-{self.sent}'
            k = int(self.rng.integers(3, 9))
            skus = [int(s) for s in self.rng.choice(self.skus, size=k, replace=False)]
            self.pub.publish(self.msg(id=pid, skus=skus))
            self.open.add(pid)
            self.sent += 1

    def run_for(self, seconds: float, every: float = 5.0, sample=None) -> None:
        """Spin and top up for ``seconds``; call ``sample()`` every ``every`` seconds."""
        end = time.monotonic() + seconds
        next_sample = time.monotonic()
        while time.monotonic() < end:
            self.top_up()
            self.client.executor.spin_once(timeout_sec=0.01)
            if sample is not None and time.monotonic() >= next_sample:
                sample()
                next_sample += every
