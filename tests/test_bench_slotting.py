# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The slotting benchmark chooses its default method on validation, not on the test orders."""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'bench'))

import bench_slotting  # noqa: E402

from darkstore_sim.store import Store  # noqa: E402
from darkstore_slotting.generator import generate_instacart, GeneratorConfig  # noqa: E402
from darkstore_slotting.pipeline import split_last_order  # noqa: E402
from darkstore_slotting.transactions import load_instacart  # noqa: E402


@pytest.fixture(scope='module')
def train(tmp_path_factory: pytest.TempPathFactory):
    d = tmp_path_factory.mktemp('orders')
    generate_instacart(d, GeneratorConfig(n_orders=1500, n_products=300, seed=3))
    tr, _ = split_last_order(load_instacart(d))
    return tr


def _args(**kw: object) -> argparse.Namespace:
    base = dict(lam=1.0, top_k=10, time_limit=2.0, ilp_gap=0.02, moves=60, sample=150, seed=0,
                exact_max=8, min_support=0.01)
    base.update(kw)
    return argparse.Namespace(**base)


def test_selection_takes_the_shortest_validation_route_of_training_orders_only(train) -> None:
    store = Store.standard()
    sel = bench_slotting.select_method(store, train, _args())
    fit, val = split_last_order(train)
    assert sel['fit_orders'] == fit.n_orders and sel['validation_orders'] == val.n_orders
    assert fit.n_orders + val.n_orders == train.n_orders
    routes = sel['validation_route']
    assert set(routes) == set(bench_slotting.CANDIDATES)
    assert routes[sel['chosen']] == min(routes.values())
    assert set(sel['paired_vs_chosen']) == set(routes) - {sel['chosen']}
    assert all(v['mean'] >= 0 for v in sel['paired_vs_chosen'].values())
    # the validation orders are scored by the route they would walk: recompute one candidate
    data, _, _, layouts, _ = bench_slotting._fit(store, fit, _args())
    score = bench_slotting._scorer(data, val)
    assert score.mean(layouts['ilp_swap']) == pytest.approx(routes['ilp_swap'])
    assert np.isfinite(list(routes.values())).all()



def test_paired_interval_separates_a_real_difference_from_noise() -> None:
    rng = np.random.default_rng(1)
    noise = rng.normal(0.0, 1.0, 2000)
    tied = bench_slotting.paired_interval(noise)
    assert tied['ci95'][0] < 0 < tied['ci95'][1] and not tied['excludes_zero']
    worse = bench_slotting.paired_interval(noise + 0.5)
    assert worse['excludes_zero'] and worse['ci95'][0] > 0
    assert worse['mean'] == pytest.approx(noise.mean() + 0.5)


def test_the_readme_names_the_nodes_real_default_method() -> None:
    import summarize

    from darkstore_slotting.pipeline import SlottingParams

    assert summarize.SLOTTING_NODE_DEFAULT == SlottingParams().method
