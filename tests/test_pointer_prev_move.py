# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The pointer actor's ``prev_move_logits`` option: the previous move reaches the move logits.

Old cards (no option recorded) must load and behave exactly as before; the option changes
the logits only through the previous move; a run trained with it exports to ONNX that
agrees with torch. No rclpy.
"""

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from darkstore_picker.checkpoint import (
    build_pointer_actor,
    CheckpointError,
    load_actor,
    PREV_MOVE_LOGITS,
    prev_move_logits_of,
)
from darkstore_picker.policy import LearnedPolicy, sha256_of
from darkstore_sim.observation import build_observation, observation_size
from darkstore_sim.store import Direction
from darkstore_sim.store_families import store_set
from training.evaluate import pick_lists
from training.imitation import imitate, load_imitation_config
from training.train import load_config

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / 'ros2_ws' / 'src' / 'darkstore_picker' / 'models'
CONFIG = ROOT / 'training' / 'configs' / 'dagger_picker.yaml'
SIZE = observation_size('ranked_prev', 10)


def _recorded(n_lists: int = 6, items: int = 6) -> np.ndarray:
    """Observations along the distance rule's walks on a validation store, previous move set."""
    fs = store_set('validation')[3]
    out = []
    for pick in pick_lists(fs.layout, items, n_lists, seed=7, split='validation'):
        slots = [fs.layout.sku_slot[s] for s in pick]
        cell, left, last = fs.store.depot, list(slots), None
        for _ in range(120):
            if not left:
                break
            picked = [t not in left for t in slots]
            obs = build_observation('ranked_prev', fs.store, cell, slots, picked, 10,
                                    last_move=last)
            out.append(obs)
            last = int(np.argmax(obs[6:10]))  # the distance rule's move
            cell = fs.store.step(cell, Direction(last))[0]
            left = [t for t in left if cell not in fs.store.slots[t].faces]
    return np.stack(out)


def test_old_cards_record_no_option_and_load_the_actor_they_always_had():
    # the PPO and paper networks, and the DAgger network shipped before session 6 (kept as
    # bench/models/dagger_500k_s0: the same file as the dagger_picker.onnx pinned then)
    old = [MODELS / 'ppo_picker.json', MODELS / 'paper_picker.json',
           ROOT / 'bench' / 'models' / 'dagger_500k_s0.json']
    for path in old:
        card = json.loads(path.read_text())
        assert 'prev_move_logits' not in json.dumps(card['config'])
        assert prev_move_logits_of(card['config']) == 'off'
    assert sha256_of(old[-1].with_suffix('.onnx')) == (
        'bdf22a897284f75aca8e36a29d40732fc8e443fc3806d754768e30a589116a37')
    fs = store_set('validation')[5]
    pick = pick_lists(fs.layout, 10, 1, 11, split='validation')[0]
    slots = [fs.layout.sku_slot[s] for s in pick]
    former = LearnedPolicy(old[-1].with_suffix('.onnx'))  # loads from its own card's digest
    assert former.card.meta['config']['darkstore/DarkStore-v0']['policy'] == 'PointerPolicy'
    former.start(fs.store, fs.store.depot, slots)
    assert former.act(fs.store.depot, slots) in tuple(Direction)[:4]
    card = json.loads((MODELS / 'ppo_picker.json').read_text())
    actor = load_actor(MODELS / 'ppo_picker.zip', card['config'], SIZE)
    assert actor.prev_move_logits == 'off'
    assert not [k for k in actor.state_dict() if k.startswith('prev_')]
    # the same weights under the option refuse to load (strict): the card decides the network
    gated = json.loads(json.dumps(card['config']))
    gated['darkstore/DarkStore-v0']['policy_kwargs']['prev_move_logits'] = 'gated'
    with pytest.raises(CheckpointError, match='do not fit'):
        load_actor(MODELS / 'ppo_picker.zip', gated, SIZE)
    # and the rebuilt 'off' actor is the shipped ONNX graph, logit for logit
    obs = _recorded()
    with torch.no_grad():
        mine = actor(torch.from_numpy(obs)).numpy()
    np.testing.assert_allclose(mine, LearnedPolicy(MODELS / 'ppo_picker.onnx').logits(obs),
                               rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize('mode', ['bias', 'gated'])
def test_the_option_changes_the_logits_through_the_previous_move_only(mode):
    torch.manual_seed(0)
    off = build_pointer_actor(10, (64, 64), 'relu', SIZE)
    new = build_pointer_actor(10, (64, 64), 'relu', SIZE, mode)
    shared = new.load_state_dict(off.state_dict(), strict=False)
    assert not shared.unexpected_keys
    assert shared.missing_keys and all(k.startswith('prev_') for k in shared.missing_keys)
    obs = torch.from_numpy(_recorded())
    with torch.no_grad():
        assert torch.equal(new(obs), off(obs))  # initialised at zero: starts as the old actor
        if mode == 'bias':
            new.prev_weight.copy_(torch.tensor([-3.0, 0.5]))
        else:
            for p in new.prev_gate.parameters():
                p.copy_(torch.randn_like(p))
        delta = (new(obs) - off(obs)).numpy()
    prev = obs[:, -4:].numpy()
    first = prev.sum(axis=1) == 0  # before the first move of a list: nothing to reverse
    assert first.any() and (~first).any()
    assert np.abs(delta[first]).max() == 0.0
    moved = delta[~first]
    reverse = prev[~first][:, [2, 3, 0, 1]].astype(bool)
    repeat = prev[~first].astype(bool)
    assert np.abs(moved[~(reverse | repeat)]).max() == 0.0  # perpendicular moves untouched
    assert np.abs(moved[reverse]).min() > 0.0
    if mode == 'bias':
        np.testing.assert_allclose(moved[reverse], -3.0, rtol=1e-6)
        np.testing.assert_allclose(moved[repeat], 0.5, rtol=1e-6)


def test_heading_shows_each_item_what_the_previous_move_did_to_it():
    """``'heading'``: one more scorer input per item, prev move . that item's distance changes."""
    assert set(PREV_MOVE_LOGITS) == {'off', 'bias', 'gated', 'heading'}
    torch.manual_seed(1)
    gated = build_pointer_actor(10, (16,), 'relu', SIZE, 'gated')
    heading = build_pointer_actor(10, (16,), 'relu', SIZE, 'heading')
    assert heading.scorer[0].in_features == gated.scorer[0].in_features + 1
    state = gated.state_dict()
    w = state['scorer.0.weight']
    state['scorer.0.weight'] = torch.cat([w, torch.zeros(w.shape[0], 1)], dim=1)
    heading.load_state_dict(state, strict=True)  # the same actor with the new input unused
    obs = torch.from_numpy(_recorded())
    with torch.no_grad():
        assert torch.allclose(heading(obs), gated(obs))
        heading.scorer[0].weight[:, -1] = 5.0
        changed = (heading(obs) - gated(obs)).abs().max(dim=1).values.numpy()
    first = obs[:, -4:].sum(dim=1).numpy() == 0
    assert changed[first].max() < 1e-6  # no previous move: nothing to show
    assert changed[~first].max() > 1e-3


def test_the_option_is_checked_in_the_config():
    from training.train import read_config

    doc = read_config(CONFIG)
    doc.pop('imitation')
    ok = load_config({**doc, 'policy_kwargs': {**doc['policy_kwargs'],
                                               'prev_move_logits': 'gated'}})
    assert prev_move_logits_of(ok) == 'gated'
    with pytest.raises(ValueError, match='prev_move_logits must be one of'):
        load_config({**doc, 'policy_kwargs': {**doc['policy_kwargs'],
                                              'prev_move_logits': 'rule'}})
    with pytest.raises(ValueError, match='needs policy PointerPolicy'):
        load_config({**doc, 'env_kwargs': {**doc['env_kwargs'], 'observation': 'ranked'},
                     'policy_kwargs': {**doc['policy_kwargs'], 'prev_move_logits': 'bias'}})
    with pytest.raises(CheckpointError, match='ranked_prev'):
        build_pointer_actor(10, (8,), 'relu', observation_size('ranked', 10), 'bias')


def test_a_gated_run_trains_the_gate_and_its_onnx_equals_torch(tmp_path):
    from training.export import ship

    cfg, im = load_imitation_config(CONFIG)
    cfg = {**cfg, 'n_envs': 4, 'n_timesteps': 1200, 'name': 'dagger_gated_tiny',
           'policy_kwargs': {**cfg['policy_kwargs'], 'prev_move_logits': 'gated'}}
    zip_path = imitate({**cfg, 'imitation': {**im, 'iterations': 2}}, tmp_path / 'run')
    card = json.loads(zip_path.with_suffix('.json').read_text())
    assert prev_move_logits_of(card['config']) == 'gated'
    actor = load_actor(zip_path, card['config'], SIZE)
    assert actor.prev_gate[-1].weight.abs().sum() > 0  # trained away from its zero start
    onnx_path = ship(zip_path, 'dagger_gated_tiny', models=tmp_path / 'out', copy_zip=False)
    obs = _recorded(10, 8)
    a, b = LearnedPolicy(onnx_path).logits(obs), LearnedPolicy(zip_path).logits(obs)
    np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-5)
    assert np.array_equal(a.argmax(1), b.argmax(1))


def test_show_failures_lists_the_failed_lists_with_their_last_moves():
    from training.show_failures import failures

    stores = store_set('validation')[:1]
    bad = failures('paper', None, 3, 2, stores=stores, last=4)  # the paper network fails
    assert len(bad) == 2 and all(f['store'] == stores[0].name for f in bad)
    assert all(1 <= len(f['last']) <= 4 and f['items_left'] >= 1 for f in bad)
    assert {m for f in bad for _, m, _ in f['last']} <= {'UP', 'RIGHT', 'DOWN', 'LEFT'}
    assert failures('distance_rule', None, 3, 2, stores=stores) == []  # it always finishes
