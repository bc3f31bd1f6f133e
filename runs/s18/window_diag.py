"""Session 18, rule runs/s18/rule_window.txt: prioritized planning with a reservation window.

A diagnostic that decides nothing. The learned fleet's robots decide one move a tick and see
the next cells of the robots decided before them; P' (and prioritized) commit every robot to
a whole path in a reservation table. Does the length of that commitment carry the planners'
lead? ``WindowedPrioritized(H)`` is ``prioritized`` (``PrioritizedPlanner``, its searches
unchanged) whose table shows each robot only the reservations up to ``H`` ticks ahead
(windowed cooperative A*, Silver 2005): every robot is replanned every tick in the goal-age
priority order the learned fleet decides in (robots that cannot move first, then
``priority_key``; random orders after a failure, as ``prioritized``). ``H = 1`` sees what a
robot of the learned fleet sees of the robots decided before it (their next cell); a large
``H`` with the same replanning every tick separates the window from the replanning.

Run: python runs/s18/window_diag.py --out runs/s18/window_diag.json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
import time

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / 'bench'))
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import bench_fleet  # noqa: E402
from darkstore_sim.fleet_env import priority_key  # noqa: E402
from darkstore_sim.fleet_planners import (  # noqa: E402
    human_view, PrioritizedPlanner, ReservationTable)
from training.splits import list_split  # noqa: E402


class WindowedTable(ReservationTable):
    """A reservation table that shows only what is held up to tick ``limit``.

    Bookings past ``limit`` are dropped (nobody sees them, so they cannot clash); within
    the window it is the parent table, double-booking refused as before.
    """

    limit = 0

    def holder(self, t: int, cell: int) -> int:
        return -1 if t > self.limit else super().holder(t, cell)

    def free_from(self, t: int, cell: int, robot: int) -> bool:
        if t > self.limit:
            return True
        f = self.forever.get(cell)
        if f is not None and f[1] != robot and f[0] <= self.limit:
            return False
        return all(tt < t or tt > self.limit or k == robot
                   for tt, k in self.at.get(cell, {}).items())

    def reserve(self, robot: int, t: int, cell: int) -> None:
        if t <= self.limit:
            super().reserve(robot, t, cell)

    def reserve_from(self, robot: int, t: int, cell: int) -> None:
        if t <= self.limit:
            super().reserve_from(robot, t, cell)


class WindowedPrioritized(PrioritizedPlanner):
    """``prioritized`` replanned every tick against reservations ``window`` ticks ahead."""

    def __init__(self, window: int, **kwargs) -> None:
        super().__init__(**kwargs)
        self.window = int(window)
        self.name = f'windowed_prioritized_{window}'

    def reset(self, twin) -> None:
        super().reset(twin)
        self.table = WindowedTable()

    def plan(self, twin) -> np.ndarray:
        now = twin.tick_count
        self.table.limit = now + self.window
        held, ahead = human_view(twin)
        avoid = held | ahead
        frozen = twin.frozen()
        key = priority_key(twin)
        base = sorted(range(twin.n), key=lambda i: (not frozen[i], -int(key[i])))
        self.version = twin.task_version.copy()
        self.full_replans += 1
        orders = [base] + [list(self.rng.permutation(twin.n)) for _ in range(self.restarts)]
        for order in orders:
            if self._plan_in_order(twin, now, avoid, order):
                break
            self.failures += 1
        return self._moves(twin)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('--seeds', type=int, nargs='+', default=[29, 30, 31, 32, 33, 34])
    ap.add_argument('--windows', type=int, nargs='+', default=[1, 4, 1000])
    ap.add_argument('--robots', type=int, nargs='+', default=[4, 8])
    ap.add_argument('--ticks', type=int, default=2000)
    ap.add_argument('--out', type=Path, required=True)
    args = ap.parse_args()
    rows = []
    for es in args.seeds:
        layout, lists, _ = bench_fleet.slotted_store(13, 13, es, 3000)
        lists = [x for x in lists if list_split(x) == 'validation']
        for n in args.robots:
            for planner in ['prioritized'] + [WindowedPrioritized(w) for w in args.windows]:
                t0 = time.perf_counter()
                r = bench_fleet.run_fleet(layout.store, lists, planner, n, 0, args.ticks, 1e9, es)
                name = planner if isinstance(planner, str) else planner.name
                row = {'eval_seed': es, 'robots': n, 'variant': name, 'ticks': r['ticks'],
                       'pick_lists': r['pick_lists'],
                       'pick_lists_per_1000_ticks': 1000 * r['pick_lists_per_tick'],
                       'deadlocks': r['deadlocks'], 'collisions': r['collisions'],
                       'blocked_share': r['blocked_share'], 'wall_s': time.perf_counter() - t0}
                rows.append(row)
                print(json.dumps(row), flush=True)
    summary = {}
    for n in args.robots:
        for v in sorted({r['variant'] for r in rows}):
            x = [r['pick_lists_per_1000_ticks'] for r in rows
                 if r['robots'] == n and r['variant'] == v]
            summary[f'{v} N={n}'] = {'mean': float(np.mean(x)),
                                     'std': float(np.std(x, ddof=1)) if len(x) > 1 else None,
                                     'deadlocks': sum(r['deadlocks'] for r in rows
                                                      if r['robots'] == n and r['variant'] == v)}
    for k, v in summary.items():
        print(f'{k:36s} {v["mean"]:7.2f}  deadlocks {v["deadlocks"]}')
    args.out.write_text(json.dumps({'rule': 'runs/s18/rule_window.txt', 'args': vars(args) | {
        'out': str(args.out)}, 'rows': rows, 'summary': summary}, indent=1) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
