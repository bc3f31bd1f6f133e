# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Procedural stores and pick-lists: the train / validation / test splits are disjoint."""

import numpy as np
import pytest

from darkstore_sim.store import CellType, Store, StoreGeometryError
from darkstore_sim.store_families import (
    random_spec,
    RESERVED_TEST,
    sample_spec,
    SET_SIZES,
    SPLITS,
    store_by_name,
    store_key,
    store_set,
    store_split,
    StoreSpec,
)
from training.splits import list_key, list_split, sample_pick_list, split_baskets
from training.train import make_env


def test_named_sets_are_disjoint_deterministic_and_hold_the_paper_store():
    keys = {split: [store_key(fs.store) for fs in store_set(split)] for split in SPLITS}
    for split in SPLITS:
        assert len(set(keys[split])) == len(keys[split])  # distinct within a set
        assert len(keys[split]) == SET_SIZES[split] + (len(RESERVED_TEST) if split == 'test'
                                                       else 0)
        assert all(store_split(fs.store) == split for fs in store_set(split))
    assert not set(keys['train']) & (set(keys['validation']) | set(keys['test']))
    assert not set(keys['validation']) & set(keys['test'])
    assert store_set('test')[0].store == Store.standard()
    assert store_split(Store.standard()) == 'test'
    assert store_by_name('paper_13x13').store == Store.standard()
    assert len({fs.store.shape for fs in store_set('train')}) > 20  # sizes vary
    assert any(fs.spec.cross_aisles for fs in store_set('train'))
    assert any(fs.spec.blocked for fs in store_set('train'))
    assert len({fs.store.depot for fs in store_set('train')}) > 10


def test_larger_sets_extend_the_named_ones_and_stay_in_their_split():
    from training.evaluate import resolve_stores
    train = {store_key(fs.store) for fs in store_set('train')}
    for split, size in (('validation', 40), ('test', 40)):
        big = store_set(split, size)
        assert big[:len(store_set(split))] == store_set(split)  # the named set comes first
        keys = [store_key(fs.store) for fs in big]
        assert len(set(keys)) == len(keys) == size + (len(RESERVED_TEST) if split == 'test'
                                                      else 0)
        assert all(store_split(fs.store) == split for fs in big)
        assert not set(keys) & train
        assert store_by_name(big[-1].name) is big[-1]  # a name of the larger set resolves
        assert [fs.name for fs in resolve_stores(f'{split}:{size}')] == [fs.name for fs in big]
    from darkstore_sim.store_families import set_holding
    assert set_holding('va119_12x13_x0_b0_d3') == ('validation', 120)  # three digits too
    assert set_holding('te41_9x9_x0_b0_d1') == ('test', 40)             # after the reserved
    assert set_holding('paper_13x13') is None and set_holding('va999_x') is None
    assert not ({store_key(fs.store) for fs in store_set('validation', 40)}
                & {store_key(fs.store) for fs in store_set('test', 40)})
    for bad in (0, -1, 501, 2.0, True):
        with pytest.raises(ValueError, match='store set size'):
            store_set('validation', bad)
    with pytest.raises(ValueError, match='whole number'):
        resolve_stores('validation:many')


def test_the_training_sampler_never_draws_a_validation_or_test_store():
    held_out = {store_key(fs.store) for s in ('validation', 'test') for fs in store_set(s)}
    raw = set()
    for seed in range(60):
        rng = np.random.default_rng(seed)
        try:
            raw.add(store_split(random_spec(rng).build()))
        except StoreGeometryError:
            pass
        spec = sample_spec(np.random.default_rng(1000 + seed), 'train')
        store = spec.build()
        assert store_split(store) == 'train'
        assert store_key(store) not in held_out
    assert raw == set(SPLITS)  # unfiltered draws do land in every split
    # the reserved test stores are test whatever their hash
    for spec in RESERVED_TEST:
        assert store_split(spec.build()) == 'test'


def test_blocked_cells_are_impassable_and_never_stocked():
    fs = next(fs for fs in store_set('train') if fs.spec.blocked)
    for cell in fs.spec.blocked:
        assert fs.store.grid[cell] == CellType.SHELF
        slot = fs.store.slot_at(cell)
        assert slot is not None and slot.index not in fs.layout.assignment
    assert len(fs.layout.skus) == len(fs.store.slots) - len(fs.spec.blocked)


def test_bad_specs_are_refused_with_the_reason():
    with pytest.raises(StoreGeometryError, match='cross aisle'):
        StoreSpec(13, 13, cross_aisles=(12,)).build()
    with pytest.raises(StoreGeometryError, match='not an aisle cell'):
        StoreSpec(13, 13, blocked=((1, 1),)).build()
    with pytest.raises(StoreGeometryError, match='outside'):
        StoreSpec(2, 13).build()
    with pytest.raises(ValueError, match='unknown split'):
        sample_spec(np.random.default_rng(0), 'holdout')
    with pytest.raises(ValueError, match='unknown store'):
        store_by_name('nowhere')


def test_pick_list_split_is_a_property_of_the_sku_set():
    assert list_key([5, 3, 3, 9]) == '3,5,9'
    assert list_split([9, 5, 3]) == list_split([3, 5, 9])
    rng = np.random.default_rng(0)
    skus = list(range(1, 89))
    seen = {list_split(rng.choice(skus, 3, replace=False).tolist()) for _ in range(300)}
    assert seen == {'train', 'validation', 'test'}
    for split in ('train', 'validation', 'test'):
        for _ in range(200):
            pick = sample_pick_list(rng, skus, int(rng.integers(1, 11)), split)
            assert list_split(pick) == split
    with pytest.raises(ValueError, match='unknown split'):
        sample_pick_list(rng, skus, 3, 'dev')
    with pytest.raises(ValueError, match='empty'):
        list_split([])
    baskets = [[1, 2], [2, 1, 1], [3]]
    assert all(list_split(b) == 'test' for b in split_baskets(baskets, 'test'))


def test_training_env_emits_only_training_lists_on_training_stores():
    env = make_env({'env_kwargs': {'observation': 'ranked'}, 'stores': 'train',
                    'cap_factor': 2.0}, [1, 10])
    env.reset(seed=3)
    train_keys = {store_key(fs.store) for fs in store_set('train')}
    for _ in range(300):
        _, info = env.reset()
        assert list_split(info['pick_list']) == 'train'
        base = env.unwrapped
        assert store_key(base.store) in train_keys
        assert base.max_steps == max(100, 2 * info['optimal_length'])  # env default 100
