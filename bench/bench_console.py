# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Benchmark the web console against the fleet graph at full speed, with 1 and then 10 pages.

Run in the ROS environment (``source env.sh``), under the shared lock::

    python bench/bench_console.py [--seconds 600] [--pages 10] [--robots 8]
                                  [--tick-period 0.01] [--out FILE.json]

The graph is the real fleet graph of ``darkstore launch --robots N`` (slotting,
fleet_sim_node with the PIBT planner ticking every ``--tick-period`` seconds,
fleet_dispatcher_node; no recorder unless ``--record``) on an isolated DDS
domain. A client keeps ``--outstanding`` pick-lists open all the time (2 per
robot by default), so every robot always has a tour and the graph makes as
many moves as its tick rate allows: 8 robots at 100 ticks/s is up to 800
moves/s, and 800 ``robot_state`` + 100 ``fleet_state`` messages a second into
the console. The console node serves headless Chromium pages (viewer token) that
stand for the operators' browsers: on this machine they share the 2 cores with
the graph, so they run at ``--browser-nice`` 10 and take the CPU the graph and
the console leave (a page costs about 15 ms of CPU per update in headless,
software-rendered Chromium; 10 pages at 20 updates/s would need 3 cores).
The first half of the run has one page open, the second half ``--pages``.

Measured, per phase:

* update lag: for every robot in every state update a page receives, the
  page's clock minus the header stamp of that robot's newest ``robot_state``
  (both clocks are this machine's), p50 / p95 / max over every page, and the
  part of it before the server rendered the update (stamp → render); the pages'
  samples are collected every 5 s, so the whole phase counts;
* updates per second each page received (the server caps it at ``--rate``);
* the graph's speed from the ``fleet_state`` counters the console shows: moves
  made per second (``steps``), refused or held-back moves (``blocked_waits``),
  ticks per second and ``robot_state`` messages per second (ticks × robots);
* the console process's CPU (share of one core), and its RSS every 5 s; for context
  the CPU of the headless Chromium processes and of the graph's nodes, and the
  machine's load average (the 2 cores are shared).

The target of issue 13 is ≥ 400 moves/s; ``moves_per_s`` says whether a phase
reached it (``reached_400_moves_per_s``).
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

from training.results_io import write_result  # noqa: E402

CLK = os.sysconf('SC_CLK_TCK')
TARGET_MOVES_PER_S = 400.0
HARVEST = ('[window.darkstore.lag.splice(0), window.darkstore.lagServer.splice(0),'
           ' window.darkstore.received]')
"""Take (and empty) a page's lag samples; its count of updates received."""


def cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of a process (from /proc)."""
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK


def descendants(root: int) -> dict[int, str]:
    """Return ``{pid: command name}`` of every living descendant of ``root``."""
    parent: dict[int, int] = {}
    names: dict[int, str] = {}
    for d in Path('/proc').iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / 'stat').read_text()
        except OSError:
            continue
        head, tail = stat.rsplit(')', 1)
        parent[int(d.name)] = int(tail.split()[1])
        names[int(d.name)] = head.split('(', 1)[1]
    out: dict[int, str] = {}
    frontier = [root]
    while frontier:
        p = frontier.pop()
        for child, ppid in parent.items():
            if ppid == p and child not in out:
                out[child] = names[child]
                frontier.append(child)
    return out


def group_cpu(pids: list[int]) -> float:
    """Return the summed CPU seconds of the processes still alive among ``pids``."""
    total = 0.0
    for pid in pids:
        try:
            total += cpu_seconds(pid)
        except (OSError, IndexError):
            pass
    return total


def rss_mb(pid: int) -> float:
    """Resident memory of a process in MB (from /proc)."""
    for line in Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024
    raise RuntimeError(f'no VmRSS for process {pid}')


def pct(values: list[float], q: float) -> float:
    """Return the ``q``-th percentile of seconds, in ms."""
    if not values:
        raise RuntimeError('no lag samples: the pages received no state update')
    return round(float(np.percentile(values, q)) * 1e3, 2)


def fleet_counters(cg: ConsoleGraph) -> dict[str, int]:
    """Return the fleet's tick and summed counters as the console shows them."""
    fleet = cg.get('/api/state', 'viewer')['fleet']
    if fleet is None:
        raise RuntimeError('the console shows no fleet_state')
    robots = fleet['robots']
    return {'tick': int(fleet['tick']), 'robots': len(robots),
            'steps': sum(int(r['steps']) for r in robots),
            'blocked_waits': sum(int(r['blocked_waits']) for r in robots)}


class Pages:
    """The open pages and what they measured since the phase began."""

    def __init__(self, pages: list) -> None:
        self.pages = pages
        self.lag: list[float] = []
        self.server: list[float] = []
        self.received = [0] * len(pages)

    def reset(self) -> None:
        """Forget what the pages measured so far."""
        for pg in self.pages:
            pg.evaluate(HARVEST)
        self.received = [int(pg.evaluate('window.darkstore.received')) for pg in self.pages]
        self.lag, self.server = [], []

    def harvest(self) -> None:
        """Move the pages' lag samples here."""
        for pg in self.pages:
            lag, server, _ = pg.evaluate(HARVEST)
            self.lag += lag
            self.server += server

    def rates(self, seconds: float, start: list[int]) -> list[float]:
        """Return updates per second per page over ``seconds``."""
        return [(int(pg.evaluate('window.darkstore.received')) - n) / seconds
                for pg, n in zip(self.pages, start)]


def phase(cg: ConsoleGraph, load: Load, pages: Pages, seconds: float,
          memory: list[dict[str, float]], t0: float) -> dict:
    """Run ``seconds`` with ``pages`` open; return the figures of the phase."""
    pages.reset()
    start_received = list(pages.received)
    pid = cg.console_pid()

    def sample() -> None:
        memory.append({'t': round(time.monotonic() - t0, 1), 'rss_mb': round(rss_mb(pid), 1),
                       'pages': len(pages.pages)})
        pages.harvest()

    browser = [p for p, name in descendants(os.getpid()).items() if 'chrom' in name]
    graph = [p.pid for p in cg.graph.procs.values()]
    cpu0, wall0, c0 = cpu_seconds(pid), time.monotonic(), fleet_counters(cg)
    b0, g0, load0 = group_cpu(browser), group_cpu(graph), os.getloadavg()[0]
    load.run_for(seconds, sample=sample)
    cpu1, wall1, c1 = cpu_seconds(pid), time.monotonic(), fleet_counters(cg)
    b1, g1 = group_cpu(browser), group_cpu(graph)
    pages.harvest()
    wall = wall1 - wall0
    ticks_per_s = (c1['tick'] - c0['tick']) / wall
    moves = (c1['steps'] - c0['steps']) / wall
    return {'pages': len(pages.pages), 'seconds': round(wall, 1), 'samples': len(pages.lag),
            'lag_ms_p50': pct(pages.lag, 50), 'lag_ms_p95': pct(pages.lag, 95),
            'lag_ms_max': pct(pages.lag, 100),
            'to_server_render_ms_p50': pct(pages.server, 50),
            'to_server_render_ms_p95': pct(pages.server, 95),
            'updates_per_s_per_page_mean': round(statistics.fmean(
                pages.rates(wall, start_received)), 2),
            'moves_per_s': round(moves, 1),
            'blocked_waits_per_s': round((c1['blocked_waits'] - c0['blocked_waits']) / wall, 1),
            'ticks_per_s': round(ticks_per_s, 1),
            'robot_states_per_s': round(ticks_per_s * c1['robots'], 1),
            'reached_400_moves_per_s': moves >= TARGET_MOVES_PER_S,
            'server_cpu_share_of_one_core': round((cpu1 - cpu0) / wall, 3),
            'browser_cpu_share_of_one_core': round((b1 - b0) / wall, 3),
            'graph_cpu_share_of_one_core': round((g1 - g0) / wall, 3),
            'load_average_1m': [round(load0, 2), round(os.getloadavg()[0], 2)]}


def fleet_graph(cg: ConsoleGraph, robots: int, tick_period: float, record: bool) -> None:
    """Make ``cg`` start the fleet graph of ``darkstore launch --robots N`` instead."""
    from darkstore_cli.graph import Graph

    overrides = {'slotting_node': {'layout_file': str(cg.work / 'layout.json')},
                 'fleet_sim_node': {'tick_period': tick_period},
                 'recorder_node': {'bag_path': str(cg.bag), 'flush_period': 1.0}}
    cg.graph = Graph(overrides=overrides, record=record, log_dir=cg.work / 'logs', env=cg.env,
                     robots=robots)


def renice_browser(nice: int) -> int:
    """Set every thread of our Chromium processes to ``nice``; return how many were set.

    Linux niceness is per thread, and a new thread or process inherits its creator's.
    """
    count = 0
    for pid, name in descendants(os.getpid()).items():
        if 'chrom' not in name:
            continue
        for task in Path(f'/proc/{pid}/task').glob('*'):
            try:
                os.setpriority(os.PRIO_PROCESS, int(task.name), nice)
                count += 1
            except (OSError, ValueError):
                pass  # the thread ended
    return count


def open_pages(browser, cg: ConsoleGraph, n: int) -> list:
    """Open ``n`` viewer pages and wait until each shows the state."""
    pages = []
    for _ in range(n):
        pg = browser.new_context(viewport={'width': 1400, 'height': 1000}).new_page()
        pg.goto(cg.page_url('viewer'))
        pg.wait_for_function('window.darkstore.state', timeout=30000)
        pages.append(pg)
    return pages


def main() -> int:
    """Run the benchmark and write the JSON."""
    from darkstore_sim.qos import readers_ready

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--seconds', type=float, default=600.0, help='whole run (two halves)')
    ap.add_argument('--pages', type=int, default=10, help='pages open in the second half')
    ap.add_argument('--robots', type=int, default=8, help='robots of the fleet (>= 2)')
    ap.add_argument('--tick-period', type=float, default=0.01,
                    help="fleet_sim_node's tick_period (s)")
    ap.add_argument('--outstanding', type=int, default=0,
                    help='pick-lists kept open (0: 2 per robot)')
    ap.add_argument('--rate', type=float, default=20.0, help="console's updates/s per page")
    ap.add_argument('--record', action='store_true', help='run the recorder too')
    ap.add_argument('--browser-nice', type=int, default=10,
                    help="niceness of the Chromium pages (they stand for operators' own "
                         'machines: they get the CPU the graph and the console leave); 0 = as '
                         'the graph')
    ap.add_argument('--out', type=Path, default=ROOT / 'bench' / 'results' / 'console.json')
    ns = ap.parse_args()
    if ns.robots < 2:
        ap.error('--robots must be at least 2 (one robot is the sim/picker graph)')
    outstanding = ns.outstanding or 2 * ns.robots
    load_start = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix='bench_console_') as tmp:
        cg = ConsoleGraph(Path(tmp), record=ns.record, console_params={'rate': ns.rate})
        fleet_graph(cg, ns.robots, ns.tick_period, ns.record)
        cg.start()
        client = RosClient(cg.domain, 'bench_console_client')
        try:
            load = Load(client, cg.skus, outstanding)
            if not client.spin_until(lambda: readers_ready(
                    client.node, load.pub, 'pick_list', 'fleet_dispatcher_node'), 30):
                raise RuntimeError('the fleet dispatcher never matched our pick_list publisher')
            client.spin_until(lambda: False, timeout=0.3)
            memory: list[dict[str, float]] = []
            t0 = time.monotonic()
            with sync_playwright() as p:
                browser = launch_chromium(p)
                renice_browser(ns.browser_nice)
                pages = open_pages(browser, cg, 1)
                renice_browser(ns.browser_nice)
                load.run_for(5.0)  # warm up: every robot on a tour
                one = phase(cg, load, Pages(pages), ns.seconds / 2, memory, t0)
                pages += open_pages(browser, cg, ns.pages - 1)
                renice_browser(ns.browser_nice)
                many = phase(cg, load, Pages(pages), ns.seconds / 2, memory, t0)
                browser.close()
        finally:
            client.close()
            cg.stop()
    rss = [m['rss_mb'] for m in memory]
    result = {
        'command': ' '.join([Path(sys.argv[0]).as_posix(), *sys.argv[1:]]),
        'machine': {'cpus': os.cpu_count(), 'python': platform.python_version(),
                    'load_average_1m_at_start': round(load_start, 2)},
        'driver': (f'the real fleet graph (darkstore launch --robots {ns.robots}): '
                   f'fleet_sim_node, PIBT planner, tick_period {ns.tick_period} s, '
                   f'fleet_dispatcher_node; recorder {"on" if ns.record else "off"}'),
        'seconds': ns.seconds, 'robots': ns.robots, 'tick_period_s': ns.tick_period,
        'recorder': ns.record, 'rate_cap_per_page': ns.rate, 'outstanding': outstanding,
        'browser_nice': ns.browser_nice,
        'pick_lists': {'sent': load.sent, 'completed': load.completed},
        'phases': [one, many],
        'memory': {'start_mb': rss[0], 'end_mb': rss[-1], 'max_mb': max(rss),
                   'samples': memory},
    }
    write_result(ns.out, result)
    print(json.dumps({k: v for k, v in result.items() if k != 'memory'}, indent=1))
    print(f'memory start {rss[0]} MB, end {rss[-1]} MB, max {max(rss)} MB → {ns.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
