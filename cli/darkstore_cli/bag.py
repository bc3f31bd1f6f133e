# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""``darkstore bag info|report|repair|play``: what ``ros2 bag`` would do, plus our report."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
import time


def _info(ns: argparse.Namespace) -> int:
    from darkstore_bag.bag import bag_info

    info = bag_info(ns.bag)
    if ns.json:
        print(json.dumps(info, indent=2))
        return 0
    print(f'bag:       {info["path"]}  (metadata.yaml: {"yes" if info["has_metadata"] else "NO"})')
    print(f'messages:  {info["messages"]}   duration: {info["duration_s"]:.2f} s')
    width = max((len(t) for t in info['topics']), default=5)
    for topic, t in info['topics'].items():
        print(f'  {topic:<{width}}  {t["count"]:>7}  {t["type"]}')
    return 0


def _report(ns: argparse.Namespace) -> int:
    from darkstore_bag.analysis import write_report

    out = ns.out or Path(ns.bag).with_name(Path(ns.bag).name + '_report')
    figures = write_report(ns.bag, out)
    print_summary(figures)
    print(f'report: {Path(out) / "report.html"} (and report.md, pick_lists.csv, summary.json)')
    return 0


def print_summary(figures: dict) -> None:
    """Print the run's summary table."""
    rows = [('pick-lists sent', figures['sent']), ('completed', figures['completed']),
            ('rejected', figures['rejected']), ('failed', figures['failed']),
            ('lost (no final status)', figures['lost']),
            ('mean steps / optimal', figures['steps_over_optimal_mean']),
            ('p95 steps / optimal', figures['steps_over_optimal_p95']),
            ('collisions', figures['collisions']),
            ('first-move latency median (ms)', figures['first_move_latency_ms_median'])]
    fleet = figures.get('fleet')
    if fleet:
        rows += [('fleet: pick-lists per hour', fleet['pick_lists_per_hour']),
                 ('fleet: pick-lists per 1000 ticks', fleet['pick_lists_per_1000_ticks']),
                 ('fleet: blocked share', fleet['blocked_share'])]
        rows += [(f'  {rid}: completed / blocked share',
                  f'{r["pick_lists_completed"]} / {r["blocked_share"]:.3f}')
                 for rid, r in fleet['robots'].items()]
    for name, value in rows:
        text = f'{value:.4f}' if isinstance(value, float) else 'n/a' if value is None \
            else str(value)
        print(f'  {name:<32} {text}')


def _repair(ns: argparse.Namespace) -> int:
    from darkstore_bag.bag import repair_bag

    counts = repair_bag(ns.bag)
    print(f'repaired {ns.bag}: {sum(counts.values())} messages kept '
          f'({", ".join(f"{t}: {n}" for t, n in counts.items())})')
    return 0


def _play(ns: argparse.Namespace) -> int:
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rosgraph_msgs.msg import Clock

    from darkstore_bag.bag import iter_raw
    from darkstore_bag.recorder_node import message_class
    from darkstore_sim.qos import COMMANDS, TOPICS

    messages = sorted(iter_raw(ns.bag), key=lambda m: m[2])
    if ns.topics:
        messages = [m for m in messages if m[0] in ns.topics]
    else:  # a recorded /clock would fight the live sim's (or --clock's); ask for it by name
        messages = [m for m in messages if m[0] != '/clock']
    if not messages:
        sys.stderr.write(f'darkstore bag play: no messages to play in {ns.bag}\n')
        return 2
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('darkstore_bag_play', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    pubs = {}
    for topic, msgtype, _, _ in messages:
        if topic not in pubs:
            qos = TOPICS.get(topic.rsplit('/', 1)[-1], (None, COMMANDS))[1]
            pubs[topic] = node.create_publisher(message_class(msgtype), topic, qos)
    clock = node.create_publisher(Clock, '/clock', 10) if ns.clock else None
    wait = time.monotonic() + ns.wait
    while time.monotonic() < wait:  # let subscribers discover the publishers
        executor.spin_once(timeout_sec=0.05)
    t0, start = messages[0][2], time.monotonic()
    try:
        for topic, _, stamp, data in messages:
            due = start + (stamp - t0) / 1e9 / ns.rate if ns.rate > 0 else 0.0
            while time.monotonic() < due:
                executor.spin_once(timeout_sec=min(0.01, max(0.0, due - time.monotonic())))
            if clock is not None:
                msg = Clock()
                msg.clock.sec, msg.clock.nanosec = divmod(int(stamp), 10**9)
                clock.publish(msg)
            pubs[topic].publish(data)
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
    except KeyboardInterrupt:
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
    print(f'played {len(messages)} messages from {ns.bag}')
    return 0


def bag_main(argv: list[str]) -> int:
    """``darkstore bag ...``."""
    parser = argparse.ArgumentParser(prog='darkstore bag',
                                     description='Inspect, analyse, repair and replay bags.')
    sub = parser.add_subparsers(dest='verb', required=True)
    p = sub.add_parser('info', help='topics, types, counts and duration')
    p.add_argument('bag', type=Path)
    p.add_argument('--json', action='store_true', help='print JSON')
    p.set_defaults(func=_info)
    p = sub.add_parser('report', help='per-pick-list table, figures, heatmap, GIF, HTML')
    p.add_argument('bag', type=Path)
    p.add_argument('--out', type=Path, default=None, help='report folder (default BAG_report)')
    p.set_defaults(func=_report)
    p = sub.add_parser('repair', help='rewrite a bag whose recorder died (restores metadata)')
    p.add_argument('bag', type=Path)
    p.set_defaults(func=_repair)
    p = sub.add_parser('play', help='republish a bag at recorded timing (or faster)')
    p.add_argument('bag', type=Path)
    p.add_argument('--rate', type=float, default=1.0, help='speed factor; 0 = as fast as possible')
    p.add_argument('--clock', action='store_true', help='publish /clock from the bag times')
    p.add_argument('--topics', nargs='*', default=None,
                   help='only these topics (a recorded /clock plays only when named here)')
    p.add_argument('--wait', type=float, default=1.0,
                   help='seconds to wait for subscribers before playing')
    p.set_defaults(func=_play)
    ns = parser.parse_args(argv)
    if not Path(ns.bag).exists():
        sys.stderr.write(f'darkstore bag {ns.verb}: {ns.bag} does not exist\n')
        return 2
    try:
        return int(ns.func(ns))
    except (FileNotFoundError, ValueError) as exc:
        sys.stderr.write(f'darkstore bag {ns.verb}: {exc}\n')
        return 2
