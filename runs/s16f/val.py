"""Session 16, rule runs/s16f/rule.txt: P (prioritized_orders) against prioritized and T.

Pairs by order seed (and fleet size): P's and the planners' rows from the new run (``--new``),
T's (the look-ahead 16x16 over each of the three Q*, averaged per order seed) from the older
benchmark files (``--old``). Checks first that the new run's prioritized rows equal the old
files' (the same setup). Writes ``--out`` and prints the table.

Run: python runs/s16f/val.py [--new runs/s16f/val.json --old runs/s14f/decide.json
runs/s15f/decide.json --out runs/s16f/val_verdict.json]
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


def rows(paths: list[Path], store: str = '13x13') -> list[dict]:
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
    d = np.array([a[s] - b[s] for s in seeds])
    se = float(d.std(ddof=1) / np.sqrt(len(d))) if len(d) > 1 else None
    return {'seeds': seeds, 'mean': float(d.mean()), 'se': se,
            'a': float(np.mean([a[s] for s in seeds])), 'b': float(np.mean([b[s] for s in seeds]))}


def reading(d: dict) -> str:
    if d['mean'] > d['se']:
        return 'T is above prioritized at a like budget too'
    if d['mean'] < -d['se']:
        return "at a like budget prioritized (P) is above T: T's margin is the compute's"
    return 'level with prioritized at a like budget'


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('--new', type=Path, default=Path('runs/s16f/val.json'))
    ap.add_argument('--old', type=Path, nargs='+',
                    default=[Path('runs/s14f/decide.json'), Path('runs/s15f/decide.json')])
    ap.add_argument('--store', default='13x13')
    ap.add_argument('--out', type=Path, default=Path('runs/s16f/val_verdict.json'))
    args = ap.parse_args()
    new, old = rows([args.new], args.store), rows(args.old, args.store)
    out: dict = {'rule': 'runs/s16f/rule.txt', 'new': str(args.new),
                 'old': [str(p) for p in args.old], 'store': args.store, 'robots': {}}
    for n in sorted({r['robots'] for r in new}):
        # the setup check: the new run's prioritized rows are the old files' rows
        for r in new:
            if r['variant'] != 'prioritized' or r['robots'] != n:
                continue
            twins = [o for o in old if o['variant'] == 'prioritized' and o['robots'] == n
                     and o['eval_seed'] == r['eval_seed']]
            if not twins:
                sys.exit(f'prioritized N={n} seed {r["eval_seed"]}: no row in the old files '
                         'to check the setup against')
            if any(r[k] != twins[0][k] for k in SAME):
                sys.exit(f'prioritized N={n} seed {r["eval_seed"]} differs from the old file: '
                         f'{[(k, r[k], twins[0][k]) for k in SAME if r[k] != twins[0][k]]}')
        p = per_seed(new, P, n)
        prio = per_seed(new, 'prioritized', n)
        t = per_seed(old, T, n, Q_STAR)
        rec = {'P - prioritized': paired(p, prio), 'T - P': paired(t, p)}
        rec['reading'] = reading(rec['T - P'])
        prow = [r for r in new if r['variant'] == P and r['robots'] == n]
        trow = [r for r in old if r['variant'] == T and r['robots'] == n and r['model'] in Q_STAR]
        rec['P_plan_ms_mean'] = float(np.mean([r['plan_ms_mean'] for r in prow]))
        rec['P_plan_ms_p99_mean'] = float(np.mean([r['plan_ms_p99'] for r in prow]))
        rec['T_plan_ms_mean'] = float(np.mean([r['plan_ms_mean'] for r in trow]))
        rec['T_plan_ms_p99_mean'] = float(np.mean([r['plan_ms_p99'] for r in trow]))
        rec['P_collisions'] = int(sum(r['collisions'] for r in prow))
        rec['P_deadlocks'] = int(sum(r['deadlocks'] for r in prow))
        out['robots'][str(n)] = rec
        for k in ('P - prioritized', 'T - P'):
            d = rec[k]
            print(f'N={n} {k}: {d["mean"]:+.2f} +- {d["se"]:.2f} '
                  f'({d["a"]:.2f} vs {d["b"]:.2f}, {len(d["seeds"])} order seeds)')
        print(f'N={n} reading: {rec["reading"]}; plan ms mean P {rec["P_plan_ms_mean"]:.1f} '
              f'T {rec["T_plan_ms_mean"]:.1f}, p99 P {rec["P_plan_ms_p99_mean"]:.0f} '
              f'T {rec["T_plan_ms_p99_mean"]:.0f}; P collisions {rec["P_collisions"]} '
              f'deadlocks {rec["P_deadlocks"]}')
    args.out.write_text(json.dumps(out, indent=1) + '\n')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
