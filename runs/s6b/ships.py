"""Exit 0 if STEM's three seeds pass the ship rule of rule.txt (validation, argmax), else 1."""
import json
import sys

import numpy as np

stem = sys.argv[1]
v = {s: {n: json.load(open(f'runs/s6b/{stem}_s{s}/val_{n}.json'))['ppo'] for n in (3, 10)}
     for s in (0, 1, 2)}
su10 = 100 * np.mean([v[s][10]['success_rate'] for s in v])
so10 = np.mean([v[s][10]['steps_over_optimal_mean'] for s in v])
su3 = 100 * np.mean([v[s][3]['success_rate'] for s in v])
coll = sum(v[s][n]['collisions_per_episode'] for s in v for n in (3, 10))
ok = su10 > 99.67 and so10 <= 1.0356 and su3 >= 99.92 and coll == 0
best = min(v, key=lambda s: (-v[s][10]['success_rate'], v[s][10]['steps_over_optimal_mean']))
print(f'{stem}: mean argmax success 10 items {su10:.3f} % (> 99.67), steps/opt 10 {so10:.4f} '
      f'(<= 1.0356), success 3 items {su3:.3f} % (>= 99.92), collisions {coll} -> '
      f'{"SHIPS" if ok else "does not ship"}; best seed on validation {best}')
sys.exit(0 if ok else 1)
