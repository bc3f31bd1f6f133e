# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""``darkstore slot``: slot the store from transactions and write ``layout.json``.

Exit codes: 0 on success, 2 on any error (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
from typing import NoReturn

import pandas as pd

from darkstore_slotting.pipeline import (
    HOLDOUTS,
    METHODS,
    PAIR_WEIGHTS,
    run_pipeline,
    SlottingParams,
)
from darkstore_slotting.route_search import WARM_STARTS
from darkstore_slotting.transactions import FORMATS
from darkstore_slotting.velocity import abc_table, RANKING_COLUMNS

_DEFAULTS = SlottingParams()
EXIT_OK = 0
EXIT_ERROR = 2


class _UsageError(Exception):
    """A command-line usage error (reported as one line, exit code 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise _UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``darkstore slot``."""
    p = _Parser(prog='darkstore slot', description=__doc__.splitlines()[0])
    p.add_argument('--data', default=None,
                   help='data directory (instacart) or file (csv); generated when omitted')
    p.add_argument('--format', dest='fmt', choices=FORMATS, default='instacart')
    p.add_argument('--skus', dest='n_skus', type=int, default=None,
                   help='SKUs to slot (default: the number of slots)')
    p.add_argument('--rows', type=int, default=13)
    p.add_argument('--cols', type=int, default=13)
    p.add_argument('--cross-aisle-every', type=int, default=0)
    p.add_argument('--lambda', dest='lam', type=float, default=1.0,
                   help='weight of the pair-affinity term')
    p.add_argument('--top-k', type=int, default=30, help='affine pairs in the ILP')
    p.add_argument('--time-limit', type=float, default=_DEFAULTS.time_limit,
                   help='HiGHS seconds, a safety cap; the ILP stops at --ilp-gap unless the '
                        'cap comes first (then the layout depends on machine speed)')
    p.add_argument('--ilp-gap', type=float, default=_DEFAULTS.ilp_gap,
                   help='HiGHS stops at this proven relative gap of the pair surrogate: the '
                        "ILP's deterministic work limit")
    p.add_argument('--method', choices=METHODS, default='route',
                   help='route (default): pair-model warm start, then annealing on the '
                        'mean optimal pick route of training orders')
    p.add_argument('--holdout', choices=HOLDOUTS, default='none',
                   help="last-order: slot on all but each user's last order and report "
                        "every layout's route on those held out")
    p.add_argument('--moves', type=int, default=5000,
                   help='annealing moves: the deterministic work limit (0 = none)')
    p.add_argument('--route-time-limit', type=float, default=0.0,
                   help='annealing seconds (0 = none; a limit makes the layout depend on '
                        'machine speed)')
    p.add_argument('--route-sample', type=int, default=2000,
                   help='training orders in the route objective')
    p.add_argument('--warm-start', choices=WARM_STARTS, default='swap',
                   help='starting layout of the route search')
    p.add_argument('--pair-weights', choices=PAIR_WEIGHTS, default='support',
                   help='pair term of the warm start: the exact pair supports (measured '
                        'better on held-out routes) or the lift-weighted Apriori rules')
    p.add_argument('--no-swap', action='store_true', help='skip the swap local search')
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--orders', dest='generate_orders', type=int, default=5000,
                   help='orders to generate when --data is omitted')
    p.add_argument('--current', dest='current_layout', default=None,
                   help='layout.json as the store stands: re-slot it within --move-budget '
                        'SKU moves instead of slotting from scratch')
    p.add_argument('--move-budget', type=int, default=10,
                   help='most SKUs that may change slot with --current')
    p.add_argument('--extra-faces', type=int, default=-1,
                   help='slots that may hold extra faces of fast movers (route method): -1 = '
                        'every slot left over by --skus; k = at most k, and without --skus '
                        'the stock is trimmed to slots - k SKUs')
    p.add_argument('--max-faces', type=int, default=4, help='most slots one SKU may take')
    p.add_argument('--facing-moves', type=int, default=0,
                   help='annealing moves of the facings phase (0 = --moves)')
    p.add_argument('--out', default='layout.json', help='layout.json to write')
    p.add_argument('--report', default=None, help='JSON report to write')
    p.add_argument('--heatmap', default=None, help='PNG heatmap to write')
    return p


def slot_main(argv: list[str] | None = None) -> int:
    """Run ``darkstore slot`` with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    try:
        args = build_parser().parse_args(argv)
    except _UsageError as exc:
        print(f'darkstore slot: error: {exc}', file=sys.stderr)
        return EXIT_ERROR
    except SystemExit as exc:  # --help
        return int(exc.code or 0)
    params = SlottingParams(data=args.data, fmt=args.fmt, n_skus=args.n_skus, rows=args.rows,
                            cols=args.cols, cross_aisle_every=args.cross_aisle_every,
                            lam=args.lam, top_k=args.top_k, time_limit=args.time_limit,
                            ilp_gap=args.ilp_gap,
                            method=args.method, swap=not args.no_swap, seed=args.seed,
                            generate_orders=args.generate_orders, holdout=args.holdout,
                            route_moves=args.moves, route_time_limit=args.route_time_limit,
                            route_sample=args.route_sample, warm_start=args.warm_start,
                            pair_weights=args.pair_weights,
                            current_layout=args.current_layout, move_budget=args.move_budget,
                            extra_faces=args.extra_faces, max_faces=args.max_faces,
                            facing_moves=args.facing_moves)
    try:
        if not args.data:
            print(f'no --data given: generating {args.generate_orders} synthetic '
                  f'Instacart-format orders (seed {args.seed})')
        layout, report = run_pipeline(params)
        print(_validation_text(report))
        print(_abc_text(report))
        out = layout.save(args.out)
        print(f'layout: {out} ({len(layout.sku_slots)} SKUs in {len(layout.assignment)} slots, '
              f'method {layout.method}, '
              f'hash {layout.hash[:12]})')
        solver = report['solver']
        obj = report['objective']
        print(f'objective {obj["total"]:.4f} (linear {obj["linear"]:.4f}, pair '
              f'{obj["pair"]:.4f}, lambda {obj["lam"]}); solver {solver["status"]}, '
              f'bound {solver["bound"]}, gap {solver["gap"]}')
        stock = report['stock']
        print(f'stock: {stock["stocked"]} of {stock["catalogue"]} SKUs fill '
              f'{stock["line_share"]:.1%} of order lines, {stock["whole_order_share"]:.1%} of '
              f'whole orders')
        fac = report['facings']
        if fac['extra_faces']:
            print(f'facings: {fac["extra_faces"]} extra faces for '
                  f'{len(fac["skus_with_extra_faces"])} SKUs; mean training route '
                  f'{fac["route_one_face"]:.2f} with one face each -> {fac["route"]:.2f}')
        if layout.method == 'reslot':
            ex = report['result']['extra']
            per = ex['saved_per_move']
            print(f're-slot: {ex["moves_used"]} of {ex["move_budget"]} moves, mean route '
                  f'{ex["route_current"]:.2f} -> {report["result"]["route_objective"]:.2f}'
                  + (f' ({per:.3f} steps saved per move)' if per is not None else '')
                  + f'; the unconstrained target {ex["route_target"]:.2f} needs '
                  f'{ex["moves_target"]} moves')
        routes = report['routes']
        print('mean pick route (steps), training sample of '
              f'{routes["sample_orders"]} orders: '
              + ', '.join(f'{k} {v:.2f}' for k, v in routes['train_route_mean'].items()))
        held = routes.get('held_out')
        if held:
            print(f'held-out ({held["held_out_orders_routed"]} last orders): '
                  + ', '.join(f'{k} {v:.2f}' for k, v in held['route_mean'].items()))
        if args.report:
            path = Path(args.report)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(report, indent=1, default=_json_default) + '\n')
            print(f'report: {path}')
        if args.heatmap:
            from darkstore_slotting.report import layout_heatmap
            print(f'heatmap: {layout_heatmap(layout, args.heatmap)}')
    except (ValueError, OSError) as exc:
        print(f'darkstore slot: error: {exc}', file=sys.stderr)
        return EXIT_ERROR
    return EXIT_OK


def _validation_text(report: dict) -> str:
    v = report['validation']
    lines = [f'data: {report["data"]["source"]}',
             f'validation: {v["rows_read"]:,} order lines read, {v["rows_kept"]:,} kept']
    for name, rk in v['files'].items():
        kinds = v['by_file'].get(name, {})
        detail = ', '.join(f'{k} {n:,}' for k, n in kinds.items())
        lines.append(f'  {name}: {rk["read"]:,} read, {rk["kept"]:,} kept'
                     + (f' (skipped: {detail})' if detail else ''))
    return '\n'.join(lines)


def _abc_text(report: dict) -> str:
    ranking = pd.DataFrame(report['abc']['ranking'], columns=list(RANKING_COLUMNS))
    return abc_table(ranking, limit=20)


def _json_default(value: object) -> object:
    if hasattr(value, 'item'):
        return value.item()
    if isinstance(value, (set, frozenset, tuple)):
        return list(value)
    return str(value)


if __name__ == '__main__':
    sys.exit(slot_main())
