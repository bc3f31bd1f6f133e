# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Slotting benchmark: held-out pick routes against the clairvoyant bound; speed; mining.

Writes ``bench/results/slotting.json``.

Quality: Instacart-format data (``--data DIR``, or generated orders with
co-purchase bundles) is split by each user's last order (held out); every
method slots the top-N SKUs of the training orders (N = the store's slots) and
is scored by the mean optimal route station → items → nearest station (the
store's packing stations, as the fleet sim drops pick-lists there) over the held-out
orders with at least two slotted items (exact Held-Karp,
:mod:`darkstore_slotting.routes`, equal to ``darkstore_sim.routers.optimal_length``;
orders above 12 slotted items by nearest neighbour, counted). The
*clairvoyant bound* slots the same SKUs with the held-out orders themselves
(their frequencies and pairs for the warm start, their routes for the
annealing, the same work) and is scored on them: what a layout could reach
had it known the future. Every method is reported as a ratio to it. The
Apriori comparison runs the same route search from a warm start whose pair
term is the lift-weighted Apriori rules instead of the exact pair supports.

*The default method is chosen on validation, not on the held-out orders*
(:func:`select_method`): each user's last training order is a validation
order; every candidate of :data:`CANDIDATES` is fitted on the other training
orders and scored on those; the shortest mean validation route wins (the rule
was fixed before it ran). Each candidate's paired difference to the chosen one,
per validation order, comes with a 95 % bootstrap interval
(:func:`paired_interval`). The lift-weighted Apriori rules replace the exact pair
supports only if the route search with them is shorter on validation with its
interval below zero. The chosen method, refitted on all training orders, is the
held-out figure of the README.
*Reachability* of the "15 % shorter than ABC" aim: the ABC baseline over
several seeds (it is random within a class) and the clairvoyant bound with
three times the work, i.e. how far below ABC any layout of these SKUs got.

Facings: the stock trimmed to ``slots - k`` SKUs (k = ``--facing-spares``);
the route search (``moves`` moves) is followed either by ``facing_moves``
more moves with one face per SKU or by ``facing_moves`` moves of the facings
phase (the k spare slots become extra faces), the same work; both are scored
on the same held-out orders (with the trimmed stock), beside the share of
held-out order lines and whole orders the trimmed stock fills (the full stock
with one face each is the quality table's route search).

Speed: the route method (warm start + annealing with a move limit) for 300
and 1,000 SKUs on 30 x 30 and 42 x 42 stores; with ``--full-scale`` the mining
pipeline at Instacart scale (3.2 M orders, ~32 M lines, generated in a
temporary directory) in a child process, with its wall time and peak RSS.

Usage: ``python bench/bench_slotting.py [--data DIR] [--full-scale] [--orders N] ...``
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import resource
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
for _pkg in ('darkstore_sim', 'darkstore_slotting'):
    _src = str(ROOT / 'ros2_ws' / 'src' / _pkg)
    if _src not in sys.path:
        sys.path.insert(0, _src)

import numpy as np  # noqa: E402

from darkstore_sim.store import Store  # noqa: E402
from darkstore_slotting.affinity import (  # noqa: E402
    association_table,
    lift_weighted_matrix,
    support_matrix,
)
from darkstore_slotting.baselines import (  # noqa: E402
    abc_slotting,
    frequency_positions,
    frequency_slotting,
    random_slotting,
)
from darkstore_slotting.generator import generate_instacart, GeneratorConfig  # noqa: E402
from darkstore_slotting.optimizer import (  # noqa: E402
    build_model,
    extract_assignment,
    ILP_GAP,
    solve_ilp,
    solve_model,
)
from darkstore_slotting.pipeline import slotting_inputs, split_last_order  # noqa: E402
from darkstore_slotting.problem import evaluate, prepare_data, SlottingData  # noqa: E402
from darkstore_slotting.reslot import reslot, stock_shares  # noqa: E402
from darkstore_slotting.route_search import (  # noqa: E402
    anneal,
    anneal_facings,
    orders_for,
    RouteObjective,
)
from darkstore_slotting.swap import swap_local_search  # noqa: E402
from darkstore_slotting.transactions import load_instacart, load_transactions, Transactions  # noqa: E402
from darkstore_slotting.velocity import (  # noqa: E402
    abc_classes,
    AbcThresholds,
    sku_ranking,
    top_skus,
)
from training.results_io import write_result  # noqa: E402

EXACT_MAX = 12


def peak_rss_mb() -> float:
    """Peak resident set size of this process in MiB (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _load(args: argparse.Namespace, orders: int, products: int, **gen: object
          ) -> Transactions:
    if args.data:
        return load_transactions(args.data, args.format)
    with tempfile.TemporaryDirectory(prefix='bench_slot_') as tmp:
        generate_instacart(tmp, GeneratorConfig(n_orders=orders, n_products=products,
                                                seed=args.seed, **gen))
        return load_instacart(tmp)


def _positions(data: SlottingData, sku_slot: dict[int, int]) -> np.ndarray:
    return np.array([sku_slot[s] for s in data.skus], dtype=np.int64)


def _route(data: SlottingData, objective: RouteObjective, start: np.ndarray,
           args: argparse.Namespace) -> tuple[np.ndarray, dict]:
    out = anneal(objective, start, moves=args.moves, seed=args.seed)
    return out.slot_of, {'train_route_start': out.start_objective,
                         'train_route': out.objective, 'moves': out.moves,
                         'accepted': out.accepted, 'anneal_s': out.time_s}


CANDIDATES = ('ilp_swap', 'route', 'route_ilp', 'route_lift')
"""The methods the validation split chooses among (the node's ``method`` / ``warm_start`` /
``pair_weights``): ILP + swap; the route search from the swap, the ILP + swap and the
lift-weighted swap warm starts."""


def _fit(store: Store, train: Transactions, args: argparse.Namespace
         ) -> tuple[SlottingData, 'object', RouteObjective, dict[str, np.ndarray], dict]:
    """Every layout of the quality table, fitted on ``train`` only."""
    lam = args.lam
    data, ranking = slotting_inputs(store, train.lines, None, AbcThresholds(), train.names())
    train_obj = RouteObjective(data, orders_for(data, train.lines, args.sample, args.seed),
                               exact_max=args.exact_max)
    layouts: dict[str, np.ndarray] = {}
    info: dict[str, dict] = {}
    for name, res in (('random', random_slotting(data, seed=args.seed, lam=lam)),
                      ('abc', abc_slotting(data, abc_classes(ranking), seed=args.seed,
                                           lam=lam)),
                      ('frequency', frequency_slotting(data, lam=lam))):
        layouts[name] = _positions(data, res.sku_slot)
    ilp = solve_ilp(data, lam=lam, top_k=args.top_k, time_limit=args.time_limit, swap=False,
                    rel_gap=args.ilp_gap)
    layouts['ilp'] = _positions(data, ilp.sku_slot)
    info['ilp'] = {'solver_status': ilp.solver_status, 'gap': ilp.gap, 'bound': ilp.bound,
                   'solve_s': ilp.time_solve_s,
                   'n_pairs_model': ilp.n_pairs, 'n_pairs_full': ilp.n_pairs_full,
                   'note': 'bound and gap of the top-k pair surrogate, not of the route'}
    layouts['ilp_swap'] = swap_local_search(data, layouts['ilp'], lam).slot_of
    swap = swap_local_search(data, frequency_positions(data), lam).slot_of
    layouts['swap'] = swap
    layouts['route'], info['route'] = _route(data, train_obj, swap, args)
    layouts['route_ilp'], info['route_ilp'] = _route(data, train_obj, layouts['ilp_swap'],
                                                     args)
    # Apriori with a job: the lift-weighted rules as the pair term of the warm start
    t1 = time.perf_counter()
    lift = prepare_data(store, data.skus, data.freq,
                        lift_weighted_matrix(train.lines, data.skus, args.min_support))
    layouts['swap_lift'] = swap_local_search(lift, frequency_positions(lift), lam).slot_of
    layouts['route_lift'], info['route_lift'] = _route(data, train_obj, layouts['swap_lift'],
                                                       args)
    info['route_lift']['apriori_s'] = time.perf_counter() - t1
    return data, ranking, train_obj, layouts, info


def _scorer(data: SlottingData, held: Transactions) -> RouteObjective:
    return RouteObjective(data, [o for o in orders_for(data, held.lines, None) if len(o) >= 2],
                          exact_max=EXACT_MAX)


def select_method(store: Store, train: Transactions, args: argparse.Namespace) -> dict:
    """Choose among :data:`CANDIDATES` on a validation split of the training orders.

    Validation = each user's last *training* order; every candidate is fitted on the
    remaining training orders and scored on those, by the same route as the test. The
    rule, fixed before it ran: the shortest mean validation route. The held-out (test)
    orders take no part.
    """
    t0 = time.perf_counter()
    fit, val = split_last_order(train)
    data, _, _, layouts, _ = _fit(store, fit, args)
    score = _scorer(data, val)
    lengths = {k: score.lengths(layouts[k]).astype(float) for k in CANDIDATES}
    routes = {k: float(v.mean()) for k, v in lengths.items()}
    chosen = min(CANDIDATES, key=lambda k: (routes[k], CANDIDATES.index(k)))
    return {'rule': 'shortest mean validation route among ' + ', '.join(CANDIDATES),
            'fit_orders': fit.n_orders, 'validation_orders': val.n_orders,
            'validation_scored_orders': score.n_orders, 'validation_route': routes,
            'chosen': chosen,
            'paired_vs_chosen': {k: paired_interval(lengths[k] - lengths[chosen])
                                 for k in CANDIDATES if k != chosen},
            'lift_minus_support': paired_interval(lengths['route_lift'] - lengths['route']),
            'time_s': time.perf_counter() - t0}


def paired_interval(diff: np.ndarray, resamples: int = 2000, seed: int = 0) -> dict:
    """Mean of per-order route differences with a 95 % bootstrap interval (orders resampled).

    Two layouts scored on the same orders: the interval says whether their difference
    is larger than the spread of the orders themselves.
    """
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(diff), size=(resamples, len(diff)))
    means = diff[idx].mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return {'mean': float(diff.mean()), 'ci95': [float(lo), float(hi)],
            'excludes_zero': bool(lo > 0 or hi < 0)}


def quality(args: argparse.Namespace) -> dict:
    """Held-out route of every method, as a ratio to the clairvoyant bound."""
    t0 = time.perf_counter()
    tx = _load(args, args.orders, args.products)
    train, held = split_last_order(tx)
    store = Store.standard(args.rows, args.cols)
    selection = select_method(store, train, args)
    print(f'selection: {json.dumps(selection)}', flush=True)
    lam = args.lam
    data, ranking, train_obj, layouts, info = _fit(store, train, args)
    score = _scorer(data, held)
    # the clairvoyant bound: the same SKUs slotted with the held-out orders themselves
    rk = sku_ranking(held.lines, data.skus).set_index('sku')
    clair_data = prepare_data(store, data.skus, rk.loc[data.skus, 'frequency'].to_numpy(),
                              support_matrix(held.lines, data.skus))
    clair_obj = RouteObjective(clair_data, orders_for(clair_data, held.lines, None),
                               exact_max=args.exact_max)
    clair_start = swap_local_search(clair_data, frequency_positions(clair_data), lam).slot_of
    layouts['clairvoyant'], info['clairvoyant'] = _route(clair_data, clair_obj, clair_start,
                                                         args)
    bound = score.mean(layouts['clairvoyant'])
    # reachability of "15 % shorter than ABC": ABC over seeds, the bound with 3x the work
    abc_seeds = [score.mean(_positions(data, abc_slotting(data, abc_classes(ranking),
                                                          seed=k, lam=lam).sku_slot))
                 for k in range(args.abc_seeds)]
    long_bound = anneal(clair_obj, layouts['clairvoyant'], moves=2 * args.moves,
                        seed=args.seed + 1)
    bound_3x = min(bound, score.mean(long_bound.slot_of))
    line_share, order_share = stock_shares(held.lines, data.skus)
    out: dict = {
        'setup': {'data': args.data or 'generated', 'orders': tx.n_orders,
                  'products': args.products if not args.data else None, 'seed': args.seed,
                  'store': f'{args.rows}x{args.cols} standard, {len(store.slots)} slots',
                  'skus': data.n_skus, 'train_orders': train.n_orders,
                  'held_out_orders': held.n_orders, 'scored_orders': score.n_orders,
                  'scored_orders_nearest_neighbour': score.n_heuristic, 'lambda': lam,
                  'top_k': args.top_k, 'ilp_time_limit_s': args.time_limit,
                  'ilp_gap': args.ilp_gap,
                  'moves': args.moves, 'train_sample': train_obj.n_orders,
                  'train_sample_nearest_neighbour': train_obj.n_heuristic,
                  'objective_exact_max': args.exact_max, 'min_support': args.min_support,
                  'stations': [list(c) for c in store.stations],
                  'route': f'exact Held-Karp station->nearest station for <= {EXACT_MAX} '
                           f'slotted items, nearest neighbour above; orders with >= 2 '
                           f'slotted items'},
        'clairvoyant_bound': bound,
    }
    for name, pos in layouts.items():
        mean = score.mean(pos)
        out[name] = {'held_out_route_mean': mean, 'ratio_to_bound': mean / bound,
                     'pair_objective': evaluate(data, pos, lam)[0], **info.get(name, {})}
    main = selection['chosen']
    out['selection'] = {**selection, 'test_route_of_chosen': out[main]['held_out_route_mean'],
                        'test_ratio_of_chosen': out[main]['ratio_to_bound']}
    best = out[main]['held_out_route_mean']
    out['relative_improvement'] = {
        f'default_vs_{b}': (out[b]['held_out_route_mean'] - best) / out[b]['held_out_route_mean']
        for b in ('random', 'abc', 'frequency', 'ilp', 'ilp_swap', 'swap')}
    out['relative_improvement']['clairvoyant_vs_abc'] = (
        (out['abc']['held_out_route_mean'] - bound) / out['abc']['held_out_route_mean'])
    best_main = best
    abc_mean = float(np.mean(abc_seeds))
    out['reachability'] = {
        'aim': '>= 15 % shorter than ABC', 'default_method': main,
        'abc_seeds': abc_seeds, 'abc_mean': abc_mean, 'abc_std': float(np.std(abc_seeds)),
        'bound_3x_work': bound_3x,
        'default_vs_abc_mean': (abc_mean - best_main) / abc_mean,
        'bound_vs_abc_mean': (abc_mean - bound) / abc_mean,
        'bound_3x_vs_abc_mean': (abc_mean - bound_3x) / abc_mean,
        'route_for_15pct_vs_abc_mean': 0.85 * abc_mean,
        'reachable_by_the_bound': bool(bound_3x <= 0.85 * abc_mean)}
    out['stock'] = {'stocked': data.n_skus, 'catalogue_train': int(train.lines['sku'].nunique()),
                    'held_out_line_share': line_share, 'held_out_whole_order_share': order_share}
    out['apriori'] = {
        'lift_weighted_route': out['route_lift']['held_out_route_mean'],
        'exact_support_route': out['route']['held_out_route_mean'],
        'lift_weighted_warm_start': out['swap_lift']['held_out_route_mean'],
        'exact_support_warm_start': out['swap']['held_out_route_mean'],
        'validation_lift_weighted_route': selection['validation_route']['route_lift'],
        'validation_exact_support_route': selection['validation_route']['route'],
        'validation_lift_minus_support': selection['lift_minus_support'],
        'kept': ('lift-weighted' if selection['lift_minus_support']['excludes_zero']
                 and selection['lift_minus_support']['mean'] < 0 else 'exact supports'),
        'kept_by': ('validation: the lift-weighted rules replace the exact supports only if '
                    'their paired 95 % interval lies below zero')}
    # the weekly re-slot: from the ABC layout towards the route layout, K SKU moves at most
    out['reslot'] = {'from': 'abc', 'target': main, 'budgets': []}
    for k in args.budgets:
        r = reslot(train_obj, layouts['abc'], k, target=layouts[main])
        held_k = score.mean(r.slot_of)
        out['reslot']['budgets'].append({
            'budget': k, 'moves': r.moves, 'train_route': r.route,
            'held_out_route': held_k,
            'held_out_saved_per_move': ((out['abc']['held_out_route_mean'] - held_k) / r.moves
                                        if r.moves else None),
            'moves_target': r.moves_target})
    out['time_s'] = time.perf_counter() - t0
    return out


def facings(args: argparse.Namespace) -> dict:
    """Trimmed stock with extra faces against the same stock with one face per SKU."""
    t0 = time.perf_counter()
    tx = _load(args, args.orders, args.products)
    train, held = split_last_order(tx)
    store = Store.standard(args.rows, args.cols)
    n_slots = len(store.slots)
    out: dict = {'setup': {'store': f'{args.rows}x{args.cols} standard, {n_slots} slots',
                           'moves': args.moves, 'facing_moves': args.facing_moves,
                           'max_faces': args.max_faces, 'train_sample': args.sample,
                           'pair_weights': 'support'}, 'cases': []}
    for k in args.facing_spares:
        n = n_slots - k
        data, _ = slotting_inputs(store, train.lines, n, AbcThresholds(), train.names())
        score = RouteObjective(data, [o for o in orders_for(data, held.lines, None)
                                      if len(o) >= 2], exact_max=EXACT_MAX)
        obj = RouteObjective(data, orders_for(data, train.lines, args.sample, args.seed),
                             exact_max=args.exact_max)
        warm = swap_local_search(data, frequency_positions(data), args.lam).slot_of
        line_share, order_share = stock_shares(held.lines, data.skus)
        case = {'skus': n, 'spare_slots': k, 'held_out_orders_scored': score.n_orders,
                'held_out_line_share': line_share, 'held_out_whole_order_share': order_share}
        t1 = time.perf_counter()
        first = anneal(obj, warm, moves=args.moves, seed=args.seed)     # shared by both arms
        t_first = time.perf_counter() - t1
        t1 = time.perf_counter()
        flat = anneal(obj, first.slot_of, moves=args.facing_moves, seed=args.seed + 1)
        case['one_face'] = {'held_out_route': score.mean(flat.slot_of),
                            'train_route': flat.objective, 'moves': first.moves + flat.moves,
                            'time_s': t_first + time.perf_counter() - t1}
        t1 = time.perf_counter()
        fo = anneal_facings(obj, first.slot_of, k, moves=args.facing_moves, seed=args.seed + 1,
                            max_faces=args.max_faces)
        faces = (fo.facings >= 0).sum(axis=1)
        top = np.argsort(-data.freq, kind='stable')[:10]
        case['facings'] = {
            'held_out_route': score.mean(fo.facings), 'train_route': fo.objective,
            'held_out_route_primary_only': score.mean(fo.slot_of),
            'extra_faces': fo.extra_faces, 'skus_with_extra_faces': int((faces > 1).sum()),
            'extra_faces_on_top10_skus': int((faces[top] - 1).sum()),
            'moves': first.moves + fo.moves, 'time_s': t_first + time.perf_counter() - t1}
        a, b = case['one_face']['held_out_route'], case['facings']['held_out_route']
        case['facings_shorter_by'] = (a - b) / a
        out['cases'].append(case)
        print(f'facings k={k}: {json.dumps(case)}', flush=True)
    out['time_s'] = time.perf_counter() - t0
    return out


def speed_case(n_skus: int, store: Store, args: argparse.Namespace) -> dict:
    """Run the route method on ``n_skus`` SKUs: stage times, held-out route vs baselines."""
    with tempfile.TemporaryDirectory(prefix='bench_slot_s_') as tmp:
        generate_instacart(tmp, GeneratorConfig(
            n_orders=args.speed_orders, n_products=max(3 * n_skus, 2000),
            n_bundles=max(12, n_skus // 8), bundle_ranks=(5, n_skus), seed=args.seed))
        tx = load_instacart(tmp)
    train, held = split_last_order(tx)
    t0 = time.perf_counter()
    _ = store.slot_distance_matrix
    t_geom = time.perf_counter() - t0
    t1 = time.perf_counter()
    data, ranking = slotting_inputs(store, train.lines, n_skus, AbcThresholds(), train.names())
    t_mine = time.perf_counter() - t1
    t1 = time.perf_counter()
    obj = RouteObjective(data, orders_for(data, train.lines, args.speed_sample or None,
                                          args.seed), exact_max=args.speed_exact_max)
    t_obj = time.perf_counter() - t1
    t1 = time.perf_counter()
    start = swap_local_search(data, frequency_positions(data), args.lam).slot_of
    t_warm = time.perf_counter() - t1
    out = anneal(obj, start, moves=args.speed_moves, seed=args.seed)
    total = time.perf_counter() - t0
    score = RouteObjective(data, [o for o in orders_for(data, held.lines, None) if len(o) >= 2],
                           exact_max=EXACT_MAX)
    freq = frequency_positions(data)
    abc = _positions(data, abc_slotting(data, abc_classes(ranking), seed=args.seed).sku_slot)
    return {'skus': n_skus, 'store': f'{store.rows}x{store.cols}', 'slots': len(store.slots),
            'orders': tx.n_orders, 'train_sample': obj.n_orders,
            'train_sample_nearest_neighbour': obj.n_heuristic,
            'objective_exact_max': args.speed_exact_max, 'moves': out.moves,
            'accepted': out.accepted, 'geometry_s': t_geom, 'mine_s': t_mine,
            'objective_build_s': t_obj, 'warm_start_s': t_warm, 'anneal_s': out.time_s,
            'total_s': total, 'train_route_warm_start': out.start_objective,
            'train_route': out.objective,
            'held_out_orders': score.n_orders,
            'held_out_route': {'route': score.mean(out.slot_of), 'warm_start': score.mean(start),
                               'frequency': score.mean(freq), 'abc': score.mean(abc)}}


def speed(args: argparse.Namespace) -> dict:
    """Solver timings."""
    out: dict = {}
    tx = _load(argparse.Namespace(data=None, seed=args.seed), args.orders, args.products)
    store = Store.standard()
    data, _ = slotting_inputs(store, tx.lines, 88, AbcThresholds(), tx.names())
    model = build_model(data, lam=0.0)
    info = solve_model(model, time_limit=args.speed_time_limit, rel_gap=1e-6)
    pos = extract_assignment(data, model, info)
    same = abs(evaluate(data, pos, 0.0)[0] - frequency_slotting(data).objective) < 1e-9
    out['frequency_only_88'] = {'build_s': model.time_build_s, 'solve_s': info.time_s,
                                'status': info.status, 'proven_optimal': info.optimal,
                                'gap': info.gap, 'equals_frequency_sort': bool(same)}
    stores = {300: Store.standard(30, 30), 1000: Store.standard(42, 42)}
    for n in args.speed_sizes:
        st = stores.get(n)
        if st is None:
            side = int(np.ceil(np.sqrt(n * 1.6))) + 3
            st = Store.standard(side, side)
        out[f'route_{n}'] = speed_case(n, st, args)
        print(f'speed {n}: {json.dumps(out[f"route_{n}"])}', flush=True)
    return out


def mine(data_dir: str, n_skus: int) -> dict:
    """Child process: the mining pipeline on ``data_dir``; timings and peak RSS."""
    t = {}
    t0 = time.perf_counter()
    tx = load_instacart(data_dir)
    t['load_validate_s'] = time.perf_counter() - t0
    t1 = time.perf_counter()
    skus = top_skus(tx.lines, n_skus)
    ranking = sku_ranking(tx.lines, skus, names=tx.names())
    t['velocity_s'] = time.perf_counter() - t1
    t1 = time.perf_counter()
    sup = support_matrix(tx.lines, skus)
    t['pair_supports_sparse_s'] = time.perf_counter() - t1
    t1 = time.perf_counter()
    rules = association_table(tx.lines, skus, min_support=0.005)
    t['apriori_rules_s'] = time.perf_counter() - t1
    t['total_s'] = time.perf_counter() - t0
    return {'orders': tx.n_orders, 'lines': tx.n_lines, 'skus': len(skus),
            'abc_counts': ranking['abc'].value_counts().to_dict(),
            'pairs_positive': int((np.triu(sup, 1) > 0).sum()), 'rules': len(rules),
            'times': t, 'peak_rss_mb': peak_rss_mb()}


def full_scale(args: argparse.Namespace) -> dict:
    """Generate Instacart-scale data, then mine it in a child process."""
    with tempfile.TemporaryDirectory(prefix='bench_slot_full_') as tmp:
        t0 = time.perf_counter()
        g = generate_instacart(tmp, GeneratorConfig(n_orders=args.full_orders,
                                                    n_products=49_688, seed=args.seed))
        t_gen = time.perf_counter() - t0
        size = sum(p.stat().st_size for p in Path(tmp).iterdir())
        proc = subprocess.run([sys.executable, __file__, '--_mine', tmp], check=True,
                              capture_output=True, text=True)
        child = json.loads(proc.stdout.strip().splitlines()[-1])
    return {'generate_s': t_gen, 'generate_peak_rss_mb': peak_rss_mb(),
            'generated_orders': g.n_orders, 'generated_lines': g.n_lines,
            'files_mb': size / 2 ** 20, 'mining': child}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--data', default=None,
                   help='Instacart-format folder (or order_id,sku CSV with --format csv); '
                        'generated data when omitted')
    p.add_argument('--format', default='instacart', choices=('instacart', 'csv'))
    p.add_argument('--orders', type=int, default=20_000)
    p.add_argument('--products', type=int, default=2_000)
    p.add_argument('--rows', type=int, default=13)
    p.add_argument('--cols', type=int, default=13)
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--lam', type=float, default=1.0)
    p.add_argument('--top-k', type=int, default=30)
    p.add_argument('--time-limit', type=float, default=120.0,
                   help='quality ILP: HiGHS seconds, a cap (the stop is --ilp-gap)')
    p.add_argument('--ilp-gap', type=float, default=ILP_GAP,
                   help='quality ILP: HiGHS stops at this relative gap (the node default)')
    p.add_argument('--moves', type=int, default=20_000, help='annealing moves (quality)')
    p.add_argument('--sample', type=int, default=3000, help='training orders in the objective')
    p.add_argument('--exact-max', type=int, default=10,
                   help='objective: exact routes up to this many items')
    p.add_argument('--min-support', type=float, default=0.005, help='Apriori min support')
    p.add_argument('--budgets', type=lambda s: [int(v) for v in s.split(',')],
                   default=[5, 10, 20, 40], help='re-slot move budgets')
    p.add_argument('--speed-sizes', type=lambda s: [int(v) for v in s.split(',')],
                   default=[300, 1000])
    p.add_argument('--speed-orders', type=int, default=20_000)
    p.add_argument('--speed-time-limit', type=float, default=30.0)
    p.add_argument('--speed-moves', type=int, default=20_000)
    p.add_argument('--speed-sample', type=int, default=0,
                   help='training orders in the objective at scale (0 = all)')
    p.add_argument('--speed-exact-max', type=int, default=8)
    p.add_argument('--abc-seeds', type=int, default=5, help='ABC baselines in reachability')
    p.add_argument('--facing-spares', type=lambda s: [int(v) for v in s.split(',')],
                   default=[8, 18], help='spare slots (extra faces) of the facings cases')
    p.add_argument('--facing-moves', type=int, default=10_000,
                   help='moves of the facings phase')
    p.add_argument('--max-faces', type=int, default=4, help='most slots one SKU may take')
    p.add_argument('--skip-facings', action='store_true')
    p.add_argument('--skip-quality', action='store_true')
    p.add_argument('--skip-speed', action='store_true')
    p.add_argument('--full-scale', action='store_true', help='Instacart-scale mining (heavy)')
    p.add_argument('--full-orders', type=int, default=3_200_000)
    p.add_argument('--out', default=str(ROOT / 'bench' / 'results' / 'slotting.json'))
    p.add_argument('--_mine', default=None, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args._mine:
        print(json.dumps(mine(args._mine, 88)))
        return 0
    out_path = Path(args.out)
    result: dict = {}
    if out_path.exists():
        try:
            result = json.loads(out_path.read_text())
        except json.JSONDecodeError:
            result = {}
    t0 = time.perf_counter()
    if not args.skip_quality:
        result['quality'] = quality(args)
        print('quality:', json.dumps(result['quality'], indent=1), flush=True)
    if not args.skip_facings:
        result['facings'] = facings(args)
    if not args.skip_speed:
        result['speed'] = speed(args)
    if args.full_scale:
        result['full_scale'] = full_scale(args)
        print('full scale:', json.dumps(result['full_scale'], indent=1), flush=True)
    result['machine_note'] = '2 shared cores; HiGHS threads=1; one process'
    result['last_run_s'] = time.perf_counter() - t0
    write_result(out_path, result, default=str)
    print(f'wrote {out_path}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
