"""runs/s14f/rule_ctrl.txt: the rule's rows against prioritized and against T (paired by seed)."""
import json
import sys

import numpy as np

ctrl, dec = (json.load(open(p)) for p in sys.argv[1:3])
M = 'pick_lists_per_1000_ticks'


def by_seed(bench, variant, n):
    out = {}
    for r in bench['stores']['13x13']['runs']:
        if r['variant'] == variant and r['robots'] == n:
            out.setdefault(r['eval_seed'], []).append(r[M])
    return {s: float(np.mean(v)) for s, v in out.items()}


(t_name,) = dec['settings']['lookahead']
ahead = t_name.split(' + look-ahead ')[1]
counts = sorted({r['robots'] for r in ctrl['stores']['13x13']['runs']})
out = {'t_variant': t_name, 'betas': {}}
for beta in ctrl['settings']['rule_betas']:
    base = f'distance rule β={beta:g} + pibt shield'
    rows = {}
    for v in (base, f'{base} + look-ahead {ahead}'):
        rows[v] = {}
        for n in counts:
            r, p, t = by_seed(ctrl, v, n), by_seed(ctrl, 'prioritized', n), by_seed(dec, t_name, n)
            seeds = sorted(r)
            assert seeds == sorted(p) == sorted(t), (seeds, sorted(p), sorted(t))
            d = np.array([t[s] - r[s] for s in seeds])
            rows[v][str(n)] = {'mean': float(np.mean([r[s] for s in seeds])),
                               'share_of_prioritized': float(np.mean([r[s] for s in seeds])
                                                             / np.mean([p[s] for s in seeds])),
                               't_minus_rule': float(d.mean()),
                               'se': float(d.std(ddof=1) / np.sqrt(len(d)))}
    la = rows[f'{base} + look-ahead {ahead}']
    out['betas'][f'{beta:g}'] = {'rows': rows, 'score': float(np.mean(
        [x['share_of_prioritized'] for x in la.values()]))}
best = max(out['betas'].items(), key=lambda kv: (kv[1]['score'], -float(kv[0])))[0]
out['chosen_beta'] = float(best)
json.dump(out, open(sys.argv[3], 'w'), indent=1)
print(json.dumps(out, indent=1))
