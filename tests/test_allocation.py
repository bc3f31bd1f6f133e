# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Unit tests of darkstore_picker.allocation: nearest-idle baseline, batching, bad input."""

import numpy as np
import pytest

from darkstore_picker.allocation import Allocator, batching_saving
from darkstore_picker.validation import ErrorCode
from darkstore_sim.fleet import FleetTwin
from darkstore_sim.layout import Layout, SkuInfo
from darkstore_sim.planner_plugins import make_planner
from darkstore_sim.store import Store

STORE = Store.standard()
ROBOTS = ['robot_0', 'robot_1', 'robot_2']


def slot_at(face):
    return next(s.index for s in STORE.slots if face in s.faces and len(s.faces) == 1)


def test_oldest_list_goes_to_the_nearest_idle_robot():
    alloc = Allocator(STORE, ROBOTS)
    assert alloc.submit('far', [slot_at((10, 9))]).ok
    assert alloc.submit('near', [slot_at((2, 0))]).ok
    out = alloc.assign([0, 1, 2], [(0, 0), (12, 9), (0, 12)])
    assert [(a.robot, a.pick_ids) for a in out] == [(1, ('far',)), (0, ('near',))]
    assert not alloc.queue


def test_a_list_for_a_named_robot_waits_for_that_robot():
    alloc = Allocator(STORE, ROBOTS)
    assert alloc.submit('mine', [slot_at((2, 0))], robot_id='robot_2').ok
    assert alloc.submit('any', [slot_at((3, 0))]).ok
    out = alloc.assign([0], [(0, 0)])
    assert [(a.robot, a.pick_ids) for a in out] == [(0, ('any',))]
    out = alloc.assign([2], [(12, 12)])
    assert [(a.robot, a.pick_ids) for a in out] == [(2, ('mine',))]


def test_a_higher_priority_list_is_served_first_then_arrival_order():
    alloc = Allocator(STORE, ROBOTS)
    assert alloc.submit('low', [slot_at((2, 0))], priority=0).ok
    assert alloc.submit('normal', [slot_at((3, 0))]).ok
    assert alloc.submit('urgent', [slot_at((10, 9))], priority=2).ok
    assert alloc.submit('normal-2', [slot_at((4, 0))], priority=1).ok
    assert [q.pick_id for q in alloc.ordered()] == ['urgent', 'normal', 'normal-2', 'low']
    out = alloc.assign([0], [(0, 0)])
    assert [a.pick_ids for a in out] == [('urgent',)]
    out = alloc.assign([0, 1, 2], [(0, 0), (0, 1), (0, 2)])
    assert [a.pick_ids for a in out] == [('normal',), ('normal-2',), ('low',)]


def test_bad_input_is_refused_with_the_reason_and_disturbs_nothing():
    alloc = Allocator(STORE, ROBOTS)
    assert alloc.submit('a', [1]).ok
    v = alloc.submit('b', [2], robot_id='robot_9')
    assert v.code == ErrorCode.UNKNOWN_ROBOT and 'robot_9' in v.reason
    assert alloc.submit('a', [3]).code == ErrorCode.DUPLICATE_ID
    assert alloc.submit('c', []).code == ErrorCode.EMPTY
    assert alloc.submit('d', [88]).code == ErrorCode.UNKNOWN_SKU
    assert list(alloc.queue) == ['a']
    with pytest.raises(ValueError, match='unknown allocation policy'):
        Allocator(STORE, ROBOTS, policy='random')
    with pytest.raises(ValueError, match='batch_size must be >= 1'):
        Allocator(STORE, ROBOTS, policy='batch', batch_size=0)
    with pytest.raises(ValueError, match='max_batch_items'):
        Allocator(STORE, ROBOTS, policy='batch', max_batch_items=40)


def test_submit_skus_uses_the_one_pick_list_check():
    layout = Layout(STORE, {i: SkuInfo(100 + i) for i in range(len(STORE.slots))})
    alloc = Allocator(STORE, ROBOTS)
    assert alloc.submit_skus(layout, 'ok', [100, 105]).ok
    assert alloc.queue['ok'].slots == (0, 5)
    assert alloc.submit_skus(layout, 'bad', [7]).code == ErrorCode.UNKNOWN_SKU
    assert alloc.submit_skus(layout, 'ok', [101]).code == ErrorCode.DUPLICATE_ID
    assert alloc.submit_skus(layout, 'r', [101], robot_id='x').code == ErrorCode.UNKNOWN_ROBOT


def test_batching_joins_lists_that_save_travel_up_to_b():
    alloc = Allocator(STORE, ROBOTS, policy='batch', batch_size=2)
    alloc.submit('a', [slot_at((9, 12))])
    alloc.submit('b', [slot_at((2, 0))])
    alloc.submit('c', [slot_at((10, 12))])
    (first,) = alloc.assign([0], [STORE.depot])
    assert first.pick_ids == ('a', 'c')  # c lies beside a: the largest saving
    assert first.lines == (1, 1)
    (second,) = alloc.assign([0], [STORE.depot])
    assert second.pick_ids == ('b',)


def test_batching_saving_is_measured_with_exact_tours():
    rng = np.random.default_rng(0)
    lists = [rng.choice(len(STORE.slots), size=int(rng.integers(1, 5)), replace=False)
             for _ in range(40)]
    one = batching_saving(STORE, lists, 1)
    assert one['saving_per_line'] == 0 and one['tours'] == 40
    two = batching_saving(STORE, lists, 2)
    three = batching_saving(STORE, lists, 3)
    assert two['batched_steps'] < one['unbatched_steps'] == two['unbatched_steps']
    assert three['saving_per_line'] >= two['saving_per_line'] > 0
    assert 20 <= two['tours'] < 40 and three['tours'] >= 40 / 3


def test_allocator_drives_a_fleet_to_run_every_list_exactly_once():
    twin = FleetTwin(STORE, 3)
    planner = make_planner('pibt')
    planner.reset(twin)
    alloc = Allocator(STORE, twin.robot_ids, policy='batch', batch_size=2)
    rng = np.random.default_rng(4)
    for k in range(30):
        alloc.submit(f'p{k}', rng.choice(len(STORE.slots), size=3, replace=False))
    for _ in range(3000):
        for a in alloc.assign(twin.idle(), [twin.cells()[i] for i in twin.idle()]):
            twin.assign(a.robot, a.pick_ids, a.slots, a.lines)
        twin.tick(planner.plan(twin))
        if not alloc.queue and all(t is None for t in twin.tasks):
            break
    done = [p for c in twin.completed for p in c.task_ids]
    assert sorted(done) == sorted(f'p{k}' for k in range(30))


def _fleet_tour_steps(store, slots):
    twin = FleetTwin(store, 1, pick_ticks=0, drop_ticks=0)
    twin.assign(0, ['f'], slots)
    planner = make_planner('pibt')
    planner.reset(twin)
    for _ in range(200):
        if twin.tick(planner.plan(twin))['completed']:
            return int(twin.steps[0]), int(twin.picks[0])
    raise AssertionError('the tour did not complete')


def test_a_fleet_robot_picks_a_sku_with_facings_at_the_nearer_extra_face():
    """Queued from the depot and resolved again from the robot's cell, as the fleet nodes do."""
    from facings_fixture import EXTRA, facings_layout, PICK

    layout = facings_layout()
    store = layout.store
    alloc = Allocator(store, ['robot_0'])
    assert alloc.submit_skus(layout, 'f', PICK).ok
    assert alloc.queue['f'].slots == (EXTRA, layout.sku_slot[PICK[1]])
    start = FleetTwin(store, 1).cell(FleetTwin(store, 1).pos[0])
    slots = layout.pick_slots(PICK, start)  # what fleet_sim_node.on_start_task targets
    assert slots[0] == EXTRA
    steps, picks = _fleet_tour_steps(store, slots)
    primary_steps, _ = _fleet_tour_steps(store, [layout.sku_slot[s] for s in PICK])
    assert picks == 2 and steps < primary_steps
