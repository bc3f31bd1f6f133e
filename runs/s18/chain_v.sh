#!/bin/bash
# session 18: rule runs/s18/rule_v.txt (candidate V, a 7 x 7 view): train 3 seeds side by side,
# select on seeds 17-22, decide on 23-28 against S*, under the heavy-job lock.
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
echo "V trainings start $(date) at $(git rev-parse --short HEAD)" >> runs/s18/chain_v.log
for s in 0 1 2; do
  python -m training.fleet_imitation --config training/configs/experiments/s18_w3.yaml --seed $s > runs/s18/train_v_$s.log 2>&1 &
done
wait
echo "V seeds 0 1 2 done $(date)" >> runs/s18/chain_v.log
for s in 0 1 2; do
  python bench/bench_fleet_rl.py --models runs/s18_w3_$s/checkpoints/* --ticks 2000 \
    --eval-seeds 17 18 19 20 21 22 --split validation --stores 13x13 --temperature 1 \
    --shields pibt --bare-stores --lookahead --planners prioritized pibt --out runs/s18/sel_v_$s.json > runs/s18/sel_v_$s.log 2>&1 &
  if [ $s = 1 ]; then wait; fi
done
wait
echo "selection benches done $(date)" >> runs/s18/chain_v.log
python -m training.fleet_select select runs/s18/sel_v_0.json runs/s18/sel_v_1.json \
  runs/s18/sel_v_2.json --score share --out runs/s18/choice_v.json > runs/s18/choice_v.log 2>&1
picked=$(python -c "import json; d=json.load(open('runs/s18/choice_v.json')); print(' '.join('runs/s18_w3_%s/checkpoints/%s' % (k.split('_')[-1], v['selected']) for k, v in sorted(d.items()) if isinstance(v, dict)))")
echo "selected: $picked" >> runs/s18/chain_v.log
python bench/bench_fleet_rl.py --models $picked runs/s17_por_0/checkpoints/s17_por_0_p3000320 runs/s17_por_1/checkpoints/s17_por_1_p3000320 runs/s17_por_2/checkpoints/s17_por_2_p3000320 \
  --ticks 2000 --eval-seeds 23 24 25 26 27 28 --split validation --stores 13x13 --temperature 1 \
  --shields pibt --bare-stores --lookahead --planners prioritized pibt --jobs 2 --out runs/s18/decide_v.json > runs/s18/decide_v.log 2>&1
new=$(for p in $picked; do basename $p; done | tr '\n' ' ')
python -m training.fleet_select decide runs/s18/decide_v.json --new $new \
  --old s17_por_0_p3000320 s17_por_1_p3000320 s17_por_2_p3000320 --out runs/s18/verdict_v.json > runs/s18/verdict_v.log 2>&1
echo "verdict done $(date)" >> runs/s18/chain_v.log
# the diagnostic, deciding nothing: V _d10 against S _d10 on the selection sample
python bench/bench_fleet_rl.py --models runs/s18_w3_0/checkpoints/s18_w3_0_d10 runs/s18_w3_1/checkpoints/s18_w3_1_d10 runs/s18_w3_2/checkpoints/s18_w3_2_d10 \
  runs/s17_por_0/checkpoints/s17_por_0_d10 runs/s17_por_1/checkpoints/s17_por_1_d10 runs/s17_por_2/checkpoints/s17_por_2_d10 \
  --ticks 2000 --eval-seeds 17 18 19 20 21 22 --split validation --stores 13x13 --temperature 1 \
  --shields pibt --lookahead --planners --jobs 2 --out runs/s18/diag_v.json > runs/s18/diag_v.log 2>&1
echo "diagnostic done $(date)" >> runs/s18/chain_v.log
