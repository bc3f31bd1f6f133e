"""Session 16: what prioritized_orders would cost as a DAgger teacher (a timing, nothing else).

With the learner driving, robots leave the teacher's plans and it plans nearly every tick.
Here a learner takes the label 70 % of the time and a random move otherwise; 8 robots on
13x13, 120 ticks (the first 20 not timed). Run: python runs/s16f/teacher_cost.py
"""

import time

import numpy as np

from darkstore_sim.fleet import FleetTwin
from darkstore_sim.fleet_planners import PrioritizedOrders, PrioritizedPlanner
from darkstore_sim.store import Store

for planner in (PrioritizedPlanner(), PrioritizedOrders()):
    twin = FleetTwin(Store.standard(), 8, seed=1)
    rng = np.random.default_rng(1)
    planner.reset(twin)
    took = []
    for _ in range(120):
        for i in twin.idle():
            twin.assign(i, ['t'], rng.choice(len(twin.store.slots), size=5, replace=False))
        t0 = time.perf_counter()
        label = planner.plan(twin)
        took.append(time.perf_counter() - t0)
        twin.tick(np.where(rng.random(8) < 0.7, label, rng.integers(0, 5, 8)))
    print(f'{planner.name}: {1e3 * np.mean(took[20:]):.1f} ms per label tick on average, '
          f'90th percentile {1e3 * np.percentile(took[20:], 90):.1f} ms')
