#!/bin/bash
# session 17: rule runs/s17/rule_s.txt, second amendment (13:07): chain_s.sh's selection benches
# ran the bench's default look-ahead rows too (not used by the rule, too slow for its time limit);
# stopped, and the rest of the chain runs from here without them (--lookahead with no spec)
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
echo "S selection (restarted without look-ahead rows) $(date)" >> runs/s17/chain.log
for s in 0 1 2; do
  python bench/bench_fleet_rl.py --models runs/s17_por_$s/checkpoints/* --ticks 2000 \
    --eval-seeds 887 888 889 890 891 892 --split validation --stores 13x13 \
    --shields pibt --bare-stores --lookahead --planners prioritized pibt --out runs/s17/sel_$s.json > runs/s17/sel_$s.log 2>&1 &
  if [ $s = 1 ]; then wait; fi
done
wait
echo "selection benches done $(date)" >> runs/s17/chain.log
python -m training.fleet_select select runs/s17/sel_0.json runs/s17/sel_1.json \
  runs/s17/sel_2.json --score share --out runs/s17/choice.json > runs/s17/choice.log 2>&1
picked=$(python -c "import json; d=json.load(open('runs/s17/choice.json')); print(' '.join('runs/s17_por_%s/checkpoints/%s' % (k.split('_')[-1], v['selected']) for k, v in sorted(d.items()) if isinstance(v, dict)))")
echo "selected: $picked" >> runs/s17/chain.log
python bench/bench_fleet_rl.py --models $picked runs/s12_seq_0/checkpoints/s12_seq_0_p3000320 runs/s12_seq_1/checkpoints/s12_seq_1_p5002240 runs/s12_seq_2/checkpoints/s12_seq_2_p5504000 \
  --ticks 2000 --eval-seeds 893 894 895 896 897 898 --split validation --stores 13x13 \
  --shields pibt --bare-stores --lookahead --planners prioritized pibt --jobs 2 --out runs/s17/decide.json > runs/s17/decide.log 2>&1
new=$(for p in $picked; do basename $p; done | tr '\n' ' ')
python -m training.fleet_select decide runs/s17/decide.json --new $new \
  --old s12_seq_0_p3000320 s12_seq_1_p5002240 s12_seq_2_p5504000 --out runs/s17/verdict.json > runs/s17/verdict.log 2>&1
echo "verdict done $(date)" >> runs/s17/chain.log
# the diagnostic, deciding nothing: the same configuration taught by prioritized, DAgger only
for s in 0 1 2; do
  python -m training.fleet_imitation --config training/configs/experiments/s12_seq.yaml --seed $s \
    --timesteps 0 --name s17_qdag > runs/s17/qdag_$s.log 2>&1 &
done
wait
python bench/bench_fleet_rl.py --models runs/s17_qdag_0 runs/s17_qdag_1 runs/s17_qdag_2 --ticks 2000 \
  --eval-seeds 887 888 889 890 891 892 --split validation --stores 13x13 \
  --shields pibt --bare-stores --lookahead --planners prioritized pibt --jobs 2 --out runs/s17/diag_dagger.json > runs/s17/diag_dagger.log 2>&1
echo "diagnostic done $(date)" >> runs/s17/chain.log
