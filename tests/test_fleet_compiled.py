# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The compiled conflict rule and observation equal the numpy code they replaced.

``resolve_moves`` and ``FleetParallelEnv._observe`` run as numba kernels since session 18
(``bench/bench_fleet.py``, env speed). The numpy versions they replaced are kept here as
oracles, line for line as they were (commit 1d792d6), and every value must come out the same,
bit for bit, on random ticks: conflicts, frozen robots, humans, illegal moves, every
observation option.
"""

import subprocess
import sys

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
    key = np.where(has, age, -1) * (n + 1) + (n - np.arange(n))          # priority_key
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


def test_observation_of_robots_without_a_goal_equals_the_numpy_observation():
    """The fleet sim's twin has idle robots (goal -1), which the env's feed never leaves."""
    from darkstore_sim.fleet import FleetTwin
    store = Store.standard()
    env = FleetParallelEnv(store, n_robots=6)
    twin = FleetTwin(store, 6)
    twin.assign(2, ['a'], [0, 5])
    twin.assign(4, ['b'], [7])
    rng = np.random.default_rng(1)
    for t in range(120):
        obs, masks = env.observe_twin(twin)
        ref_obs, ref_masks = reference_observe(env)
        assert obs.tobytes() == ref_obs.tobytes(), f'tick {t}'
        assert np.array_equal(masks, ref_masks.astype(bool))
        assert (twin.goal < 0).sum() >= 4
        if t == 60:
            twin.cancel(2)
        twin.tick((rng.random(masks.shape) * masks).argmax(1))


def test_each_observation_is_a_fresh_array():
    env = FleetParallelEnv(n_robots=4, max_ticks=10**9)
    obs, infos = env.reset(seed=0)
    obs2, _, _, _, infos2 = env.step({a: WAIT for a in env.possible_agents})
    assert not np.shares_memory(infos['robot_0']['action_mask'], infos2['robot_0']['action_mask'])
    assert not np.shares_memory(obs['robot_0'], obs2['robot_0'])


def test_observation_leaves_the_scratch_maps_as_found():
    env = FleetParallelEnv(n_robots=8, max_ticks=10**9)
    _, infos = env.reset(seed=3)
    rng = np.random.default_rng(0)
    moved = 0
    for _ in range(100):
        before = env.twin.pos.copy()
        masks = np.stack([infos[a]['action_mask'] for a in env.possible_agents])
        act = (rng.random(masks.shape) * masks).argmax(1)
        _, _, _, _, infos = env.step(dict(zip(env.possible_agents, act.tolist())))
        moved += int((env.twin.pos != before).sum())
        assert (env._robot_at == -1).all() and (env._want_map == 0).all()
    assert moved > 100


@pytest.mark.parametrize('bad', ['want 5', 'want -1', 'cell off the table', 'short frozen',
                                 'short occ', 'short forbidden'])
def test_conflict_rule_refuses_what_its_kernel_cannot_index(bad):
    steps = step_table(STORE)
    cells = STORE.rows * STORE.cols
    cur = np.array([0, 8], dtype=np.int64)
    want = np.array([1, 2], dtype=np.int64)
    frozen = np.zeros(2, dtype=bool)
    occ = np.full(cells, -1, dtype=np.int64)
    occ[cur] = [0, 1]
    forbidden = None
    if bad == 'want 5':
        want[1] = 5
    elif bad == 'want -1':
        want[0] = -1
    elif bad == 'cell off the table':
        cur[1] = cells
    elif bad == 'short frozen':
        frozen = frozen[:1]
    elif bad == 'short occ':
        occ = occ[:-1]
    else:
        forbidden = np.zeros(cells - 1, dtype=bool)
    with pytest.raises(ValueError, match='resolve_moves'):
        resolve_moves(steps, cur, want, frozen, forbidden, occ)


def test_kernels_are_compiled_before_the_first_step():
    """A node builds its twin and env at configure: the first tick must not compile.

    In a fresh process (this one has compiled both kernels already).
    """
    code = (
        'from darkstore_sim import fleet, fleet_env as fe\n'
        'assert not fleet._resolve_core.signatures and not fe._observe_core.signatures\n'
        'env = fe.FleetParallelEnv(n_robots=3, humans=1, max_ticks=10**9, sequential=True)\n'
        'kernels = (fleet._resolve_core, fe._observe_core, fe._priority_fill)\n'
        'compiled = tuple(len(k.signatures) for k in kernels)\n'
        'assert compiled == (1, 1, 1), compiled\n'
        'env.reset(seed=0)\n'
        'for _ in range(20):\n'
        '    env.decision_waves()\n'
        '    env.step({a: 1 for a in env.possible_agents})\n'
        'after = tuple(len(k.signatures) for k in kernels)\n'
        'assert after == compiled, after\n'
        'print("ok")\n')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == 'ok', out.stderr[-2000:]


def test_a_kernel_that_cannot_be_cached_is_compiled_in_memory_with_a_warning():
    from darkstore_sim.compiled import njit_cached
    ns: dict = {}
    # a function without a source file: numba has nowhere to put its cache
    exec(compile('def twice(x):\n    return 2 * x\n', '<no file>', 'exec'), ns)
    with pytest.warns(RuntimeWarning, match='NUMBA_CACHE_DIR'):
        twice = njit_cached(ns['twice'])
    assert twice(21) == 42
