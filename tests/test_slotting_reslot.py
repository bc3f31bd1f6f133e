# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Stock choice (catalogue larger than the shelves) and re-slotting with a move budget."""

import numpy as np
import pandas as pd
import pytest

from darkstore_sim.store import Store
from darkstore_slotting.baselines import random_slotting
from darkstore_slotting.problem import prepare_data, SlottingError
from darkstore_slotting.reslot import choose_stock, reslot, stock_shares
from darkstore_slotting.route_search import RouteObjective


def test_stock_choice_shares_by_hand():
    lines = pd.DataFrame({'order_id': [1, 1, 2, 3, 3, 3, 4],
                          'sku': [10, 11, 10, 10, 12, 13, 11]})
    choice = choose_stock(lines, 2)
    assert choice.skus == [10, 11] and choice.catalogue == 4
    assert choice.line_share == pytest.approx(5 / 7)
    assert choice.order_share == pytest.approx(3 / 4)      # orders 1, 2, 4
    assert stock_shares(lines, [12, 13]) == pytest.approx((2 / 7, 0.0))
    best = max(stock_shares(lines, [a, b])[0] for a in range(10, 14) for b in range(a + 1, 14))
    assert choice.line_share == pytest.approx(best)
    with pytest.raises(SlottingError, match='at least one place'):
        choose_stock(lines, 0)


@pytest.fixture(scope='module')
def problem():
    store = Store.standard(7, 7)
    rng = np.random.default_rng(2)
    n = 18
    orders = [rng.choice(n, rng.integers(1, 5), replace=False, p=np.linspace(2, 1, n) /
                         np.linspace(2, 1, n).sum()) for _ in range(300)]
    data = prepare_data(store, list(range(n)), np.full(n, 0.1))
    current = np.array([random_slotting(data, seed=3).sku_slot[s] for s in range(n)])
    return RouteObjective(data, orders), current


def test_reslot_respects_the_budget_and_never_worsens(problem):
    obj, current = problem
    out = reslot(obj, current, budget=6, moves=1500, seed=1)
    assert out.moves <= 6 and int((out.slot_of != current).sum()) == out.moves
    routes = [s.route for s in out.steps]
    assert all(b < a for a, b in zip(routes, routes[1:]))
    assert out.route == pytest.approx(obj.mean(out.slot_of)) == pytest.approx(routes[-1])
    assert out.route < out.route_current and out.saved_per_move > 0
    assert out.route_target <= out.route_current
    wide = reslot(obj, current, budget=100, moves=1500, seed=1)
    assert wide.route <= out.route
    none = reslot(obj, current, budget=0, moves=1500, seed=1)
    assert none.moves == 0 and np.array_equal(none.slot_of, current)
    with pytest.raises(SlottingError, match='budget'):
        reslot(obj, current, budget=-1)


def test_pipeline_reslot_and_stock(tmp_path):
    from darkstore_slotting.generator import generate_instacart
    from darkstore_slotting.pipeline import run_pipeline
    from darkstore_slotting.transactions import load_instacart

    generate_instacart(tmp_path / 'd', n_orders=800, n_products=200, seed=6)
    tx = load_instacart(tmp_path / 'd')
    kw = dict(transactions=tx, rows=7, cols=7, route_moves=300)
    first, report = run_pipeline(**kw)
    assert 0 < report['stock']['whole_order_share'] < report['stock']['line_share'] < 1
    path = first.save(tmp_path / 'current.json')
    again, rep2 = run_pipeline(current_layout=str(path), move_budget=3, method='frequency',
                               **{**kw, 'seed': 1})
    ex = rep2['result']['extra']
    assert again.method == 'reslot' and ex['moves_used'] <= 3
    assert sorted(again.sku_slot) == sorted(first.sku_slot)
    moved = sum(again.sku_slot[s] != first.sku_slot[s] for s in first.sku_slot)
    assert moved == ex['moves_used']
    assert rep2['result']['route_objective'] <= ex['route_current']
    with pytest.raises(SlottingError, match='is for'):
        run_pipeline(current_layout=str(path), **{**kw, 'rows': 10})
