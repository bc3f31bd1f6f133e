# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Training, evaluation and checkpoint integrity of the learned picking policy."""

import json
from pathlib import Path
import shutil

import pytest

from darkstore_picker.policy import (
    LearnedPolicy,
    load_model_card,
    make_policy,
    PolicyError,
    sha256_of,
)
from darkstore_sim.env import default_layout
from darkstore_sim.store import Direction
from training.evaluate import eval_main, evaluate, KEYS, pick_lists, reslotted_layout
from training.imitation import imitation_main
from training.splits import list_key, list_split
from training.train import ItemCountWrapper, load_config, make_env, train, train_main

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / 'training' / 'configs'
SHIPPED = ROOT / 'ros2_ws' / 'src' / 'darkstore_picker' / 'models' / 'ppo_picker.onnx'

TINY = {
    'algo': 'maskable_ppo', 'name': 'tiny', 'seed': 3, 'n_timesteps': 1024, 'n_envs': 2,
    'n_steps': 64, 'batch_size': 64, 'n_epochs': 2, 'items': [1, 4],
    'policy_kwargs': {'net_arch': [16, 16]},
    'env_kwargs': {'observation': 'distance', 'reward': 'shaped', 'max_items': 6},
    'eval_freq': 512, 'eval_episodes': 2, 'checkpoint_freq': 512,
    'final_eval_episodes': 0, 'progress_bar': False,
}


@pytest.fixture(scope='module')
def tiny_model(tmp_path_factory) -> Path:
    return train(TINY, tmp_path_factory.mktemp('run') / 'tiny_run')


def test_training_run_saves_everything_and_reloads(tiny_model):
    run = tiny_model.parent
    assert tiny_model.name == 'tiny.zip'
    for part in ('config.yaml', 'tiny.json', 'monitor/0.monitor.csv', 'eval/evaluations.npz',
                 'checkpoints/tiny_512_steps.zip'):
        assert (run / part).is_file(), part
    assert any((run / 'tb').rglob('events.out.tfevents*'))
    card = load_model_card(tiny_model)
    assert card.sha256 == sha256_of(tiny_model)
    assert (card.algo, card.observation, card.max_items) == ('maskable_ppo', 'distance', 6)
    assert card.meta['timesteps'] >= 1024 and card.meta['config']
    assert card.meta['reproduce']
    policy = LearnedPolicy(tiny_model, masked=True)
    assert policy.backend == 'torch'  # a zip runs in torch, its weights read without unpickling
    store = default_layout().store
    slots = [3, 40, 70]
    policy.start(store, store.depot, slots)
    move = policy.act(store.depot, slots)
    assert isinstance(move, Direction)
    assert not store.step(store.depot, move)[1]  # the masked variant never moves into a shelf
    result = evaluate('ppo', model_path=tiny_model, items=3, episodes=3, split='validation')
    assert set(KEYS) | {'shelf_overrides_per_episode', 'overrides_per_decision'} <= set(result)


def test_a_pointer_policy_trains_exports_and_runs_from_onnx(tmp_path):
    from training.export import ship

    cfg = {**TINY, 'algo': 'ppo', 'name': 'ptr', 'policy': 'PointerPolicy', 'stores': 'train',
           'cap_factor': 2.0, 'eval_freq': 0, 'checkpoint_freq': 0,
           'policy_kwargs': {'net_arch': {'pi': [8], 'vf': [16]}},
           'env_kwargs': {'observation': 'ranked', 'reward': 'shaped', 'max_items': 6}}
    model = train(cfg, tmp_path / 'run')
    onnx_path = ship(model, 'ptr', models=tmp_path / 'shipped')
    policy = LearnedPolicy(onnx_path)
    assert policy.backend == 'onnx' and policy.max_items == 6
    res = evaluate('ppo', model_path=onnx_path, items=4, episodes=3, split='validation')
    assert res['backend'] == 'onnx' and res['episodes'] == 3
    with pytest.raises(ValueError, match='PointerPolicy needs'):
        load_config({**cfg, 'env_kwargs': {'observation': 'distance'}})


def test_tampered_checkpoint_is_refused(tiny_model, tmp_path):
    bad = tmp_path / 'bad.zip'
    shutil.copy(tiny_model, bad)
    shutil.copy(tiny_model.with_suffix('.json'), tmp_path / 'bad.json')
    LearnedPolicy(bad)  # intact copy loads
    data = bytearray(bad.read_bytes())
    data[len(data) // 2] ^= 0xFF
    bad.write_bytes(bytes(data))
    with pytest.raises(PolicyError, match='integrity'):
        LearnedPolicy(bad)
    (tmp_path / 'bad.json').unlink()
    with pytest.raises(PolicyError, match='model card'):
        make_policy('ppo', bad)


def test_optimal_router_scores_exactly_one_and_heuristics_do_not_beat_it():
    opt = evaluate('optimal', items=4, episodes=60, seed=11)
    assert opt['success_rate'] == 1.0
    assert opt['steps_over_optimal_mean'] == 1.0
    assert opt['steps_over_optimal_p95'] == 1.0
    assert opt['collisions_per_episode'] == 0.0
    for name in ('sshape', 'nearest'):
        res = evaluate(name, items=4, episodes=60, seed=11)
        assert res['success_rate'] == 1.0
        assert res['steps_over_optimal_mean'] >= 1.0
    # a longer route on some lists: the figures are computed, not fixed
    assert evaluate('sshape', items=4, episodes=60, seed=11)['steps_over_optimal_mean'] > 1.0


def test_eval_cli_writes_json_per_policy(tmp_path, capsys):
    out = tmp_path / 'eval.json'
    assert eval_main(['--policy', 'optimal', '--policy', 'largest_gap', '--episodes', '5',
                      '--items', '3', '--json', str(out), '--reslot']) == 0
    doc = json.loads(out.read_text())
    assert set(doc) == {'optimal', 'largest_gap'}
    for res in doc.values():
        assert set(KEYS) <= set(res)
        assert res['episodes'] == 5 and res['layout'] == 'reslotted'
    assert 'success' in capsys.readouterr().out
    assert eval_main(['--policy', 'teleport']) == 2
    assert eval_main(['--policy', 'optimal', '--episodes', '0']) == 2


def test_eval_refuses_stores_of_another_split_unless_asked(tmp_path, capsys):
    # validation lists on the 13 x 13 paper store (a test store) mix the splits: refused
    # with the reason; --mixed-splits runs it and the JSON records the stores' split
    assert eval_main(['--policy', 'optimal', '--split', 'validation', '--episodes', '2']) == 2
    err = capsys.readouterr().err
    assert '--stores standard holds test stores but --split is validation' in err
    out = tmp_path / 'mixed.json'
    assert eval_main(['--policy', 'optimal', '--split', 'validation', '--episodes', '2',
                      '--mixed-splits', '--json', str(out)]) == 0
    doc = json.loads(out.read_text())['optimal']
    assert doc['split'] == 'validation' and doc['store_splits'] == ['test']
    assert eval_main(['--policy', 'optimal', '--stores', 'validation', '--episodes', '1',
                      '--json', str(out)]) == 2          # validation stores, test lists
    assert eval_main(['--policy', 'optimal', '--stores', 'validation', '--split',
                      'validation', '--episodes', '1', '--json', str(out)]) == 0
    assert json.loads(out.read_text())['optimal']['store_splits'] == ['validation']


def test_pick_lists_are_held_out_and_reslotting_permutes_skus():
    layout = default_layout()
    env = make_env({'env_kwargs': {}}, [1, 3])
    env.reset(seed=0)
    train_keys = {list_key(env.reset()[1]['pick_list']) for _ in range(2000)}
    assert {list_split(k.split(',')) for k in train_keys} == {'train'}
    for split in ('validation', 'test'):
        for n in (1, 2, 3):
            held = {list_key(p) for p in pick_lists(layout, n, 300, seed=0, split=split)}
            assert {list_split(k.split(',')) for k in held} == {split}
            assert not held & train_keys  # every 1-item list recurs in training: not these
    with pytest.raises(ValueError, match='evaluation split'):
        pick_lists(layout, 3, 5, seed=0, split='train')
    assert pick_lists(layout, 3, 5, seed=4) == pick_lists(layout, 3, 5, seed=4)
    moved = reslotted_layout(4)
    assert sorted(moved.skus) == sorted(layout.skus)
    assert moved.store == layout.store and moved.sku_slot != layout.sku_slot
    # the same SKU lists, now in other slots: the routes change
    assert pick_lists(moved, 3, 20, seed=4) == pick_lists(layout, 3, 20, seed=4)
    here = evaluate('optimal', items=3, episodes=20, seed=4)
    there = evaluate('optimal', items=3, episodes=20, seed=4, layout=moved)
    assert here['optimal_length_mean'] != there['optimal_length_mean']


def test_item_count_wrapper_draws_lengths_in_range():
    env = make_env({'env_kwargs': {'max_items': 5}}, [1, 5])
    assert isinstance(env.env, ItemCountWrapper)
    env.reset(seed=1)
    lengths = {len(env.reset()[1]['pick_list']) for _ in range(200)}
    assert lengths == {1, 2, 3, 4, 5}
    assert env.get_wrapper_attr('action_masks')().dtype == bool


def test_config_validation(tmp_path, capsys):
    assert load_config(CONFIGS / 'ppo_paper.yaml')['n_timesteps'] == 200_000
    shipped = load_config(CONFIGS / 'ppo_picker.yaml')
    assert shipped['n_timesteps'] <= 2_000_000 and shipped['stores'] == 'train'
    with pytest.raises(ValueError, match='unknown config keys'):
        load_config({**TINY, 'learnig_rate': 1e-3})
    with pytest.raises(ValueError, match='shaping_gamma'):
        load_config({**TINY, 'gamma': 0.9,
                     'env_kwargs': {'reward': 'shaped', 'shaping_gamma': 0.99}})
    with pytest.raises(ValueError, match='items'):
        load_config({**TINY, 'items': [2, 9]})
    bad = tmp_path / 'bad.yaml'
    bad.write_text('darkstore/DarkStore-v0: {algo: a2c}\n')
    assert train_main(['--config', str(bad)]) == 2
    assert 'algo' in capsys.readouterr().err
    assert train_main(['--config', str(tmp_path / 'missing.yaml')]) == 2
    capsys.readouterr()
    # the imitation trainer shares the command line (training.train.config_cli)
    assert imitation_main(['--config', str(tmp_path / 'missing.yaml')]) == 2
    assert capsys.readouterr().err.startswith('python -m training.imitation: ')


def test_shipped_policy_verifies_and_picks():
    assert SHIPPED.is_file(), f'no shipped checkpoint at {SHIPPED}'
    card = load_model_card(SHIPPED)
    assert card.pinned
    assert 'darkstore train --config training/configs/' in card.meta['reproduce']
    res = evaluate('ppo', items=3, episodes=100, seed=99, split='validation')
    assert res['success_rate'] >= 0.99
    assert res['collisions_per_episode'] == 0.0
    assert res['decision_latency_ms_median'] < 1.0
    assert res['steps_over_optimal_mean'] < 1.05  # the shipped policy routes near-optimally
