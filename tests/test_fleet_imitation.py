# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""DAgger from a fleet teacher: labels, BC loss, config, initial weights, checkpoints.

The teachers: prioritized, pibt, committed and the look-ahead layer over a network.
"""

import copy
import json

import numpy as np
import pytest

from darkstore_sim.fleet import WAIT
from darkstore_sim.fleet_env import FleetParallelEnv
from darkstore_sim.fleet_planners import PIBTPlanner, PrioritizedOrders, PrioritizedPlanner
from darkstore_sim.store import Store
from training import ROOT
from training.fleet_imitation import (
    agreement,
    beta_schedule,
    collect,
    finetune,
    linear_decay,
    load_dagger_config,
    load_init,
    LookaheadTeacher,
    make_model,
    make_teacher,
    masked_cross_entropy,
    PIBTTeacher,
    PrioritizedOrdersTeacher,
    PrioritizedTeacher,
    sample_masked,
    train,
    train_bc,
)
from training.fleet_rl import FleetVecEnv
from training.fleet_train import ENV_NAME, training_lists

STORE = Store.standard()


def _env(n, ticks, seed=0, lists=60):
    rng = np.random.default_rng(seed)
    return FleetParallelEnv(store=STORE, n_robots=n, max_ticks=ticks,
                            pick_lists=training_lists(STORE, lists, 10, rng))


def test_labels_on_the_teachers_own_trajectory_are_the_planners_actions():
    # beta = 1: the teacher drives; an independent PrioritizedPlanner on an identical env,
    # stepped with its own actions, must choose exactly the labels, tick by tick.
    env, ref = _env(6, 120), _env(6, 120)
    data = collect(env, PrioritizedTeacher(), None, 1.0, np.random.default_rng(0), seed=5)
    obs_d, infos = ref.reset(seed=5)
    planner = PrioritizedPlanner()
    planner.reset(ref.twin)
    want = []
    while ref.agents:
        act = planner.plan(ref.twin)
        free = ~ref.twin.frozen()
        want.append(act[free])
        obs_d, _, _, _, infos = ref.step(dict(zip(ref.possible_agents, act.tolist())))
    want = np.concatenate(want)
    assert len(want) == len(data['labels']) > 300
    np.testing.assert_array_equal(data['labels'], want)
    assert data['teacher_share'] == 1.0 and data['illegal_labels'] == 0
    assert (data['labels'] != WAIT).mean() > 0.5       # it labels moves, not just waits
    assert data['lists'] == len(ref.twin.completed) > 0


def test_after_a_deviation_the_label_is_a_replan_from_the_current_state():
    # The robots follow the teacher, then some take other legal moves. The label of the
    # next tick must be what a fresh prioritized planner plans from that very state, not
    # the next step of the old reservations (which the robots no longer match).
    env = _env(6, 10**6, seed=3)
    env.reset(seed=1)
    teacher = PrioritizedTeacher()
    teacher.reset(env.twin)
    rng = np.random.default_rng(4)
    checked = stale_differs = 0
    for t in range(160):
        label = teacher.label(env.twin)
        act = label.copy()
        if t % 8 == 7:      # deviate: robots with a move take another legal action
            masks = env.action_masks().astype(bool)
            for i in rng.choice(env.n, size=3, replace=False):
                other = [a for a in np.flatnonzero(masks[i]) if a != label[i]]
                if other and not env.twin.frozen()[i]:
                    act[i] = rng.choice(other)
        env.step(dict(zip(env.possible_agents, act.tolist())))
        if t % 8 == 7:
            twin = env.twin
            old = teacher.planner
            stale = np.full(twin.n, WAIT)
            off = False
            for i in range(twin.n):
                p, k = old.plans[i], twin.tick_count - old.start[i]
                off |= bool(p) and p[min(k, len(p) - 1)] != twin.pos[i]
                if p and k + 1 < len(p):
                    stale[i] = old.graph._dir(p[k], p[k + 1])
            fresh = PrioritizedPlanner()
            twin_copy = copy.deepcopy(twin)
            fresh.reset(twin_copy)
            want = fresh.plan(twin_copy)
            failures0 = old.failures
            got = teacher.label(twin)
            teacher_failed = old.failures > failures0 or fresh.failures
            if off and old.wait_until <= twin.tick_count and not teacher_failed:
                np.testing.assert_array_equal(got, want)
                checked += 1
                stale_differs += int((stale != got).any())
            env.step(dict(zip(env.possible_agents, got.tolist())))
    assert checked >= 10
    assert stale_differs >= 1       # the check can tell a stale plan from a replan


def test_pibt_teacher_labels_are_pibts_own_decisions_not_prioritized():
    # beta = 1: the PIBT teacher drives; an independent PIBTPlanner with the episode's seed
    # on an identical env, stepped with its own actions, must choose exactly the labels.
    env, ref = _env(6, 120), _env(6, 120)
    data = collect(env, PIBTTeacher(), None, 1.0, np.random.default_rng(0), seed=5)
    ref.reset(seed=5)
    planner = PIBTPlanner(seed=5)
    planner.reset(ref.twin)
    want = []
    while ref.agents:
        act = planner.plan(ref.twin)
        want.append(act[~ref.twin.frozen()])
        ref.step(dict(zip(ref.possible_agents, act.tolist())))
    want = np.concatenate(want)
    assert len(want) == len(data['labels']) > 300
    np.testing.assert_array_equal(data['labels'], want)
    assert data['teacher_share'] == 1.0 and data['illegal_labels'] == 0
    assert data['unplanned'] == 0 and data['lists'] > 0
    # the prioritized teacher on the same episode labels differently: the check can fail
    prio = collect(_env(6, 120), PrioritizedTeacher(), None, 1.0, np.random.default_rng(0), seed=5)
    assert len(prio['labels']) != len(want) or (prio['labels'] != want).any()


def test_pibt_teacher_labels_the_current_state_after_deviations_and_resets():
    # Robots deviate from the labels; the teacher is asked twice in some ticks. Its labels
    # and goal ages must be those of a PIBTPlanner that sees each tick once; after a reset
    # on a new twin, those of a fresh planner (no ages carried over from the last twin).
    teacher = PIBTTeacher()
    rng = np.random.default_rng(4)
    for episode, seed in enumerate((1, 2)):
        env = _env(6, 10**6, seed=3 + episode)
        env.reset(seed=seed)
        teacher.reset(env.twin, seed=11)
        ref = PIBTPlanner(seed=11)
        ref.reset(env.twin)
        differ = 0
        for t in range(150):
            want = ref.plan(env.twin)
            got = teacher.label(env.twin)
            if t % 3 == 0:
                np.testing.assert_array_equal(teacher.label(env.twin), got)
            np.testing.assert_array_equal(got, want)
            np.testing.assert_array_equal(teacher.planner.prio, ref.prio)
            act = got.copy()
            if t % 5 == 4:      # deviate: three robots take another legal action
                masks = env.action_masks().astype(bool)
                for i in rng.choice(env.n, size=3, replace=False):
                    other = [a for a in np.flatnonzero(masks[i]) if a != got[i]]
                    if other:
                        act[i] = rng.choice(other)
                        differ += 1
            env.step(dict(zip(env.possible_agents, act.tolist())))
        assert differ > 20
    assert teacher.planner.prio.max() > 5       # goal ages did grow: the check has teeth


def test_bc_loss_drops_and_the_actor_agrees_with_the_teacher_on_held_out_states():
    import torch

    torch.manual_seed(0)
    cfg, _ = load_dagger_config({ENV_NAME: {'fleets': [4], 'net_arch': [64, 64]}})
    train_data = collect(_env(4, 400, seed=1), PrioritizedTeacher(), None, 1.0,
                         np.random.default_rng(0), seed=11)
    held = collect(_env(4, 200, seed=2), PrioritizedTeacher(), None, 1.0,
                   np.random.default_rng(1), seed=12)
    venv = FleetVecEnv([_env(4, 50)])
    model = make_model(cfg, 0, venv)
    before = agreement(model.policy, held['obs'], held['masks'], held['labels'])
    opt = torch.optim.Adam(list(model.policy.mlp_extractor.policy_net.parameters())
                           + list(model.policy.action_net.parameters()), lr=3e-3)
    losses = train_bc(model.policy, opt, train_data['obs'], train_data['masks'],
                      train_data['labels'], 12, 256, np.random.default_rng(0))
    after = agreement(model.policy, held['obs'], held['masks'], held['labels'])
    assert losses[-1] < 0.75 * losses[0]
    # chance: a uniform draw over the legal actions
    chance = float(np.mean(1.0 / held['masks'].sum(1)))
    assert after > max(chance + 0.3, before + 0.2), (before, after, chance)


def test_masked_cross_entropy_ignores_illegal_actions():
    import torch

    logits = torch.tensor([[5.0, 0.0, 0.0, 0.0, 0.0]])
    mask = torch.tensor([[False, True, True, True, True]])
    label = torch.tensor([1])
    masked = float(masked_cross_entropy(logits, mask, label))
    assert masked == pytest.approx(np.log(4), rel=1e-5)      # the illegal 5.0 is gone
    plain = float(torch.nn.functional.cross_entropy(logits, label))
    assert plain > masked + 3


def test_the_mixture_draws_only_legal_learner_actions():
    rng = np.random.default_rng(0)
    logits = rng.normal(size=(2000, 5))
    masks = rng.random((2000, 5)) < 0.5
    masks[:, 4] = True
    act = sample_masked(logits, masks, rng)
    assert masks[np.arange(2000), act].all()


def test_the_config_refuses_unknown_and_bad_keys():
    cfg, dcfg = load_dagger_config({ENV_NAME: {'dagger': {'iterations': 3}}})
    assert dcfg['iterations'] == 3 and cfg['window'] == 2
    assert beta_schedule({'iterations': 3, 'beta0': 1.0, 'beta_decay': 0.5}) == [1.0, 0.5, 0.25]
    with pytest.raises(ValueError, match='unknown dagger keys'):
        load_dagger_config({ENV_NAME: {'dagger': {'iteratons': 3}}})
    with pytest.raises(ValueError, match='unknown config keys'):
        load_dagger_config({ENV_NAME: {'n_timestep': 3}})
    assert load_dagger_config({ENV_NAME: {'dagger': {'teacher': 'pibt'}}})[1]['teacher'] == 'pibt'
    with pytest.raises(ValueError, match='teacher must be one of prioritized, pibt'):
        load_dagger_config({ENV_NAME: {'dagger': {'teacher': 'astar'}}})
    with pytest.raises(ValueError, match='prioritized, pibt'):
        make_teacher('independent')
    assert isinstance(make_teacher('pibt'), PIBTTeacher)
    with pytest.raises(ValueError, match='beta'):
        load_dagger_config({ENV_NAME: {'dagger': {'beta0': 1.5}}})
    with pytest.raises(ValueError, match='nothing to train'):
        load_dagger_config({ENV_NAME: {'n_timesteps': 0, 'dagger': {'iterations': 0}}})
    assert load_dagger_config({ENV_NAME: {'n_timesteps': 10,
                                          'dagger': {'iterations': 0}}})[1]['iterations'] == 0
    with pytest.raises(ValueError, match='local'):
        load_dagger_config({ENV_NAME: {'critic': 'central'}})
    with pytest.raises(ValueError):
        load_dagger_config({'other': {}})
    from training import ROOT

    shipped_cfg, shipped_d = load_dagger_config(ROOT / 'training/configs/mappo_fleet_dagger.yaml')
    assert shipped_d['teacher'] == 'prioritized_orders' and shipped_d['teacher_orders'] == 16


def test_linear_decay_runs_the_ppo_step_size_down_to_zero_after_the_warm_up():
    f = linear_decay(3e-4, 1000, 9000)            # SB3's horizon: 10,000 steps
    assert f(1.0 - 1000 / 10000) == pytest.approx(3e-4)
    assert f(1.0 - 5500 / 10000) == pytest.approx(1.5e-4)
    assert f(0.0) == 0.0 and f(1.0) == pytest.approx(3e-4)   # never above the config's
    with pytest.raises(ValueError, match='lr_decay must be one of constant, linear'):
        load_dagger_config({ENV_NAME: {'dagger': {'lr_decay': 'cosine'}}})
    # through finetune: the optimizer's last step size is near 0, and constant stays put
    cfg, _ = load_dagger_config({ENV_NAME: {'fleets': [3], 'max_ticks': 60, 'n_steps': 32,
                                            'batch_size': 32, 'n_epochs': 1,
                                            'net_arch': [16, 16]}})
    last = {}
    for decay in ('linear', 'constant'):
        model = make_model(cfg, 0, FleetVecEnv([_env(3, 60)]))
        finetune(model, 960, {'value_warmup': 96, 'lr_decay': decay})
        last[decay] = model.policy.optimizer.param_groups[0]['lr']
    lr = float(model.learning_rate)
    assert last['constant'] == pytest.approx(lr)
    assert 0 <= last['linear'] < 0.15 * lr


def test_a_run_folder_serves_the_fleet_planner_and_the_export(tmp_path):
    # a tiny DAgger run, then one PPO update after a value warm-up: the run folder must
    # load as the planner mappo (torch) and export to ONNX with the same actions
    from darkstore_picker.fleet_policy import FleetPolicyPlanner
    from darkstore_sim.fleet import FleetTwin
    from training.export import ship_fleet

    cfg, dcfg = load_dagger_config({ENV_NAME: {
        'fleets': [3], 'max_ticks': 60, 'lists_per_env': 30, 'net_arch': [32, 32],
        'n_steps': 32, 'batch_size': 32, 'n_epochs': 1, 'n_timesteps': 96, 'name': 'tiny',
        'dagger': {'iterations': 2, 'epochs': 1, 'value_warmup': 96}}})
    run = train(cfg, dcfg, 0, tmp_path)
    card = json.loads((run / 'model.json').read_text())
    assert card['method'] == 'DAgger from prioritized, then PPO'
    assert card['finetune']['value_warmup'] >= 96 and card['finetune']['ppo_timesteps'] >= 96
    assert [r['iteration'] for r in card['dagger_iterations']] == [0, 1]
    pol = FleetPolicyPlanner(run / 'model.zip', seed=0)
    twin = FleetTwin(STORE, 3)
    pol.reset(twin)
    assert pol.plan(twin).shape == (3,)
    onnx = ship_fleet(run, 'tiny_fleet', models=tmp_path / 'models')
    assert onnx.is_file()
    # the PIBT teacher, with the intent channel: the card carries intent, so the served
    # planner and the export build the same 168 + 25 numbers
    from darkstore_sim.fleet_env import fleet_observation_size

    cfg, dcfg = load_dagger_config({ENV_NAME: {**cfg, 'name': 'tiny_pibt', 'n_timesteps': 0,
                                               'intent': 3,
                                               'dagger': {**dcfg, 'teacher': 'pibt'}}})
    run = train(cfg, dcfg, 0, tmp_path)
    card = json.loads((run / 'model.json').read_text())
    assert card['method'] == 'DAgger from pibt' and card['teacher'] == 'pibt (training only)'
    assert card['obs_size'] == fleet_observation_size(2, 0, 3) == 168 + 25
    assert card['config'][ENV_NAME]['intent'] == 3
    pol = FleetPolicyPlanner(run / 'model.zip', seed=0)
    pol.reset(twin)
    assert pol.intent == 3 and pol.env.observation_space('robot_0').shape == (193,)
    assert pol.plan(twin).shape == (3,)
    onnx = ship_fleet(run, 'tiny_pibt_fleet', models=tmp_path / 'models')
    assert FleetPolicyPlanner(onnx, seed=0).obs_size == 193


def test_prioritized_orders_teacher_labels_are_the_planners_and_its_key_is_its_own():
    # beta = 1: the teacher drives; PrioritizedOrders(orders=4) on an identical env, stepped
    # with its own actions, chooses exactly the labels; its plans are the ones it kept
    env, ref = _env(6, 80), _env(6, 80)
    teacher = make_teacher('prioritized_orders', {'teacher_orders': 4})
    assert isinstance(teacher, PrioritizedOrdersTeacher) and teacher.planner.orders == 4
    data = collect(env, teacher, None, 1.0, np.random.default_rng(0), seed=5,
                   drop_unplanned=True)
    ref.reset(seed=5)
    planner = PrioritizedOrders(orders=4)
    planner.reset(ref.twin)
    want = []
    while ref.agents:
        act = planner.plan(ref.twin)
        want.append(act[~ref.twin.frozen()])
        ref.step(dict(zip(ref.possible_agents, act.tolist())))
    np.testing.assert_array_equal(data['labels'], np.concatenate(want))
    assert planner.order_changes > 0                  # not prioritized's labels in disguise
    assert teacher.planner.plans is teacher.planner.base.plans
    _, dcfg = load_dagger_config({ENV_NAME: {'dagger': {'teacher': 'prioritized_orders',
                                                         'teacher_orders': 16}}})
    assert make_teacher(dcfg['teacher'], dcfg).planner.orders == 16
    with pytest.raises(ValueError, match='teacher_orders: only the prioritized_orders teacher'):
        load_dagger_config({ENV_NAME: {'dagger': {'teacher': 'pibt', 'teacher_orders': 4}}})
    with pytest.raises(ValueError, match='teacher_orders must be a whole number, got 4.5'):
        load_dagger_config({ENV_NAME: {'dagger': {'teacher': 'prioritized_orders',
                                                   'teacher_orders': 4.5}}})
    with pytest.raises(ValueError, match='orders must be in 1..1024'):
        load_dagger_config({ENV_NAME: {'dagger': {'teacher': 'prioritized_orders',
                                                   'teacher_orders': 0}}})


def test_dropping_unplanned_robots_removes_exactly_the_teachers_give_ups():
    # an untrained learner drives 8 robots (beta = 0): the teacher's searches fail at
    # times; with drop_unplanned exactly those robot-ticks leave the data, all WAITs
    import torch

    torch.manual_seed(0)
    cfg, _ = load_dagger_config({ENV_NAME: {'fleets': [8], 'net_arch': [32, 32]}})
    model = make_model(cfg, 0, FleetVecEnv([_env(8, 50)]))
    runs = [collect(_env(8, 150, seed=4), PrioritizedTeacher(), model.policy, 0.0,
                    np.random.default_rng(9), seed=2, drop_unplanned=drop)
            for drop in (False, True)]
    full, kept = runs
    assert full['unplanned'] == 0 and kept['unplanned'] > 0
    assert len(full['labels']) - len(kept['labels']) == kept['unplanned']
    assert kept['lists'] == full['lists'] and kept['teacher_share'] == full['teacher_share']
    # the dropped samples are WAIT labels: the WAIT share falls by exactly them
    assert (full['labels'] == WAIT).sum() - (kept['labels'] == WAIT).sum() == kept['unplanned']


def test_the_shipped_configuration_file_is_the_shipped_networks_configuration():
    """``mappo_fleet_dagger.yaml`` trains what ``mappo_fleet.onnx`` was trained with."""
    from training import ROOT

    card = json.loads((ROOT / 'ros2_ws/src/darkstore_picker/models/mappo_fleet.json')
                      .read_text())
    shipped_cfg, shipped_d = load_dagger_config(card['config'])   # the card's defaults filled
    cfg, dcfg = load_dagger_config(ROOT / 'training/configs/mappo_fleet_dagger.yaml')
    differ = {k for k in cfg if cfg[k] != shipped_cfg[k]}
    assert differ <= {'name', 'seed'}, differ
    assert dcfg == shipped_d


def test_checkpoints_are_complete_run_folders_and_the_last_one_is_the_run(tmp_path):
    # checkpoint_every: a run folder at the first rollout past every K PPO steps and at the
    # end; each serves as the planner mappo, and the last acts as the run's own model.zip
    from darkstore_picker.fleet_policy import FleetPolicyPlanner
    from darkstore_sim.fleet import FleetTwin

    with pytest.raises(ValueError, match='checkpoint_every must be >= 0'):
        load_dagger_config({ENV_NAME: {'dagger': {'checkpoint_every': -1}}})
    cfg, dcfg = load_dagger_config({ENV_NAME: {
        'fleets': [3], 'max_ticks': 60, 'lists_per_env': 30, 'net_arch': [16, 16],
        'n_steps': 32, 'batch_size': 32, 'n_epochs': 1, 'n_timesteps': 300, 'name': 'ck',
        'dagger': {'iterations': 1, 'epochs': 1, 'value_warmup': 96, 'checkpoint_every': 100}}})
    run = train(cfg, dcfg, 0, tmp_path)
    folders = sorted((run / 'checkpoints').iterdir(), key=lambda p: int(p.name.split('_p')[-1]))
    # 96 agent-steps per rollout: PPO steps 96 (< 100), 192, 288, 384 (the end)
    assert [f.name for f in folders] == ['ck_0_p192', 'ck_0_p288', 'ck_0_p384']
    cards = [json.loads((f / 'model.json').read_text()) for f in folders]
    assert all(c['checkpoint_of'] == 'runs/ck_0' for c in cards)
    assert [c['finetune']['ppo_timesteps'] for c in cards] == [192, 288, 384]
    walls = [c['finetune']['ppo_wall_s'] for c in cards]     # PPO's own time, rising
    assert 0 < walls[0] <= walls[1] <= walls[2] <= cards[-1]['train_wall_s']
    assert [c['timesteps'] - c['finetune']['value_warmup'] for c in cards] == [192, 288, 384]
    final = json.loads((run / 'model.json').read_text())
    assert 'checkpoint_of' not in final and final['finetune']['ppo_timesteps'] == 384
    obs = np.random.default_rng(0).random((20, final['obs_size'])).astype(np.float32)
    logits = []
    for path in (folders[-1] / 'model.zip', run / 'model.zip', folders[0] / 'model.zip'):
        pol = FleetPolicyPlanner(path, seed=0)
        pol.reset(FleetTwin(STORE, 3))
        logits.append(pol.logits(obs))
    np.testing.assert_allclose(logits[0], logits[1], rtol=1e-6)
    assert not np.allclose(logits[0], logits[2])      # PPO moved the weights in between
    # without checkpoint_every there is no checkpoints folder
    cfg2, dcfg2 = load_dagger_config({ENV_NAME: {**cfg, 'name': 'nock', 'n_timesteps': 96,
                                                 'dagger': {**dcfg, 'checkpoint_every': 0}}})
    assert not (train(cfg2, dcfg2, 0, tmp_path) / 'checkpoints').exists()


Q_STAR = ROOT / 'runs/s12_seq_0/checkpoints/s12_seq_0_p3000320'
"""A shipped fleet network (sequential, window 2): a base for the lookahead teacher."""


def test_lookahead_teacher_labels_are_the_served_look_ahead_layers_moves():
    # beta = 1: the teacher drives; an independent FleetPolicyPlanner with the same network,
    # look-ahead and seed on an identical env, stepped with its own moves, must play exactly
    # the labels tick by tick, and the log counts the layer's changes as the planner does
    from darkstore_picker.fleet_policy import FleetPolicyPlanner

    def env():
        rng = np.random.default_rng(3)
        return FleetParallelEnv(store=STORE, n_robots=8, max_ticks=60, window=2,
                                sequential=True,
                                pick_lists=training_lists(STORE, 40, 10, rng))

    teacher = LookaheadTeacher(Q_STAR, lookahead=4, rollouts=4)
    # with a pibt shield config too: the teacher's moves passed its own shield already and
    # are played as labelled
    data = collect(env(), teacher, None, 1.0, np.random.default_rng(0), seed=5, shield='pibt')
    ref = env()
    ref.reset(seed=5)
    planner = FleetPolicyPlanner(Q_STAR / 'model.zip', lookahead=4, rollouts=4, seed=5)
    planner.reset(ref.twin)
    want, rows = [], []
    while ref.agents:
        act = planner.plan(ref.twin)
        want.append(act[~ref.twin.frozen()])
        rows.append(planner.rows[~ref.twin.frozen()])
        ref.step(dict(zip(ref.possible_agents, act.tolist())))
    want = np.concatenate(want)
    assert len(want) == len(data['labels']) > 100
    np.testing.assert_array_equal(data['labels'], want)
    # the rows are the ones the layer's network decided from (its own draws in the
    # commitment channel), as a served network sees them
    np.testing.assert_array_equal(data['obs'], np.concatenate(rows))
    assert data['lookahead_overrides'] == planner.lookahead_overrides > 0
    assert data['shield_overrides'] == planner.shield_overrides
    assert data['illegal_labels'] == 0 and data['collisions'] == 0
    # a second label in the same tick is the first answer (the layer is not asked twice)
    twin = ref.twin
    teacher.reset(twin, seed=1)
    first = teacher.label(twin)
    np.testing.assert_array_equal(teacher.label(twin), first)
    assert np.all(teacher.planned(twin))


def test_the_lookahead_teacher_and_init_refuse_what_they_cannot_use(tmp_path):
    seq = json.loads((Q_STAR / 'model.json').read_text())['config'][ENV_NAME]
    with pytest.raises(ValueError, match='needs beta0 and beta_decay 1'):
        load_dagger_config({ENV_NAME: {**seq, 'dagger': {
            'teacher': 'lookahead', 'init': str(Q_STAR), 'beta_decay': 0.5}}})
    with pytest.raises(ValueError, match='teacher_lookahead: only the lookahead teacher'):
        load_dagger_config({ENV_NAME: {'dagger': {'teacher': 'pibt', 'teacher_lookahead': 4}}})
    with pytest.raises(ValueError, match='no checkpoint would be written'):
        load_dagger_config({ENV_NAME: {'dagger': {'iterations': 2, 'checkpoint_iterations': 3}}})
    with pytest.raises(ValueError, match='needs a base network'):
        load_dagger_config({ENV_NAME: {'dagger': {'teacher': 'lookahead'}}})
    with pytest.raises(ValueError, match='checkpoint not found'):
        load_dagger_config({ENV_NAME: {'dagger': {'teacher': 'lookahead',
                                                  'teacher_model': str(tmp_path)}}})
    with pytest.raises(ValueError, match='rollouts >= 2'):
        LookaheadTeacher(Q_STAR, lookahead=4, rollouts=1)
    with pytest.raises(ValueError, match='no checkpoint at'):
        load_dagger_config({ENV_NAME: {'dagger': {'init': str(tmp_path / 'none')}}})
    with pytest.raises(ValueError, match='checkpoint_iterations must be >= 0'):
        load_dagger_config({ENV_NAME: {'dagger': {'checkpoint_iterations': -1}}})


def test_init_starts_the_learner_from_the_runs_weights_and_refuses_a_misfit():
    # the learner built from the run's own config starts with exactly its actor; another
    # net_arch is refused with the reason
    import torch

    from darkstore_picker.fleet_policy import FleetPolicyPlanner
    from darkstore_sim.fleet import FleetTwin
    from training.fleet_rl import actor_logits

    raw = json.loads((Q_STAR / 'model.json').read_text())['config']   # the run's own config
    raw[ENV_NAME]['dagger'] = {**raw[ENV_NAME]['dagger'], 'init': str(Q_STAR)}
    cfg, dcfg = load_dagger_config(raw)
    env = FleetParallelEnv(store=STORE, n_robots=3, max_ticks=20, window=2, sequential=True,
                           pick_lists=training_lists(STORE, 20, 10, np.random.default_rng(0)))
    fresh = make_model(cfg, 0, FleetVecEnv([env]))
    obs = np.random.default_rng(0).random((16, 193)).astype(np.float32)
    served = FleetPolicyPlanner(Q_STAR / 'model.zip', seed=0)
    served.reset(FleetTwin(STORE, 3))
    with torch.no_grad():
        before = actor_logits(fresh.policy, torch.as_tensor(obs)).numpy()
    assert not np.allclose(before, served.logits(obs), atol=1e-3)
    load_init(fresh, dcfg['init'])
    with torch.no_grad():
        after = actor_logits(fresh.policy, torch.as_tensor(obs)).numpy()
    np.testing.assert_allclose(after, served.logits(obs), rtol=1e-5, atol=1e-5)
    small, _ = load_dagger_config({ENV_NAME: {**cfg, 'net_arch': [32, 32]}})
    with pytest.raises(ValueError, match='do not fit'):
        load_init(make_model(small, 0, FleetVecEnv([env])), Q_STAR)
    # the config refuses an init or a teacher whose network differs from the config's
    for change, what in (({'net_arch': [32, 32]}, 'init'), ({'activation_fn': 'tanh'}, 'init'),
                         ({'sequential': False}, 'init')):
        with pytest.raises(ValueError, match=f'{what} s12_seq_0_p3000320: its network differs'):
            load_dagger_config({ENV_NAME: {**raw[ENV_NAME], **change}})
    with pytest.raises(ValueError, match='teacher s12_seq_0_p3000320: its network differs'):
        load_dagger_config({ENV_NAME: {'window': 3, 'dagger': {
            'teacher': 'lookahead', 'teacher_model': str(Q_STAR)}}})


def test_iteration_checkpoints_and_a_lookahead_run_from_an_init(tmp_path):
    # checkpoint_iterations 2 of 3 DAgger iterations: one folder, after iteration 2, that serves
    # as the planner; then a run distils the look-ahead over that tiny run, starting from it
    from darkstore_picker.fleet_policy import FleetPolicyPlanner
    from darkstore_sim.fleet import FleetTwin

    base = {'fleets': [3], 'max_ticks': 40, 'lists_per_env': 30, 'net_arch': [16, 16],
            'n_timesteps': 0, 'name': 'it'}
    cfg, dcfg = load_dagger_config({ENV_NAME: {**base, 'dagger': {
        'teacher': 'pibt', 'iterations': 3, 'epochs': 1, 'checkpoint_iterations': 2}}})
    run = train(cfg, dcfg, 0, tmp_path)
    assert [f.name for f in (run / 'checkpoints').iterdir()] == ['it_0_d2']
    ck = json.loads((run / 'checkpoints/it_0_d2/model.json').read_text())
    assert ck['checkpoint_of'] == 'runs/it_0' and ck['dagger_iteration'] == 2
    assert [r['iteration'] for r in ck['dagger_iterations']] == [0, 1]
    assert json.loads((run / 'model.json').read_text())['dagger_iteration'] == 3
    pol = FleetPolicyPlanner(run / 'checkpoints/it_0_d2/model.zip', seed=0)
    pol.reset(FleetTwin(STORE, 3))
    obs = np.random.default_rng(1).random((8, pol.obs_size)).astype(np.float32)
    assert not np.allclose(pol.logits(obs), FleetPolicyPlanner(run / 'model.zip').logits(obs))
    cfg2, dcfg2 = load_dagger_config({ENV_NAME: {**base, 'name': 'la', 'dagger': {
        'teacher': 'lookahead', 'teacher_lookahead': 2, 'teacher_rollouts': 2,
        'init': str(run), 'iterations': 1, 'epochs': 1}}})
    run2 = train(cfg2, dcfg2, 0, tmp_path)
    card = json.loads((run2 / 'model.json').read_text())
    assert card['method'] == 'DAgger from lookahead 2x2 over it_0, starting from it_0'
    assert card['init'] == str(run) and card['dagger_iterations'][0]['illegal_labels'] == 0
    assert 'lookahead_overrides' in card['dagger_iterations'][0]
