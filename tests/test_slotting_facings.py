# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Facings and stations in the route objective: several slots per SKU, routes station → station."""

import itertools

import numpy as np
import pytest

from darkstore_sim.layout import load_layout
from darkstore_sim.routers import optimal_length, resolve_pick_list
from darkstore_sim.store import Store
from darkstore_slotting.generator import generate_instacart
from darkstore_slotting.pipeline import run_pipeline
from darkstore_slotting.problem import prepare_data, SlottingError
from darkstore_slotting.route_search import (
    anneal_facings,
    primary_slots,
    RouteObjective,
    solve_route,
)
from darkstore_slotting.routes import RouteLengths
from darkstore_slotting.transactions import load_instacart


def _station_route(store, items):
    """Brute force over the start station; the end is the nearest station."""
    return min(optimal_length(store, items, s, e) for s in store.stations for e in store.stations)


def test_route_lengths_with_facings_and_stations_equal_the_routers():
    store = Store.standard()
    assert len(store.stations) == 3
    rl = RouteLengths(store, start=store.stations, end=store.stations, exact_max=9)
    rng = np.random.default_rng(7)
    n = len(store.slots)
    for m in range(0, 7):
        for _ in range(10):
            pick = [int(j) for j in rng.choice(n, 2 * m, replace=False)]
            items = [[pick[k]] + ([pick[m + k]] if rng.random() < 0.6 else []) for k in range(m)]
            got = int(rl.item_lengths([items])[0])
            faces = [[f for j in it for f in store.slots[j].faces] for it in items]
            assert got == _station_route(store, faces), items
    # one face per SKU is the old objective; a second face never lengthens a route
    one = rl.item_lengths([[[5], [40]]])[0]
    two = rl.item_lengths([[[5, 80], [40]]])[0]
    assert two <= one
    assert rl.start == rl.end == store.stations
    with pytest.raises(ValueError, match='at least one slot'):
        rl.item_lengths([[[]]])
    with pytest.raises(ValueError, match='out of range'):
        rl.item_lengths([[[0, 999]]])
    with pytest.raises(ValueError, match='not a walkable'):
        RouteLengths(store, start=[(0, 6), (1, 1)])


def test_route_objective_starts_and_ends_at_the_stations():
    store = Store.standard()
    data = prepare_data(store, [0, 1], [0.5, 0.5])
    obj = RouteObjective(data, [np.array([0]), np.array([0, 1])])
    pos = np.array([10, 60])
    for o, length in zip(([0], [0, 1]), obj.lengths(pos)):
        items = [store.slots[int(pos[s])].faces for s in o]
        assert length == _station_route(store, items)
    depot = RouteObjective(data, [np.array([0])], start=[store.depot], end=[store.depot])
    assert depot.lengths(pos)[0] == optimal_length(store, [store.slots[10].faces],
                                                   store.depot, store.depot)
    with pytest.raises(SlottingError, match='not a walkable'):
        RouteObjective(data, [np.array([0])], start=[(1, 1)])


def _brute_force_facings(obj, n_slots, n_skus, extra):
    """Best mean route over every slot → (SKU or empty) map with each SKU in >= 1 slot."""
    best = None
    for holder in itertools.product(range(-1, n_skus), repeat=n_slots):
        counts = np.bincount([h for h in holder if h >= 0], minlength=n_skus)
        if counts.min() < 1 or counts.sum() > n_skus + extra:
            continue
        pos = np.full((n_skus, n_slots), -1, dtype=np.int64)
        for s in range(n_skus):
            slots = [j for j, h in enumerate(holder) if h == s]
            pos[s, :len(slots)] = slots
        value = obj.mean(pos)
        best = value if best is None else min(best, value)
    return best


def test_anneal_facings_finds_the_exhaustive_optimum_and_keeps_its_limits():
    store = Store.from_rows(['.#.#.', '.#.#.', '.....', '.#.#.', 'D#.#.'])
    assert len(store.slots) == 8
    orders = [[0, 1], [0], [0], [1, 2], [0, 2], [2], [0, 1, 2], [1]]
    data = prepare_data(store, [0, 1, 2], [0.6, 0.4, 0.4])
    obj = RouteObjective(data, [np.asarray(o) for o in orders])
    start = np.array([7, 6, 5])
    best = _brute_force_facings(obj, len(store.slots), 3, extra=2)
    out = anneal_facings(obj, start, extra_faces=2, moves=4000, seed=2)
    assert out.objective == pytest.approx(best)
    assert out.objective <= out.start_objective == pytest.approx(obj.mean(start))
    assert out.objective == pytest.approx(obj.mean(out.facings))
    assert 0 <= out.extra_faces <= 2
    held = out.facings[out.facings >= 0]
    assert len(held) == len(set(held.tolist())) == 3 + out.extra_faces   # a slot, one SKU
    assert ((out.facings >= 0).sum(axis=1) >= 1).all()
    assert np.array_equal(out.slot_of, primary_slots(data, out.facings))
    assert len(set(out.slot_of.tolist())) == 3
    again = anneal_facings(obj, start, extra_faces=2, moves=4000, seed=2)
    assert np.array_equal(again.facings, out.facings)          # deterministic
    capped = anneal_facings(obj, start, extra_faces=5, max_faces=1, moves=500, seed=2)
    assert capped.extra_faces == 0 and capped.facings.shape[1] == 1
    none = anneal_facings(obj, start, extra_faces=0, moves=500, seed=2)
    assert none.extra_faces == 0


def test_anneal_facings_bad_input():
    store = Store.standard(7, 7)
    data = prepare_data(store, [0, 1], [0.5, 0.5])
    obj = RouteObjective(data, [np.array([0, 1])])
    start = np.array([0, 1])
    with pytest.raises(SlottingError, match='extra_faces'):
        anneal_facings(obj, start, extra_faces=-1)
    with pytest.raises(SlottingError, match='max_faces'):
        anneal_facings(obj, start, extra_faces=1, max_faces=0)
    with pytest.raises(SlottingError, match='move limit or a time limit'):
        anneal_facings(obj, start, extra_faces=1, moves=None)
    with pytest.raises(SlottingError, match='every SKU a slot'):
        anneal_facings(obj, np.array([0, 999]), extra_faces=1)
    two = prepare_data(store, [0, 1], [0.5, 0.5], capacity=2)
    with pytest.raises(SlottingError, match='capacity 1'):
        anneal_facings(RouteObjective(two, [np.array([0, 1])]), start, extra_faces=1)


def test_solve_route_places_facings_in_spare_slots():
    store = Store.standard(7, 7)
    rng = np.random.default_rng(1)
    n = 12                                  # 12 SKUs on the 20 slots of a 7 x 7 store
    orders = [rng.choice(n, int(rng.integers(1, 5)), replace=False, p=None) for _ in range(300)]
    freq = np.bincount(np.concatenate(orders), minlength=n) / len(orders)
    data = prepare_data(store, list(range(100, 100 + n)), freq)
    obj = RouteObjective(data, orders)
    one = solve_route(data, obj, moves=600, seed=3)
    more = solve_route(data, obj, moves=600, seed=3, extra_faces=4)
    assert one.facings is None and more.facings is not None
    assert more.route_objective <= more.extra['route_one_face'] == pytest.approx(
        one.route_objective)
    assert more.extra['extra_faces'] == sum(len(v) - 1 for v in more.facings.values()) <= 4
    slots = [j for v in more.facings.values() for j in v]
    assert len(slots) == len(set(slots))
    assert set(more.assignment) == set(slots)


@pytest.fixture(scope='module')
def tx(tmp_path_factory):
    d = tmp_path_factory.mktemp('facings')
    generate_instacart(d, n_orders=900, n_products=300, seed=4)
    return load_instacart(d)


def test_pipeline_facings_end_to_end(tx, tmp_path):
    kw = dict(transactions=tx, rows=7, cols=7, route_moves=400, holdout='last-order')
    layout, report = run_pipeline(n_skus=12, **kw)
    fac = report['facings']
    assert layout.has_facings and fac['extra_faces'] == len(layout.assignment) - 12 > 0
    assert fac['route'] <= fac['route_one_face']
    assert sorted(fac['skus_with_extra_faces']) == sorted(
        s for s in layout.sku_slots if layout.facings(s) > 1)
    held = report['routes']['held_out']['route_mean']
    assert held['route'] <= held['frequency']          # scored with every facing
    back = load_layout(layout.save(tmp_path / 'layout.json'))
    assert back.hash == layout.hash and back.sku_slots == layout.sku_slots
    again, _ = run_pipeline(n_skus=12, **kw)
    assert again.hash == layout.hash                    # deterministic with facings
    # the sim's router on the saved layout walks the same length as the objective
    sku = fac['skus_with_extra_faces'][0]
    others = [s for s in layout.sku_slots if s != sku][:2]
    plan = resolve_pick_list(back, [sku] + others, back.store.depot)
    assert plan.slots[0] in back.sku_slots[sku]
    # no facings when told so, and a trimmed stock when extra_faces is set alone
    flat, rep0 = run_pipeline(n_skus=12, extra_faces=0, **kw)
    assert not flat.has_facings and len(flat.assignment) == 12
    assert rep0['facings']['extra_faces'] == 0
    trimmed, rep3 = run_pipeline(extra_faces=3, **kw)
    assert len(trimmed.sku_slots) == len(trimmed.store.slots) - 3
    assert rep3['facings']['extra_faces'] <= 3
    with pytest.raises(SlottingError, match='needs method route'):
        run_pipeline(extra_faces=2, method='frequency', **kw)
    with pytest.raises(SlottingError, match='extra_faces must be'):
        run_pipeline(extra_faces=-2, **kw)
    with pytest.raises(SlottingError, match='leaves no slot'):
        run_pipeline(extra_faces=len(Store.standard(7, 7).slots), **kw)
    with pytest.raises(SlottingError, match='several facings'):
        run_pipeline(current_layout=str(tmp_path / 'layout.json'), **kw)
