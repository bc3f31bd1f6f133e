#!/bin/bash
# session 9 rule t (runs/s9f/rule_t.txt): the fleet policy's sampling temperature on validation.
# Run after runs/s9f/verdict.json exists; NETS = the three selected checkpoints that ship.
cd /work/main && source env.sh
NETS=${NETS:?set NETS to the three run folders}
for T in 0.85 1.0 1.2 1.5; do
  python bench/bench_fleet_rl.py --models $NETS --temperature $T --ticks 2000 \
    --eval-seeds 937 938 939 940 941 942 --split validation --stores 13x13 --shields pibt \
    --bare-stores --out runs/s9f/temp_$T.json > runs/s9f/temp_$T.log 2>&1
done
# T* = the highest mean over the 3 networks and N in {4, 8}; a tie goes to 1.0, then nearer 1.0
best=$(python - <<'PY'
import json
from training.fleet_select import per_model, score
import numpy as np
rows = {}
for t in ('0.85', '1.0', '1.2', '1.5'):
    tables = per_model(json.load(open(f'runs/s9f/temp_{t}.json')))
    rows[t] = float(np.mean([score(tab) for tab in tables.values()]))
    print(f'T {t}: score {rows[t]:.3f}', file=__import__('sys').stderr)
best = max(rows, key=lambda t: (round(rows[t], 9), t == '1.0', -abs(float(t) - 1.0)))
json.dump({'scores': rows, 'chosen': best}, open('runs/s9f/temp_choice.json', 'w'), indent=2)
print(best)
PY
)
echo "T* = $best $(date)" >> runs/s9f/chain.log
if [ "$best" != "1.0" ]; then
  for T in $best 1.0; do
    python bench/bench_fleet_rl.py --models $NETS --temperature $T --ticks 2000 \
      --eval-seeds 943 944 945 946 947 948 --split validation --stores 13x13 --shields pibt \
      --bare-stores --out runs/s9f/tdec_$T.json > runs/s9f/tdec_$T.log 2>&1
  done
  names=$(for p in $NETS; do basename $p; done | tr '\n' ' ')
  python -m training.fleet_select decide runs/s9f/tdec_$best.json --old-bench runs/s9f/tdec_1.0.json \
    --new $names --old $names --out runs/s9f/tverdict.json > runs/s9f/tverdict.log 2>&1
  echo "t verdict done $(date)" >> runs/s9f/chain.log
fi
