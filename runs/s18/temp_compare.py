"""Session 18, rule runs/s18/rule_temp.txt: the screen's score and the decision's paired test.

``screen``: reads runs/s18/scr_{t1,t07,t05,det}.json, scores each variant (mean over N = 4, 8
of its pick-lists per 1,000 ticks / prioritized's, from scr_t1.json's planner rows), writes the
chosen variant (best score other than T = 1). ``decide``: reads runs/s18/dec_t1.json and
runs/s18/dec_<chosen>.json, pairs by order seed (mean over the three networks), applies the
rule's test.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

import numpy as np

ROW = 'mappo + pibt shield'
VARIANTS = {'t1': 'T = 1', 't07': 'T = 0.7', 't05': 'T = 0.5', 'det': 'most likely action'}
D = Path('runs/s18')
SAME = ('pick_lists', 'ticks', 'deadlocks', 'collisions', 'blocked_share', 'decisions',
        'overrides', 'shield_overrides')


def runs(path: Path) -> list[dict]:
    return json.loads(path.read_text())['stores']['13x13']['runs']


def per_seed(rows: list[dict], variant: str, n: int, models: int | None = 3) -> dict:
    by: dict[int, list[float]] = {}
    for r in rows:
        if r['variant'] == variant and r['robots'] == n:
            by.setdefault(r['eval_seed'], []).append(r['pick_lists_per_1000_ticks'])
    if models and any(len(v) != models for v in by.values()):
        sys.exit(f'{variant} N={n}: not {models} networks on every seed: {by}')
    return {s: float(np.mean(v)) for s, v in by.items()}


def safety(rows: list[dict]) -> dict:
    mine = [r for r in rows if r['variant'] == ROW]
    return {'collisions': int(sum(r.get('collisions', 0) for r in mine)),
            'deadlocks': int(sum(r.get('deadlocks', 0) for r in mine))}


def recheck() -> dict:
    """The screen on the re-run's files, and every row of them against the first run's."""
    global D
    first, D = D, D / 'recheck'
    out = screen()
    diffs = []
    for key in VARIANTS:
        a, b = runs(first / f'scr_{key}.json'), runs(D / f'scr_{key}.json')
        ident = lambda r: (r['variant'], r['robots'], r['eval_seed'], r.get('model'))  # noqa: E731
        ra, rb = {ident(r): r for r in a}, {ident(r): r for r in b}
        if set(ra) != set(rb):
            diffs.append(f'{key}: other rows')
        for i in sorted(set(ra) & set(rb), key=str):
            for f in SAME:
                if ra[i].get(f) != rb[i].get(f):
                    diffs.append(f'{key} {i} {f}: {ra[i].get(f)} then {rb[i].get(f)}')
    out['step'] = 'screen re-run (amendment 1)'
    out['rows_equal_first_run'] = not diffs
    out['differences'] = diffs[:50]
    print('every row equals the first run:', not diffs, diffs[:10])
    return out


def screen() -> dict:
    base = runs(D / 'scr_t1.json')
    prio = {n: per_seed(base, 'prioritized', n, models=None) for n in (4, 8)}
    out: dict = {'rule': 'runs/s18/rule_temp.txt', 'step': 'screen', 'variants': {}}
    for key, name in VARIANTS.items():
        rows = runs(D / f'scr_{key}.json')
        res = {}
        for n in (4, 8):
            v = per_seed(rows, ROW, n)
            if sorted(v) != sorted(prio[n]):
                sys.exit(f'{key}: order seeds {sorted(v)} against {sorted(prio[n])}')
            res[str(n)] = {'mean': float(np.mean(list(v.values()))),
                           'prioritized': float(np.mean(list(prio[n].values())))}
        score = float(np.mean([res[k]['mean'] / res[k]['prioritized'] for k in res]))
        out['variants'][key] = {'name': name, 'per_robots': res, 'score': score, **safety(rows)}
        print(f'{name:20s} N=4 {res["4"]["mean"]:6.2f}  N=8 {res["8"]["mean"]:6.2f}  '
              f'score {score:.4f}  (prioritized {res["4"]["prioritized"]:.1f} / '
              f'{res["8"]["prioritized"]:.1f})')
    others = {k: v['score'] for k, v in out['variants'].items() if k != 't1'}
    out['chosen'] = max(others, key=others.get)
    print('chosen for step 2:', out['chosen'])
    return out


def decide(chosen: str) -> dict:
    a_rows, b_rows = runs(D / f'dec_{chosen}.json'), runs(D / 'dec_t1.json')
    out: dict = {'rule': 'runs/s18/rule_temp.txt', 'step': 'decision', 'chosen': chosen,
                 'chosen_safety': safety(a_rows), 't1_safety': safety(b_rows), 'per_robots': {}}
    ok = out['chosen_safety'] == {'collisions': 0, 'deadlocks': 0}
    for n in (4, 8):
        a, b = per_seed(a_rows, ROW, n), per_seed(b_rows, ROW, n)
        if sorted(a) != sorted(b):
            sys.exit(f'order seeds differ: {sorted(a)} against {sorted(b)}')
        d = np.array([a[s] - b[s] for s in sorted(a)])
        se = float(d.std(ddof=1) / np.sqrt(len(d)))
        passes = bool(d.mean() > se) if n == 8 else bool(d.mean() >= -se)
        ok = ok and passes
        out['per_robots'][str(n)] = {'order_seeds': sorted(a), 'chosen': float(np.mean(list(a.values()))),
                                     't1': float(np.mean(list(b.values()))),
                                     'diff_mean': float(d.mean()), 'diff_se': se, 'passes': passes}
        print(f'N={n}: {VARIANTS[chosen]} {np.mean(list(a.values())):.2f} - T = 1 '
              f'{np.mean(list(b.values())):.2f} = {d.mean():+.2f} +- {se:.2f}  passes {passes}')
    out['passes'] = ok
    print('passes:', ok, out['chosen_safety'])
    return out


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('step', choices=('screen', 'recheck', 'decide'))
    ap.add_argument('--chosen')
    ap.add_argument('--out', type=Path, required=True)
    args = ap.parse_args()
    out = {'screen': screen, 'recheck': recheck}[args.step]() if args.step != 'decide' \
        else decide(args.chosen)
    args.out.write_text(json.dumps(out, indent=1, sort_keys=True) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
