# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""DAgger from the exact router (training/imitation.py): expert, loss, run. No rclpy."""

from pathlib import Path

import numpy as np
import pytest

from darkstore_sim.routers import optimal_length
from darkstore_sim.store import MOVE_DIRECTIONS
from darkstore_sim.store_families import store_set
from training.imitation import (
    agreement,
    collect,
    expert_for,
    fit,
    imitate,
    imitation_loss,
    load_imitation_config,
    RouterExpert,
    start_episode,
)
from training.train import _vec_env, build_model, make_env

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'training' / 'configs' / 'dagger_picker.yaml'


def _small(**over):
    cfg, im = load_imitation_config(CONFIG)
    return load_imitation_config({**cfg, 'n_envs': 4, **over, 'imitation': im})


@pytest.mark.parametrize('mode', ['no_depot', 'return'])
def test_expert_labels_are_exactly_the_moves_that_start_an_optimal_route(mode):
    """Checked against optimal_length from the next cell (not the expert's own tables)."""
    rng = np.random.default_rng(3)
    stores = store_set('train')[:6]
    checked = 0
    for k in range(40):
        fs = stores[k % len(stores)]
        store = fs.store
        targets = [int(t) for t in rng.choice(sorted(fs.layout.assignment), 4, replace=False)]
        faces = [frozenset(store.slots[t].faces) for t in targets]
        home = store.depot if mode == 'return' else None
        expert = RouterExpert(store, targets, home)
        cells = store.walkable_cells
        cell = cells[int(rng.integers(len(cells)))]
        remaining = [bool(rng.random() < 0.7) and cell not in f for f in faces]
        if not any(remaining) and home is None:
            continue
        items = [sorted(f) for f, r in zip(faces, remaining) if r]
        now = optimal_length(store, items, cell, home)
        labels = expert.optimal_moves(cell, remaining)
        assert labels.any(), 'every state with something left to do has an optimal move'
        for a, d in enumerate(MOVE_DIRECTIONS):
            new, hit = store.step(cell, d)
            if hit:
                assert not labels[a], 'a move into a shelf is never optimal'
                continue
            left = [sorted(f) for f, r in zip(faces, remaining) if r and new not in f]
            after = optimal_length(store, left, new, home)
            assert labels[a] == (after == now - 1), (fs.name, cell, d, now, after)
        checked += 1
    assert checked >= 30


def test_the_expert_alone_walks_optimal_routes_on_training_episodes():
    cfg, _ = _small()
    env = make_env(cfg, cfg['items'])
    rng = np.random.default_rng(0)
    for episode in range(15):
        obs, info = env.reset(seed=episode)
        expert = expert_for(env)
        done = False
        while not done:
            left = [s not in set(info['picked']) for s in info['pick_list']]
            a = int(rng.choice(np.flatnonzero(expert.optimal_moves(info['cell'], left))))
            obs, _, term, trunc, info = env.step(a)
            done = term or trunc
        assert info['is_success'] and info['steps'] == info['optimal_length']


def test_masked_cross_entropy_prefers_mass_on_the_optimal_moves():
    import torch

    optimal = torch.tensor([[True, True, False, False]])
    on = torch.tensor([[5.0, 5.0, -5.0, -5.0]])
    off = torch.tensor([[-5.0, -5.0, 5.0, 5.0]])
    one_side = torch.tensor([[9.0, -5.0, -5.0, -5.0]])
    for target in ('set', 'uniform'):
        assert imitation_loss(on, optimal, target) < imitation_loss(off, optimal, target)
    # the set target is satisfied by either optimal move; the uniform one wants both
    assert imitation_loss(one_side, optimal, 'set') < 1e-3
    assert imitation_loss(one_side, optimal, 'uniform') > 1.0


def _model(cfg):
    venv = _vec_env(cfg, 1, cfg['items'], None)
    model = build_model(cfg, venv)
    venv.close()
    return model


def _rollout(cfg, policy, seed, steps, beta):
    envs = [make_env(cfg, cfg['items']) for _ in range(cfg['n_envs'])]
    state = [start_episode(env, seed + i) for i, env in enumerate(envs)]
    return collect(policy, envs, state, steps, beta, np.random.default_rng(seed))


def test_behaviour_cloning_loss_falls_and_the_actor_agrees_with_the_expert_on_held_states():
    import torch

    torch.manual_seed(0)
    cfg, im = _small()
    model = _model(cfg)
    policy = model.policy
    train = _rollout(cfg, policy, seed=0, steps=6000, beta=1.0)
    held = _rollout(cfg, policy, seed=500, steps=2000, beta=1.0)  # other lists and stores
    assert train['success_rate'] == 1.0 and train['steps_over_optimal_mean'] == 1.0
    assert train['optimal'].any(axis=1).all(), 'every recorded state has an optimal move'
    chance = float(held['optimal'].sum(1).mean()) / 4
    before = agreement(policy, held['obs'], held['optimal'])
    opt = torch.optim.Adam(policy.parameters(), lr=im['learning_rate'])
    losses = fit(policy, opt, train['obs'], train['optimal'], 6, 256,
                 np.random.default_rng(0))
    after = agreement(policy, held['obs'], held['optimal'])
    with pytest.raises(ValueError, match='no optimal move'):
        fit(policy, opt, train['obs'][:2], np.zeros((2, 4), dtype=bool), 1, 2,
            np.random.default_rng(0))
    assert losses[-1] < 0.7 * losses[0], losses
    assert after > chance + 0.5, (after, chance)
    assert after > before + 0.05, (before, after)
    assert after > 0.9, after


def test_config_refuses_unknown_and_bad_keys(tmp_path):
    cfg, im = load_imitation_config(CONFIG)
    with pytest.raises(ValueError, match='unknown imitation keys'):
        load_imitation_config({**cfg, 'imitation': {**im, 'betta': 0.5}})
    with pytest.raises(ValueError, match='unknown config keys'):
        load_imitation_config({**cfg, 'dagger_iterations': 3, 'imitation': im})
    with pytest.raises(ValueError, match='needs an `imitation` mapping'):
        load_imitation_config(cfg)
    with pytest.raises(ValueError, match='target'):
        load_imitation_config({**cfg, 'imitation': {**im, 'target': 'hard'}})
    with pytest.raises(ValueError, match='beta_decay'):
        load_imitation_config({**cfg, 'imitation': {**im, 'beta_decay': 1.5}})
    bad = tmp_path / 'bad.yaml'
    bad.write_text(CONFIG.read_text().replace('  imitation:\n', '  imitation:\n    epocs: 3\n'))
    with pytest.raises(ValueError, match="unknown imitation keys \\['epocs'\\]"):
        load_imitation_config(bad)


def test_a_tiny_run_writes_a_card_the_picker_loads_and_exports_to_onnx(tmp_path):
    import json

    from darkstore_picker.policy import LearnedPolicy
    from training.export import ship

    cfg, im = _small(n_timesteps=1200, name='dagger_tiny')
    zip_path = imitate({**cfg, 'imitation': {**im, 'iterations': 2}}, tmp_path / 'run')
    card = json.loads(zip_path.with_suffix('.json').read_text())
    assert card['timesteps'] == 1200 and card['trainer'] == 'dagger_from_exact_router'
    log = json.loads((tmp_path / 'run' / 'dagger_log.json').read_text())
    assert [e['beta'] for e in log] == [1.0, 0.5]
    onnx_path = ship(zip_path, 'dagger_tiny', models=tmp_path / 'out', copy_zip=False)
    from darkstore_sim.observation import observation_size

    size = observation_size('ranked_prev', 10)
    obs = np.random.default_rng(1).uniform(-1, 1, (300, size)).astype(np.float32)
    a = LearnedPolicy(onnx_path).logits(obs).argmax(1)
    b = LearnedPolicy(zip_path).logits(obs).argmax(1)
    assert (a == b).all()
