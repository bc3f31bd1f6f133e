# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Benchmark of the ROS-free simulation core; writes ``bench/results/sim.json``.

Measures, on one process:

* environment steps per second with random valid actions, per observation mode;
* all-pairs walking distances (BFS from every cell) for the 13 x 13 store and a
  60 x 100 store with cross aisles, each on a fresh ``Store`` instance;
* the exact router's time for 3, 8 and 12 items (median over repeats);
* each heuristic's route length relative to the optimum on 1,000 random
  3-item and 10-item pick-lists, without and with the return to the depot.

Run: ``python bench/bench_sim.py [--out bench/results/sim.json] [--lists 1000]``.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import platform
import statistics
import sys
import time

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros2_ws' / 'src' / 'darkstore_sim'
if str(SRC) not in sys.path:
    sys.path.insert(0, str(SRC))

import numpy as np  # noqa: E402

from darkstore_sim.env import DarkStoreEnv  # noqa: E402
from darkstore_sim.routers import optimal_length, optimal_route, ROUTERS  # noqa: E402
from darkstore_sim.store import Store  # noqa: E402
from training.results_io import write_result  # noqa: E402


def env_steps_per_second(observation: str, steps: int, seed: int = 0) -> float:
    env = DarkStoreEnv(observation=observation)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    for _ in range(steps):
        action = int(rng.choice(np.flatnonzero(env.action_masks())))
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t0)


def all_pairs_time(rows: int, cols: int, every: int, repeats: int) -> dict:
    build, bfs = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        store = Store.standard(rows, cols, cross_aisle_every=every)
        t1 = time.perf_counter()
        _ = store.distance_matrix
        t2 = time.perf_counter()
        build.append(t1 - t0)
        bfs.append(t2 - t1)
    return {'rows': rows, 'cols': cols, 'cross_aisle_every': every,
            'walkable_cells': len(store.walkable_cells), 'slots': len(store.slots),
            'construct_s_median': statistics.median(build),
            'all_pairs_s_median': statistics.median(bfs), 'repeats': repeats}


def router_times(store: Store, sizes: tuple[int, ...], repeats: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    out = {}
    for k in sizes:
        route_t, length_t = [], []
        for _ in range(repeats):
            slots = rng.choice(len(store.slots), size=k, replace=False)
            items = [store.slots[int(s)].faces for s in slots]
            t0 = time.perf_counter()
            optimal_route(store, items, store.depot, store.depot)
            t1 = time.perf_counter()
            optimal_length(store, items, store.depot, store.depot)
            t2 = time.perf_counter()
            route_t.append(t1 - t0)
            length_t.append(t2 - t1)
        out[str(k)] = {'optimal_route_s_median': statistics.median(route_t),
                       'optimal_length_s_median': statistics.median(length_t),
                       'repeats': repeats}
    return out


def heuristic_quality(store: Store, sizes: tuple[int, ...], lists: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    out: dict = {}
    for k in sizes:
        cases = [rng.choice(len(store.slots), size=k, replace=False) for _ in range(lists)]
        for mode in ('no_depot', 'return'):
            home = store.depot if mode == 'return' else None
            lengths: dict[str, list[int]] = {name: [] for name in ROUTERS}
            for slots in cases:
                items = [store.slots[int(s)].faces for s in slots]
                for name, router in ROUTERS.items():
                    lengths[name].append(router(store, items, store.depot, home).length)
                if optimal_length(store, items, store.depot, home) != lengths['optimal'][-1]:
                    raise RuntimeError('optimal_route and optimal_length disagree')
            opt = np.array(lengths['optimal'], dtype=float)
            entry = {'optimal_mean_length': float(opt.mean())}
            for name, values in lengths.items():
                if name == 'optimal':
                    continue
                v = np.array(values, dtype=float)
                if (v < opt).any():
                    raise RuntimeError(f'{name} beat the exact optimum')
                entry[name] = {'mean_ratio': float((v / opt).mean()),
                               'ratio_of_means': float(v.mean() / opt.mean()),
                               'optimal_share': float((v == opt).mean()),
                               'mean_length': float(v.mean())}
            out[f'{k}_items_{mode}'] = entry
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=Path, default=ROOT / 'bench' / 'results' / 'sim.json')
    parser.add_argument('--lists', type=int, default=1000)
    parser.add_argument('--env-steps', type=int, default=20000)
    args = parser.parse_args()
    store = Store.standard()
    started = time.perf_counter()
    result = {
        'benchmark': 'darkstore_sim core',
        'python': platform.python_version(),
        'numpy': np.__version__,
        'machine': {'platform': platform.platform(), 'cpu_count': os.cpu_count()},
        'env_steps_per_second': {
            obs: env_steps_per_second(obs, args.env_steps) for obs in ('distance', 'paper')},
        'env_settings': {'n_items': 3, 'mode': 'no_depot', 'reward': 'shaped',
                         'actions': 'uniform among action_masks()', 'steps': args.env_steps},
        'all_pairs_distances': [all_pairs_time(13, 13, 0, 10), all_pairs_time(60, 100, 10, 3)],
        'optimal_router_time': router_times(store, (3, 8, 12), repeats=20, seed=1),
        'heuristic_vs_optimal': heuristic_quality(store, (3, 10), args.lists, seed=2),
        'heuristic_settings': {'store': '13x13 standard', 'start': 'depot',
                               'lists': args.lists, 'pick_lists': 'uniform distinct slots'},
    }
    result['wall_time_s'] = time.perf_counter() - started
    write_result(args.out, result)
    print(json.dumps(result, indent=1))


if __name__ == '__main__':
    main()
