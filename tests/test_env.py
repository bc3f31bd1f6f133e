# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The Gymnasium environment: API conformance, determinism, rules, info and routing."""

import pickle

import gymnasium
from gymnasium.utils.env_checker import check_env
import numpy as np
import pytest

from darkstore_sim import env as env_module
from darkstore_sim.env import DarkStoreEnv, default_layout, ENV_ID, register_envs
from darkstore_sim.layout import Layout, SkuInfo
from darkstore_sim.observation import (
    build_observation,
    observation_size,
    observation_space,
    OBSERVATIONS,
)
from darkstore_sim.render import grid_rgb, render_store_png, trajectory_gif
from darkstore_sim.routers import optimal_route
from darkstore_sim.store import Store


def random_valid_actions(env, rng, n):
    for _ in range(n):
        yield int(rng.choice(np.flatnonzero(env.action_masks())))


@pytest.mark.parametrize('observation', sorted(OBSERVATIONS))
@pytest.mark.parametrize('mode', ['no_depot', 'return'])
@pytest.mark.parametrize('reward', ['shaped', 'paper', 'sparse'])
def test_check_env(observation, mode, reward):
    env = DarkStoreEnv(observation=observation, mode=mode, reward=reward)
    check_env(env, skip_render_check=True)


def test_make_registered_env_and_render_modes():
    register_envs()  # idempotent: already registered at import
    register_envs()
    assert ENV_ID in gymnasium.registry
    for mode in ('rgb_array', 'ansi'):
        env = gymnasium.make(ENV_ID, render_mode=mode, n_items=4)
        check_env(env.unwrapped)
        env.reset(seed=0)
        env.step(2)
        frame = env.render()
        if mode == 'rgb_array':
            store = env.unwrapped.store
            assert frame.dtype == np.uint8
            assert frame.shape == (store.rows * 16, store.cols * 16, 3)
        else:
            lines = frame.splitlines()
            assert lines[1][6] == 'R'  # moved down from the depot (0, 6)
            assert lines[0][6] == 'D'
            assert sum(line.count('T') + line.count('v') for line in lines[:13]) == 4
        env.close()


def test_same_seed_same_trajectory():
    def rollout(seed):
        env = DarkStoreEnv(n_items=5, reward='paper')
        obs, info = env.reset(seed=seed)
        out = [(obs.tobytes(), tuple(info['pick_list']))]
        for a in (2, 2, 1, 0, 3, 2, 2, 2, 1, 1):
            obs, r, term, trunc, info = env.step(a)
            out.append((obs.tobytes(), r, term, trunc, info['cell']))
        obs, info = env.reset()
        out.append(tuple(info['pick_list']))
        return out

    assert rollout(3) == rollout(3)
    assert rollout(3) != rollout(4)


def test_pickling_keeps_the_state():
    env = DarkStoreEnv(mode='return', render_mode='ansi')
    env.reset(seed=5)
    env.step(2)
    clone = pickle.loads(pickle.dumps(env))
    assert clone.render() == env.render()
    for a in (2, 1, 1, 0):
        o1, r1, t1, u1, i1 = env.step(a)
        o2, r2, t2, u2, i2 = clone.step(a)
        assert np.array_equal(o1, o2) and r1 == r2 and i1 == i2
    assert clone.reset(seed=9)[1] == env.reset(seed=9)[1]


def test_truncation_at_max_steps():
    env = DarkStoreEnv(max_steps=7)
    env.reset(seed=0, options={'pick_list': [88]})  # slot (11, 11): far from the depot
    for k in range(1, 8):
        _, _, terminated, truncated, info = env.step(0)  # UP at the front: always collides
        assert not terminated
        assert truncated == (k == 7)
    assert info['steps'] == 7 and info['collisions'] == 7 and not info['is_success']


def test_collisions_never_enter_a_shelf():
    env = DarkStoreEnv(n_items=6, max_steps=400)
    env.reset(seed=1)
    rng = np.random.default_rng(1)
    collisions = 0
    for _ in range(400):
        cell = env.unwrapped._twin.robots[env.ROBOT].cell
        mask = env.action_masks()
        a = int(rng.integers(4))
        _, _, terminated, truncated, info = env.step(a)
        assert env.store.is_walkable(info['cell'])
        if not mask[a]:
            collisions += 1
            assert info['cell'] == cell
        else:
            assert info['cell'] != cell
        assert info['collisions'] == collisions
        if terminated or truncated:
            break
    assert collisions > 0


def test_info_fields_and_pick_counts():
    env = DarkStoreEnv(n_items=3)
    _, info = env.reset(seed=2)
    assert set(info) >= {'steps', 'collisions', 'picks', 'picked', 'pick_list',
                         'optimal_length', 'is_success'}
    assert info['steps'] == 0 and info['picks'] == 0 and info['picked'] == []
    assert len(info['pick_list']) == 3 == len(set(info['pick_list']))
    assert set(info['pick_list']) <= set(env.layout.skus)
    assert info['optimal_length'] == info['distance_to_go'] > 0
    rng = np.random.default_rng(0)
    for a in random_valid_actions(env, rng, 100):
        _, _, terminated, truncated, info = env.step(a)
        assert info['picks'] == len(info['picked'])
        assert set(info['picked']) <= set(info['pick_list'])
        if terminated or truncated:
            break


@pytest.mark.parametrize('mode', ['no_depot', 'return'])
@pytest.mark.parametrize('observation', sorted(OBSERVATIONS))
def test_optimal_route_replay_finishes_in_optimal_length(mode, observation):
    env = DarkStoreEnv(n_items=6, mode=mode, observation=observation, max_steps=200)
    for seed in range(5):
        _, info = env.reset(seed=seed)
        items = [env.store.slots[env.layout.sku_slot[s]].faces for s in info['pick_list']]
        home = env.store.depot if mode == 'return' else None
        route = optimal_route(env.store, items, env.store.depot, home)
        assert route.length == info['optimal_length']
        total = 0.0
        for k, move in enumerate(route.moves, start=1):
            _, reward, terminated, truncated, info = env.step(int(move))
            total += reward
            assert terminated == (k == route.length)
        assert info['is_success'] and info['collisions'] == 0
        assert info['steps'] == info['optimal_length']
        assert info['picks'] == 6
        if mode == 'return':
            assert info['cell'] == env.store.depot


def test_return_mode_needs_the_depot():
    env = DarkStoreEnv(mode='return')
    env.reset(seed=0, options={'pick_list': [1]})  # slot (1, 1): faces (0, 1), (1, 0)
    moves = [3] * 5  # LEFT along the front aisle to (0, 1)
    for a in moves:
        _, _, terminated, _, info = env.step(a)
    assert info['picks'] == 1 and not terminated
    for a in [1] * 5:
        _, _, terminated, _, info = env.step(a)
    assert terminated and info['is_success'] and info['steps'] == 10 == info['optimal_length']


def test_no_depot_mode_ends_at_the_last_pick():
    env = DarkStoreEnv(mode='no_depot', reward='sparse')
    env.reset(seed=0, options={'pick_list': [1]})
    rewards = [env.step(3)[1] for _ in range(5)]
    assert rewards == [0.0] * 4 + [1.0]


def test_reset_options():
    env = DarkStoreEnv()
    _, info = env.reset(seed=0, options={'pick_list': [5, 17], 'start': (12, 0)})
    assert info['pick_list'] == [5, 17] and info['cell'] == (12, 0)
    store = Store.standard(11, 10, cross_aisle_every=3)
    layout = Layout(store, {s.index: SkuInfo(sku=1000 + s.index) for s in store.slots})
    _, info = env.reset(options={'layout': layout})
    assert env.store is store and set(info['pick_list']) <= set(layout.skus)
    assert info['cell'] == store.depot
    _, info = env.reset()
    assert env.store is store  # the new layout stays
    for bad in ({'pick_list': [999999]}, {'pick_list': [1000, 1000]}, {'start': (1, 1)},
                {'pick_list': []}, {'speed': 2}):
        with pytest.raises(ValueError):
            env.reset(options=bad)


def test_orders_sampling():
    orders = [[1, 2, 3, 4, 5, 6], [7], [500, 8, 600], [700, 800]]
    env = DarkStoreEnv(n_items=3, orders=orders)
    seen = set()
    for seed in range(60):
        _, info = env.reset(seed=seed)
        pick = info['pick_list']
        seen.add(tuple(pick))
        assert 1 <= len(pick) <= 3
        assert any(set(pick) <= set(b) for b in orders)
        assert set(pick) <= set(env.layout.skus)
    assert (7,) in seen and (8,) in seen
    assert any(len(p) == 3 and set(p) <= {1, 2, 3, 4, 5, 6} for p in seen)
    with pytest.raises(ValueError, match='no basket'):
        DarkStoreEnv(orders=[[500, 600]])


def test_constructor_rejects_bad_arguments():
    for kwargs in ({'n_items': 0}, {'n_items': 11}, {'max_items': 99}, {'mode': 'x'},
                   {'reward': 'x'}, {'observation': 'x'}, {'render_mode': 'human'},
                   {'max_steps': 0}):
        with pytest.raises(ValueError):
            DarkStoreEnv(**kwargs)
    with pytest.raises(ValueError, match='integer'):
        env = DarkStoreEnv()
        env.reset(seed=0)
        env.step(7)


def test_shaped_reward_is_potential_based():
    env = DarkStoreEnv(mode='return', reward='shaped', shaping_gamma=1.0, max_steps=200)
    _, info = env.reset(seed=4)
    items = [env.store.slots[env.layout.sku_slot[s]].faces for s in info['pick_list']]
    route = optimal_route(env.store, items, env.store.depot, env.store.depot)
    total = sum(env.step(int(m))[1] for m in route.moves)
    # with gamma = 1 the shaping telescopes: return = -steps + optimal_length = 0 on the optimum
    assert total == pytest.approx(0.0)
    env.reset(seed=4)
    _, r_bad, *_ = env.step(0)  # UP at the depot collides
    assert r_bad == pytest.approx(-2.0)


def test_action_masks_match_the_collision_rule():
    env = DarkStoreEnv()
    env.reset(seed=0, options={'start': (5, 3)})
    assert env.action_masks().tolist() == [True, False, True, False]
    env.reset(seed=0)
    assert env.action_masks().tolist() == [False, True, True, True]


def test_observation_builders_are_pure_and_in_space():
    store = default_layout().store
    for mode in OBSERVATIONS:
        space = observation_space(mode, 10)
        obs = build_observation(mode, store, (5, 3), [0, 40, 87], [False, True, False], 10)
        assert obs.dtype == np.float32 and obs.shape == (observation_size(mode, 10),)
        assert space.contains(obs)
        again = build_observation(mode, store, (5, 3), [0, 40, 87], [False, True, False], 10)
        assert np.array_equal(obs, again)
    with pytest.raises(ValueError):
        build_observation('distance', store, (1, 1), [0], [False], 10)
    with pytest.raises(ValueError):
        build_observation('paper', store, (0, 0), [0, 1], [False], 10)
    with pytest.raises(ValueError):
        build_observation('nope', store, (0, 0), [0], [False], 10)


def test_distance_observation_points_downhill():
    store = Store.standard()
    slot = next(s for s in store.slots if s.cell == (6, 4))  # face (6, 3)
    obs = build_observation('distance', store, (0, 3), [slot.index], [False], 10)
    blocked = obs[:4]
    to_item = obs[4:4 + 50].reshape(5, 10)[:, 0]
    assert blocked.tolist() == [1.0, 0.0, 0.0, 0.0]
    assert to_item[2] < to_item[4] < to_item[1]  # DOWN is closer than staying, RIGHT farther


def test_render_files(tmp_path):
    layout = default_layout()
    store = layout.store
    png = render_store_png(layout, tmp_path / 'store.png', robot=(0, 6), targets=[0, (6, 4)],
                           trail=[(0, 6), (0, 5), (0, 4)])
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    items = [store.slots[0].faces, store.slots[40].faces]
    route = optimal_route(store, items, store.depot, store.depot)
    gif = trajectory_gif(store, route.cells, tmp_path / 'walk.gif', targets=[0, 40])
    from PIL import Image

    with Image.open(gif) as im:
        assert im.n_frames == len(route.cells)
    rgb = grid_rgb(store, (0, 6), [0], [False], cell_px=1)
    assert tuple(rgb[store.slots[0].cell]) == env_module_colour('target')
    assert tuple(rgb[0, 6]) == env_module_colour('robot')
    rgb = grid_rgb(store, cell_px=1)
    others = [c for c in store.stations if c != store.depot]
    assert others and all(tuple(rgb[c]) == env_module_colour('station') for c in others)
    assert tuple(rgb[store.depot]) == env_module_colour('depot')


def env_module_colour(name):
    from darkstore_sim.render import COLOURS

    return COLOURS[name]


def test_module_registers_on_import():
    assert env_module.ENV_ID in gymnasium.registry
    spec = gymnasium.spec(ENV_ID)
    assert spec.entry_point == 'darkstore_sim.env:DarkStoreEnv'


def test_distance_observation_pair_and_depot_blocks_match_the_store():
    store = Store.standard()
    targets, picked = [0, 40, 87, 5], [False, False, True, False]
    obs = build_observation('distance', store, (0, 6), targets, picked, 10,
                            return_to_depot=True)
    scale = float(store.distance_matrix.max())
    pos = 4 + 50 + 20
    pair = obs[pos:pos + 45]
    full = np.zeros((10, 10))
    todo = [0, 1, 3]
    for i in todo:
        for j in todo:
            full[i, j] = store.slot_distance_matrix[targets[i], targets[j]]
    assert np.allclose(pair, full[np.triu_indices(10, 1)] / scale)
    depot = obs[pos + 45:pos + 55]
    expected = [store.slot_depot_distance[t] / scale if not p else 0.0
                for t, p in zip(targets, picked)] + [0.0] * 6
    assert np.allclose(depot, expected)
    assert obs[-1] == 1.0 and obs[-6] == 0.0  # return flag; UP at the depot stays put


@pytest.mark.parametrize('mode', ['no_depot', 'return'])
def test_a_sku_with_facings_is_targeted_and_picked_at_the_facing_of_the_shortest_route(mode):
    from facings_fixture import EXTRA, facings_layout, PICK

    layout = facings_layout()
    store = layout.store
    home = store.depot if mode == 'return' else None
    env = DarkStoreEnv(layout=layout, n_items=2, mode=mode, max_steps=200)
    _, info = env.reset(seed=0, options={'pick_list': PICK})
    assert env.targets == layout.pick_slots(PICK, store.depot, home) and EXTRA in env.targets
    at_primary = optimal_route(store, [store.slots[layout.sku_slot[s]].faces for s in PICK],
                               store.depot, home).length
    assert info['optimal_length'] == optimal_route(store, layout.pick_items(PICK), store.depot,
                                                   home).length < at_primary
    route = optimal_route(store, [store.slots[j].faces for j in env.targets], store.depot, home)
    for move in route.moves:
        _, _, terminated, _, info = env.step(int(move))
    assert terminated and info['is_success'] and info['picks'] == 2
    assert info['steps'] == info['optimal_length']
    assert env.targets[0] == EXTRA
