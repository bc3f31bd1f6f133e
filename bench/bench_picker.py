# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Benchmark of the picking policies on the TEST split; writes ``bench/results/picker.json``.

Every policy runs through :func:`training.evaluate.evaluate_stores` (``Policy.start`` /
``Policy.act`` as the picker node drives them, ``DarkStoreEnv`` applying the moves)
on the test stores (``--stores``, default :data:`DEFAULT_STORES`: 50 test stores of
:func:`darkstore_sim.store_families.store_set`,
the 13 x 13 paper store among them; never trained on) with test pick-lists
(:mod:`training.splits`; never trained on), ``--episodes`` lists per store and
condition: 3 items and 10 items.

Rows:

* ``ppo``: the bare learned policy, one row per seed of the shipped configuration
  (:data:`GROUPS`, ``bench/models/<stem>_s<seed>.onnx``) and their mean ± std; seed 2
  (best on validation) is the shipped ``models/ppo_picker.onnx``; it is trained for the
  paper's 200k steps, so it is also the paper-budget row;
* ``ppo_sampled``: the same seed networks, bare, each move drawn from the policy at
  the temperature chosen on validation (``python -m training.sweep_temperature``);
* ``dagger`` / ``dagger_200k``: the same network trained by DAgger from the exact router
  (``training/imitation.py``) for 500k / 200k environment steps, three seeds each, run bare
  (most probable move; the router is a training-time expert only); ``dagger_sampled``: the
  500k networks sampled like ``ppo_sampled``, at their own validated temperature;
* ``dagger_prev`` / ``dagger_prev_sampled``: DAgger with the previous move reaching the move
  logits (``policy_kwargs.prev_move_logits: gated``, 1M environment steps, session 6), three
  seeds, bare / sampled at its own validated temperature; ``dagger_prev_2m`` /
  ``dagger_prev_2m_sampled``: the same at 2M steps (session 6b), seed 0 shipped as
  ``models/dagger_picker.onnx`` (session 7);
* ``ppo_masked``: the shipped network with the shelf and revisit masks (a named
  variant), with the share of decisions the masks changed;
* ``paper`` (3 items; it was trained for 3), ``distance_rule`` (the one-line
  rule on the ranked observation), ``nearest``, ``optimal``, ``sshape``,
  ``largest_gap``, ``return``.

Runtime (``runtime``): decision latency of the shipped policy with onnxruntime
(``.onnx``) and with torch (the training zip, rebuilt without unpickling) on the
same lists, and the picker node's memory (RSS, MB) with each: a graph per backend
on its own ROS domain, RSS read once ready and again after 20 pick-lists.

Rows are evaluated in ``--workers`` processes (default 2, one per core); the
runtime figures are measured afterwards, alone. Run: ``python bench/bench_picker.py
[--episodes 60] [--seed S] [--out FILE] [--no-memory] [--workers 2]``.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
import json
from multiprocessing import get_context
import os
from pathlib import Path
import platform
import re
import sys
import tempfile
import time
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
for _p in (ROOT, ROOT / 'bench'):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

from training import ensure_workspace_path  # noqa: E402

ensure_workspace_path()

from darkstore_picker.policy import (  # noqa: E402
    DAGGER_SAMPLING_TEMPERATURE,
    make_policy,
    ROUTER_POLICIES,
    SAMPLING_TEMPERATURE,
)
from training.evaluate import (  # noqa: E402
    DEFAULT_SEED,
    evaluate_stores,
    format_table,
    resolve_stores,
)
from training.results_io import write_result  # noqa: E402

MODELS_DIR = ROOT / 'ros2_ws' / 'src' / 'darkstore_picker' / 'models'
SEED_DIR = ROOT / 'bench' / 'models'
CONDITIONS = {'test_3': 3, 'test_10': 10}
DEFAULT_STORES = 'test:48'
"""The test stores (``--stores``): the 2 reserved + 48 generated test stores (session 11; the
named 10-store set is their first ten). 50 stores x 60 lists = 3,000 lists per seed and
length: at 600 one failure moved a success rate by 0.17 points, too coarse for a 99.9 % aim."""
SEEDS = (0, 1, 2)
FIGURES = ('success_rate', 'steps_over_optimal_mean', 'steps_over_optimal_p95',
           'collisions_per_episode')


GROUPS = {'ppo': 'v3_200k', 'ppo_sampled': 'v3_200k', 'dagger': 'dagger_500k',
          'dagger_sampled': 'dagger_500k', 'dagger_200k': 'dagger_200k',
          'dagger_prev': 'dagger_prev_1m', 'dagger_prev_sampled': 'dagger_prev_1m',
          'dagger_prev_2m': 'dagger_prev_2m', 'dagger_prev_2m_sampled': 'dagger_prev_2m'}
"""Row → file stem of its seed models in ``bench/models`` (``<stem>_s<seed>.onnx``):
``ppo`` is the shipped configuration (v3 of ``training/EXPERIMENTS.md``, trained for the
paper's 200k steps), run bare; ``ppo_sampled`` the same three networks sampled at the
temperature chosen on validation (:data:`darkstore_picker.policy.SAMPLING_TEMPERATURE`);
``dagger`` the same network trained by DAgger from the exact router
(``training/imitation.py``, ``training/configs/dagger_picker.yaml``, session 5 of
``training/EXPERIMENTS.md``), run bare (its most probable move), ``dagger_sampled`` the
same networks sampled at their own temperature (:data:`GROUP_TEMPERATURE`), and
``dagger_200k`` the same at the paper's 200k-step budget, run bare; ``dagger_prev`` the DAgger
network whose move logits also see the previous move (``prev_move_logits``, session 6 of
``training/EXPERIMENTS.md``; 1M steps), run bare, and ``dagger_prev_sampled`` the same networks
sampled at their own temperature; ``dagger_prev_2m`` / ``dagger_prev_2m_sampled`` the same
configuration trained for 2M steps (session 6b; shipped since session 7), bare / sampled. The
v2 models in ``bench/models`` are not benchmarked on test: they were trained before the station
cells changed the store hashes, so their training stores are not the current training set."""

GROUP_POLICY = {'dagger': 'ppo', 'dagger_sampled': 'ppo_sampled', 'dagger_200k': 'ppo',
                'dagger_prev': 'ppo', 'dagger_prev_sampled': 'ppo_sampled',
                'dagger_prev_2m': 'ppo', 'dagger_prev_2m_sampled': 'ppo_sampled'}
"""Row → the policy of :func:`darkstore_picker.policy.make_policy` that runs its models
(default: the row's own name): a DAgger network runs as ``ppo``, the bare network alone."""

SESSION5_DAGGER_TEMPERATURE = 0.35
"""Sampling temperature of the session-5 DAgger networks (``dagger_500k``), chosen for them on
validation (training/EXPERIMENTS.md, session 6); they are benchmarked, no longer shipped."""

GATED_1M_TEMPERATURE = 0.2
"""Sampling temperature of the ``gated`` 1M networks (``dagger_prev_1m``, shipped in session 6),
chosen for them on validation (training/EXPERIMENTS.md, session 6); benchmarked, no longer
shipped. Its own constant, so that a new sweep of the shipped network cannot move this row."""

GROUP_TEMPERATURE = {'ppo_sampled': SAMPLING_TEMPERATURE,
                     'dagger_sampled': SESSION5_DAGGER_TEMPERATURE,
                     'dagger_prev_sampled': GATED_1M_TEMPERATURE,
                     'dagger_prev_2m_sampled': DAGGER_SAMPLING_TEMPERATURE}
"""Sampled row → its temperature, each chosen for that configuration on validation over its
three seeds (``python -m training.sweep_temperature --stem STEM --min-success 0.999``;
training/EXPERIMENTS.md: session 4 for ``ppo_sampled``, session 6 for ``dagger_500k`` and
``dagger_prev_1m``, session 6b for ``dagger_prev_2m``): :data:`SESSION5_DAGGER_TEMPERATURE` and
:data:`GATED_1M_TEMPERATURE` for the networks no longer shipped; the shipped one
(``dagger_prev_2m`` seed 0 = ``models/dagger_picker.onnx``) samples at
:data:`darkstore_picker.policy.DAGGER_SAMPLING_TEMPERATURE`, as ``policy:=dagger_sampled``."""


def seed_models(stem: str) -> dict[int, Path]:
    """Return ``{seed: onnx}`` of the seed runs of one group that exist."""
    return {s: SEED_DIR / f'{stem}_s{s}.onnx' for s in SEEDS
            if (SEED_DIR / f'{stem}_s{s}.onnx').is_file()}


def spread(results: list[dict]) -> dict[str, Any]:
    """Return mean and std (population, over seeds) of the headline figures."""
    out: dict[str, Any] = {'seeds': len(results)}
    for key in FIGURES:
        values = np.array([r[key] for r in results], dtype=float)
        out[key] = {'mean': float(values.mean()), 'std': float(values.std()),
                    'values': values.tolist()}
    return out


def _run_row(job: tuple) -> dict:
    """Evaluate one row on every test store (run in a worker process)."""
    (cond, items, row, policy_name, model), episodes, seed, stores_name = job
    group = re.sub(r'_s\d+$', '', row)
    policy = make_policy(policy_name, model, GROUP_TEMPERATURE.get(group))
    res = evaluate_stores(policy_name, resolve_stores(stores_name), items, episodes, seed=seed,
                          split='test', policy=policy)
    res['row'] = row
    return res


def picker_memory(model_path: Path | None, work: Path, n_lists: int = 20) -> dict[str, float]:
    """Return the picker node's RSS (MB) once ready and after ``n_lists`` pick-lists."""
    sys.path.insert(0, str(ROOT / 'tests'))
    from darkstore_msgs.msg import PickList, PickListStatus
    from ros_harness import isolated_env, next_domain_id, RosClient

    from bench.bench_graph import rss_mb
    from darkstore_cli.graph import Graph
    from darkstore_sim.env import default_layout
    from darkstore_sim.qos import COMMANDS, STATUS

    domain = next_domain_id()
    layout = default_layout()
    path = layout.save(work / 'layout.json')
    picker = {'policy': 'ppo'}
    if model_path is not None:
        picker['model_path'] = str(model_path)
    graph = Graph(overrides={'slotting_node': {'layout_file': str(path)},
                             'picker_node': picker, 'sim_node': {'state_rate': 0.0}},
                  record=False, log_dir=work / 'logs', env=isolated_env(domain, work / 'home'))
    graph.start()
    client = None
    try:
        if not graph.wait_ready(timeout=120):
            raise RuntimeError(f'graph did not come up; logs in {work / "logs"}')
        pid = graph.procs['picker_node'].pid
        ready = rss_mb(pid)
        client = RosClient(domain, 'bench_picker_client')
        done: set[str] = set()
        client.node.create_subscription(
            PickListStatus, 'pick_list_status',
            lambda m: done.add(m.pick_list_id) if m.state in (
                PickListStatus.STATE_COMPLETED, PickListStatus.STATE_FAILED) else None, STATUS)
        pub = client.node.create_publisher(PickList, 'pick_list', COMMANDS)
        client.spin_until(lambda: pub.get_subscription_count() >= 1, 30)
        rng = np.random.default_rng(0)
        skus = layout.skus
        for i in range(n_lists):
            pick = [int(skus[int(k)]) for k in rng.choice(len(skus), 5, replace=False)]
            pub.publish(PickList(id=f'mem-{i}', skus=pick))
        client.spin_until(lambda: len(done) >= n_lists, 120)
        return {'ready_mb': round(ready, 1), 'after_mb': round(rss_mb(pid), 1),
                'pick_lists_done': len(done)}
    finally:
        if client is not None:
            client.close()
        graph.stop()


def main(argv: list[str] | None = None) -> int:
    """Run every row; write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--episodes', type=int, default=60, help='test lists per store')
    parser.add_argument('--seed', type=int, default=DEFAULT_SEED)
    parser.add_argument('--out', default=str(ROOT / 'bench' / 'results' / 'picker.json'))
    parser.add_argument('--no-memory', action='store_true', help='skip the picker-node RSS')
    parser.add_argument('--workers', type=int, default=2, help='evaluation processes')
    parser.add_argument('--stores', default=DEFAULT_STORES,
                        help='test stores: test (the named set) or test:N (extended to N '
                             f'generated stores; default {DEFAULT_STORES})')
    args = parser.parse_args(argv)
    if not args.no_memory:  # fail now, not after the rows: the memory figures run the graph
        try:
            import darkstore_msgs.msg  # noqa: F401
        except ImportError:
            parser.error('the picker-node memory figures run the ROS graph: start it from a '
                         "shell after 'source env.sh' (or pass --no-memory)")
    if args.stores.partition(':')[0] != 'test':
        parser.error(f'--stores {args.stores!r}: the benchmark runs on test stores only')
    try:
        stores = resolve_stores(args.stores)
    except ValueError as exc:
        parser.error(str(exc))
    t0 = time.perf_counter()
    groups = {tag: seed_models(stem) for tag, stem in GROUPS.items()}
    tasks: list[tuple[str, int, str, str, Path | None]] = []
    for cond, items in CONDITIONS.items():
        for tag, models in groups.items():
            tasks += [(cond, items, f'{tag}_s{s}', GROUP_POLICY.get(tag, tag), m)
                      for s, m in models.items()]
        tasks.append((cond, items, 'ppo_masked', 'ppo_masked', None))
        if items <= 3:
            tasks.append((cond, items, 'paper', 'paper', None))
        tasks.append((cond, items, 'distance_rule', 'distance_rule', None))
        tasks += [(cond, items, name, name, None) for name in ROUTER_POLICIES]
    tasks.sort(key=lambda t: -t[1])  # the long lists first: the two workers end together
    jobs = [(t, args.episodes, args.seed, args.stores) for t in tasks]
    with ProcessPoolExecutor(max_workers=args.workers, mp_context=get_context('fork')) as pool:
        done = list(pool.map(_run_row, jobs))
    table: dict[str, dict[str, Any]] = {cond: {} for cond in CONDITIONS}
    for (cond, _, row, _, _), res in zip(tasks, done):
        table[cond][row] = res
    for cond, rows in table.items():
        for tag in GROUPS:
            # exactly <tag>_s<seed>: 'ppo_s0' is a ppo seed, 'ppo_sampled_s0' is not
            per = [rows[k] for k in sorted(rows) if re.fullmatch(rf'{tag}_s\d+', k)]
            if per:
                rows[tag] = spread(per)
        print(f'\n== {cond} ==')
        print(format_table([r for r in rows.values() if 'policy' in r]))
    # runtime: one decision, ONNX vs torch, same lists
    runtime: dict[str, Any] = {}
    for backend, path in (('onnx', MODELS_DIR / 'ppo_picker.onnx'),
                          ('torch', MODELS_DIR / 'ppo_picker.zip')):
        policy = make_policy('ppo', path)
        res = evaluate_stores('ppo', stores[:1], 3, 200, seed=args.seed, split='test',
                              policy=policy)
        runtime[backend] = {'decision_latency_ms_median': res['decision_latency_ms_median'],
                            'decision_latency_ms_p99': res['decision_latency_ms_p99'],
                            'decisions': res['decisions'], 'store': res['stores'][0]}
    if not args.no_memory:
        for backend, path in (('onnx', None), ('torch', MODELS_DIR / 'ppo_picker.zip')):
            with tempfile.TemporaryDirectory(prefix='darkstore-mem-') as tmp:
                runtime[backend]['picker_node_rss'] = picker_memory(path, Path(tmp))
    print('\n== runtime ==')
    print(json.dumps(runtime, indent=2))
    doc = {
        'benchmark': 'darkstore picking policies (test stores x test pick-lists)',
        'episodes_per_store': args.episodes,
        'seed': args.seed,
        'split': 'test',
        'store_set': args.stores,
        'stores': [{'name': fs.name, 'shape': list(fs.store.shape), 'depot': list(fs.store.depot),
                    'slots': len(fs.layout.skus)} for fs in stores],
        'groups': GROUPS,
        'group_policy': GROUP_POLICY,
        'sampling_temperature': SAMPLING_TEMPERATURE,
        'group_temperature': GROUP_TEMPERATURE,
        'models': {f'{tag}_s{s}': str(p.relative_to(ROOT)) for tag, models in groups.items()
                   for s, p in models.items()},
        'wall_time_s': round(time.perf_counter() - t0, 1),
        'machine': {'platform': platform.platform(), 'cpu_count': os.cpu_count(),
                    'python': platform.python_version()},
        'conditions': table,
        'runtime': runtime,
    }
    out = write_result(Path(args.out), doc, indent=2, sort_keys=True, default=float)
    print(f'\nwrote {out}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
