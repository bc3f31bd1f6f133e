# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Benchmark of the fleet: planners, throughput, blocking, batching, env speed.

Writes ``bench/results/fleet.json``. On one process, for the 13 x 13 store and a
larger standard store (22 x 31: 11 aisles, 400 slots), both slotted by frequency
from a generated order history whose baskets (up to 10 stored items) are the
pick-lists:

* every planner (``independent``, ``prioritized``, ``pibt``) at N = 1, 2, 4, 8, 12,
  16 robots, and 4 robots with 2 human pickers: the dispatcher baseline
  (first come, nearest idle robot) keeps every robot busy; each run is
  ``--ticks`` ticks (or stops at ``--run-budget`` seconds of wall time, the ticks
  run are recorded); throughput in pick-lists and order-lines per hour at 1 s per
  tick (1 m cells at 1 m/s) and at 5 s per tick (TA-RWARE's pick rate), mean
  pick-list cycle time (assignment to drop-off), share of robot-ticks spent
  blocked (with a task, not picking or dropping, not moving: refused by the rule or
  held back by the planner) and the share refused by the rule, deadlocks (K = 50
  ticks), collisions (shelf bumps plus any rule violation found by an independent
  check of every tick), planner milliseconds per tick (p50 / p99);
* the no-blocking bound: N x the single-robot throughput, capped by the station
  capacity (station cells / (drop ticks + 1) per tick), and each planner's share;
* order batching: exact closed tours of the same baskets, unbatched against the
  seed/savings batches of B = 2, 3, 4 pick-lists: travel saved per order-line;
* environment speed: agent-steps per second of the PettingZoo env at N = 4 and 8
  (uniformly random legal actions, one process) beside ``rware-tiny-4ag-v2`` and
  ``rware-small-8ag-v2`` (uniformly random actions) in the same run, interleaved
  in rounds with the ratio paired within a round (the host's speed drifts).

Run: ``python bench/bench_fleet.py [--ticks 10000] [--run-budget 120] [--out FILE]``;
``--env-speed-only`` re-measures the env speed alone into the existing file.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import platform
import subprocess
import sys
import tempfile
import time
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from training import ensure_workspace_path  # noqa: E402

ensure_workspace_path()

import numpy as np  # noqa: E402

from darkstore_picker.allocation import Allocator, batching_saving  # noqa: E402
from darkstore_sim.fleet import FleetTwin  # noqa: E402
from darkstore_sim.fleet_env import FleetParallelEnv  # noqa: E402
from darkstore_sim.fleet_planners import FleetPlanner, PLANNERS  # noqa: E402
from darkstore_sim.layout import Layout  # noqa: E402
from darkstore_sim.planner_plugins import make_planner  # noqa: E402
from darkstore_sim.store import Store  # noqa: E402
from darkstore_slotting.generator import generate_instacart, GeneratorConfig  # noqa: E402
from darkstore_slotting.pipeline import run_pipeline  # noqa: E402
from darkstore_slotting.transactions import load_transactions  # noqa: E402
from training.results_io import write_result  # noqa: E402

FLEET_SIZES = (1, 2, 4, 8, 12, 16)
STORES = {'13x13': dict(rows=13, cols=13), '22x31': dict(rows=22, cols=31)}
SECONDS_PER_TICK = (1.0, 5.0)
MAX_ITEMS = 10


def slotted_store(rows: int, cols: int, seed: int, orders: int
                  ) -> tuple[Layout, list[list[int]], dict[str, Any]]:
    """Slot a generated order history by frequency; return layout, pick-lists (slots), info."""
    store = Store.standard(rows, cols)
    with tempfile.TemporaryDirectory(prefix='darkstore-fleet-') as tmp:
        generate_instacart(tmp, GeneratorConfig(n_orders=orders,
                                                n_products=max(2 * len(store.slots), 200),
                                                seed=seed))
        tx = load_transactions(tmp, 'instacart')
    layout, _ = run_pipeline(transactions=tx, store=store, method='frequency', seed=seed)
    stocked = layout.sku_slots
    lists = []
    for _, group in tx.lines.groupby('order_id', sort=True)['sku']:
        skus = list(dict.fromkeys(int(s) for s in group.tolist() if int(s) in stocked))
        if skus:  # the facing of each SKU as the fleet sim resolves it, from the depot
            lists.append(layout.pick_slots(skus[:MAX_ITEMS], store.depot))
    info = {'store': f'{rows}x{cols} standard', 'slots': len(store.slots),
            'aisles': int(sum(1 for c in range(cols) if store.walkable[1:-1, c].all())),
            'stations': [list(c) for c in store.stations], 'orders_generated': orders,
            'pick_lists': len(lists), 'mean_lines': float(np.mean([len(x) for x in lists])),
            'slotting': 'frequency', 'max_items': MAX_ITEMS}
    return layout, lists, info


def run_fleet(store: Store, lists: list[list[int]], planner_name: str | FleetPlanner, n: int,
              humans: int, ticks: int, budget: float, seed: int) -> dict[str, Any]:
    """Run one fleet with the nearest-idle-robot dispatcher; return its figures.

    ``planner_name`` names a planner of :data:`PLANNERS` or is a planner object
    (``reset(twin)``, ``plan(twin)``, ``name``), e.g. a learned policy.
    """
    twin = FleetTwin(store, n, humans=humans, deadlock_ticks=50, seed=seed)
    if isinstance(planner_name, str):
        planner = make_planner(planner_name)
    else:
        planner, planner_name = planner_name, planner_name.name
    planner.reset(twin)
    alloc = Allocator(store, twin.robot_ids, 'nearest')
    rng = np.random.default_rng(seed)
    order = rng.permutation(len(lists))
    fed = 0
    plan_ms: list[float] = []
    conflicts = 0
    started = time.perf_counter()
    ran = 0
    for _ in range(ticks):
        while len(alloc.queue) < n + 2:
            alloc.submit(f'p{fed}', lists[int(order[fed % len(order)])])
            fed += 1
        idle = twin.idle()
        if idle:
            cells = twin.cells()
            for a in alloc.assign(idle, [cells[i] for i in idle]):
                twin.assign(a.robot, a.pick_ids, a.slots, a.lines)
        t0 = time.perf_counter()
        intents = planner.plan(twin)
        plan_ms.append(1e3 * (time.perf_counter() - t0))
        before = twin.pos.copy()
        twin.tick(intents)
        conflicts += twin.conflicts(before)
        ran += 1
        if time.perf_counter() - started > budget:
            break
    wall = time.perf_counter() - started
    done = twin.completed
    lines = sum(sum(c.lines) for c in done)
    lists_done = sum(len(c.task_ids) for c in done)
    per_tick = lists_done / ran
    out = {
        'planner': planner_name, 'robots': n, 'humans': humans, 'ticks': ran,
        'pick_lists': lists_done, 'lines': lines,
        'pick_lists_per_tick': per_tick,
        'throughput': {f'{s:g}s_per_tick': {
            'pick_lists_per_hour': per_tick * 3600 / s,
            'lines_per_hour': lines / ran * 3600 / s} for s in SECONDS_PER_TICK},
        'cycle_ticks_mean': float(np.mean([c.finished - c.assigned for c in done])) if done
        else None,
        'blocked_share': float(twin.waits.sum() / (n * ran)),
        'refused_share': float(twin.blocked_waits.sum() / (n * ran)),
        'deadlocks': twin.detector.count,
        'unresolved_deadlock_at_end': bool(twin.detector.deadlocked),
        'collisions': int(twin.collisions.sum()) + conflicts,
        'rule_violations': conflicts,
        'human_blocked_ticks': twin.human_blocked,
        'plan_ms_p50': float(np.percentile(plan_ms, 50)),
        'plan_ms_p99': float(np.percentile(plan_ms, 99)),
        'plan_ms_mean': float(np.mean(plan_ms)),
        'wall_s': wall,
    }
    for key in dict.fromkeys(('replans', 'full_replans', 'failures',
                              *getattr(planner, 'counters', ()))):
        if hasattr(planner, key):
            out[key] = getattr(planner, key)
    return out


def station_capacity(store: Store, drop_ticks: int = 1) -> float:
    """Upper bound on drop-offs per tick: each holds a station cell drop_ticks + 1 ticks."""
    return len(store.stations) / (drop_ticks + 1)


def fleet_section(name: str, spec: dict, args: argparse.Namespace) -> dict[str, Any]:
    """Every planner x fleet size (and the humans case) on one store, with bounds."""
    layout, lists, info = slotted_store(spec['rows'], spec['cols'], args.seed, args.orders)
    store = layout.store
    runs = []
    for planner in PLANNERS:
        for n in FLEET_SIZES:
            runs.append(run_fleet(store, lists, planner, n, 0, args.ticks, args.run_budget,
                                  args.seed))
            print(name, json.dumps({k: runs[-1][k] for k in (
                'planner', 'robots', 'ticks', 'pick_lists', 'blocked_share', 'deadlocks',
                'collisions', 'plan_ms_p50', 'plan_ms_p99')}), flush=True)
        runs.append(run_fleet(store, lists, planner, 4, 2, args.ticks, args.run_budget,
                              args.seed))
        print(name, 'humans', json.dumps({k: runs[-1][k] for k in (
            'planner', 'robots', 'ticks', 'pick_lists', 'blocked_share', 'deadlocks')}),
            flush=True)
    single = max(r['pick_lists_per_tick'] for r in runs if r['robots'] == 1)
    cap = station_capacity(store)
    for r in runs:
        bound = min(r['robots'] * single, cap)
        r['no_blocking_bound_per_tick'] = bound
        r['share_of_bound'] = r['pick_lists_per_tick'] / bound if bound else None
    batching = [batching_saving(store, lists[:args.batch_lists], b) for b in (2, 3, 4)]
    return {'setup': info, 'single_robot_pick_lists_per_tick': single,
            'station_capacity_per_tick': cap, 'runs': runs, 'batching': batching}


def env_speed(steps: int, seed: int = 0, rounds: int = 20) -> dict[str, Any]:
    """Agent-steps per second: our PettingZoo env against RWARE, random actions.

    The host's speed drifts by up to 2x within minutes (a shared machine), so
    one long run of each env after the other can put them at different speeds.
    The steps are split into ``rounds`` rounds; in each round every env runs its
    share back to back (every other round in reverse order), and the ratio to
    RWARE is taken within the round. The
    figures are medians over the rounds (agent-steps/s, and the paired ratio with
    its quartiles). Each env runs on across rounds (RWARE resets when its
    episode ends; ours never ends).
    """
    import gymnasium
    import rware  # noqa: F401  (registers the rware environments)

    rng = np.random.default_rng(seed)
    runners: dict[str, tuple[int, int, Any]] = {}     # name -> (agents, steps a round, run)

    def ours(n: int) -> Any:
        env = FleetParallelEnv(n_robots=n, max_ticks=10**9)
        state = list(env.reset(seed=seed))
        agents = env.possible_agents

        def run(k: int) -> None:
            infos = state[1]
            for _ in range(k):
                mask = np.stack([infos[a]['action_mask'] for a in agents])
                act = (rng.random(mask.shape) * mask).argmax(1)
                _, _, _, _, infos = env.step(dict(zip(agents, act.tolist())))
            state[1] = infos
        return run

    def theirs(name: str, wrapped: bool) -> tuple[int, Any]:
        env = gymnasium.make(name, disable_env_checker=not wrapped)
        env = env if wrapped else env.unwrapped
        env.reset(seed=seed)
        n = env.unwrapped.n_agents

        def run(k: int) -> None:
            for _ in range(k):
                _, _, term, trunc, _ = env.step(tuple(rng.integers(0, 5, size=n).tolist()))
                if term or trunc:
                    env.reset()
        return n, run

    per_round = max(steps // rounds, 1)
    for n, ref in ((4, 'rware-tiny-4ag-v2'), (8, 'rware-small-8ag-v2')):
        runners[f'darkstore_fleet_{n}'] = (n, per_round, ours(n))
        for wrapped in (False, True):
            agents, run = theirs(ref, wrapped)
            key = ref + ('' if not wrapped else ' (gymnasium.make wrappers)')
            runners[key] = (agents, max(per_round // 4, 250), run)
    rates: dict[str, list[float]] = {name: [] for name in runners}
    for rnd in range(rounds):
        # every other round in reverse, so a drift within a round favours neither side
        names = list(runners) if rnd % 2 == 0 else list(runners)[::-1]
        for name in names:
            agents, k, run = runners[name]
            t0 = time.perf_counter()
            run(k)
            rates[name].append(k * agents / (time.perf_counter() - t0))
    out: dict[str, Any] = {'rounds': rounds, 'method': (
        'interleaved: every env runs its share in each round, ratios paired within a '
        'round; medians over the rounds')}
    for name, (agents, k, _) in runners.items():
        out[name] = {'agents': agents, 'steps': k * rounds,
                     'agent_steps_per_s': float(np.median(rates[name])),
                     'agent_steps_per_s_min_max': [min(rates[name]), max(rates[name])]}
    for n, ref in ((4, 'rware-tiny-4ag-v2'), (8, 'rware-small-8ag-v2')):
        paired = np.array(rates[f'darkstore_fleet_{n}']) / np.array(rates[ref])
        out[f'ratio_{n}'] = float(np.median(paired))
        out[f'ratio_{n}_quartiles'] = [float(q) for q in np.percentile(paired, [25, 75])]
    return out


_FIRST_STEP = """
import time
t0 = time.perf_counter()
from darkstore_sim.fleet_env import FleetParallelEnv
t1 = time.perf_counter()
env = FleetParallelEnv(n_robots=4)
env.reset(seed=0)
env.step({a: 4 for a in env.possible_agents})
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def kernel_compile_time() -> dict[str, Any]:
    """Seconds to import the fleet env and to build, reset and step it once, in a fresh process.

    Twice with an empty numba cache folder (``NUMBA_CACHE_DIR``): the first compiles the
    kernels (``cold``), the second loads them from that cache (``cached``), as every later
    start of a node does.
    """
    out: dict[str, Any] = {'method': 'a fresh process each: import darkstore_sim.fleet_env, '
                           'then FleetParallelEnv(n_robots=4), reset and one step; '
                           'NUMBA_CACHE_DIR an empty folder, then the same folder again'}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for name in ('cold', 'cached'):
            res = subprocess.run([sys.executable, '-c', _FIRST_STEP], env=env, check=True,
                                 capture_output=True, text=True)
            imp, first = (float(x) for x in res.stdout.split())
            out[name] = {'import_s': imp, 'build_reset_step_s': first}
    return out


def main(argv: list[str] | None = None) -> int:
    """Run every section and write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=Path, default=ROOT / 'bench' / 'results' / 'fleet.json')
    parser.add_argument('--ticks', type=int, default=10_000)
    parser.add_argument('--run-budget', type=float, default=120.0,
                        help='wall seconds after which one fleet run stops early')
    parser.add_argument('--orders', type=int, default=3000)
    parser.add_argument('--batch-lists', type=int, default=200)
    parser.add_argument('--env-steps', type=int, default=20_000)
    parser.add_argument('--stores', nargs='+', default=list(STORES), choices=list(STORES))
    parser.add_argument('--env-rounds', type=int, default=20,
                        help='rounds the env-speed steps are split into (paired ratios)')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--env-speed-only', action='store_true',
                        help='measure the env speed alone and replace that section of '
                             'the existing --out file, keeping its fleet runs')
    args = parser.parse_args(argv)
    command = 'python bench/bench_fleet.py ' + ' '.join(argv or sys.argv[1:])
    if args.env_speed_only:
        if not args.out.is_file():
            parser.error(f'--env-speed-only replaces a section of {args.out}, which does not '
                         'exist: run the whole benchmark first')
        result = json.loads(args.out.read_text())
        result['env_speed'] = env_speed(args.env_steps, args.seed, args.env_rounds)
        result['env_speed']['kernel_compile'] = kernel_compile_time()
        result['env_speed']['command'] = command
        print(json.dumps(result['env_speed'], indent=1), flush=True)
        write_result(args.out, result)
        print(f'wrote {args.out} (env_speed only)')
        return 0
    started = time.perf_counter()
    result: dict[str, Any] = {
        'benchmark': 'darkstore fleet',
        'python': platform.python_version(), 'numpy': np.__version__,
        'machine': {'platform': platform.platform(), 'cpu_count': os.cpu_count()},
        'settings': {'ticks': args.ticks, 'run_budget_s': args.run_budget,
                     'pick_ticks': 1, 'drop_ticks': 1, 'deadlock_ticks': 50,
                     'dispatcher': 'nearest (first come, nearest idle robot)',
                     'seconds_per_tick': list(SECONDS_PER_TICK), 'seed': args.seed,
                     'command': command},
        'env_speed': env_speed(args.env_steps, args.seed, args.env_rounds),
    }
    result['env_speed']['kernel_compile'] = kernel_compile_time()
    print(json.dumps(result['env_speed'], indent=1), flush=True)
    result['stores'] = {name: fleet_section(name, STORES[name], args) for name in args.stores}
    result['wall_time_s'] = time.perf_counter() - started
    write_result(args.out, result)
    print(f'wrote {args.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
