"""Rule runs/s9s/rule.txt: does B (dagger_e4) ship against A (dagger_prev_2m)? Prints the table.

Run from the repo root: python runs/s9s/ships.py (exit 0: B ships, 1: it does not).
"""
import json
import sys

import numpy as np


def figures(stem):
    v = {s: {n: json.load(open(f'runs/s9s/{stem}_s{s}_i{n}.json'))['ppo'] for n in (3, 10)}
         for s in (0, 1, 2)}
    for s in v:
        print(f'{stem} seed {s}: ' + ', '.join(
            f'{n} items {100 * v[s][n]["success_rate"]:.3f} % {v[s][n]["steps_over_optimal_mean"]:.4f}'
            for n in (3, 10)))
    out = {n: (100 * np.mean([v[s][n]['success_rate'] for s in v]),
               100 * np.std([v[s][n]['success_rate'] for s in v]),
               np.mean([v[s][n]['steps_over_optimal_mean'] for s in v]),
               np.std([v[s][n]['steps_over_optimal_mean'] for s in v])) for n in (3, 10)}
    coll = sum(v[s][n]['collisions_per_episode'] for s in v for n in (3, 10))
    best = min(v, key=lambda s: (-v[s][10]['success_rate'], v[s][10]['steps_over_optimal_mean']))
    for n in (3, 10):
        print(f'{stem} mean ± std, {n} items: {out[n][0]:.3f} ± {out[n][1]:.3f} %, '
              f'{out[n][2]:.4f} ± {out[n][3]:.4f}')
    return out, coll, best


a, coll_a, _ = figures('dagger_prev_2m')
b, coll_b, best = figures('dagger_e4')
walls = [json.load(open(f'bench/models/dagger_e4_s{s}.json'))['train_wall_time_s'] for s in (0, 1, 2)]
ok = (b[3][0] >= a[3][0] and b[10][0] >= a[10][0] and b[10][2] <= a[10][2]
      and coll_a == 0 and coll_b == 0 and max(walls) <= 1800)
print(f'B train wall {walls} s (cap 1800); success 3: {b[3][0]:.3f} vs {a[3][0]:.3f}; '
      f'success 10: {b[10][0]:.3f} vs {a[10][0]:.3f}; steps/opt 10: {b[10][2]:.4f} vs '
      f'{a[10][2]:.4f}; collisions {coll_b}/{coll_a} -> {"B SHIPS" if ok else "B does not ship"}'
      f'; best B seed on this sample: {best}')
sys.exit(0 if ok else 1)
