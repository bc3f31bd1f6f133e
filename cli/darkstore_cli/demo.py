# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""``darkstore demo``: the main job, end to end, on generated or real transactions.

1. transactions: generate Instacart-format files (or use ``--data``);
2. slotting: ``darkstore slot`` → ``layout.json``, ``slotting.json``, heatmap;
3. bring-up: slotting (publishing that layout), sim, picker, recorder nodes;
4. stream: the order-stream node sends ``--pick-lists`` held-out orders;
5. analysis: the bag → report (table, figures, heatmap, GIF) and a summary.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import shutil
import subprocess
import sys
import time

from darkstore_cli.bag import print_summary
from darkstore_cli.graph import Graph
from darkstore_cli.ros import executable_path


def demo_main(argv: list[str]) -> int:
    """Run the whole pipeline; exit 0 when every pick-list got exactly one final status."""
    parser = argparse.ArgumentParser(prog='darkstore demo', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--out', type=Path, default=Path('out/demo'),
                        help='output folder (default out/demo; its bag/ and report/ are '
                             'replaced)')
    parser.add_argument('--data', type=Path, default=None,
                        help='real transaction files (Instacart folder or order_id,sku CSV)')
    parser.add_argument('--format', default='instacart', choices=('instacart', 'csv'))
    parser.add_argument('--orders', type=int, default=5000,
                        help='orders to generate when --data is not given')
    parser.add_argument('--pick-lists', type=int, default=30, help='pick-lists to stream')
    parser.add_argument('--rate', type=float, default=3.0, help='pick-lists per second')
    parser.add_argument('--policy', default=None,
                        help='picker policy (default ppo): ppo, ppo_sampled, ppo_masked, '
                             'dagger, dagger_sampled, distance_rule or a router name; with '
                             '--robots > 1, ppo is the learned fleet policy (planner mappo)')
    parser.add_argument('--robots', type=int, default=1,
                        help='robots in the store (> 1: the fleet sim and dispatcher; the '
                             'summary adds per-robot and fleet figures)')
    parser.add_argument('--planner', default=None,
                        help='fleet planner with --robots > 1 (default pibt): pibt, '
                             'prioritized, independent, or mappo (the learned fleet policy)')
    parser.add_argument('--time-limit', type=float, default=10.0, help='ILP seconds')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--timeout', type=float, default=300.0,
                        help='seconds to wait for the stream to finish')
    ns = parser.parse_args(argv)
    from darkstore_picker.fleet_policy import launch_overrides

    try:   # the launch file's rule: a single-robot policy for a fleet is refused, not ignored
        walking = launch_overrides(ns.robots, ns.policy, ns.planner)
    except ValueError as exc:
        parser.error(str(exc))
    out = ns.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    for stale in ('bag', 'report', 'logs'):
        shutil.rmtree(out / stale, ignore_errors=True)

    data, fmt = ns.data, ns.format
    if data is None:
        from darkstore_slotting.generator import generate_instacart, GeneratorConfig

        data, fmt = out / 'data', 'instacart'
        print(f'[1/5] generating {ns.orders} Instacart-format orders in {data}', flush=True)
        generate_instacart(data, GeneratorConfig(n_orders=ns.orders, seed=ns.seed))
    else:
        print(f'[1/5] using transactions in {data} ({fmt})', flush=True)
    data = Path(data).resolve()

    print('[2/5] slotting (validation, ABC, Apriori, route search)', flush=True)
    from darkstore_slotting.cli import slot_main

    code = slot_main(['--data', str(data), '--format', fmt, '--out', str(out / 'layout.json'),
                      '--report', str(out / 'slotting.json'), '--heatmap',
                      str(out / 'layout_heatmap.png'), '--time-limit', str(ns.time_limit),
                      '--seed', str(ns.seed), '--holdout', 'last-order'])
    if code != 0:
        return code
    from darkstore_sim.layout import load_layout
    from darkstore_sim.render import render_store_png

    render_store_png(load_layout(out / 'layout.json'), out / 'store.png')

    walks = ('policy ' + str(walking.get('picker_node', {}).get('policy', 'ppo'))
             if ns.robots == 1 else
             'planner ' + str(walking.get('fleet_sim_node', {}).get('planner', 'pibt')))
    print(f'[3/5] bringing up the graph ({walks}); logs in {out / "logs"}', flush=True)
    graph = Graph(overrides={'slotting_node': {'layout_file': str(out / 'layout.json')},
                             'recorder_node': {'bag_path': str(out / 'bag')}, **walking},
                  log_dir=out / 'logs', robots=ns.robots)
    graph.start()
    try:
        if not graph.wait_ready():
            why = f' ({graph.bring_up_error})' if graph.bring_up_error else ''
            sys.stderr.write(f'darkstore demo: the graph did not come up{why}; '
                             f'see {out / "logs"}\n')
            return 1
        print(f'[4/5] streaming {ns.pick_lists} pick-lists from held-out orders', flush=True)
        stream = subprocess.run(
            [sys.executable, str(executable_path('darkstore_slotting', 'order_stream_node')),
             '--ros-args', '-p', f'data_dir:={data}', '-p', f'format:={fmt}',
             '-p', f'count:={ns.pick_lists}', '-p', f'rate:={ns.rate}',
             '-p', f'seed:={ns.seed + 1}', '-p', f'picker_node_name:={graph.ready_node}',
             '-p', 'min_subscribers:=2'],
            timeout=ns.timeout, capture_output=True, text=True)
        tail = [line for line in stream.stdout.splitlines() + stream.stderr.splitlines()
                if 'stream done' in line or 'Error' in line]
        print('      ' + ('\n      '.join(tail) or f'stream exited {stream.returncode}'))
        dead = graph.failed()
        if dead:
            sys.stderr.write(f'darkstore demo: nodes exited early: {dead}; see {out / "logs"}\n')
    except subprocess.TimeoutExpired:
        sys.stderr.write(f'darkstore demo: the stream did not finish in {ns.timeout:.0f} s\n')
        dead = ['order_stream_node']
    finally:
        graph.stop()
    time.sleep(0.2)

    print(f'[5/5] analysing the bag {out / "bag"}', flush=True)
    from darkstore_bag.analysis import write_report

    figures = write_report(out / 'bag', out / 'report')
    print_summary(figures)
    print(f'report: {out / "report" / "report.html"}')
    ok = not dead and figures['lost'] == 0 and figures['sent'] == ns.pick_lists
    return 0 if ok else 1
