"""Session 17: hashes of the fleet env's observations, masks and rewards over 3,000 random steps.

Five configurations; runs/s17/obs_golden.log has the hashes of the code before the speed-up
(04e1ba2) and after: they must be equal. Run: python runs/s17/obs_golden.py
"""
import sys, numpy as np, hashlib
from darkstore_sim.fleet_env import FleetParallelEnv
from darkstore_sim.store import Store
out = {}
confs = [dict(n_robots=4), dict(n_robots=8, sight=4, intent=3, dwell_wants=True),
         dict(n_robots=6, humans=2, window=3, sequential=True), dict(n_robots=3, window=0, pick_ticks=0, drop_ticks=0),
         dict(n_robots=12, sight=3, intent=5)]
for ci, c in enumerate(confs):
    env = FleetParallelEnv(max_ticks=10**9, **c)
    obs, infos = env.reset(seed=ci)
    rng = np.random.default_rng(ci)
    h = hashlib.sha256()
    for t in range(3000):
        mask = np.stack([infos[a]['action_mask'] for a in env.possible_agents])
        act = (rng.random(mask.shape) * mask).argmax(1)
        if t % 7 == 0: act[0] = rng.integers(0, 5)  # sometimes illegal
        obs, rew, _, _, infos = env.step(dict(zip(env.possible_agents, act.tolist())))
        for a in env.possible_agents:
            h.update(obs[a].tobytes()); h.update(infos[a]['action_mask'].tobytes())
        h.update(np.array(list(rew.values())).tobytes())
        h.update(env.twin.pos.tobytes()); h.update(env.twin.blocked_waits.tobytes()); h.update(env.twin.collisions.tobytes())
    out[ci] = h.hexdigest()
    print(ci, out[ci])
