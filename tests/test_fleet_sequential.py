# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Sequential fleet decisions: robots decide in priority order, seeing earlier next cells."""

import json

import numpy as np
import pytest

from darkstore_sim.fleet import FleetTwin
from darkstore_sim.fleet_env import (
    decide_in_waves,
    fleet_observation_size,
    FleetParallelEnv,
    priority_key,
)
from darkstore_sim.store import Direction, Store
from training.fleet_rl import FleetVecEnv, SequentialMaskablePPO
from training.fleet_train import ENV_NAME, training_lists

STORE = Store.standard()


def _rows(env, obs, infos):
    return (np.stack([obs[a] for a in env.possible_agents]),
            np.stack([infos[a]['action_mask'] for a in env.possible_agents]).astype(bool))


def _one_by_one(env, obs, choose):
    """Decide every robot in priority order, frozen robots first (the definition)."""
    twin = env.twin
    frozen, key = twin.frozen(), priority_key(twin)
    out = obs.copy()
    acts = np.full(env.n, 4, dtype=np.int64)
    nxt, decided = twin.pos.copy(), np.zeros(env.n, dtype=bool)
    for i in sorted(range(env.n), key=lambda i: (not frozen[i], -int(key[i]))):
        env.fill_commitments(out, [i], nxt, decided)
        acts[i] = choose(np.array([i]), out[[i]])[0]
        nxt[i] = twin.pos[i] if frozen[i] else env.next_cells(acts)[i]
        decided[i] = True
    return out, acts


def _reader(masks, dim, seed=0):
    """Return a decision that reads the row: a fixed linear score of it."""
    w = np.random.default_rng(seed).normal(size=(dim, 5))

    def choose(robots, rows):
        score = 0.1 * rows @ w
        score[:, :4] -= 5.0 * rows[:, 8:12]     # mostly towards the goal, so robots pick
        return np.argmax(np.where(masks[robots], score, -np.inf), axis=1)
    return choose


def test_the_commitment_channel_adds_one_window_and_starts_empty():
    assert fleet_observation_size(2, sequential=True) == fleet_observation_size(2) + 25 == 193
    assert fleet_observation_size(2, 12, 3, True) == 18 + 8 * 25 + 12
    env = FleetParallelEnv(n_robots=4, sequential=True)
    obs, _ = env.reset(seed=0)
    rows = np.stack(list(obs.values()))
    assert rows.shape == (4, 193)
    np.testing.assert_array_equal(rows[:, env._commit_at:env._commit_at + 25], 0.0)
    # without it, the observation is the old one, number for number
    plain = FleetParallelEnv(n_robots=4)
    base, _ = plain.reset(seed=0)
    np.testing.assert_array_equal(np.stack(list(base.values())),
                                  np.delete(rows, np.s_[env._commit_at:env._commit_at + 25], 1))
    with pytest.raises(ValueError, match='sequential=True'):
        plain.fill_commitments(np.stack(list(base.values())), [0], plain.twin.pos,
                               np.zeros(4, dtype=bool))


@pytest.mark.parametrize('pick_ticks', [1, 4])
def test_deciding_in_waves_equals_deciding_one_robot_at_a_time(pick_ticks):
    # the decision reads the row, so a row filled late (or not at all) changes it; with
    # long picks and three robots paused at the start (side by side), robots that cannot
    # move stand near each other and see each other too
    rng = np.random.default_rng(0)
    env = FleetParallelEnv(n_robots=8, n_items=5, sequential=True, pick_ticks=pick_ticks,
                           pick_lists=training_lists(STORE, 80, 10, rng))
    obs, infos = env.reset(seed=3)
    waves_seen, lit, frozen_pairs = [], 0, 0
    for t in range(150):
        if pick_ticks > 1:
            env.twin.paused[:3] = t < 60
            obs, masks = env.observe_twin(env.twin)
            obs = dict(zip(env.possible_agents, obs))
            infos = {a: {'action_mask': m} for a, m in zip(env.possible_agents, masks)}
        rows, masks = _rows(env, obs, infos)
        choose = _reader(masks, rows.shape[1], seed=t)
        want, want_acts = _one_by_one(env, rows, choose)
        waves = env.decision_waves()
        waves_seen.append(len(waves))
        assert sorted(np.concatenate(waves).tolist()) == list(range(8))
        got = rows.copy()
        acts = decide_in_waves(env, got, choose)
        np.testing.assert_array_equal(got, want)
        np.testing.assert_array_equal(acts, want_acts)
        lit += int(got[:, env._commit_at:env._commit_at + 25].sum())
        fr = np.flatnonzero(env.twin.frozen())
        rc = np.stack(np.divmod(env.twin.pos[fr], STORE.cols), axis=1)
        frozen_pairs += int(any(np.abs(rc[a] - rc[b]).max() <= env.r + 1
                                for a in range(len(fr)) for b in range(a)))
        obs, _, _, _, infos = env.step(dict(zip(env.possible_agents, acts.tolist())))
    assert lit > 0                      # robots did see their neighbours' decisions
    assert min(waves_seen) < 8 and max(waves_seen) > 1
    if pick_ticks > 1:
        assert frozen_pairs > 10


def test_a_robot_sees_the_cell_a_robot_of_higher_priority_moves_into():
    # two robots in the front row, two cells apart, the older goal first: the left one
    # (higher priority) moves right, into the cell between them; the right one sees it
    twin = FleetTwin(STORE, 2)
    env = FleetParallelEnv(store=STORE, n_robots=2, sequential=True)
    row = 0
    free = [c for r, c in STORE.walkable_cells if r == row]
    a, b = STORE.cols * row + free[0], STORE.cols * row + free[2]
    twin.pos[:] = [a, b]
    twin.occ[:] = -1
    twin.occ[[a, b]] = [0, 1]
    slot = 0
    twin.assign(0, ['x'], [slot])
    twin.assign(1, ['y'], [slot])
    twin.goal_since[:] = [0, 5]          # robot 0 has waited longer: it goes first
    obs, masks = env.observe_twin(twin)
    assert priority_key(twin)[0] > priority_key(twin)[1]
    acts = decide_in_waves(env, obs, lambda robots, _: np.full(len(robots), int(Direction.RIGHT)))
    np.testing.assert_array_equal(acts, [Direction.RIGHT, Direction.RIGHT])
    win = obs[:, env._commit_at:env._commit_at + 25].reshape(2, 5, 5)
    assert win[1, 2, 1] == 1.0 and win[1].sum() == 1.0      # just left of robot 1
    assert win[0].sum() == 0.0                              # robot 0 saw nobody decided


def _vec(seq=True, fleets=(3, 5), seed=0):
    rng = np.random.default_rng(seed)
    envs = [FleetParallelEnv(store=STORE, n_robots=n, max_ticks=40, sequential=seq,
                             pick_lists=training_lists(STORE, 40, 10, rng)) for n in fleets]
    return FleetVecEnv(envs, progress=0.1)


def _six_robots():
    """Return a seeded sequential 6-robot episode of 80 ticks (the DAgger collection tests)."""
    rng = np.random.default_rng(0)
    return FleetParallelEnv(store=STORE, n_robots=6, max_ticks=80, sequential=True,
                            pick_lists=training_lists(STORE, 60, 10, rng))


def test_the_vec_env_decides_each_env_as_the_env_alone_would():
    venv = _vec()
    obs = venv.reset()
    for t in range(30):
        masks = venv.action_masks()
        choose = _reader(masks, obs.shape[1], seed=t)
        filled, acts = venv.decide_in_waves(obs, choose)
        for e, env in enumerate(venv.envs):
            o = int(venv.offsets[e])
            mine = _reader(masks[o:o + env.n], obs.shape[1], seed=t)
            want, want_acts = _one_by_one(env, obs[o:o + env.n], mine)
            np.testing.assert_array_equal(filled[o:o + env.n], want)
            np.testing.assert_array_equal(acts[o:o + env.n], want_acts)
        obs, _, _, _ = venv.step(acts)
    with pytest.raises(ValueError, match='sequential=True'):
        _vec(seq=False).decide_in_waves(obs, lambda idx, rows: np.zeros(len(idx)))


def test_sequential_ppo_stores_what_each_robot_saw_at_its_turn():
    # after one rollout the buffer's log-probabilities are those the policy gives the
    # stored observations (with their commitment channels) and actions: PPO's ratio
    # starts at 1, which it would not if the buffer held the observations before the
    # decisions
    import torch

    from training.fleet_rl import actor_logits

    venv = _vec()
    model = SequentialMaskablePPO('MlpPolicy', venv, n_steps=16, batch_size=16, n_epochs=1,
                                  seed=0, device='cpu', policy_kwargs={'net_arch': [16]})
    _, callback = model._setup_learn(16, None)
    assert model.collect_rollouts(venv, callback, model.rollout_buffer, 16)
    buf = model.rollout_buffer
    obs = torch.as_tensor(buf.observations.reshape(-1, venv.observation_space.shape[0]))
    acts = torch.as_tensor(buf.actions.reshape(-1))
    masks = buf.action_masks.reshape(-1, 5).astype(bool)
    with torch.no_grad():
        _, logp, _ = model.policy.evaluate_actions(obs, acts, action_masks=masks)
    np.testing.assert_allclose(logp.numpy(), buf.log_probs.reshape(-1), atol=1e-5)
    at = venv.envs[0]._commit_at
    assert buf.observations[..., at:at + 25].sum() > 0
    # without the Gumbel noise each stored action is the masked argmax of the actor on
    # the stored row: the actions were drawn from the rows the buffer holds
    class NoNoise:
        def gumbel(self, size):
            return np.zeros(size)

    model._draws = NoNoise()
    assert model.collect_rollouts(venv, callback, model.rollout_buffer, 16)
    buf = model.rollout_buffer
    obs = torch.as_tensor(buf.observations.reshape(-1, venv.observation_space.shape[0]))
    masks = buf.action_masks.reshape(-1, 5).astype(bool)
    with torch.no_grad():
        lg = actor_logits(model.policy, obs).numpy()
    np.testing.assert_array_equal(np.argmax(np.where(masks, lg, -np.inf), axis=1),
                                  buf.actions.reshape(-1))


def test_an_ending_episode_is_bootstrapped_on_what_the_robots_would_see():
    # the time-limit bootstrap values the last state with its commitment channel filled
    venv = _vec(fleets=(4,))
    model = SequentialMaskablePPO('MlpPolicy', venv, n_steps=48, batch_size=48, n_epochs=1,
                                  seed=0, device='cpu', policy_kwargs={'net_arch': [16]})
    seen = []
    fill = model._decide_terminal

    def spy(env, rows, masks):
        before = rows.copy()
        fill(env, rows, masks)
        seen.append((before, rows.copy()))
    _, callback = model._setup_learn(48, None)
    model._decide_terminal = spy
    assert model.collect_rollouts(venv, callback, model.rollout_buffer, 48)   # 40-tick episodes
    assert len(seen) == 1
    before, after = seen[0]
    at = venv.envs[0]._commit_at
    assert before[:, at:at + 25].sum() == 0 and after[:, at:at + 25].sum() > 0
    np.testing.assert_array_equal(np.delete(before, np.s_[at:at + 25], 1),
                                  np.delete(after, np.s_[at:at + 25], 1))


def test_sequential_ppo_runs_with_the_central_critic():
    from training.fleet_rl import CentralCriticPolicy

    rng = np.random.default_rng(0)
    envs = [FleetParallelEnv(store=STORE, n_robots=3, max_ticks=40, sequential=True,
                             pick_lists=training_lists(STORE, 40, 10, rng))]
    venv = FleetVecEnv(envs, critic='central')
    model = SequentialMaskablePPO(CentralCriticPolicy, venv, n_steps=16, batch_size=16,
                                  n_epochs=1, seed=0, device='cpu',
                                  policy_kwargs={'net_arch': [16], 'critic_arch': [16],
                                                 'actor_obs': venv.actor_obs_size})
    model.learn(32)
    assert model.num_timesteps >= 32


def test_a_sequential_run_serves_and_exports(tmp_path):
    from darkstore_picker.fleet_policy import FleetPolicyPlanner
    from training.export import ship_fleet
    from training.fleet_imitation import load_dagger_config, train

    cfg, dcfg = load_dagger_config({ENV_NAME: {
        'fleets': [3], 'max_ticks': 60, 'lists_per_env': 30, 'net_arch': [32, 32],
        'n_steps': 32, 'batch_size': 32, 'n_epochs': 1, 'n_timesteps': 96, 'name': 'tiny_seq',
        'sequential': True, 'dagger': {'iterations': 2, 'epochs': 1, 'value_warmup': 96}}})
    run = train(cfg, dcfg, 0, tmp_path)
    card = json.loads((run / 'model.json').read_text())
    assert card['obs_size'] == 193 and card['config'][ENV_NAME]['sequential'] is True
    assert card['finetune']['ppo_timesteps'] >= 96
    pol = FleetPolicyPlanner(run / 'model.zip', seed=0)
    twin = FleetTwin(STORE, 3)
    for i in range(3):
        twin.assign(i, [f'l{i}'], [i])
    pol.reset(twin)
    assert pol.sequential and pol.plan(twin).shape == (3,)
    # the ONNX file decides as the torch run does, tick by tick
    onnx = ship_fleet(run, 'tiny_seq_fleet', models=tmp_path / 'models')
    served = FleetPolicyPlanner(onnx, seed=4)
    torch_p = FleetPolicyPlanner(run / 'model.zip', seed=4)
    a, b = FleetTwin(STORE, 3), FleetTwin(STORE, 3)
    for t in (a, b):
        for i in range(3):
            t.assign(i, [f'l{i}'], [i, 10 + i])
    for _ in range(40):
        x, y = served.plan(a), torch_p.plan(b)
        np.testing.assert_array_equal(x, y)
        a.tick(x)
        b.tick(y)
    assert served.decisions == torch_p.decisions > 0


def test_consistent_rows_leave_out_exactly_the_rows_that_saw_a_deviation():
    # the same rollout with and without the filter (it draws nothing): the kept rows are
    # the full rows minus those counted inconsistent; with the teacher driving, none is
    import torch

    from training.fleet_imitation import (
        _saw_a_deviation,
        collect,
        load_dagger_config,
        make_model,
        PrioritizedTeacher,
    )

    torch.manual_seed(0)
    cfg, _ = load_dagger_config({ENV_NAME: {'fleets': [6], 'net_arch': [32, 32],
                                            'sequential': True}})
    model = make_model(cfg, 0, _vec())
    runs = [collect(_six_robots(), PrioritizedTeacher(), model.policy, 0.3,
                    np.random.default_rng(1), seed=5, consistent_rows=c) for c in (False, True)]
    full, kept = runs
    assert full['inconsistent'] == 0 < kept['inconsistent']
    assert len(kept['labels']) == len(full['labels']) - kept['inconsistent']
    assert kept['lists'] == full['lists'] and kept['ticks'] == full['ticks']
    driven = collect(_six_robots(), PrioritizedTeacher(), None, 1.0, np.random.default_rng(1),
                     seed=5, consistent_rows=True)
    assert driven['inconsistent'] == 0
    with pytest.raises(ValueError, match='sequential'):
        collect(FleetParallelEnv(n_robots=2), PrioritizedTeacher(), None, 1.0,
                np.random.default_rng(0), seed=0, consistent_rows=True)
    with pytest.raises(ValueError, match='needs sequential: true'):
        load_dagger_config({ENV_NAME: {'dagger': {'consistent_rows': True}}})
    # the rule itself: robot 1 sees robot 0 (decided first) move next to it, off the plan
    e = FleetParallelEnv(store=STORE, n_robots=2, sequential=True)
    twin = FleetTwin(STORE, 2)
    free_cells = [c for r, c in STORE.walkable_cells if r == 0]
    a, b = free_cells[0], free_cells[2]
    twin.pos[:] = [a, b]
    twin.occ[:] = -1
    twin.occ[[a, b]] = [0, 1]
    twin.assign(0, ['x'], [0])
    twin.assign(1, ['y'], [0])
    twin.goal_since[:] = [0, 5]
    e.observe_twin(twin)
    free = np.ones(2, dtype=bool)
    right, wait = int(Direction.RIGHT), 4
    np.testing.assert_array_equal(_saw_a_deviation(e, np.array([right, wait]),
                                                   np.array([wait, wait]), free), [False, True])
    np.testing.assert_array_equal(_saw_a_deviation(e, np.array([right, wait]),
                                                   np.array([right, right]), free), [False, False])


def test_the_committed_teacher_labels_around_the_moves_decided_before():
    # with the teacher driving nobody deviates: the labels and the rollout are the
    # prioritized teacher's; with a learner, a relabelled robot's label never walks into
    # the cell a robot decided before it committed to, and some labels do change
    import torch

    from training.fleet_imitation import (
        collect,
        CommittedTeacher,
        load_dagger_config,
        make_model,
        PrioritizedTeacher,
    )

    runs = [collect(_six_robots(), t, None, 1.0, np.random.default_rng(1), seed=5)
            for t in (PrioritizedTeacher(), CommittedTeacher())]
    np.testing.assert_array_equal(runs[0]['labels'], runs[1]['labels'])
    assert runs[0]['lists'] == runs[1]['lists'] > 0

    torch.manual_seed(0)
    cfg, _ = load_dagger_config({ENV_NAME: {'fleets': [6], 'net_arch': [32, 32],
                                            'sequential': True}})
    model = make_model(cfg, 0, _vec())
    teacher = CommittedTeacher()
    e = _six_robots()
    seen = {'checked': 0, 'tick': -1}
    relabel = teacher.relabel

    def checked(twin, robots, chosen, decided, nxt):
        before = (teacher.fallbacks, teacher.held)
        out = relabel(twin, robots, chosen, decided, nxt)
        if teacher.held > before[1] and teacher.fallbacks == before[0]:
            assert teacher.planner.pending     # a held robot makes the planner replan
        if teacher.fallbacks == before[0]:
            # every deviation so far is planned around: no label of this wave moves into
            # a cell a robot decided before committed to, or swaps with one
            acts = chosen.copy()
            acts[robots] = out
            mine = e.next_cells(acts)
            taken = set(nxt[decided].tolist())
            for r in robots.tolist():
                if mine[r] == twin.pos[r]:
                    continue
                assert mine[r] not in taken, (r, mine[r], taken)
                assert not any(twin.pos[j] == mine[r] and nxt[j] == twin.pos[r]
                               for j in np.flatnonzero(decided)), r
            seen['checked'] += len(robots)
        return out
    teacher.relabel = checked
    run = collect(e, teacher, model.policy, 0.3, np.random.default_rng(1), seed=5)
    assert seen['checked'] > 0 and teacher.replanned > 0 and teacher.changed > 0
    assert run['changed_labels'] == teacher.changed and run['relabel_fallbacks'] > 0
    assert run['illegal_labels'] == 0 and run['collisions'] == 0
    with pytest.raises(ValueError, match='sequential'):
        collect(FleetParallelEnv(n_robots=2), CommittedTeacher(), None, 1.0,
                np.random.default_rng(0), seed=0)
    with pytest.raises(ValueError, match='needs sequential: true'):
        load_dagger_config({ENV_NAME: {'dagger': {'teacher': 'committed'}}})
