"""Session 17: prioritized and prioritized_orders on busy fleets make the moves of the code before make-way.

Hashes of every tick's moves (8 robots, 300 ticks, seeds 1 and 2, every idle robot given a
pick-list at once); runs/s17/busy_moves.log has them from 04e1ba2 and from this commit.
Run: python runs/s17/busy_moves.py
"""
import numpy as np, hashlib, sys
from darkstore_sim.fleet import FleetTwin
from darkstore_sim.planner_plugins import make_planner
from darkstore_sim.store import Store
out=[]
for name in ['prioritized', 'prioritized_orders']:
  for seed in (1, 2):
    twin = FleetTwin(Store.standard(), 8, seed=seed)
    p = make_planner(name, {'orders': 8} if name == 'prioritized_orders' else {}); p.reset(twin)
    rng = np.random.default_rng(seed); h = hashlib.sha256()
    for t in range(300):
        for i in twin.idle():
            twin.assign(int(i), [f'l{t}'], rng.choice(len(twin.store.slots), 4, replace=False))
        a = p.plan(twin); h.update(a.tobytes()); twin.tick(a)
    out.append((name, seed, h.hexdigest()[:16], int(twin.completed_count.sum()), getattr(p, 'make_ways', '-')))
print(out)
