"""Session 17: prioritized planning with idle robots round the station (the jam and its fix).

8 robots on 13x13 from their start cells (twin seed 899); only robots 0, 2, 4, 6 ever get
pick-lists (4 random slots each, drawn at once when one is idle); robots 1, 3, 5, 7 stay idle
at (0,4), (2,6), (0,9), (0,2), round the station. 300 ticks per planner; pick-lists made,
deadlocks, collisions and (where the planner counts them) make-ways. Run with the code of a
commit on the path to compare (runs/s17/idle_scenario.log: 04e1ba2, before the fix, and after).

Run: python runs/s17/idle_scenario.py
"""

from __future__ import annotations

import numpy as np

from darkstore_sim.fleet import FleetTwin
from darkstore_sim.planner_plugins import make_planner
from darkstore_sim.store import Store

for name in ('prioritized', 'prioritized_orders', 'pibt'):
    twin = FleetTwin(Store.standard(), 8, seed=899)
    planner = make_planner(name)
    planner.reset(twin)
    rng = np.random.default_rng(0)
    for t in range(300):
        for i in twin.idle():
            if i % 2 == 0:
                twin.assign(int(i), [f'l{t}'], rng.choice(len(twin.store.slots), 4,
                                                          replace=False))
        twin.tick(planner.plan(twin))
    print(f'{name}: {int(twin.completed_count.sum())} pick-lists in 300 ticks, '
          f'{twin.detector.count} deadlocks, {int(twin.collisions.sum())} collisions, '
          f"make_ways {getattr(planner, 'make_ways', '-')}", flush=True)
