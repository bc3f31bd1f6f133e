# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The route objective: batch route lengths, the annealing search, hold-out in the pipeline."""

import itertools

import numpy as np
import pytest

from darkstore_sim.routers import nearest_neighbour_route, optimal_length
from darkstore_sim.store import Store
from darkstore_slotting.baselines import frequency_positions
from darkstore_slotting.generator import generate_instacart
from darkstore_slotting.pipeline import run_pipeline
from darkstore_slotting.problem import prepare_data, SlottingError
from darkstore_slotting.route_search import (
    anneal,
    orders_for,
    RouteObjective,
    solve_route,
    start_temperature,
)
from darkstore_slotting.routes import csr_orders, RouteLengths
from darkstore_slotting.transactions import load_instacart

STORES = [Store.standard(), Store.standard(20, 17, cross_aisle_every=5),
          Store.from_rows(['..#..', '.....', '#.#.#', 'D....'])]


@pytest.mark.parametrize('store', STORES, ids=repr)
def test_lengths_equal_the_routers(store):
    rl = RouteLengths(store, exact_max=7)
    rng = np.random.default_rng(3)
    n = len(store.slots)
    for m in range(0, min(n, 10) + 1):
        orders = [rng.choice(n, m, replace=False) for _ in range(12)]
        got = rl.lengths(orders)
        for o, length in zip(orders, got):
            items = [store.slots[int(j)].faces for j in sorted(o)]
            if m <= 7:
                want = optimal_length(store, items, store.depot, store.depot)
            else:
                want = nearest_neighbour_route(store, items, store.depot, store.depot).length
            assert length == want, (m, sorted(o))
    assert rl.n_heuristic([[0, 1], list(range(min(n, 8)))]) == (1 if n >= 8 else 0)


def test_lengths_other_end_and_repeats():
    store = Store.standard()
    rl = RouteLengths(store, end=(12, 0))
    items = [store.slots[j].faces for j in (3, 40)]
    assert rl.lengths([[40, 3, 3]])[0] == optimal_length(store, items, store.depot, (12, 0))
    assert rl.lengths([[]])[0] == store.distance(store.depot, (12, 0))


def test_lengths_bad_input():
    store = Store.standard(7, 7)
    with pytest.raises(ValueError, match='exact_max'):
        RouteLengths(store, exact_max=17)
    with pytest.raises(ValueError, match='not a walkable'):
        RouteLengths(store, start=(1, 1))
    with pytest.raises(ValueError, match='out of range'):
        RouteLengths(store).lengths([[0, 999]])
    assert csr_orders([])[0].tolist() == [0]


def _objective(store, freq, orders):
    data = prepare_data(store, list(range(len(freq))), freq)
    return data, RouteObjective(data, [np.asarray(o) for o in orders])


def test_anneal_finds_the_exhaustive_optimum():
    store = Store.from_rows(['.#.#.', '.#.#.', '.....', '.#.#.', 'D#.#.'])
    orders = [[0, 1], [0, 1], [1, 2], [2], [0, 1, 2], [0]]
    data, obj = _objective(store, [0.5, 0.6, 0.4], orders)
    best = min(obj.mean(np.array(p)) for p in itertools.permutations(range(data.n_slots), 3))
    start = frequency_positions(data)
    out = anneal(obj, start, moves=3000, seed=1)
    assert out.objective == pytest.approx(best)
    assert out.objective <= out.start_objective
    assert out.objective == pytest.approx(obj.mean(out.slot_of))


def test_anneal_is_deterministic_and_respects_capacity():
    store = Store.standard(7, 7)
    rng = np.random.default_rng(0)
    orders = [rng.choice(30, rng.integers(1, 6), replace=False) for _ in range(200)]
    data = prepare_data(store, list(range(30)), np.full(30, 0.1), capacity=2)
    obj = RouteObjective(data, orders)
    start = frequency_positions(data)
    a = anneal(obj, start, moves=800, seed=5)
    b = anneal(obj, start, moves=800, seed=5)
    assert np.array_equal(a.slot_of, b.slot_of) and a.moves == 800
    assert np.bincount(a.slot_of, minlength=data.n_slots).max() <= 2
    assert a.objective < a.start_objective
    timed = anneal(obj, start, moves=None, time_limit=0.3, seed=5)
    assert timed.stopped_by == 'time' and timed.objective <= timed.start_objective


def test_anneal_bad_input():
    data, obj = _objective(Store.standard(7, 7), [0.5, 0.5], [[0, 1]])
    start = frequency_positions(data)
    with pytest.raises(SlottingError, match='move limit or a time limit'):
        anneal(obj, start, moves=None)
    with pytest.raises(SlottingError, match='near_share'):
        anneal(obj, start, near_share=2.0)
    with pytest.raises(SlottingError, match='at least one order'):
        RouteObjective(data, [])
    with pytest.raises(SlottingError, match='warm start'):
        solve_route(data, obj, warm_start='magic')


@pytest.fixture(scope='module')
def tx(tmp_path_factory):
    d = tmp_path_factory.mktemp('routes')
    generate_instacart(d, n_orders=900, n_products=300, seed=4)
    return load_instacart(d)


def test_orders_for_sample(tx):
    store = Store.standard(7, 7)
    data = prepare_data(store, [int(s) for s in tx.lines['sku'].value_counts().index[:20]],
                        np.full(20, 0.1))
    every = orders_for(data, tx.lines, None)
    some = orders_for(data, tx.lines, 50, seed=1)
    assert len(some) == 50 and all(len(o) >= 1 for o in every)
    assert [o.tolist() for o in some] == [o.tolist() for o in orders_for(data, tx.lines, 50, 1)]
    with pytest.raises(SlottingError, match='sample'):
        orders_for(data, tx.lines, 0)


def test_pipeline_holdout_progress_and_determinism(tx):
    calls = []
    kw = dict(transactions=tx, rows=7, cols=7, route_moves=400, holdout='last-order')
    layout, report = run_pipeline(progress=lambda *a: calls.append(a), **kw)
    held = report['routes']['held_out']
    assert held['train_orders'] + held['held_out_orders'] == tx.n_orders
    assert set(held['route_mean']) == {'route', 'frequency', 'abc', 'random'}
    assert report['result']['route_objective'] == pytest.approx(
        report['routes']['train_route_mean']['route'])
    assert report['result']['extra']['route_start'] >= report['result']['route_objective']
    stages = list(dict.fromkeys(c[0] for c in calls))
    assert stages == ['load', 'mine', 'warm_start', 'anneal', 'layout']
    assert all(0.0 <= c[1] <= 1.0 for c in calls)
    again, _ = run_pipeline(**kw)
    assert again.hash == layout.hash
    with pytest.raises(SlottingError, match='holdout'):
        run_pipeline(holdout='first', **{k: v for k, v in kw.items() if k != 'holdout'})
    with pytest.raises(SlottingError, match='route_moves or route_time_limit'):
        run_pipeline(**{**kw, 'route_moves': 0})


def test_pair_weights_choice(tx):
    kw = dict(transactions=tx, rows=7, cols=7, route_moves=200)
    _, exact = run_pipeline(**kw)
    _, lift = run_pipeline(pair_weights='lift', **kw)
    assert exact['params']['pair_weights'] == 'support'
    assert exact['rules_role'].startswith("the analysts' view")
    assert lift['rules_role'].startswith("the warm start's pair term")
    assert lift['result']['extra']['route_start'] != exact['result']['extra']['route_start']
    with pytest.raises(SlottingError, match='pair weights'):
        run_pipeline(pair_weights='cosine', **kw)


def test_start_temperature_follows_the_typical_uphill_step_not_the_far_tail():
    """A few huge uphill deltas (far moves of fast movers) must not make the start hot."""
    import math

    deltas = iter([5, -3, 5, None, 5, 5, 4000, 6, 5, 0] * 20)
    t0 = start_temperature(lambda: next(deltas), 200)
    assert t0 == pytest.approx(5 / math.log(5.0))
    assert start_temperature(lambda: -1, 10) == 1.0  # nothing uphill: a neutral start
