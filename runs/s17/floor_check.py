"""Session 17: how often the cost floor of prioritized_orders binds, on the bench and in idle time.

P' (the floor, ``max(start + len, now + 1)``) and P (without it) made the same pick-lists on all
24 validation runs (runs/s17/val_verdict.log). This counts, on the bench's own loop
(bench_fleet.run_fleet: the dispatcher keeps every robot busy) and on a fleet with half its
robots idle (no pick-list for them; tests/test_planners.py's scenario, where they used to
wall the station in), the candidate costs in which some plan had ended before the tick (the
only case the floor changes a cost), and the pick-lists made with and without the floor.

Run: python runs/s17/floor_check.py (validation order seed 899, 13x13, N = 8, 300 ticks).
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / 'bench'))
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import bench_fleet  # noqa: E402
from darkstore_sim.fleet import FleetTwin  # noqa: E402
from darkstore_sim.fleet_planners import PrioritizedOrders  # noqa: E402
from darkstore_sim.store import Store  # noqa: E402

calls = {'costs': 0, 'floored': 0}
real = PrioritizedOrders.cost


def counting(planner, now):
    calls['costs'] += 1
    if any(int(s) + len(p) < now + 1 for p, s in zip(planner.plans, planner.start)):
        calls['floored'] += 1
    return real(planner, now)


def unfloored(planner, now):
    return int(sum(int(s) + len(p) for p, s in zip(planner.plans, planner.start)))


PrioritizedOrders.cost = staticmethod(counting)


def idle_half(ticks: int = 300, n: int = 8, seed: int = 899) -> int:
    """Run the idle scenario; return the pick-lists completed."""
    twin = FleetTwin(Store.standard(), n, seed=seed)
    rng = np.random.default_rng(seed)
    planner = PrioritizedOrders()
    planner.reset(twin)
    for t in range(ticks):
        for i in twin.idle():
            if i % 2 == 0:                              # robots 1, 3, 5, 7 get nothing
                twin.assign(int(i), [f'l{t}'], rng.choice(len(twin.store.slots), 4,
                                                          replace=False))
        twin.tick(planner.plan(twin))
    return int(twin.completed_count.sum())


if __name__ == '__main__':
    layout, lists, _ = bench_fleet.slotted_store(13, 13, 899, 3000)
    bench_fleet.run_fleet(layout.store, lists, PrioritizedOrders(), 8, 0, 300, 600.0, 899)
    print(f"bench loop (every robot kept busy): {calls['floored']} of {calls['costs']} candidate "
          'costs had a plan that ended before the tick')
    calls.update(costs=0, floored=0)
    done = idle_half()
    print(f"half the robots idle: {calls['floored']} of {calls['costs']} candidate costs had a "
          f'plan that ended before the tick; {done} pick-lists in 300 ticks')
    PrioritizedOrders.cost = staticmethod(unfloored)
    print(f'the same without the floor (P, session 16): {idle_half()} pick-lists in 300 ticks')
