# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Tests of darkstore_sim.fleet_env: the PettingZoo ParallelEnv over the fleet twin."""

import numpy as np
from pettingzoo.test import parallel_api_test
import pytest

from darkstore_sim.fleet_env import FleetParallelEnv
from darkstore_sim.store import Direction, Store


@pytest.mark.parametrize('n, humans', [(1, 0), (4, 0), (6, 2)])
def test_parallel_api_test_passes(n, humans):
    parallel_api_test(FleetParallelEnv(n_robots=n, humans=humans, max_ticks=200),
                      num_cycles=300)


def rollout(env, seed, ticks):
    obs, infos = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    trace = []
    for _ in range(ticks):
        acts = {}
        for a in env.agents:
            legal = np.flatnonzero(infos[a]['action_mask'])
            acts[a] = int(rng.choice(legal))
        obs, rew, term, trunc, infos = env.step(acts)
        trace.append((env.twin.cells(), sum(rew.values())))
        if not env.agents:
            break
    return trace


def test_same_seed_same_trajectory_and_truncation():
    env = FleetParallelEnv(n_robots=4, max_ticks=50)
    a, b = rollout(env, 7, 80), rollout(env, 7, 80)
    assert a == b and len(a) == 50
    assert rollout(env, 8, 80) != a
    with pytest.raises(ValueError, match='call reset'):
        env.step({})


def test_masks_forbid_shelves_and_moves_while_dwelling_and_obs_point_to_the_goal():
    env = FleetParallelEnv(n_robots=2, n_items=1, pick_ticks=3)
    obs, infos = env.reset(seed=0)
    twin = env.twin
    store = env.store
    for k, a in enumerate(env.agents):
        cell = twin.cells()[k]
        mask = infos[a]['action_mask']
        for d in range(4):
            assert mask[d] == (not store.step(cell, d)[1])
        assert mask[Direction.WAIT] == 1
        goal = twin.cell(twin.goal[k])
        here = store.distance(cell, goal)
        for d in range(4):
            nxt, bump = store.step(cell, d)
            want = 0 if bump else np.sign(store.distance(nxt, goal) - here)
            assert obs[a][8 + d] == want
        assert env.observation_space(a).contains(obs[a])
    # one robot walks to its goal on the observation alone, then waits: it picks
    env = FleetParallelEnv(n_robots=1, n_items=1, pick_ticks=3)
    obs, infos = env.reset(seed=0)
    twin = env.twin
    for _ in range(200):
        o, m = obs['robot_0'], infos['robot_0']['action_mask']
        d = int(np.argmin(np.where(m[:4] > 0, o[8:12], 9)))
        act = Direction.WAIT if twin.pos[0] == twin.goal[0] else d
        obs, rew, _, _, infos = env.step({'robot_0': int(act)})
        if twin.dwell[0] > 0:
            break
    assert twin.dwell[0] > 0
    assert infos['robot_0']['action_mask'].tolist() == [0, 0, 0, 0, 1]


def test_rewards_count_picks_and_drops():
    env = FleetParallelEnv(n_robots=1, n_items=1, pick_ticks=1, drop_ticks=1)
    obs, infos = env.reset(seed=3)
    twin = env.twin
    total = 0.0
    for _ in range(100):
        goal = twin.cell(twin.goal[0])
        path = env.store.path(twin.cells()[0], goal)
        act = Direction.WAIT if len(path) == 1 else env.store.directions(path)[0]
        obs, rew, _, _, infos = env.step({'robot_0': int(act)})
        total += rew['robot_0']
        if twin.completed:
            break
    ticks = twin.tick_count
    assert len(twin.completed) == 1
    assert total == pytest.approx(2.0 - 0.01 * ticks)


def test_render_and_bad_arguments():
    env = FleetParallelEnv(n_robots=3, humans=1, render_mode='ansi')
    env.reset(seed=1)
    text = env.render()
    assert text.count('\n') == 12 and all(str(k) in text for k in range(3)) and 'H' in text
    with pytest.raises(ValueError, match='cannot fit'):
        FleetParallelEnv(store=Store.standard(rows=3, cols=3), n_robots=9, n_items=1)
    with pytest.raises(ValueError, match='n_items'):
        FleetParallelEnv(n_items=0)
    with pytest.raises(ValueError, match='render_mode'):
        FleetParallelEnv(render_mode='human')


def test_neighbour_features_see_a_robot_that_wants_my_cell_and_who_has_priority():
    """Two robots head for each other in aisle column 3: each sees the other's wish."""
    from darkstore_sim.fleet import FleetTwin
    from darkstore_sim.fleet_env import CHANNELS, N_SCALARS

    store = Store.standard()
    env = FleetParallelEnv(store=store, n_robots=2)
    twin = FleetTwin(store, 2, starts=[(2, 3), (6, 3)])
    deep = next(s.index for s in store.slots if (9, 3) in s.faces)
    front = next(s.index for s in store.slots if (1, 3) in s.faces)
    twin.assign(0, ['a'], [deep])    # robot 0 wants DOWN, robot 1 wants UP
    twin.assign(1, ['b'], [front])
    obs, _ = env.observe_twin(twin)
    up, down = Direction.UP, Direction.DOWN
    assert obs[:, 14:18].sum() == 0                                 # not adjacent yet
    assert obs[0, 13] == obs[1, 13] == 0                            # both goals are new
    for _ in range(3):                           # robot 1 walks up until it is adjacent
        twin.tick([Direction.WAIT, up])
    assert twin.cells()[1] == (3, 3)
    obs, _ = env.observe_twin(twin)
    assert obs[0, 14 + down] == 1 and obs[1, 14 + up] == 1   # each wants the other's cell
    assert obs[0, 14:18].sum() == 1 and obs[1, 14:18].sum() == 1
    k = env._k
    centre, below = k // 2, k // 2 + 5                                # window side 5
    robot, frozen, higher, wanted = (N_SCALARS + CHANNELS.index(c) * k for c in CHANNELS[1:5])
    assert obs[0, robot + below] == 1 and obs[0, robot + centre] == 0  # not oneself
    assert obs[0, frozen + below] == 0
    # equal goal ages: the tie goes to the lower index, robot 0
    assert obs[0, higher + below] == 0 and obs[1, higher + k // 2 - 5] == 1
    assert obs[0, wanted + centre] == 0.5          # one robot wants robot 0's cell
    assert obs[0, wanted + below] == 0             # robot 0's own wish is not counted
    assert obs[1, wanted + centre] == 0.5          # and robot 0 wants robot 1's
    assert env.observation_space('robot_0').contains(obs[0])


def test_line_of_sight_sees_the_first_robot_down_an_aisle_its_wish_and_priority():
    """Robots 0 and 1 in aisle column 3, four cells apart, head for each other; 2 is behind 1."""
    from darkstore_sim.fleet import FleetTwin
    from darkstore_sim.fleet_env import fleet_observation_size, SIGHT_FEATURES

    store = Store.standard()
    env = FleetParallelEnv(store=store, n_robots=3, sight=12)
    plain = FleetParallelEnv(store=store, n_robots=3)
    assert env.observation_space('robot_0').shape == (fleet_observation_size(2, 12),)
    assert fleet_observation_size(2, 12) == fleet_observation_size(2) + 4 * len(SIGHT_FEATURES)
    twin = FleetTwin(store, 3, starts=[(2, 3), (6, 3), (8, 3)])
    deep = next(s.index for s in store.slots if (10, 3) in s.faces)
    front = next(s.index for s in store.slots if (1, 3) in s.faces)
    twin.assign(0, ['a'], [deep])     # robot 0 wants DOWN
    twin.assign(1, ['b'], [front])    # robot 1 wants UP
    twin.tick([Direction.WAIT] * 3)   # robot 2 has no goal: lowest priority
    obs, _ = env.observe_twin(twin)
    np.testing.assert_array_equal(obs[:, :-12], plain.observe_twin(twin)[0])  # the rest as before
    sight = obs[:, -12:].reshape(3, 4, 3)
    up, down, left = Direction.UP, Direction.DOWN, Direction.LEFT
    np.testing.assert_allclose(sight[0, down], [1 / 4, 1, 0])   # 1 is 4 away, coming, lower
    np.testing.assert_allclose(sight[1, up], [1 / 4, 1, 1])     # 0 comes too, and goes first
    np.testing.assert_allclose(sight[1, down], [1 / 2, 0, 0])   # 2 behind: idle, lower
    np.testing.assert_allclose(sight[2, up], [1 / 2, 0, 1])     # 1 walks away from 2
    assert sight[0, up].sum() == 0 and sight[0, left].sum() == 0  # open aisle end; a shelf
    with pytest.raises(ValueError, match='sight'):
        FleetParallelEnv(sight=-1)


def test_dwell_wants_shows_which_way_a_picking_robot_will_leave():
    """Robot 1 picks at (6, 3), then goes to (1, 3): towards robot 0 coming down the aisle."""
    from darkstore_sim.fleet import FleetTwin

    store = Store.standard()
    env = FleetParallelEnv(store=store, n_robots=2, sight=12, dwell_wants=True)
    plain = FleetParallelEnv(store=store, n_robots=2, sight=12)
    twin = FleetTwin(store, 2, starts=[(2, 3), (6, 3)], pick_ticks=3)
    face = {cell: next(s.index for s in store.slots if cell in s.faces)
            for cell in ((10, 3), (6, 3), (1, 3))}
    twin.assign(0, ['a'], [face[(10, 3)]])
    twin.assign(1, ['b'], [face[(6, 3)], face[(1, 3)]])
    twin.tick([Direction.WAIT] * 2)                 # robot 1 starts its pick: it dwells
    assert twin.dwell[1] > 0
    got, masks = env.observe_twin(twin)
    before, masks_before = plain.observe_twin(twin)
    down = Direction.DOWN
    sight, sight_before = got[0, -12:].reshape(4, 3), before[0, -12:].reshape(4, 3)
    assert sight_before[down, 1] == 0 and sight[down, 1] == 1    # now: it will come this way
    differ = np.flatnonzero(got != before)
    assert differ.tolist() == [got.shape[1] - 12 + 3 * down + 1]  # nothing else changes
    np.testing.assert_array_equal(masks, masks_before)
    twin.tick([Direction.WAIT] * 2)                 # still dwelling; after its last stop's
    twin.tick([Direction.WAIT] * 2)                 # pick it wants its next stop anyway
    assert twin.dwell[1] == 0
    np.testing.assert_array_equal(env.observe_twin(twin)[0], plain.observe_twin(twin)[0])


def test_line_of_sight_with_humans_on_the_floor():
    """The human channel and the line of sight are separate columns (they once overlapped)."""
    from darkstore_sim.fleet_env import CHANNELS, N_SCALARS

    env = FleetParallelEnv(n_robots=4, humans=2, sight=3, max_ticks=30)
    plain = FleetParallelEnv(n_robots=4, humans=2, max_ticks=30)
    obs, _ = env.reset(seed=0)
    ref, _ = plain.reset(seed=0)
    k = env._k
    for _ in range(30):
        assert env.twin.human_cells.tolist() == plain.twin.human_cells.tolist()
        for a in env.possible_agents:
            np.testing.assert_array_equal(obs[a][:N_SCALARS + len(CHANNELS) * k], ref[a])
        if not env.agents:
            break
        acts = {a: Direction.WAIT for a in env.agents}
        obs, *_ = env.step(acts)
        ref, *_ = plain.step(acts)


# Observations of seeded random-move episodes as they were before the intent channel
# existed (sha256 over every observation and mask; computed at the commit before it).
GOLDEN = {(): 'bb30de1c96501485a1ac00437fe8f8189194b1f3eb5e3cbfaf96b17ee681b0e7',
          (('sight', 12),): 'c685cd0a216cfc94b47afc04175413b09eb714e8945b80bac989a2cae0220fad',
          (('humans', 2), ('window', 3)):
          'b0951033d2273a6ac3d4b5a9fc24f3c45b647f35b5f6ce24aa5a3947bedbd1d4'}


def _digest(**kw):
    import hashlib

    env = FleetParallelEnv(n_robots=6, max_ticks=80, **kw)
    h = hashlib.sha256()
    obs, infos = env.reset(seed=3)
    rng = np.random.default_rng(0)
    while True:
        for a in env.possible_agents:
            h.update(obs[a].tobytes())
            h.update(infos[a]['action_mask'].tobytes())
        if not env.agents:
            break
        acts = {a: int(rng.choice(np.flatnonzero(infos[a]['action_mask']))) for a in env.agents}
        obs, _, _, _, infos = env.step(acts)
    return h.hexdigest()


@pytest.mark.parametrize('kw', list(GOLDEN))
def test_intent_zero_leaves_the_observation_byte_identical(kw):
    assert _digest(**dict(kw)) == GOLDEN[kw]
    assert _digest(intent=0, **dict(kw)) == GOLDEN[kw]


def test_intent_observation_size():
    from darkstore_sim.fleet_env import fleet_observation_size

    assert fleet_observation_size(2) == fleet_observation_size(2, 0, 0) == 168
    assert fleet_observation_size(2, 0, 6) == 168 + 25
    assert fleet_observation_size(2, 0, 1) == 168 + 25        # one channel whatever K
    assert fleet_observation_size(3, 12, 6) == 18 + 7 * 49 + 12
    assert FleetParallelEnv(intent=6).observation_space('robot_0').shape == (193,)
    with pytest.raises(ValueError, match='intent'):
        fleet_observation_size(2, 0, -1)
    with pytest.raises(ValueError, match='intent'):
        FleetParallelEnv(intent=-1)


def test_intent_channel_follows_the_other_robots_shortest_paths_for_k_steps():
    """Robot 0 walks down aisle column 3 from (2, 3) to (9, 3); the others watch."""
    from darkstore_sim.fleet import FleetTwin
    from darkstore_sim.fleet_env import CHANNELS, N_SCALARS

    store = Store.standard()
    twin = FleetTwin(store, 4, starts=[(2, 3), (4, 3), (6, 3), (11, 3)], pick_ticks=3)
    face = {f: s.index for s in store.slots for f in s.faces if len(s.faces) == 1}
    twin.assign(0, ['a'], [face[(9, 3)]])   # 7 steps down the aisle
    twin.assign(2, ['b'], [face[(6, 3)]])   # stands at its goal: no path
    twin.assign(3, ['c'], [face[(10, 3)]])  # one step up, then its path ends
    # robot 1 has no goal: no path
    env = FleetParallelEnv(store=store, n_robots=4, intent=6)
    plain = FleetParallelEnv(store=store, n_robots=4)
    obs, _ = env.observe_twin(twin)
    k = env._k
    c0 = N_SCALARS + len(CHANNELS) * k
    np.testing.assert_array_equal(obs[:, :c0], plain.observe_twin(twin)[0])  # the rest as before
    chan = obs[:, c0:c0 + k].reshape(4, 5, 5)          # window rows/cols -2..2 around each robot

    def expect(centre, cells):
        out = np.zeros((5, 5), dtype=np.float32)
        for (r, c), v in cells.items():
            if abs(r - centre[0]) <= 2 and abs(c - centre[1]) <= 2:
                out[r - centre[0] + 2, c - centre[1] + 2] = v
        return out

    path0 = {(2 + t, 3): 1 - (t - 1) / 6 for t in range(1, 7)}   # (3,3) 1 ... (8,3) 1/6
    path3 = {(10, 3): 1.0}
    np.testing.assert_allclose(chan[0], 0)                       # its own path is left out
    np.testing.assert_allclose(chan[1], expect((4, 3), path0))   # (3,3) 1, (4,3) 5/6, ...
    np.testing.assert_allclose(chan[2], expect((6, 3), {**path0, **path3}))
    assert chan[2, 4, 2] == pytest.approx(1 / 6)                 # (8, 3): the 6th step
    # robot 3 sees its own path nowhere, and robot 0's 7th step (9, 3) is beyond K = 6
    np.testing.assert_allclose(chan[3], expect((11, 3), path0))
    assert chan[3, 0, 2] == 0
    far = FleetParallelEnv(store=store, n_robots=4, intent=8).observe_twin(twin)[0]
    assert far[3, c0 + 2] == pytest.approx(1 - 6 / 8)            # K = 8 reaches (9, 3)
    # robot 0 takes a step, robot 2 picks (3 ticks) at its goal: a dwelling robot adds nothing
    twin.tick([Direction.DOWN, Direction.WAIT, Direction.WAIT, Direction.UP])
    assert twin.frozen()[2]
    obs, _ = env.observe_twin(twin)
    chan = obs[:, c0:c0 + k].reshape(4, 5, 5)
    np.testing.assert_allclose(chan[2], expect((6, 3), {(3 + t, 3): 1 - (t - 1) / 6
                                                        for t in range(1, 7)}))
    np.testing.assert_allclose(chan[0], 0)       # 2 dwells, 3 stands at its goal, 1 has none


def test_intent_channel_matches_a_plain_loop_on_random_states():
    from darkstore_sim.fleet import WAIT
    from darkstore_sim.fleet_env import CHANNELS, N_SCALARS
    from darkstore_sim.fleet_planners import graph_of

    env = FleetParallelEnv(n_robots=8, intent=5, max_ticks=60)
    obs, infos = env.reset(seed=2)
    rng = np.random.default_rng(1)
    g = graph_of(env.store)
    k, r, cols = env._k, env.r, env.store.cols
    c0 = N_SCALARS + len(CHANNELS) * k
    nonzero = 0
    while env.agents:
        twin = env.twin
        frozen = twin.frozen()
        paths = []
        for j in range(twin.n):
            cells = {}
            cur = int(twin.pos[j])
            if twin.goal[j] >= 0 and not frozen[j]:
                for t in range(1, 6):
                    d = int(g.next_hop[g.widx[cur], g.widx[twin.goal[j]]])
                    if d == WAIT:
                        break
                    cur = next(c for c, dd in g.nbrs[cur] if dd == d)
                    cells[cur] = 1 - (t - 1) / 5
            paths.append(cells)
        for i in range(twin.n):
            pr, pc = divmod(int(twin.pos[i]), cols)
            want = np.zeros(k, dtype=np.float32)
            for m, (dr, dc) in enumerate((a, b) for a in range(-r, r + 1)
                                         for b in range(-r, r + 1)):
                rr, cc = pr + dr, pc + dc
                if 0 <= rr < env.store.rows and 0 <= cc < cols:
                    want[m] = max([p.get(rr * cols + cc, 0.0) for j, p in enumerate(paths)
                                   if j != i], default=0.0)
            got = obs[env.possible_agents[i]][c0:c0 + k]
            np.testing.assert_allclose(got, want, atol=1e-6)
            nonzero += int((want > 0).sum())
        acts = {a: int(rng.choice(np.flatnonzero(infos[a]['action_mask']))) for a in env.agents}
        obs, _, _, _, infos = env.step(acts)
    assert nonzero > 100
