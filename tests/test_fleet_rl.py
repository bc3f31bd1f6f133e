# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The shared-parameter fleet PPO: VecEnv adapter, masks, the policy as a fleet planner."""

from pathlib import Path
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from darkstore_sim.fleet import FleetTwin, WAIT
from darkstore_sim.fleet_env import FleetParallelEnv
from darkstore_sim.fleet_planners import graph_of
from darkstore_sim.store import Direction, Store
from training.fleet_rl import FleetVecEnv, observe, PolicyPlanner
from training.fleet_train import load_config, make_vec_env, training_lists


def _envs(max_ticks=50):
    return [FleetParallelEnv(n_robots=2, max_ticks=max_ticks),
            FleetParallelEnv(n_robots=3, max_ticks=max_ticks)]


def test_adapter_shapes_and_agent_order_match_the_parallel_envs():
    venv = FleetVecEnv(_envs())
    assert venv.num_envs == 5
    assert [venv.agent_of(i) for i in range(5)] == [
        (0, 'robot_0'), (0, 'robot_1'), (1, 'robot_0'), (1, 'robot_1'), (1, 'robot_2')]
    venv.seed(7)
    obs = venv.reset()
    assert obs.shape == (5,) + venv.observation_space.shape and obs.dtype == np.float32
    ref = _envs()
    o0, i0 = ref[0].reset(seed=7)
    o1, i1 = ref[1].reset(seed=7 + 2)       # VecEnv.seed gives sub-env i the seed 7 + i
    want = [o0['robot_0'], o0['robot_1'], o1['robot_0'], o1['robot_1'], o1['robot_2']]
    np.testing.assert_array_equal(obs, np.stack(want))
    masks = venv.action_masks()
    np.testing.assert_array_equal(masks, np.stack(
        [i0[a]['action_mask'] for a in ref[0].possible_agents]
        + [i1[a]['action_mask'] for a in ref[1].possible_agents]).astype(bool))
    # the same actions step both the same way
    rng = np.random.default_rng(0)
    for _ in range(20):
        m = venv.action_masks()
        act = (rng.random(m.shape) * m).argmax(1)
        obs, rew, done, _ = venv.step(act)
        s0 = ref[0].step(dict(zip(ref[0].possible_agents, act[:2].tolist())))
        s1 = ref[1].step(dict(zip(ref[1].possible_agents, act[2:].tolist())))
        np.testing.assert_array_equal(obs, np.stack(list(s0[0].values()) + list(s1[0].values())))
        np.testing.assert_allclose(rew, list(s0[1].values()) + list(s1[1].values()), atol=1e-6)
        assert not done.any()


def test_masks_are_served_to_maskableppo_and_truncation_resets_every_agent_together():
    from sb3_contrib.common.maskable.utils import get_action_masks, is_masking_supported

    venv = FleetVecEnv(_envs(max_ticks=3))
    venv.reset()
    assert is_masking_supported(venv)
    np.testing.assert_array_equal(get_action_masks(venv), venv.action_masks())
    assert get_action_masks(venv).shape == (5, 5)
    for _ in range(3):
        _, _, done, infos = venv.step(np.full(5, WAIT))
    assert done.all()
    assert all('terminal_observation' in i and i['TimeLimit.truncated'] for i in infos)
    _, _, done, _ = venv.step(np.full(5, WAIT))   # reset happened: a fresh episode
    assert not done.any()


def test_progress_reward_pays_a_step_towards_the_goal_and_charges_one_away():
    env = FleetParallelEnv(n_robots=1, max_ticks=50)
    venv = FleetVecEnv([env], progress=0.5)
    venv.reset()
    g = graph_of(env.store)
    twin = env.twin
    d0 = g.d(twin.pos[0], twin.goal[0])
    toward = int(g.next_hop[g.widx[twin.pos[0]], g.widx[twin.goal[0]]])
    picks = twin.picks.sum()
    _, rew, _, _ = venv.step(np.array([toward]))
    assert g.d(twin.pos[0], twin.goal[0]) == d0 - 1 or twin.picks.sum() > picks
    assert rew[0] == pytest.approx(-0.01 + 0.5 + (twin.picks.sum() - picks))


def test_bad_input_is_a_value_error():
    with pytest.raises(ValueError):
        FleetVecEnv([])
    with pytest.raises(ValueError):
        FleetVecEnv([FleetParallelEnv(n_robots=2, window=1), FleetParallelEnv(n_robots=2)])
    venv = FleetVecEnv(_envs())
    venv.reset()
    with pytest.raises(ValueError):
        venv.step(np.zeros(3, dtype=int))
    with pytest.raises(ValueError):
        venv.agent_of(5)
    with pytest.raises(ValueError):
        load_config({'darkstore/Fleet-v0': {'n_timestep': 10}})
    with pytest.raises(ValueError):
        load_config({'other': {}})
    with pytest.raises(ValueError, match='dwell_wants'):
        load_config({'darkstore/Fleet-v0': {'dwell_wants': 'yes'}})


def test_training_lists_are_distinct_slots_of_the_right_sizes():
    store = Store.standard()
    lists = training_lists(store, 200, 10, np.random.default_rng(0))
    assert all(1 <= len(x) <= 10 and len(set(x)) == len(x) for x in lists)
    assert {len(x) for x in lists} == set(range(1, 11))
    assert all(0 <= s < len(store.slots) for x in lists for s in x)
    from training.splits import list_split

    assert {list_split(x) for x in lists} == {'train'}   # never a validation or test list


class _AlwaysUp:
    """A policy double whose logits always prefer UP (then WAIT): exercises the mask."""

    def __init__(self, dim):
        self.observation_space = SimpleNamespace(shape=(dim,))
        self.policy = self

    def get_distribution(self, obs):
        import torch

        logits = torch.tensor([[5.0, 0.0, 0.0, 0.0, 1.0]]).repeat(obs.shape[0], 1)
        return SimpleNamespace(distribution=SimpleNamespace(logits=logits))


def test_the_mask_overrides_illegal_moves_and_is_counted():
    store = Store.standard()
    twin = FleetTwin(store, 3, starts=[(0, 0), (0, 3), (0, 12)])   # UP is off the grid
    dim = FleetParallelEnv(store=store, n_robots=3).observation_space('robot_0').shape[0]
    pol = PolicyPlanner(_AlwaysUp(dim), deterministic=True)
    pol.reset(twin)
    _, masks = observe(twin, pol.env)
    assert not masks[:, Direction.UP].any()
    act = pol.plan(twin)
    assert (act == WAIT).all()            # the best legal action
    assert pol.decisions == 3 and pol.overrides == 3
    bare = PolicyPlanner(_AlwaysUp(dim), deterministic=True, masked=False)
    bare.reset(twin)
    assert (bare.plan(twin) == Direction.UP).all()
    twin.tick(bare.plan(twin))
    assert twin.collisions.sum() == 3     # the bare policy bumps: the twin counts it


def test_a_trained_policy_as_planner_gives_legal_intents_on_a_small_fleet():
    from sb3_contrib import MaskablePPO

    cfg = load_config({'darkstore/Fleet-v0': {'fleets': [3], 'lists_per_env': 50,
                                              'max_ticks': 64}})
    venv = make_vec_env(cfg, seed=0)
    model = MaskablePPO('MlpPolicy', venv, n_steps=32, batch_size=32, n_epochs=1, seed=0,
                        device='cpu', policy_kwargs={'net_arch': [16]})
    model.learn(96)
    store = Store.standard()
    twin = FleetTwin(store, 3)
    pol = PolicyPlanner(model, seed=1)
    pol.reset(twin)
    lists = training_lists(store, 30, 4, np.random.default_rng(3))
    for t in range(120):
        for i in twin.idle():
            twin.assign(i, [f'l{t}_{i}'], lists[(t + i) % len(lists)])
        _, masks = observe(twin, pol.env)
        act = pol.plan(twin)
        assert act.shape == (3,) and masks[np.arange(3), act].all()
        before = twin.pos.copy()
        twin.tick(act)
        assert twin.conflicts(before) == 0
    assert twin.collisions.sum() == 0
    assert pol.decisions > 0 and 0 <= pol.overrides <= pol.decisions
    with pytest.raises(ValueError):
        PolicyPlanner(model, window=1).reset(twin)


def test_the_benchmark_loop_runs_a_policy_planner_with_the_planners_metrics():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'bench'))
    from bench_fleet import run_fleet

    store = Store.standard()
    dim = FleetParallelEnv(store=store, n_robots=2).observation_space('robot_0').shape[0]
    lists = [[0, 5, 9], [20, 30], [40]]
    masked = run_fleet(store, lists, PolicyPlanner(_AlwaysUp(dim), deterministic=True), 2, 0,
                       30, 1e9, 0)
    assert masked['planner'] == 'mappo' and masked['ticks'] == 30
    assert masked['collisions'] == 0
    bare = run_fleet(store, lists, PolicyPlanner(_AlwaysUp(dim), deterministic=True,
                                                 masked=False), 2, 0, 30, 1e9, 0)
    assert bare['collisions'] > 0


def test_the_in_way_penalty_falls_on_the_robot_that_blocked_a_higher_priority_one():
    from darkstore_sim.fleet_env import priority_key

    store = Store.standard()
    env = FleetParallelEnv(store=store, n_robots=2)
    twin = FleetTwin(store, 2, starts=[(2, 3), (3, 3)])
    deep = next(s.index for s in store.slots if (9, 3) in s.faces)
    front = next(s.index for s in store.slots if (1, 3) in s.faces)
    twin.assign(0, ['a'], [deep])
    twin.assign(1, ['b'], [front])
    env.twin = twin
    key0 = priority_key(twin)
    assert key0[0] > key0[1]                      # equal ages: the lower index goes first
    for act, blamed in (([Direction.DOWN, WAIT], [0.0, 1.0]),    # 1 stood in 0's way
                        ([WAIT, Direction.UP], [0.0, 0.0])):     # 0 outranks 1: no blame
        pos0, free0 = twin.pos.copy(), ~twin.frozen()
        act = np.array(act)
        twin.tick(act)
        got = FleetVecEnv._in_way(env, pos0, act, key0, free0)
        np.testing.assert_array_equal(got, blamed)
    with pytest.raises(ValueError):
        FleetVecEnv(_envs(), in_way=-1)


def test_the_critic_state_maps_every_robot_goal_and_this_robot():
    from training.fleet_rl import CRITIC_MAPS, critic_state, critic_state_size

    store = Store.standard()
    twin = FleetTwin(store, 3)
    lists = training_lists(store, 3, 3, np.random.default_rng(5))
    for i in range(2):                       # robot 2 stays without a goal
        twin.assign(i, [f'l{i}'], lists[i])
    state = critic_state(twin)
    size = store.rows * store.cols
    assert state.shape == (3, critic_state_size(store)) == (3, len(CRITIC_MAPS) * size)
    maps = state.reshape(3, len(CRITIC_MAPS), size)
    for i in range(3):
        np.testing.assert_array_equal(np.flatnonzero(maps[i, 0]), np.sort(twin.pos))
        assert np.flatnonzero(maps[i, 3]).tolist() == [twin.pos[i]]
        want_goal = [twin.goal[i]] if twin.goal[i] >= 0 else []
        assert np.flatnonzero(maps[i, 4]).tolist() == want_goal
    goals = twin.goal[twin.goal >= 0]
    assert set(np.flatnonzero(maps[0, 1]).tolist()) == set(goals.tolist())
    assert (maps[:, 2] == 0).all()            # nobody is picking or dropping yet


def test_a_central_critic_sees_the_store_and_the_actor_only_its_own_view(tmp_path):
    from sb3_contrib import MaskablePPO
    import torch

    from darkstore_picker.checkpoint import load_mlp_actor
    from training.fleet_rl import CentralCriticPolicy, critic_state

    cfg = load_config({'darkstore/Fleet-v0': {'fleets': [3], 'lists_per_env': 50,
                                              'max_ticks': 40, 'critic': 'central'}})
    venv = make_vec_env(cfg, seed=0)
    local = venv.envs[0].observation_space('robot_0').shape[0]
    assert venv.actor_obs_size == local
    obs = venv.reset()
    assert obs.shape == (3, local + critic_state(venv.envs[0].twin).shape[1])
    np.testing.assert_array_equal(obs[:, local:], critic_state(venv.envs[0].twin))
    for _ in range(40):                      # to the truncation: the terminal obs is full size
        obs, _, done, infos = venv.step(np.full(3, WAIT))
    assert done.all() and infos[0]['terminal_observation'].shape == (obs.shape[1],)
    model = MaskablePPO(CentralCriticPolicy, venv, n_steps=40, batch_size=40, n_epochs=1,
                        seed=0, device='cpu',
                        policy_kwargs={'net_arch': [16], 'actor_obs': local,
                                       'critic_arch': [32]})
    model.learn(120)
    pol = model.policy
    t = torch.as_tensor(obs)
    other = t.clone()
    other[:, local:] = torch.rand_like(other[:, local:])
    with torch.no_grad():
        same = pol.get_distribution(t).distribution.logits
        np.testing.assert_allclose(pol.get_distribution(other).distribution.logits, same)
        assert not torch.allclose(pol.predict_values(t), pol.predict_values(other))
    # the actor rebuilds from the weights alone at the actor's own input size (export, ONNX)
    model.save(str(tmp_path / 'central.zip'))
    actor = load_mlp_actor(tmp_path / 'central.zip', local, [16], 'tanh', 5)
    with torch.no_grad():
        np.testing.assert_allclose(torch.log_softmax(actor(t[:, :local]), 1), same, atol=1e-5)
    with pytest.raises(ValueError, match='one store size'):
        FleetVecEnv([FleetParallelEnv(n_robots=2),
                     FleetParallelEnv(store=Store.standard(22, 31), n_robots=2)],
                    critic='central')
    with pytest.raises(ValueError, match='critic must be'):
        FleetVecEnv(_envs(), critic='global')
    mixed = load_config({'darkstore/Fleet-v0': {'critic': 'central', 'stores': ['family-train']}})
    with pytest.raises(ValueError, match='one size'):
        make_vec_env(mixed, seed=0)


def test_every_training_episode_draws_fresh_pick_lists_on_one_store():
    """A reset used to replay the first lists of one fixed set on a single training store."""
    cfg = load_config({'darkstore/Fleet-v0': {'fleets': [2], 'lists_per_env': 30,
                                              'max_ticks': 5}})
    venv = make_vec_env(cfg, seed=0)
    venv.reset()
    first = [list(p) for p in venv.envs[0].pick_lists]
    for _ in range(5):                                           # to the truncation
        venv.step(np.full(2, WAIT))
    second = [list(p) for p in venv.envs[0].pick_lists]
    assert venv.envs[0].store == Store.standard()                # the same one store
    assert first != second and len(second) == 30                 # but fresh lists
    again = make_vec_env(cfg, seed=0)                            # and reproducible
    assert [list(p) for p in again.envs[0].pick_lists] == first
