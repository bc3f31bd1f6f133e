"""Session 15, rule runs/s15f/rule.txt step 2: U ships iff (a) and (b); writes verdict.json."""
import json
import sys

sys.path.insert(0, '.')
from training.results_io import write_result  # noqa: E402

a = json.load(open('runs/s15f/verdict_a.json'))
b = json.load(open('runs/s15f/verdict_b.json'))
b_ok = {n: r['diff_mean'] >= -r['diff_se'] for n, r in b['per_robots'].items()}
b_safe = b['new_collisions'] == 0 and b['new_deadlocks'] == 0
out = {'a_ships': a['ships'], 'b_not_worse': b_ok, 'b_safe': b_safe,
       'ships': bool(a['ships'] and all(b_ok.values()) and b_safe),
       'new_best': a['new_best'],
       'a': {n: {k: r[k] for k in ('new_mean', 'old_mean', 'diff_mean', 'diff_se', 'passes')}
             for n, r in a['per_robots'].items()},
       'b': {n: {k: r[k] for k in ('new_mean', 'old_mean', 'diff_mean', 'diff_se')}
             for n, r in b['per_robots'].items()}}
print(json.dumps(out, indent=2))
write_result('runs/s15f/verdict.json', out, indent=2, sort_keys=True)
