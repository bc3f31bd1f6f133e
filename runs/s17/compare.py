"""Session 17, rule runs/s17/rule.txt: P' (prioritized_orders, cost fixed) against P, prioritized, T.

Pairs by order seed (and fleet size): P' and prioritized from ``--new``; P's rows (before the
fix) and prioritized's from ``--before``; T's (the look-ahead 16x16 over each of the three Q*,
averaged per order seed) from ``--t``. Checks first that ``--new``'s prioritized rows equal
``--before``'s (the same setup). Writes ``--out`` and prints the table.

``--keep FILE --out F`` instead writes FILE's prioritized_orders and prioritized rows (every
store) to F: P's rows kept before ``--replace`` drops them from FILE.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

import numpy as np

T = 'mappo + pibt shield + look-ahead 16x16'
P = 'prioritized_orders'
Q_STAR = ('s12_seq_0_p3000320', 's12_seq_1_p5002240', 's12_seq_2_p5504000')
SAME = ('pick_lists', 'ticks', 'deadlocks', 'collisions', 'blocked_share')


def rows(paths: list[Path], store: str) -> list[dict]:
    out = []
    for p in paths:
        out += json.loads(p.read_text())['stores'][store]['runs']
    return out


def per_seed(runs: list[dict], variant: str, n: int, models: tuple | None = None) -> dict:
    """Return {order seed: mean pick-lists per 1,000 ticks} of one row (over models)."""
    by: dict[int, list[float]] = {}
    for r in runs:
        if r['variant'] == variant and r['robots'] == n and (models is None
                                                               or r['model'] in models):
            by.setdefault(r['eval_seed'], []).append(r['pick_lists_per_1000_ticks'])
    if models is not None:
        short = {s: len(v) for s, v in by.items() if len(v) != len(models)}
        if short:
            sys.exit(f'{variant} N={n}: seeds without all {len(models)} networks: {short}')
    return {s: float(np.mean(v)) for s, v in by.items()}


def paired(a: dict, b: dict) -> dict:
    seeds = sorted(set(a) & set(b))
    if seeds != sorted(a) or seeds != sorted(b):
        sys.exit(f'the two sides have other order seeds: {sorted(a)} against {sorted(b)}')
    d = np.array([a[s] - b[s] for s in seeds])
    se = float(d.std(ddof=1) / np.sqrt(len(d))) if len(d) > 1 else None
    return {'seeds': seeds, 'mean': float(d.mean()), 'se': se,
            'a': float(np.mean([a[s] for s in seeds])), 'b': float(np.mean([b[s] for s in seeds]))}


def keep(src: Path, out: Path) -> int:
    body = json.loads(src.read_text())
    kept = {name: {'runs': [r for r in s['runs'] if r['variant'] in (P, 'prioritized')]}
            for name, s in body['stores'].items()}
    out.write_text(json.dumps({'from': str(src), 'stores': kept}, indent=1) + '\n')
    print(f'kept {sum(len(s["runs"]) for s in kept.values())} rows of {src} in {out}')
    return 0


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('--new', type=Path)
    ap.add_argument('--before', type=Path)
    ap.add_argument('--t', type=Path, nargs='+')
    ap.add_argument('--store', default='13x13')
    ap.add_argument('--keep', type=Path)
    ap.add_argument('--out', type=Path, required=True)
    args = ap.parse_args()
    if args.keep:
        return keep(args.keep, args.out)
    new, before = rows([args.new], args.store), rows([args.before], args.store)
    t_rows = rows(args.t, args.store)
    out: dict = {'rule': 'runs/s17/rule.txt', 'new': str(args.new), 'before': str(args.before),
                 't': [str(p) for p in args.t], 'store': args.store, 'robots': {}}
    for n in sorted({r['robots'] for r in new if r['variant'] == P}):
        for r in new:          # the setup check
            if r['variant'] != 'prioritized' or r['robots'] != n:
                continue
            twins = [o for o in before if o['variant'] == 'prioritized' and o['robots'] == n
                     and o['eval_seed'] == r['eval_seed']]
            if not twins:
                sys.exit(f'prioritized N={n} seed {r["eval_seed"]}: nothing to check against')
            if any(r[k] != twins[0][k] for k in SAME):
                sys.exit(f'prioritized N={n} seed {r["eval_seed"]} differs: '
                         f'{[(k, r[k], twins[0][k]) for k in SAME if r[k] != twins[0][k]]}')
        p_new, p_old = per_seed(new, P, n), per_seed(before, P, n)
        prio, t = per_seed(new, 'prioritized', n), per_seed(t_rows, T, n, Q_STAR)
        rec = {"P' - P": paired(p_new, p_old), "P' - prioritized": paired(p_new, prio),
               "T - P'": paired(t, p_new)}
        prow = [r for r in new if r['variant'] == P and r['robots'] == n]
        rec["P'_plan_ms_mean"] = float(np.mean([r['plan_ms_mean'] for r in prow]))
        rec["P'_plan_ms_p99_mean"] = float(np.mean([r['plan_ms_p99'] for r in prow]))
        rec["P'_order_changes"] = int(sum(r.get('order_changes', 0) for r in prow))
        rec["P'_collisions"] = int(sum(r['collisions'] for r in prow))
        rec["P'_deadlocks"] = int(sum(r['deadlocks'] for r in prow))
        out['robots'][str(n)] = rec
        for k in ("P' - P", "P' - prioritized", "T - P'"):
            d = rec[k]
            se = 'n/a' if d['se'] is None else f'{d["se"]:.2f}'
            print(f'{args.store} N={n} {k}: {d["mean"]:+.2f} +- {se} '
                  f'({d["a"]:.2f} vs {d["b"]:.2f}, {len(d["seeds"])} order seeds)')
        ms, p99 = rec["P'_plan_ms_mean"], rec["P'_plan_ms_p99_mean"]
        hit, stuck = rec["P'_collisions"], rec["P'_deadlocks"]
        print(f"{args.store} N={n}: P' plan ms mean {ms:.1f}, p99 {p99:.0f}; collisions "
              f'{hit} deadlocks {stuck}')
    args.out.write_text(json.dumps(out, indent=1) + '\n')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
