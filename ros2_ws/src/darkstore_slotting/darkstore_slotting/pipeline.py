# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The slotting pipeline: transactions → velocity → affinity → optimisation → layout.

:func:`run_pipeline` is the entry point of the slotting node and of
``darkstore slot``: it loads and validates the transactions (or generates a
synthetic Instacart-format set when no data is given), slots the top-N SKUs by
frequency (N defaults to the number of slots), and returns the
:class:`~darkstore_sim.layout.Layout` with a JSON-serialisable report.
:func:`split_last_order` is the train / held-out split: with
``holdout='last-order'`` the pipeline slots on the training orders only and
reports every layout's mean route on the held-out ones.

``progress(stage, share, best_objective)`` (optional) is called as the stages
advance: ``'load'``, ``'mine'``, ``'warm_start'``, ``'anneal'``, ``'facings'`` (when
spare slots become extra faces; ``best_objective`` the best mean training
route so far, ``nan`` before there is one), ``'layout'``.

Facings: with fewer SKUs than slots (``n_skus``, or ``extra_faces`` trimming the
stock) the route method turns the spare slots into extra faces of the SKUs
whose routes they shorten most; the layout lists a SKU in each of its slots.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from pathlib import Path
import tempfile
import time
from typing import Any, Callable

import numpy as np
import pandas as pd

from darkstore_sim.layout import Layout, load_layout, SkuInfo
from darkstore_sim.store import Store, StoreGeometryError
from darkstore_slotting.affinity import association_table, lift_weighted_matrix, support_matrix
from darkstore_slotting.baselines import abc_slotting, frequency_slotting, random_slotting
from darkstore_slotting.generator import generate_instacart, GeneratorConfig
from darkstore_slotting.optimizer import ILP_GAP, solve_ilp
from darkstore_slotting.problem import (
    make_result,
    prepare_data,
    SlottingData,
    SlottingError,
    SlottingResult,
)
from darkstore_slotting.reslot import reslot, stock_shares
from darkstore_slotting.route_search import (
    orders_for,
    Progress,
    RouteObjective,
    solve_route,
    WARM_STARTS,
)
from darkstore_slotting.transactions import FORMATS, load_transactions, Transactions
from darkstore_slotting.velocity import (
    abc_classes,
    AbcThresholds,
    class_counts,
    sku_ranking,
    top_skus,
    VelocityError,
)

METHODS = ('route', 'ilp_swap', 'ilp', 'frequency', 'abc', 'random')
HOLDOUTS = ('none', 'last-order')
PAIR_WEIGHTS = ('lift', 'support')


@dataclass
class SlottingParams:
    """Parameters of :func:`run_pipeline` (the slotting node's ROS parameters).

    Attributes:
        data: data directory (``instacart``) or file/directory (``csv``);
            ``None`` or ``''`` generates synthetic data.
        fmt: ``'instacart'`` or ``'csv'``.
        n_skus: SKUs to slot (the most frequent); ``0``/``None`` = number of slots.
        rows: store rows (``Store.standard``).
        cols: store columns.
        cross_aisle_every: cross aisle spacing of the standard store (0 = none).
        lam: weight of the pair-affinity term.
        top_k: affine pairs in the ILP (the swap search uses all).
        time_limit: HiGHS time limit in seconds: a safety cap. The ILP stops at
            ``ilp_gap``, a point of HiGHS's deterministic search (one thread), so the
            same data give the same layout on any machine unless this cap stops it
            first (the report's ``solver_status`` then says "Time limit reached").
        ilp_gap: relative gap of the pair surrogate at which HiGHS stops (``ilp``,
            ``ilp_swap``, warm start ``ilp``): the ILP's deterministic work limit.
        swap: run the swap local search after the ILP.
        swap_time_limit: seconds for the swap search.
        max_variables: SKU × slot variables above which candidate slots are restricted.
        method: one of :data:`METHODS` (``'route'``: warm start on the pair model, then
            simulated annealing on the mean optimal pick route of training orders).
        holdout: ``'none'`` (slot on every order) or ``'last-order'`` (slot on all but
            each user's last order, report routes on those held out).
        route_sample: training orders in the route objective (seeded sample).
        route_moves: annealing moves (the deterministic work limit; 0 = none).
        route_time_limit: annealing seconds (0 = none; then the layout depends on speed).
        route_exact_max: orders up to this many slots are routed exactly (Held-Karp),
            larger ones by nearest neighbour.
        warm_start: starting layout of ``'route'``: one of ``swap``, ``ilp``, ``frequency``.
        pair_weights: pair term of the route method's warm start: ``'support'`` (the
            exact pair supports; the default: with the station → station route
            ``bench/bench_slotting.py`` measured shorter held-out routes with them, for
            the warm start and after the route search) or ``'lift'`` (the Apriori
            rules' support x lift, :func:`~darkstore_slotting.affinity.lift_weighted_matrix`).
            With ``'support'`` the mined rules are the analysts' view in the report.
        current_layout: ``layout.json`` of the store as it stands: re-slot it (same SKUs,
            their frequencies from the log) within ``move_budget`` SKU moves instead of
            slotting from scratch; the result's method is ``'reslot'``.
        move_budget: most SKUs that may change slot when re-slotting.
        extra_faces: slots that may hold a second (or further) face of a SKU, method
            ``'route'`` only: ``-1`` (default) every slot left over when fewer SKUs than
            slots are stocked; ``k >= 0`` at most ``k``, and with ``n_skus`` unset the
            stock is trimmed to ``slots - k`` SKUs to make room for them.
        max_faces: most slots one SKU may take.
        facing_moves: annealing moves of the facings phase (0 = ``route_moves``).
        seed: seed of the generator and the random / ABC baselines.
        abc_a: cumulative share threshold of class A.
        abc_b: cumulative share threshold of class B.
        min_support: Apriori minimum support of the reported rules.
        report_pairs: pairs and rules listed in the report.
        generate_orders: orders of the synthetic data.
        generate_products: catalogue size of the synthetic data.
    """

    data: str | None = None
    fmt: str = 'instacart'
    n_skus: int | None = None
    rows: int = 13
    cols: int = 13
    cross_aisle_every: int = 0
    lam: float = 1.0
    top_k: int = 30
    time_limit: float = 120.0
    ilp_gap: float = ILP_GAP
    swap: bool = True
    swap_time_limit: float = 60.0
    max_variables: int = 60_000
    method: str = 'route'
    holdout: str = 'none'
    route_sample: int = 2000
    route_moves: int = 5000
    route_time_limit: float = 0.0
    route_exact_max: int = 10
    warm_start: str = 'swap'
    pair_weights: str = 'support'
    current_layout: str | None = None
    move_budget: int = 10
    extra_faces: int = -1
    max_faces: int = 4
    facing_moves: int = 0
    seed: int = 0
    abc_a: float = 0.80
    abc_b: float = 0.95
    min_support: float = 0.005
    report_pairs: int = 10
    generate_orders: int = 5000
    generate_products: int = 2000

    def check(self) -> None:
        """Raise :class:`SlottingError` for a bad parameter."""
        if self.fmt not in FORMATS:
            raise SlottingError(f'unknown format {self.fmt!r}, expected one of '
                                f'{", ".join(FORMATS)}')
        if self.method not in METHODS:
            raise SlottingError(f'unknown method {self.method!r}, expected one of '
                                f'{", ".join(METHODS)}')
        if self.holdout not in HOLDOUTS:
            raise SlottingError(f'unknown holdout {self.holdout!r}, expected one of '
                                f'{", ".join(HOLDOUTS)}')
        if self.warm_start not in WARM_STARTS:
            raise SlottingError(f'unknown warm start {self.warm_start!r}, expected one of '
                                f'{", ".join(WARM_STARTS)}')
        if self.route_sample < 1:
            raise SlottingError(f'route_sample must be >= 1, got {self.route_sample}')
        if self.route_moves < 0 or self.route_time_limit < 0:
            raise SlottingError('route_moves and route_time_limit must be >= 0')
        if self.method == 'route' and not (self.route_moves or self.route_time_limit):
            raise SlottingError('the route search needs route_moves or route_time_limit')
        if not 1 <= self.route_exact_max <= 16:
            raise SlottingError(f'route_exact_max must be in [1, 16], got '
                                f'{self.route_exact_max}')
        if self.pair_weights not in PAIR_WEIGHTS:
            raise SlottingError(f'unknown pair weights {self.pair_weights!r}, expected one of '
                                f'{", ".join(PAIR_WEIGHTS)}')
        if self.move_budget < 0:
            raise SlottingError(f'move_budget must be >= 0, got {self.move_budget}')
        if self.extra_faces < -1:
            raise SlottingError(f'extra_faces must be -1 (every spare slot) or >= 0, got '
                                f'{self.extra_faces}')
        if self.max_faces < 1:
            raise SlottingError(f'max_faces must be >= 1, got {self.max_faces}')
        if self.facing_moves < 0:
            raise SlottingError(f'facing_moves must be >= 0, got {self.facing_moves}')
        if self.extra_faces > 0 and self.method != 'route':
            raise SlottingError(f'extra_faces needs method route (got {self.method!r}): only '
                                f'the route search places facings')
        if self.n_skus is not None and self.n_skus < 0:
            raise SlottingError(f'n_skus must be >= 0, got {self.n_skus}')
        if self.lam < 0 or not np.isfinite(self.lam):
            raise SlottingError(f'lambda must be a finite number >= 0, got {self.lam}')
        if self.top_k < 0:
            raise SlottingError(f'top_k must be >= 0, got {self.top_k}')
        if not 0 <= self.ilp_gap < 1:
            raise SlottingError(f'ilp_gap must be in [0, 1), got {self.ilp_gap}')
        if self.time_limit <= 0 or self.swap_time_limit <= 0:
            raise SlottingError('time limits must be positive')
        if not 0 < self.min_support <= 1:
            raise SlottingError(f'min_support must be in (0, 1], got {self.min_support}')
        if self.generate_orders < 1 or self.generate_products < 1:
            raise SlottingError('generate_orders and generate_products must be >= 1')


def build_store(params: SlottingParams) -> Store:
    """Return ``Store.standard(rows, cols, cross_aisle_every)``; errors as SlottingError."""
    try:
        return Store.standard(params.rows, params.cols,
                              cross_aisle_every=params.cross_aisle_every)
    except StoreGeometryError as exc:
        raise SlottingError(f'store: {exc}') from None


def split_last_order(tx: Transactions) -> tuple[Transactions, Transactions]:
    """Split by each user's last order: ``(train, held_out)``.

    The held-out set is, per user, the order with the highest ``order_number``
    (all its lines); training is every other order. Lines are never split at
    random, so no order is in both.
    """
    lines = tx.lines
    if len(lines) == 0:
        raise SlottingError('the transaction log is empty: nothing to split')
    last = lines.groupby('user_id', sort=False)['order_number'].transform('max')
    held = (lines['order_number'] == last).to_numpy()
    return tx.subset(~held), tx.subset(held)


def slotting_inputs(store: Store, lines: pd.DataFrame, n_skus: int | None,
                    thresholds: AbcThresholds, names: dict[int, str] | None = None,
                    skus: list[int] | None = None) -> tuple[SlottingData, pd.DataFrame]:
    """Return the optimiser data and the ABC ranking of the top-``n_skus`` SKUs of ``lines``.

    The top SKUs by lines are the stock choice that fills the most order lines
    (:func:`~darkstore_slotting.reslot.choose_stock`); ``skus`` given instead
    fixes the SKU set (a re-slot keeps the stock).
    """
    if len(lines) == 0:
        raise SlottingError('the transaction log is empty: no order lines to slot')
    n = n_skus or len(store.slots)
    try:
        if skus is None:
            skus = top_skus(lines, n)
        ranking = sku_ranking(lines, skus, names=names, thresholds=thresholds)
    except VelocityError as exc:
        raise SlottingError(str(exc)) from None
    skus = ranking['sku'].astype(int).tolist()
    data = prepare_data(store, skus, ranking['frequency'].to_numpy(),
                        support_matrix(lines, skus))
    return data, ranking


def run_method(data: SlottingData, ranking: pd.DataFrame, params: SlottingParams,
               route: RouteObjective | None = None, progress: Progress | None = None,
               lines: pd.DataFrame | None = None) -> SlottingResult:
    """Run ``params.method`` on ``data`` (objectives with ``params.lam``).

    ``'route'`` needs ``route``, the route objective over training orders, and
    with ``pair_weights='lift'`` the training ``lines`` for the Apriori rules.
    """
    m = params.method
    if m == 'route':
        if route is None:
            raise SlottingError("method 'route' needs the route objective of training orders")
        warm = None
        if params.pair_weights == 'lift':
            if lines is None:
                raise SlottingError("pair_weights 'lift' needs the training order lines")
            warm = prepare_data(data.store, data.skus, data.freq,
                                lift_weighted_matrix(lines, data.skus, params.min_support),
                                capacity=data.capacity)
        spare = data.n_slots - data.n_skus
        extra = spare if params.extra_faces < 0 else min(params.extra_faces, spare)
        return solve_route(data, route, lam=params.lam, warm_start=params.warm_start,
                           warm_data=warm, extra_faces=extra, max_faces=params.max_faces,
                           facing_moves=params.facing_moves or None,
                           moves=params.route_moves or None, seed=params.seed,
                           time_limit=params.route_time_limit or None, progress=progress,
                           top_k=params.top_k, ilp_time_limit=params.time_limit,
                           rel_gap=params.ilp_gap,
                           max_variables=params.max_variables)
    if m in ('ilp_swap', 'ilp'):
        return solve_ilp(data, lam=params.lam, top_k=params.top_k,
                         time_limit=params.time_limit, rel_gap=params.ilp_gap,
                         swap=(m == 'ilp_swap' and params.swap),
                         swap_time_limit=params.swap_time_limit,
                         max_variables=params.max_variables)
    if m == 'frequency':
        return frequency_slotting(data, lam=params.lam)
    if m == 'abc':
        return abc_slotting(data, abc_classes(ranking), seed=params.seed, lam=params.lam)
    return random_slotting(data, seed=params.seed, lam=params.lam)


def build_layout(data: SlottingData, result: SlottingResult, ranking: pd.DataFrame,
                 objective: dict[str, Any] | None = None) -> Layout:
    """Return the :class:`Layout` of ``result``; names, classes, frequencies from ``ranking``."""
    info = {int(r.sku): SkuInfo(sku=int(r.sku), name=str(r.name), abc=str(r.abc),
                                frequency=float(r.frequency))
            for r in ranking.itertuples(index=False)}
    assignment = {slot: info[sku] for slot, sku in result.assignment.items()}
    return Layout(data.store, assignment, method=result.method,
                  objective=objective if objective is not None else _objective(result))


def _objective(result: SlottingResult) -> dict[str, Any]:
    # No timings: the layout's content hash must not depend on machine speed.
    keep = ('lam', 'objective', 'objective_linear', 'objective_pair', 'objective_ilp',
            'model_objective', 'bound', 'gap', 'solver_status', 'proven_optimal', 'n_pairs',
            'n_pairs_full', 'route_objective')
    d = result.to_dict()
    return {k: d[k] for k in keep}


def _generate(params: SlottingParams, out: Path) -> Transactions:
    cfg = GeneratorConfig(n_orders=params.generate_orders, n_products=params.generate_products,
                          seed=params.seed)
    generate_instacart(out, cfg)
    return load_transactions(out, 'instacart')


def run_pipeline(params: SlottingParams | None = None, *, transactions: Transactions | None
                 = None, store: Store | None = None, progress: Progress | None = None,
                 **overrides: Any) -> tuple[Layout, dict[str, Any]]:
    """Run the whole slotting chain; return ``(layout, report)``.

    Args:
        params: the parameters (default :class:`SlottingParams`).
        transactions: already loaded transactions (then ``params.data`` is unused).
        store: the geometry (default ``Store.standard(params.rows, params.cols, ...)``).
        progress: ``progress(stage, share, best_objective)`` callback (module docstring).
        overrides: field values replacing those of ``params``.

    Raises :class:`SlottingError` (a ``ValueError``) or
    :class:`~darkstore_slotting.transactions.TransactionError` with the reason.
    """
    t_start = time.perf_counter()
    params = params or SlottingParams()
    if overrides:
        names = {f.name for f in fields(SlottingParams)}
        bad = sorted(set(overrides) - names)
        if bad:
            raise SlottingError(f'unknown slotting parameter {bad[0]!r}')
        params = SlottingParams(**{**asdict(params), **overrides})
    params.check()
    store = store or build_store(params)
    times: dict[str, float] = {}
    say: Callable[[str, float, float], None] = progress or (lambda *_: None)
    nan = float('nan')
    say('load', 0.0, nan)

    t0 = time.perf_counter()
    generated = False
    if transactions is None:
        if params.data:
            transactions = load_transactions(params.data, params.fmt)
        else:
            generated = True
            with tempfile.TemporaryDirectory(prefix='darkstore_slot_') as tmp:
                transactions = _generate(params, Path(tmp))
                transactions.source = (f'generated ({params.generate_orders} orders, '
                                       f'{params.generate_products} products, '
                                       f'seed {params.seed})')
    times['load_s'] = time.perf_counter() - t0
    if len(transactions.lines) == 0:
        raise SlottingError(f'the transaction log is empty: no valid order lines in '
                            f'{transactions.source or "the data"}')
    held: Transactions | None = None
    train = transactions
    if params.holdout == 'last-order':
        train, held = split_last_order(transactions)
        if len(train.lines) == 0:
            raise SlottingError('holdout last-order leaves no training orders: every user '
                                'has a single order')
    lines = train.lines
    say('load', 1.0, nan)
    say('mine', 0.0, nan)

    t0 = time.perf_counter()
    try:
        thresholds = AbcThresholds(params.abc_a, params.abc_b)
    except VelocityError as exc:
        raise SlottingError(str(exc)) from None
    current = None
    if params.current_layout:
        current = load_layout(params.current_layout)
        if current.store != store:
            raise SlottingError(f'the current layout {params.current_layout} is for '
                                f'{current.store!r}, not {store!r}')
        if not current.assignment:
            raise SlottingError(f'the current layout {params.current_layout} stores no SKU')
        data, ranking = slotting_inputs(store, lines, None, thresholds, transactions.names(),
                                        skus=current.skus)
    else:
        n_skus = params.n_skus
        if not n_skus and params.method == 'route' and params.extra_faces > 0:
            n_skus = len(store.slots) - params.extra_faces  # trim the stock for the facings
            if n_skus < 1:
                raise SlottingError(f'extra_faces {params.extra_faces} leaves no slot for '
                                    f'a SKU: the store has {len(store.slots)} slots')
        data, ranking = slotting_inputs(store, lines, n_skus, thresholds,
                                        transactions.names())
    times['velocity_affinity_s'] = time.perf_counter() - t0

    t0 = time.perf_counter()
    rules = association_table(lines, data.skus, params.min_support,
                              limit=params.report_pairs)
    times['apriori_s'] = time.perf_counter() - t0
    say('mine', 1.0, nan)

    t0 = time.perf_counter()
    route = RouteObjective(data, orders_for(data, lines, params.route_sample, params.seed),
                           exact_max=params.route_exact_max)
    times['route_objective_s'] = time.perf_counter() - t0
    t0 = time.perf_counter()
    if current is not None:
        if current.has_facings:
            raise SlottingError(f'the current layout {params.current_layout} gives some SKUs '
                                f'several facings; re-slotting with a move budget keeps one '
                                f'slot per SKU and cannot start from it')
        result = _reslot(data, route, current, params, progress)
    else:
        result = run_method(data, ranking, params, route=route, progress=progress,
                            lines=lines)
    times['optimise_s'] = time.perf_counter() - t0
    others = {
        'frequency': frequency_slotting(data, lam=params.lam),
        'abc': abc_slotting(data, abc_classes(ranking), seed=params.seed, lam=params.lam),
        'random': random_slotting(data, seed=params.seed, lam=params.lam),
    }
    baselines = {k: r.objective for k, r in others.items()}
    say('layout', 0.0, result.route_objective if result.route_objective is not None else nan)
    layout = build_layout(data, result, ranking)
    everyone = {result.method: result, **{k: r for k, r in others.items()
                                          if k != result.method}}
    routes = {'sample_orders': route.n_orders,
              'orders_nearest_neighbour': route.n_heuristic,
              'exact_max': route.routes.exact_max,
              'start': [list(c) for c in route.routes.start],
              'end': [list(c) for c in route.routes.end],
              'ends': 'a route starts at a station and ends at the nearest station',
              'train_route_mean': {k: route.mean(_positions(data, r))
                                   for k, r in everyone.items()}}
    if held is not None:
        held_route = RouteObjective(data, orders_for(data, held.lines, None),
                                    exact_max=params.route_exact_max)
        routes['held_out'] = {
            'split': 'last-order', 'train_orders': train.n_orders,
            'held_out_orders': held.n_orders, 'held_out_orders_routed': held_route.n_orders,
            'orders_nearest_neighbour': held_route.n_heuristic,
            'route_mean': {k: held_route.mean(_positions(data, r))
                           for k, r in everyone.items()}}
    times['total_s'] = time.perf_counter() - t_start
    say('layout', 1.0, result.route_objective if result.route_objective is not None else nan)

    names = transactions.names()
    iu, ju = np.triu_indices(data.n_skus, k=1)
    sup = data.support[iu, ju]
    order = np.lexsort((np.arange(len(sup)), -sup))[:params.report_pairs]
    top_pairs = [{'a': data.skus[iu[k]], 'b': data.skus[ju[k]],
                  'name_a': names.get(data.skus[iu[k]], ''),
                  'name_b': names.get(data.skus[ju[k]], ''), 'support': float(sup[k])}
                 for k in order if sup[k] > 0]
    n_lines_slotted = int(ranking['count'].sum())
    line_share, order_share = stock_shares(lines, data.skus)
    report: dict[str, Any] = {
        'data': {'source': transactions.source, 'generated': generated,
                 'format': 'instacart' if generated else params.fmt,
                 'orders': transactions.n_orders, 'lines': transactions.n_lines,
                 'skus_in_log': int(lines['sku'].nunique())},
        'validation': transactions.report.to_dict(),
        'store': {'rows': store.rows, 'cols': store.cols, 'slots': len(store.slots),
                  'depot': list(store.depot)},
        'skus': {'slotted': data.n_skus, 'requested': params.n_skus or len(store.slots),
                 'line_coverage': n_lines_slotted / max(1, transactions.n_lines)},
        'stock': {'catalogue': int(lines['sku'].nunique()), 'stocked': data.n_skus,
                  'line_share': line_share, 'whole_order_share': order_share,
                  'scope': 'training orders'},
        'facings': {'extra_faces': (sum(len(v) - 1 for v in result.facings.values())
                                    if result.facings else 0),
                    'skus_with_extra_faces': (sorted(k for k, v in result.facings.items()
                                                     if len(v) > 1)
                                              if result.facings else []),
                    'route_one_face': result.extra.get('route_one_face'),
                    'route': result.route_objective},
        'abc': {'thresholds': {'A': thresholds.a, 'B': thresholds.b},
                'scope': 'slotted SKUs', 'counts': class_counts(ranking),
                'ranking': [{k: (v.item() if hasattr(v, 'item') else v) for k, v in row.items()}
                            for row in ranking.to_dict(orient='records')]},
        'top_pairs': top_pairs,
        'rules_role': ("the analysts' view: the optimiser uses the exact pair supports"
                       if params.pair_weights == 'support' or params.method != 'route' else
                       "the warm start's pair term (support x lift); the route search "
                       "then minimises the route itself"),
        'rules': [{'antecedents': sorted(int(i) for i in r.antecedents),
                   'consequents': sorted(int(i) for i in r.consequents),
                   'support': float(r.support), 'confidence': float(r.confidence),
                   'lift': float(r.lift)} for r in rules.itertuples(index=False)],
        'method': result.method,
        'solver': {'status': result.solver_status, 'proven_optimal': result.proven_optimal,
                   'model_objective': result.model_objective, 'bound': result.bound,
                   'gap': result.gap, 'time_s': result.time_solve_s,
                   'restricted': result.restricted,
                   'pulp_status': result.extra.get('pulp_status')},
        'objective': {'lam': params.lam, 'total': result.objective,
                      'linear': result.objective_linear, 'pair': result.objective_pair,
                      'ilp': result.objective_ilp, 'baselines': baselines},
        'result': result.to_dict(),
        'routes': routes,
        'times': times,
        'params': asdict(params),
        'layout_hash': layout.hash,
    }
    return layout, report



def _positions(data: SlottingData, result: SlottingResult) -> np.ndarray:
    """SKU index → slot (1-D), or → every facing (2-D, ``-1`` padding) with facings."""
    if not result.facings:
        return np.array([result.sku_slot[s] for s in data.skus], dtype=np.int64)
    depth = max(len(v) for v in result.facings.values())
    out = np.full((data.n_skus, depth), -1, dtype=np.int64)
    for i, s in enumerate(data.skus):
        slots = result.facings[s]
        out[i, :len(slots)] = slots
    return out


def _reslot(data: SlottingData, route: RouteObjective, current: Layout,
            params: SlottingParams, progress: Progress | None) -> SlottingResult:
    """Re-slot ``current`` within ``params.move_budget`` moves on the route objective."""
    t0 = time.perf_counter()
    if progress is not None:
        progress('anneal', 0.0, float('nan'))
    start = np.array([current.sku_slot[s] for s in data.skus], dtype=np.int64)
    out = reslot(route, start, params.move_budget, moves=params.route_moves or 5000,
                 seed=params.seed)
    if progress is not None:
        progress('anneal', 1.0, out.route)
    res = make_result(data, 'reslot', out.slot_of, params.lam, route_objective=out.route,
                      extra={'move_budget': params.move_budget, 'moves_used': out.moves,
                             'route_current': out.route_current,
                             'route_target': out.route_target,
                             'moves_target': out.moves_target,
                             'saved_per_move': out.saved_per_move,
                             'steps': [{'moves': st.moves, 'route': st.route,
                                        'moved': st.moved} for st in out.steps]})
    res.time_total_s = time.perf_counter() - t0
    return res
