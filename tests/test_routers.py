# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Routers: the exact Held-Karp router against brute force, the heuristics' walks."""

import itertools
import random
import time

import pytest

from darkstore_sim.routers import (
    aisle_structure,
    DistanceToGo,
    MAX_EXACT_ITEMS,
    optimal_length,
    optimal_route,
    ROUTERS,
    s_shape_route,
)
from darkstore_sim.store import Store

STORES = {
    'standard': Store.standard(),
    'cross': Store.standard(11, 10, cross_aisle_every=3),
}


def brute_force(store, items, start, return_to):
    best = None
    for perm in itertools.permutations(range(len(items))):
        for faces in itertools.product(*(items[i] for i in perm)):
            points = [start, *faces] + ([return_to] if return_to is not None else [])
            length = sum(store.distance(a, b) for a, b in zip(points, points[1:]))
            best = length if best is None else min(best, length)
    return best


def random_case(store, rng, k):
    slots = rng.sample(range(len(store.slots)), k)
    items = [store.slots[i].faces for i in slots]
    start = rng.choice(store.walkable_cells)
    return items, start


def check_walk(store, items, start, return_to, route):
    """Replay the route's moves through the collision rule and check every claim."""
    assert route.length == len(route.moves) == len(route.cells) - 1
    assert route.cells[0] == start
    cell = start
    for move, expected in zip(route.moves, route.cells[1:]):
        cell, collided = store.step(cell, move)
        assert not collided
        assert cell == expected
    if return_to is not None:
        assert cell == return_to
    elif items:
        assert cell == route.faces[-1]
    assert sorted(route.visit_order) == list(range(len(items)))
    walked = set(route.cells)
    for item, face in zip(route.visit_order, route.faces):
        assert face in items[item]
        assert face in walked


@pytest.mark.parametrize('store_name', sorted(STORES))
@pytest.mark.parametrize('with_return', [False, True])
def test_optimal_equals_brute_force(store_name, with_return):
    store = STORES[store_name]
    rng = random.Random(f'{store_name}-{with_return}')
    for _ in range(40):
        items, start = random_case(store, rng, rng.randint(1, 5))
        ret = (rng.choice([store.depot, rng.choice(store.walkable_cells)])
               if with_return else None)
        expected = brute_force(store, items, start, ret)
        route = optimal_route(store, items, start, ret)
        check_walk(store, items, start, ret, route)
        assert route.length == expected
        assert optimal_length(store, items, start, ret) == expected
        assert DistanceToGo(store, items, ret).to_go(start, [True] * len(items)) == expected


def test_distance_to_go_matches_optimal_length_on_subsets():
    store = STORES['standard']
    rng = random.Random(7)
    items, _ = random_case(store, rng, 5)
    for ret in (None, store.depot):
        table = DistanceToGo(store, items, ret)
        for mask in range(1 << len(items)):
            cell = rng.choice(store.walkable_cells)
            sub = [f for i, f in enumerate(items) if mask >> i & 1]
            assert table.to_go(cell, mask) == optimal_length(store, sub, cell, ret)


def test_faces_matter_for_the_optimum():
    # a slot picked from its cross-aisle face is cheaper than from the aisle face
    store = Store.standard()
    slot = next(s for s in store.slots if s.cell == (1, 8))
    assert len(slot.faces) == 2
    route = optimal_route(store, [slot.faces], store.depot)
    assert route.faces == [(0, 8)]
    assert route.length == 2


@pytest.mark.parametrize('store_name', sorted(STORES))
@pytest.mark.parametrize('name', sorted(ROUTERS))
def test_heuristics_are_valid_and_not_below_optimal(store_name, name):
    store = STORES[store_name]
    rng = random.Random(f'{name}-{store_name}')
    for _ in range(25):
        items, start = random_case(store, rng, rng.randint(1, 9))
        for ret in (None, store.depot):
            route = ROUTERS[name](store, items, start, ret)
            check_walk(store, items, start, ret, route)
            assert route.length >= optimal_length(store, items, start, ret)


@pytest.mark.parametrize('shape', [(30, 31, 5), (30, 29, 4)])
@pytest.mark.parametrize('name', sorted(ROUTERS))
def test_routers_on_a_large_store_with_cross_aisles(shape, name):
    rows, cols, every = shape
    store = Store.standard(rows, cols, cross_aisle_every=every)
    aisles = aisle_structure(store)
    assert len(aisles.blocks) > 2
    rng = random.Random(name)
    for _ in range(5):
        items, _ = random_case(store, rng, 8)
        for ret in (None, store.depot):
            route = ROUTERS[name](store, items, store.depot, ret)
            check_walk(store, items, store.depot, ret, route)
            assert route.length >= optimal_length(store, items, store.depot, ret)


def test_aisle_structure_of_the_standard_store():
    aisles = aisle_structure(Store.standard())
    assert aisles.cross_rows == (0, 12)
    assert aisles.blocks == ((0, 12, (0, 3, 6, 9, 12)),)


def test_s_shape_traverses_each_picking_aisle():
    store = Store.standard()
    # faces (2, 0) and (2, 3): S-shape runs down aisle 0 to the rear and up aisle 3
    items = [[(2, 0)], [(2, 3)]]
    route = s_shape_route(store, items, store.depot, store.depot)
    assert route.length == 6 + 12 + 3 + 10 + 5
    assert (12, 0) in route.cells
    assert optimal_length(store, items, store.depot, store.depot) == 8 + 7 + 5


def test_return_and_largest_gap_on_one_aisle_are_optimal():
    store = Store.standard()
    items = [[(5, 3)], [(8, 3)]]
    for name in ('return', 'largest_gap'):
        route = ROUTERS[name](store, items, store.depot, store.depot)
        assert route.length == 3 + 8 + 8 + 3
        assert route.visit_order == [0, 1]


def test_twelve_items_are_fast_and_limits_are_checked():
    store = Store.standard()
    rng = random.Random(12)
    items, _ = random_case(store, rng, 12)
    t0 = time.perf_counter()
    route = optimal_route(store, items, store.depot, store.depot)
    assert time.perf_counter() - t0 < 1.0
    check_walk(store, items, store.depot, store.depot, route)
    for name in ROUTERS:
        assert ROUTERS[name](store, items, store.depot, store.depot).length >= route.length
    too_many = [store.slots[i].faces for i in range(MAX_EXACT_ITEMS + 1)]
    with pytest.raises(ValueError, match='at most'):
        optimal_length(store, too_many, store.depot)
    with pytest.raises(ValueError, match='not a walkable'):
        optimal_route(store, items, (1, 1))
    with pytest.raises(ValueError, match='no pick face'):
        optimal_route(store, [[]], store.depot)


def test_empty_pick_list():
    store = Store.standard()
    assert optimal_route(store, [], store.depot).length == 0
    assert optimal_length(store, [], (12, 0), store.depot) == store.distance((12, 0), store.depot)
    for name in ROUTERS:
        route = ROUTERS[name](store, [], (12, 0), store.depot)
        assert route.length == store.distance((12, 0), store.depot)


# ------------------------------------------------------------------ facings
def test_resolve_pick_list_picks_each_sku_at_the_facing_of_the_shortest_walk():
    import numpy as np

    from darkstore_sim.layout import Layout, LayoutError, SkuInfo
    from darkstore_sim.routers import resolve_pick_list

    store = Store.standard()
    rng = np.random.default_rng(4)
    for trial in range(15):
        slots = [int(j) for j in rng.choice(len(store.slots), 8, replace=False)]
        # SKUs 0..3, SKU k in slots[k]; SKUs 0 and 1 get a second facing
        assignment = {slots[k]: SkuInfo(k) for k in range(4)}
        assignment[slots[4]] = SkuInfo(0)
        assignment[slots[5]] = SkuInfo(1)
        layout = Layout(store, assignment)
        skus = [0, 1, 2, 3]
        plan = resolve_pick_list(layout, skus, store.depot, store.depot)
        # brute force over which facing serves SKUs 0 and 1
        best = min(optimal_length(store, [store.slots[a].faces, store.slots[b].faces,
                                          store.slots[slots[2]].faces,
                                          store.slots[slots[3]].faces], store.depot, store.depot)
                   for a in (slots[0], slots[4]) for b in (slots[1], slots[5]))
        assert plan.route.length == best, trial
        assert plan.slots[2] == slots[2] and plan.slots[3] == slots[3]
        assert plan.slots[0] in (slots[0], slots[4]) and plan.slots[1] in (slots[1], slots[5])
        for i, face in zip(plan.route.visit_order, plan.route.faces):
            assert face in store.slots[plan.slots[i]].faces
        # the resolved slots, as one facing each, give the same walk length
        one = optimal_length(store, [store.slots[j].faces for j in plan.slots], store.depot,
                             store.depot)
        assert one == best
    with pytest.raises(ValueError, match='twice'):
        resolve_pick_list(layout, [0, 0], store.depot)
    with pytest.raises(LayoutError, match='sku 9 is not stored'):
        resolve_pick_list(layout, [9], store.depot)
    with pytest.raises(ValueError, match='unknown router'):
        resolve_pick_list(layout, [0], store.depot, router='teleport')
    near = resolve_pick_list(layout, [0, 1], store.depot, router='nearest')
    assert len(near.slots) == 2 and -1 not in near.slots
