"""Rule runs/s14f/rule.txt step 1: the look-ahead with the best mean share of prioritized."""
import json
import re
import sys

import numpy as np

bench = json.load(open(sys.argv[1]))
runs = bench['stores']['13x13']['runs']
assert {s['split'] for s in bench['stores']['13x13']['setup']} == {'validation'}
M = 'pick_lists_per_1000_ticks'


def mean(variant, n):
    by_seed = {}
    for r in runs:
        if r['variant'] == variant and r['robots'] == n:
            by_seed.setdefault(r['eval_seed'], []).append(r[M])
    return float(np.mean([np.mean(v) for v in by_seed.values()])), sorted(by_seed)


scores = {}
for v, spec in bench['settings']['lookahead'].items():
    per_n = {}
    for n in sorted({r['robots'] for r in runs}):
        t, seeds = mean(v, n)
        p, pseeds = mean('prioritized', n)
        assert seeds == pseeds
        per_n[str(n)] = {'mean': t, 'prioritized': p, 'share': t / p}
    scores[v] = {'ticks': spec['ticks'], 'rollouts': spec['rollouts'], 'per_robots': per_n,
                 'score': float(np.mean([x['share'] for x in per_n.values()]))}
top = max(s['score'] for s in scores.values())
near = [v for v, s in scores.items() if s['score'] >= top - 0.002]
chosen = min(near, key=lambda v: (scores[v]['ticks'] * scores[v]['rollouts'], v))
out = {'rule': 'runs/s14f/rule.txt step 1', 'scores': scores, 'chosen': chosen,
       'ticks': scores[chosen]['ticks'], 'rollouts': scores[chosen]['rollouts']}
json.dump(out, open(sys.argv[2], 'w'), indent=1)
print(json.dumps(out, indent=1))
