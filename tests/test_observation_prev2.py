# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The ``ranked_prev2`` observation (the last two moves) and the gated actor on it.

The new mode must be ``ranked_prev`` plus a one-hot of the move before the previous one,
built the same by the env and by the picker's policy (by the mode name on the model card);
the older modes must not change; the gated actor on it weighs both past moves and exports
to ONNX that agrees with torch. No rclpy.
"""

import json
from pathlib import Path

from gymnasium.utils.env_checker import check_env
import numpy as np
import pytest
import torch

from darkstore_picker.checkpoint import build_pointer_actor, CheckpointError, load_actor
from darkstore_picker.policy import LearnedPolicy
from darkstore_sim.env import DarkStoreEnv
from darkstore_sim.observation import (
    build_observation,
    observation_moves,
    observation_size,
    OBSERVATIONS,
)
from darkstore_sim.store import Direction, Store
from darkstore_sim.store_families import store_set
from training.evaluate import pick_lists
from training.imitation import imitate, load_imitation_config
from training.train import load_config, read_config

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'training' / 'configs' / 'experiments' / 'dagger_prev2_gated.yaml'
SIZE2 = observation_size('ranked_prev2', 10)
SLOTS = [3, 40, 70]


def test_ranked_prev2_is_ranked_prev_plus_a_one_hot_move_before():
    store = Store.standard()
    args = (store, store.depot, SLOTS, [False] * 3, 10)
    prev = build_observation('ranked_prev', *args, last_move=Direction.RIGHT)
    two = build_observation('ranked_prev2', *args, last_move=Direction.RIGHT,
                            move_before=Direction.DOWN)
    assert len(two) == SIZE2 == observation_size('ranked_prev', 10) + 4
    assert np.array_equal(two[:-4], prev) and two[-4:].tolist() == [0, 0, 1, 0]
    assert two[-8:-4].tolist() == [0, 1, 0, 0]
    first = build_observation('ranked_prev2', *args)
    assert not first[-8:].any()
    one = build_observation('ranked_prev2', *args, last_move=Direction.UP)
    assert one[-8:].tolist() == [1, 0, 0, 0, 0, 0, 0, 0]
    with pytest.raises(ValueError, match='move_before'):
        build_observation('ranked_prev2', *args, last_move=Direction.UP,
                          move_before=Direction.WAIT)
    with pytest.raises(ValueError, match='needs last_move'):
        build_observation('ranked_prev2', *args, move_before=Direction.UP)


def test_the_older_modes_ignore_the_move_before_and_keep_their_sizes():
    store = Store.standard()
    args = (store, store.depot, SLOTS, [False] * 3, 10)
    assert {m: observation_moves(m) for m in OBSERVATIONS} == {
        'paper': 0, 'distance': 0, 'ranked': 0, 'ranked_prev': 1, 'ranked_prev2': 2}
    sizes = {'paper': 32, 'distance': 135, 'ranked': 125, 'ranked_prev': 129}
    for mode, size in sizes.items():
        plain = build_observation(mode, *args, last_move=Direction.LEFT)
        more = build_observation(mode, *args, last_move=Direction.LEFT,
                                 move_before=Direction.UP)
        assert len(plain) == observation_size(mode, 10) == size
        assert np.array_equal(plain, more)


def test_the_env_shows_the_last_two_moves_and_forgets_them_on_reset():
    env = DarkStoreEnv(observation='ranked_prev2', n_items=3)
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (SIZE2,) and not obs[-8:].any()
    obs, *_ = env.step(int(Direction.RIGHT))
    assert obs[-8:].tolist() == [0, 1, 0, 0, 0, 0, 0, 0]
    obs, *_ = env.step(int(Direction.UP))  # a collision still is the move commanded
    assert obs[-8:].tolist() == [1, 0, 0, 0, 0, 1, 0, 0]
    obs, *_ = env.step(int(Direction.LEFT))
    assert obs[-8:].tolist() == [0, 0, 0, 1, 1, 0, 0, 0]
    obs, _ = env.reset()
    assert not obs[-8:].any()
    old = DarkStoreEnv(observation='ranked_prev', n_items=3)
    o, _ = old.reset(seed=0)
    o, *_ = old.step(int(Direction.RIGHT))
    o, *_ = old.step(int(Direction.UP))
    assert o.shape == (129,) and o[-4:].tolist() == [1, 0, 0, 0]


def _recorded(n_lists: int = 6, items: int = 6) -> np.ndarray:
    """``ranked_prev2`` observations along the distance rule's walks on a validation store."""
    fs = store_set('validation')[3]
    out = []
    for pick in pick_lists(fs.layout, items, n_lists, seed=7, split='validation'):
        slots = [fs.layout.sku_slot[s] for s in pick]
        cell, left, last, before = fs.store.depot, list(slots), None, None
        for _ in range(120):
            if not left:
                break
            picked = [t not in left for t in slots]
            obs = build_observation('ranked_prev2', fs.store, cell, slots, picked, 10,
                                    last_move=last, move_before=before)
            out.append(obs)
            before, last = last, int(np.argmax(obs[6:10]))  # the distance rule's move
            cell = fs.store.step(cell, Direction(last))[0]
            left = [t for t in left if cell not in fs.store.slots[t].faces]
    return np.stack(out)


def test_the_gated_actor_on_two_moves_changes_logits_only_through_them():
    torch.manual_seed(0)
    one = build_pointer_actor(10, (64, 64), 'relu', observation_size('ranked_prev', 10), 'gated')
    assert one.prev_gate[-1].out_features == 2  # the ranked_prev actor is as before
    two = build_pointer_actor(10, (64, 64), 'relu', SIZE2, 'gated')
    assert two.prev_gate[-1].out_features == 4
    assert two.prev_gate[0].in_features == one.prev_gate[0].in_features + 4
    obs = torch.from_numpy(_recorded())
    with torch.no_grad():
        start = two(obs)
        for p in two.prev_gate.parameters():
            p.copy_(torch.randn_like(p))
        delta = (two(obs) - start).numpy()
    past = obs[:, -8:].numpy().reshape(-1, 2, 4) > 0  # (last move, move before), one-hot
    touched = (past | past[:, :, [2, 3, 0, 1]]).any(axis=1)  # reverses/repeats either
    none = past.sum(axis=(1, 2)) == 0
    assert none.any() and (~none).any()
    assert np.abs(delta[none]).max() == 0.0  # nothing moved yet: the scorer's logits
    assert np.abs(delta[~touched]).max() == 0.0
    assert np.abs(delta[touched]).min() > 0.0
    # the move before reaches the logits through its own two weights
    with torch.no_grad():
        two.prev_gate[-1].weight[2:].zero_()
        two.prev_gate[-1].bias[2:].zero_()
        only_last = (two(obs) - start).numpy()
    last = past[:, 0]
    assert np.abs(only_last[~(last | last[:, [2, 3, 0, 1]])]).max() == 0.0
    for mode in ('bias', 'heading'):
        with pytest.raises(CheckpointError, match='ranked_prev'):
            build_pointer_actor(10, (8,), 'relu', SIZE2, mode)


def test_the_config_accepts_ranked_prev2_with_gated_only():
    doc = read_config(CONFIG)
    doc.pop('imitation')
    cfg = load_config(doc)
    assert cfg['env_kwargs']['observation'] == 'ranked_prev2'
    with pytest.raises(ValueError, match='gated: or ranked_prev2'):
        load_config({**doc, 'policy_kwargs': {**doc['policy_kwargs'],
                                              'prev_move_logits': 'bias'}})


def test_a_ranked_prev2_run_trains_exports_and_the_policy_builds_its_observation(tmp_path):
    from training.export import ship

    cfg, im = load_imitation_config(CONFIG)
    cfg = {**cfg, 'n_envs': 4, 'n_timesteps': 1200, 'name': 'dagger_prev2_tiny'}
    zip_path = imitate({**cfg, 'imitation': {**im, 'iterations': 2}}, tmp_path / 'run')
    card = json.loads(zip_path.with_suffix('.json').read_text())
    assert card['observation'] == 'ranked_prev2'
    actor = load_actor(zip_path, card['config'], SIZE2)
    assert actor.two_moves and actor.prev_gate[-1].weight.abs().sum() > 0
    onnx_path = ship(zip_path, 'dagger_prev2_tiny', models=tmp_path / 'out', copy_zip=False)
    obs = _recorded(10, 8)
    a, b = LearnedPolicy(onnx_path).logits(obs), LearnedPolicy(zip_path).logits(obs)
    np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-5)
    # the picker's policy builds the card's mode and remembers its own last two moves
    policy = LearnedPolicy(onnx_path)
    fs = store_set('validation')[3]
    slots = [fs.layout.sku_slot[s] for s in pick_lists(fs.layout, 5, 1, seed=3,
                                                       split='validation')[0]]
    policy.start(fs.store, fs.store.depot, slots)
    cell, moves = fs.store.depot, []
    assert not policy.observe(cell, slots)[-8:].any()
    for _ in range(3):
        d = policy.act(cell, slots)
        moves.append(int(d))
        cell = fs.store.step(cell, d)[0]
        seen = policy.observe(cell, slots)
        assert len(seen) == SIZE2 and seen[-8 + moves[-1]] == 1.0
        if len(moves) > 1:
            assert seen[-4 + moves[-2]] == 1.0 and seen[-4:].sum() == 1.0
    policy.start(fs.store, fs.store.depot, slots)
    assert not policy.observe(fs.store.depot, slots)[-8:].any()
