"""Exit 0 if RUN's argmax (ppo) meets every aim on validation (rule.txt), else 1."""
import json
import sys

run = sys.argv[1]
ok = True
for n, cap in ((3, 1.02), (10, 1.04)):
    r = json.load(open(f'{run}/val_{n}.json'))['ppo']
    ok &= r['success_rate'] == 1.0 and r['collisions_per_episode'] == 0.0
    ok &= r['steps_over_optimal_mean'] <= cap and r['episodes'] == 400
print(run, 'qualifies' if ok else 'does not qualify')
sys.exit(0 if ok else 1)
