# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The compiled conflict rule and observation equal the numpy code they replaced.

``resolve_moves`` and ``FleetParallelEnv._observe`` run as numba kernels since session 18
(``bench/bench_fleet.py``, env speed). The numpy versions they replaced are kept here as
oracles, line for line as they were (commit 1d792d6), and every value must come out the same,
bit for bit, on random ticks: conflicts, frozen robots, humans, illegal moves, every
observation option.
"""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from darkstore_sim import fleet_env as fe
from darkstore_sim.fleet import resolve_moves, step_table, WAIT
from darkstore_sim.fleet_env import FleetParallelEnv
from darkstore_sim.store import Store


def reference_resolve(steps, cur, want, frozen, forbidden, occ):
    """Resolve a tick as the numpy conflict rule of commit 1d792d6 did (the oracle)."""
    n = cur.shape[0]
    want = np.where(frozen, WAIT, want)
    tgt = steps[cur, want]
    collided = tgt < 0
    tgt = np.where(collided, cur, tgt)
    if forbidden is not None:
        blocked = (want != WAIT) & ~collided & forbidden[tgt]
        tgt = np.where(blocked, cur, tgt)
    else:
        blocked = np.zeros(n, dtype=bool)
    idx = np.arange(n)
    owner = np.empty(occ.shape[0], dtype=np.int64)
    for _ in range(n + 1):
        move = tgt != cur
        if not np.count_nonzero(move):
            break
        owner[tgt] = n
        np.minimum.at(owner, tgt[move], idx[move])
        owner[cur[~move]] = -1
        lose = move & (owner[tgt] != idx)
        j = occ[tgt]
        swap = move & (j >= 0) & (tgt[j] == cur)
        rev = lose | swap
        if not np.count_nonzero(rev):
            break
        tgt = np.where(rev, cur, tgt)
        blocked |= rev
    return tgt, blocked, collided


def reference_observe(env):
    """Observe as the numpy code of commit 1d792d6 did (the oracle): ``(obs (N, dim), masks)``."""
    twin = env.twin
    pos, goal = twin.pos, twin.goal
    n, k, nb = env.n, env._k, env._nb
    has = goal >= 0
    gsafe = np.where(has, goal, pos)
    frozen = (twin.dwell > 0) | twin.paused
    age = twin.tick_count - twin.goal_since
    key = fe._priority_of(has, age)
    obs = np.empty((n, env._obs_dim), dtype=np.float32)
    here = env._rc[pos]
    obs[:, 0:2] = here
    obs[:, 2:4] = env._rc[gsafe] - here
    obs[:, 4] = has
    obs[:, 5:7] = twin.phase[:, None] == fe._PICK_AND_STATION
    obs[:, 7] = frozen
    delta = env._delta[env._widx[pos], env._widx[gsafe]] * has[:, None]
    obs[:, fe.DISTANCE_CHANGE] = delta
    obs[:, 12] = twin.last_blocked
    obs[:, 13] = np.minimum(np.where(has, age, 0), fe.AGE_CAP) / fe.AGE_CAP
    wants = (delta < 0) & ~frozen[:, None]
    if env.dwell_wants:
        nxt = env._after_dwell(twin)
        dw = nxt >= 0
        if dw.any():
            wants[dw] = env._delta[env._widx[pos[dw]], env._widx[nxt[dw]]] < 0
    who, d = np.nonzero(wants)
    tgt = nb[pos[who], d]
    obs[:, 14:18] = 0.0
    j = twin.occ[tgt]
    hit = j >= 0
    obs[j[hit], 14 + fe.OPPOSITE[d[hit]]] = 1.0
    win = env._win[pos]
    c0 = fe.N_SCALARS
    obs[:, c0:c0 + k] = env._wall_win[pos]
    robot_at = np.full(env._pad_size, -1, dtype=np.int64)
    robot_at[env._pad_of[pos]] = np.arange(n)
    near = robot_at[win]
    some = near >= 0
    some[:, k // 2] = False
    safe = np.where(some, near, 0)
    obs[:, c0 + k:c0 + 2 * k] = some
    obs[:, c0 + 2 * k:c0 + 3 * k] = some & frozen[safe]
    obs[:, c0 + 3 * k:c0 + 4 * k] = some & (key[safe] > key[:, None])
    want_map = np.bincount(env._pad_of[tgt], minlength=env._pad_size)
    wanted = want_map[win]
    if env.r:
        wanted -= np.bincount(who * k + env._step_in_window[d],
                              minlength=n * k).reshape(n, k)
    obs[:, c0 + 4 * k:c0 + 5 * k] = np.minimum(wanted, 2) / 2.0
    if twin.humans:
        hum = np.zeros(env._pad_size, dtype=np.float32)
        hum[env._pad_of[twin.human_cells]] = 1.0
        obs[:, c0 + 5 * k:c0 + 6 * k] = hum[win]
    else:
        obs[:, c0 + 5 * k:c0 + 6 * k] = 0.0
    if env.intent:
        obs[:, c0 + 6 * k:c0 + 7 * k] = env._intent_window(pos, goal, frozen, win)
    if env.sequential:
        obs[:, env._commit_at:env._commit_at + k] = 0.0
    if env.sight:
        obs[:, env._obs_dim - 4 * len(fe.SIGHT_FEATURES):] = env._line_of_sight(pos, wants, key)
    masks = env._mask_of[pos]
    if np.count_nonzero(frozen):
        masks[frozen, :4] = 0
    return obs, masks


STORE = Store.from_rows(['D......',
                         '.#.#.#.',
                         '.#...#.',
                         '.......'])


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_compiled_conflict_rule_equals_the_numpy_rule(data):
    steps = step_table(STORE)
    free = [r * STORE.cols + c for r, c in STORE.walkable_cells]
    n = data.draw(st.integers(0, 12))
    cur = np.array(data.draw(st.permutations(free))[:n], dtype=np.int64)
    want = np.array(data.draw(st.lists(st.integers(0, WAIT), min_size=n, max_size=n)),
                    dtype=np.int64)
    frozen = np.array(data.draw(st.lists(st.booleans(), min_size=n, max_size=n)), dtype=bool)
    occ = np.full(STORE.rows * STORE.cols, -1, dtype=np.int64)
    occ[cur] = np.arange(n)
    forbidden = None
    if data.draw(st.booleans()):
        forbidden = np.zeros(STORE.rows * STORE.cols, dtype=bool)
        forbidden[data.draw(st.lists(st.sampled_from(free), max_size=4))] = True
    got = resolve_moves(steps, cur, want, frozen, forbidden, occ)
    expected = reference_resolve(steps, cur, want, frozen, forbidden, occ)
    for g, e in zip(got, expected):
        assert g.dtype == e.dtype and np.array_equal(g, e)


def test_conflict_rule_with_a_chain_a_cycle_and_a_swap_equals_the_numpy_rule():
    """A train of robots in one row, a rotation round a block, and a head-on swap."""
    steps = step_table(STORE)
    cols = STORE.cols
    cells = [(3, 0), (3, 1), (3, 2), (0, 2), (0, 3), (1, 4), (2, 4), (2, 3), (2, 2)]
    cur = np.array([r * cols + c for r, c in cells], dtype=np.int64)
    r_, l_, u_, d_ = 1, 3, 0, 2
    for want in ([r_, r_, r_, r_, l_, WAIT, WAIT, WAIT, WAIT],  # train + swap (0,2)<->(0,3)
                 [r_, r_, WAIT, r_, d_, d_, l_, l_, u_],        # a rotation in the block
                 [l_, l_, l_, u_, u_, u_, u_, u_, u_]):         # walls and shelves
        occ = np.full(STORE.rows * cols, -1, dtype=np.int64)
        occ[cur] = np.arange(len(cur))
        want = np.array(want, dtype=np.int64)
        frozen = np.zeros(len(cur), dtype=bool)
        got = resolve_moves(steps, cur, want, frozen, None, occ)
        expected = reference_resolve(steps, cur, want, frozen, None, occ)
        for g, e in zip(got, expected):
            assert np.array_equal(g, e)


CONFIGS = [dict(n_robots=4), dict(n_robots=8, sight=4, intent=3, dwell_wants=True),
           dict(n_robots=6, humans=2, window=3, sequential=True),
           dict(n_robots=3, window=0, pick_ticks=0, drop_ticks=0),
           dict(n_robots=12, sight=3, intent=5, n_items=5),
           dict(n_robots=5, window=1, humans=1, dwell_wants=True, pick_ticks=3)]


@pytest.mark.parametrize('config', CONFIGS,
                         ids=lambda c: ','.join(f'{k}={v}' for k, v in c.items()))
def test_compiled_observation_equals_the_numpy_observation(config):
    env = FleetParallelEnv(max_ticks=10**9, **config)
    obs, infos = env.reset(seed=7)
    rng = np.random.default_rng(7)
    agents = env.possible_agents
    paused_some = False
    for t in range(600):
        ref_obs, ref_masks = reference_observe(env)
        got = np.stack([obs[a] for a in agents])
        masks = np.stack([infos[a]['action_mask'] for a in agents])
        # bit for bit (a -0.0 is not a 0.0 here)
        assert got.tobytes() == ref_obs.tobytes(), f'tick {t}'
        assert masks.tobytes() == ref_masks.tobytes() and masks.dtype == ref_masks.dtype
        act = (rng.random(masks.shape) * masks).argmax(1)
        if t % 7 == 0:
            act[0] = rng.integers(0, 5)                       # sometimes into a shelf
        if t == 200:                                          # a paused robot is frozen too
            env.twin.paused[1] = True
            paused_some = True
        if t == 260:
            env.twin.paused[1] = False
        obs, _, _, _, infos = env.step(dict(zip(agents, act.tolist())))
    assert paused_some and env.twin.picks.sum() > 0


def test_observation_leaves_the_scratch_maps_as_found():
    env = FleetParallelEnv(n_robots=8, max_ticks=10**9)
    env.reset(seed=3)
    for _ in range(50):
        env.step({a: int(np.random.default_rng(0).integers(0, 5)) for a in env.possible_agents})
        assert (env._robot_at == -1).all() and (env._want_map == 0).all()
