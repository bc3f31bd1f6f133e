# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Benchmark the web console against the graph at full speed, with 1 and then 10 pages open.

Run in the ROS environment (``source env.sh``), under the shared lock::

    python bench/bench_console.py [--seconds 600] [--pages 10] [--out FILE.json]

The graph (slotting, sim, picker with the optimal router, recorder) runs on an
isolated DDS domain; a client keeps ``--outstanding`` pick-lists open all the
time, so the robot moves as fast as the graph goes. The console node serves
headless Chromium pages (viewer token). The first half of the run has one page
open, the second half ``--pages``. Measured:

* update lag: for every state update a page receives, now minus the header
  stamp of the newest ``robot_state`` in it (both clocks are this machine's),
  p50 / p95 / max per phase, over every page; and the part of it spent before
  the server rendered the update (stamp → render);
* updates per second each page received (the server caps it at ``rate``);
* moves per second of the graph (the sim's ``moves`` counter on ``diagnostics``);
* the console process's CPU (share of one core) per phase, and its RSS every 5 s.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import platform
import statistics
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'tests'))  # the DDS and browser helpers live with the tests
sys.path.insert(0, str(ROOT / 'ros2_ws' / 'src' / 'darkstore_console'))

from console_harness import ConsoleGraph, launch_chromium, Load  # noqa: E402
import numpy as np  # noqa: E402
from playwright.sync_api import sync_playwright  # noqa: E402
from ros_harness import RosClient  # noqa: E402

CLK = os.sysconf('SC_CLK_TCK')


def cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of a process (from /proc)."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK


def rss_mb(pid: int) -> float:
    """Resident memory of a process in MB (from /proc)."""
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024
    return float('nan')


def pct(values: list[float], q: float) -> float:
    """Return the ``q``-th percentile, in ms."""
    return round(float(np.percentile(values, q)) * 1e3, 2)


def sim_moves(cg: ConsoleGraph) -> int:
    """Return the sim's applied-move counter as the console shows it."""
    for d in cg.get('/api/state', 'viewer')['diagnostics']:
        if d['name'].endswith(': twin'):
            return int(d['values'].get('moves', 0))
    return 0


def phase(cg: ConsoleGraph, load: Load, pages: list, seconds: float,
          memory: list[dict[str, float]], t0: float) -> dict:
    """Run ``seconds`` with ``pages`` open; return the figures of the phase."""
    for pg in pages:
        pg.evaluate('window.darkstore.lag = []; window.darkstore.lagServer = [];'
                    'window.darkstore.received = 0')
    pid = cg.console_pid()
    cpu0, wall0, moves0 = cpu_seconds(pid), time.monotonic(), sim_moves(cg)
    load.run_for(seconds, sample=lambda: memory.append(
        {'t': round(time.monotonic() - t0, 1), 'rss_mb': round(rss_mb(pid), 1),
         'pages': len(pages)}))
    cpu1, wall1, moves1 = cpu_seconds(pid), time.monotonic(), sim_moves(cg)
    lags: list[float] = []
    server: list[float] = []
    rates = []
    for pg in pages:
        lags += pg.evaluate('window.darkstore.lag')
        server += pg.evaluate('window.darkstore.lagServer')
        rates.append(pg.evaluate('window.darkstore.received') / (wall1 - wall0))
    return {'pages': len(pages), 'seconds': round(wall1 - wall0, 1), 'samples': len(lags),
            'lag_ms_p50': pct(lags, 50), 'lag_ms_p95': pct(lags, 95),
            'lag_ms_max': pct(lags, 100),
            'to_server_render_ms_p50': pct(server, 50), 'to_server_render_ms_p95': pct(server, 95),
            'updates_per_s_per_page_mean': round(statistics.fmean(rates), 2),
            'moves_per_s': round((moves1 - moves0) / (wall1 - wall0), 1),
            'server_cpu_share_of_one_core': round((cpu1 - cpu0) / (wall1 - wall0), 3)}


def main() -> int:
    """Run the benchmark and write the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=600.0, help='whole run (two halves)')
    ap.add_argument('--pages', type=int, default=10, help='pages open in the second half')
    ap.add_argument('--outstanding', type=int, default=8, help='pick-lists kept open')
    ap.add_argument('--rate', type=float, default=20.0, help="console's updates/s per page")
    ap.add_argument('--out', type=Path, default=ROOT / 'bench' / 'results' / 'console.json')
    ns = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix='bench_console_') as tmp:
        cg = ConsoleGraph(Path(tmp), record=True, console_params={'rate': ns.rate})
        cg.start()
        client = RosClient(cg.domain, 'bench_console_client')
        try:
            load = Load(client, cg.skus, ns.outstanding)
            client.spin_until(lambda: load.pub.get_subscription_count() >= 2, 30)
            memory: list[dict[str, float]] = []
            t0 = time.monotonic()
            with sync_playwright() as p:
                browser = launch_chromium(p)
                pages = []
                for _ in range(ns.pages):
                    pg = browser.new_context(viewport={'width': 1400, 'height': 1000}).new_page()
                    pages.append(pg)
                pages[0].goto(cg.page_url('viewer'))
                pages[0].wait_for_function('window.darkstore.state', timeout=30000)
                load.run_for(3.0)  # warm up
                one = phase(cg, load, pages[:1], ns.seconds / 2, memory, t0)
                for pg in pages[1:]:
                    pg.goto(cg.page_url('viewer'))
                    pg.wait_for_function('window.darkstore.state', timeout=30000)
                many = phase(cg, load, pages, ns.seconds / 2, memory, t0)
                browser.close()
        finally:
            client.close()
            cg.stop()
    rss = [m['rss_mb'] for m in memory]
    result = {
        'command': ' '.join([Path(sys.argv[0]).as_posix(), *sys.argv[1:]]),
        'machine': {'cpus': os.cpu_count(), 'python': platform.python_version()},
        'seconds': ns.seconds, 'rate_cap_per_page': ns.rate, 'outstanding': ns.outstanding,
        'pick_lists': {'sent': load.sent, 'completed': load.completed},
        'phases': [one, many],
        'memory': {'start_mb': rss[0], 'end_mb': rss[-1], 'max_mb': max(rss),
                   'samples': memory},
    }
    ns.out.parent.mkdir(parents=True, exist_ok=True)
    ns.out.write_text(json.dumps(result, indent=1) + '\n')
    print(json.dumps({k: v for k, v in result.items() if k != 'memory'}, indent=1))
    print(f'memory start {rss[0]} MB, end {rss[-1]} MB, max {max(rss)} MB → {ns.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
