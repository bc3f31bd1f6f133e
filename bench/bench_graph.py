# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Benchmark the node graph over DDS: latency, steps/s, a burst, a soak, the recorder.

Run in the ROS environment (``make bench`` or ``.venv/bin/darkstore run``-style
shell: ``source env.sh``)::

    python bench/bench_graph.py [--burst 10000] [--soak-seconds 180] [--out FILE.json]

Every figure is measured here, on an isolated DDS domain, and written to JSON:

* ``latency``: pick-lists sent one at a time; pick-list publish → first ``Move``
  seen by a subscriber (ms), and moves per second while a pick-list runs;
* ``burst``: N pick-lists published at once (random 1–3 items; a few invalid
  ones mixed in), then every final status awaited: sent / completed / rejected /
  failed / lost, pick-lists with more than one final status, recorder counts
  against published counts, node memory (RSS) at start, middle and end;
* ``soak``: a sustained stream at the capacity measured in the burst;
* ``recorder``: messages per second the recorder takes without loss.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import platform
import statistics
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'tests'))  # the DDS isolation helpers live with the tests

from darkstore_msgs.msg import Move, PickList, PickListStatus  # noqa: E402
import numpy as np  # noqa: E402
from ros_harness import isolated_env, next_domain_id, RosClient  # noqa: E402

from darkstore_bag.bag import bag_info  # noqa: E402
from darkstore_cli.graph import Graph  # noqa: E402
from darkstore_sim.env import default_layout  # noqa: E402
from darkstore_sim.qos import COMMANDS, STATUS  # noqa: E402
from training.results_io import write_result  # noqa: E402

FINAL = (PickListStatus.STATE_REJECTED, PickListStatus.STATE_COMPLETED,
         PickListStatus.STATE_FAILED, PickListStatus.STATE_CANCELLED)


def rss_mb(pid: int) -> float:
    """Resident memory of a process in MB (from /proc)."""
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return float('nan')


class Bench:
    """One graph on its own domain plus a client."""

    def __init__(self, work: Path, policy: str, queue_size: int) -> None:
        self.domain = next_domain_id()
        layout = default_layout()
        self.skus = layout.skus
        path = layout.save(work / 'layout.json')
        self.bag = work / 'bag'
        self.graph = Graph(overrides={
            'slotting_node': {'layout_file': str(path)},
            'recorder_node': {'bag_path': str(self.bag)},
            'picker_node': {'policy': policy, 'queue_size': queue_size},
            'sim_node': {'state_rate': 0.0}},
            log_dir=work / 'logs', env=isolated_env(self.domain, work / 'ros_home'))
        self.graph.start()
        if not self.graph.wait_ready(timeout=90):
            raise RuntimeError(f'graph did not come up; logs in {work / "logs"}')
        self.client = RosClient(self.domain, 'bench_client')
        self.statuses: list[PickListStatus] = []
        self.moves: list[tuple[float, str]] = []
        self.client.node.create_subscription(PickListStatus, 'pick_list_status',
                                             self.statuses.append, STATUS)
        self.client.node.create_subscription(
            Move, 'move', lambda m: self.moves.append((time.monotonic(), m.pick_list_id)),
            COMMANDS)
        self.pub = self.client.node.create_publisher(PickList, 'pick_list', COMMANDS)
        self.client.spin_until(lambda: self.pub.get_subscription_count() >= 2, 30)
        self.client.spin_until(lambda: False, 1.0)
        self.published = 0

    def send(self, pid: str, skus: list[int]) -> None:
        """Publish one pick-list."""
        self.pub.publish(PickList(id=pid, skus=skus))
        self.published += 1

    def finals(self) -> dict[str, list[PickListStatus]]:
        """Return the final statuses received, per pick-list id."""
        out: dict[str, list[PickListStatus]] = {}
        for s in self.statuses:
            if s.state in FINAL:
                out.setdefault(s.pick_list_id, []).append(s)
        return out

    def memory(self) -> dict[str, float]:
        """Return the RSS of every node process, MB."""
        return {name: round(rss_mb(p.pid), 1) for name, p in self.graph.procs.items()}

    def close(self) -> dict:
        """Stop the graph; return the bag's topics."""
        self.client.spin_until(lambda: False, 1.0)
        self.client.close()
        self.graph.stop()
        return bag_info(self.bag)['topics']


def latency(b: Bench, n: int, rng: np.random.Generator) -> dict:
    first_move_ms, steps_per_s = [], []
    for k in range(n):
        pid = f'lat-{k}'
        t0 = time.monotonic()
        b.send(pid, [int(s) for s in rng.choice(b.skus, size=3, replace=False)])
        done = b.client.spin_until(lambda pid=pid: pid in b.finals(), 30)
        if not done:
            continue
        mine = [t for t, p in b.moves if p == pid]
        final = b.finals()[pid][0]
        if mine:
            first_move_ms.append((mine[0] - t0) * 1e3)
            if len(mine) > 1 and mine[-1] > mine[0]:
                steps_per_s.append((len(mine) - 1) / (mine[-1] - mine[0]))
        del final
    q = np.percentile
    return {'pick_lists': n, 'measured': len(first_move_ms),
            'first_move_latency_ms_median': statistics.median(first_move_ms),
            'first_move_latency_ms_p95': float(q(first_move_ms, 95)),
            'steps_per_second_median': statistics.median(steps_per_s),
            'steps_per_second_p5': float(q(steps_per_s, 5))}


def burst(b: Bench, n: int, rng: np.random.Generator, timeout: float) -> dict:
    memory = {'start': b.memory()}
    sent: list[str] = []
    invalid = 0
    t0 = time.monotonic()
    for k in range(n):
        pid = f'burst-{k}'
        if k % 100 == 99:  # a few invalid ones: duplicates and unknown SKUs
            skus = [int(b.skus[0])] * 2 if k % 200 == 199 else [10**9 + k]
            invalid += 1
        else:
            skus = [int(s) for s in rng.choice(b.skus, size=int(rng.integers(1, 4)),
                                               replace=False)]
        b.send(pid, skus)
        sent.append(pid)
        if k % 200 == 0:
            b.client.executor.spin_once(timeout_sec=0)
    t_sent = time.monotonic() - t0
    deadline = time.monotonic() + timeout
    middle_taken = False
    while time.monotonic() < deadline:
        b.client.spin_until(lambda: False, 1.0)
        finals = b.finals()
        done = sum(1 for pid in sent if pid in finals)
        if not middle_taken and done >= n // 2:
            memory['middle'] = b.memory()
            middle_taken = True
        if done >= n:
            break
    t_all = time.monotonic() - t0
    memory['end'] = b.memory()
    every = b.finals()
    finals = {pid: every[pid] for pid in sent if pid in every}
    states = [f[0].state for f in finals.values()]
    completed = sum(s == PickListStatus.STATE_COMPLETED for s in states)
    return {
        'pick_lists': n, 'invalid_sent': invalid, 'publish_s': round(t_sent, 2),
        'all_final_s': round(t_all, 2),
        'completed': completed,
        'rejected': sum(s == PickListStatus.STATE_REJECTED for s in states),
        'failed': sum(s == PickListStatus.STATE_FAILED for s in states),
        'lost': sum(1 for pid in sent if pid not in finals),
        'more_than_one_final': sum(1 for f in finals.values() if len(f) > 1),
        'failed_reasons': sorted({f'{f[0].error_code}: {f[0].reason}' for f in finals.values()
                                  if f[0].state == PickListStatus.STATE_FAILED}),
        'capacity_pick_lists_per_s': round(completed / t_all, 2),
        'memory_rss_mb': memory,
    }


def soak(b: Bench, seconds: float, rate: float, rng: np.random.Generator) -> dict:
    sent = []
    t0 = time.monotonic()
    k = 0
    mem = [b.memory()]
    while time.monotonic() - t0 < seconds:
        due = t0 + k / rate
        b.client.spin_until(lambda due=due: time.monotonic() >= due, max(0.0, due -
                                                                          time.monotonic()))
        pid = f'soak-{k}'
        b.send(pid, [int(s) for s in rng.choice(b.skus, size=int(rng.integers(1, 4)),
                                               replace=False)])
        sent.append(pid)
        k += 1
        if k % int(max(1, rate * 30)) == 0:
            mem.append(b.memory())

    def all_final() -> bool:
        finals = b.finals()
        return all(p in finals for p in sent)

    b.client.spin_until(all_final, 120)
    mem.append(b.memory())
    finals = b.finals()
    return {'seconds': seconds, 'rate': rate, 'sent': len(sent),
            'completed': sum(finals[p][0].state == PickListStatus.STATE_COMPLETED
                             for p in sent if p in finals),
            'lost': sum(1 for p in sent if p not in finals),
            'memory_rss_mb_samples': mem}


def recorder_throughput(work: Path, rates: list[int], seconds: float) -> dict:
    """Publish statuses at fixed rates to a lone recorder; the fastest rate it keeps whole."""
    import os
    import signal
    import subprocess

    from darkstore_cli.ros import executable_path

    runs = []
    for rate in rates:
        domain = next_domain_id()
        bag = work / f'rec_bag_{rate}'
        proc = subprocess.Popen(
            [sys.executable, str(executable_path('darkstore_bag', 'recorder_node')),
             '--ros-args', '-p', f'bag_path:={bag}'],
            env=isolated_env(domain, work / 'ros_home'), stdout=subprocess.DEVNULL,
            stderr=subprocess.STDOUT, start_new_session=True)
        client = RosClient(domain, 'rec_bench')
        pub = client.node.create_publisher(PickListStatus, 'pick_list_status', STATUS)
        client.spin_until(lambda pub=pub: pub.get_subscription_count() >= 1, 30)
        client.spin_until(lambda: False, 1.0)
        n = int(rate * seconds)
        t0 = time.monotonic()
        for k in range(n):
            while time.monotonic() < t0 + k / rate:
                pass
            pub.publish(PickListStatus(pick_list_id=f'r{k}', steps=k))
        achieved = n / (time.monotonic() - t0)
        client.spin_until(lambda: False, 3.0)
        client.close()
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=60)
        got = bag_info(bag)['topics'].get('/pick_list_status', {}).get('count', 0)
        runs.append({'target_rate': rate, 'achieved_rate': round(achieved, 1),
                     'published': n, 'recorded': got, 'lost': n - got})
        print('recorder', runs[-1], flush=True)
    lossless = [r['achieved_rate'] for r in runs if r['lost'] == 0]
    return {'runs': runs, 'max_lossless_messages_per_s': max(lossless) if lossless else 0.0}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--policy', default='optimal')
    parser.add_argument('--latency-n', type=int, default=100)
    parser.add_argument('--burst', type=int, default=2000, help='pick-lists in the burst')
    parser.add_argument('--burst-timeout', type=float, default=900.0)
    parser.add_argument('--soak-seconds', type=float, default=0.0, help='0 = no soak')
    parser.add_argument('--recorder-rates', type=int, nargs='+',
                        default=[1000, 2000, 4000, 8000, 16000],
                        help='messages per second tried against the recorder')
    parser.add_argument('--recorder-seconds', type=float, default=3.0)
    parser.add_argument('--seed', type=int, default=7)
    parser.add_argument('--out', type=Path, default=ROOT / 'bench' / 'results' / 'graph.json')
    ns = parser.parse_args()
    rng = np.random.default_rng(ns.seed)
    results: dict = {'machine': {'python': platform.python_version(),
                                 'cpus': __import__('os').cpu_count()},
                     'policy': ns.policy, 'command': ' '.join(sys.argv)}
    with tempfile.TemporaryDirectory(prefix='darkstore_bench_') as tmp:
        work = Path(tmp)
        b = Bench(work / 'graph', ns.policy, queue_size=max(100, ns.burst + 10))
        try:
            results['latency'] = latency(b, ns.latency_n, rng)
            print('latency', results['latency'], flush=True)
            results['burst'] = burst(b, ns.burst, rng, ns.burst_timeout)
            print('burst', results['burst'], flush=True)
            if ns.soak_seconds > 0:
                rate = 0.8 * results['burst']['capacity_pick_lists_per_s']
                results['soak'] = soak(b, ns.soak_seconds, rate, rng)
                print('soak', results['soak'], flush=True)
        finally:
            published = {'/pick_list': b.published, '/pick_list_status': len(b.statuses),
                         '/move': len(b.moves)}
            topics = b.close()
        results['recorded_vs_published'] = {
            t: {'published_or_received': n, 'recorded': topics.get(t, {}).get('count', 0)}
            for t, n in published.items()}
        results['recorder'] = recorder_throughput(work, ns.recorder_rates,
                                                  ns.recorder_seconds)
    write_result(ns.out, results, indent=2)
    print(f'wrote {ns.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
