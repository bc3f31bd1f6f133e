"""Apply the temperature rule of rule.txt to the two half sweeps; print the chosen T."""
import json
import sys

import numpy as np

figs = {}
for path in sys.argv[1:]:
    figs.update(json.load(open(path))['figures'])
ok = [t for t in figs if all(r['collisions_per_episode'] == 0 for rows in figs[t].values()
                             for r in rows)
      and all(np.mean([r['success_rate'] for r in rows]) >= 0.999 for rows in figs[t].values())]
pick = min(ok, key=lambda t: np.mean([r['steps_over_optimal_mean'] for r in figs[t]['10']]))
for t in sorted(figs, key=float):
    cells = []
    for n in ('3', '10'):
        rows = figs[t][n]
        su = [100 * r['success_rate'] for r in rows]
        so = [r['steps_over_optimal_mean'] for r in rows]
        co = [r['collisions_per_episode'] for r in rows]
        cells.append(f'{np.mean(su):.2f} ± {np.std(su):.2f} %, {np.mean(so):.4f} ± '
                     f'{np.std(so):.4f}, {np.mean(co):.4f}')
    print(f'| dagger_prev_2m | {t}{" = chosen" if t == pick else ""} | {cells[0]} | {cells[1]} |',
          file=sys.stderr)
print(pick)
