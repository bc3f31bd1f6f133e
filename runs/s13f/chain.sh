#!/bin/bash
# session 13: rule runs/s13f/rule.txt (candidate R, the committed teacher): train 3 seeds side by
# side, select on S10, decide on C10 against the shipped Q*; under the heavy-job lock.
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
echo "R trainings start $(date)" >> runs/s13f/chain.log
for s in 0 1 2; do
  python -m training.fleet_imitation --config training/configs/experiments/s13_com.yaml --seed $s > runs/s13f/train_$s.log 2>&1 &
done
wait
echo "R seeds 0 1 2 done $(date)" >> runs/s13f/chain.log
# selection: two benches side by side (2 cores), then the third
for s in 0 1 2; do
  python bench/bench_fleet_rl.py --models runs/s13_com_$s/checkpoints/* --ticks 2000 \
    --eval-seeds 831 832 833 834 835 836 --split validation --stores 13x13 \
    --shields pibt --bare-stores --out runs/s13f/sel_$s.json > runs/s13f/sel_$s.log 2>&1 &
  if [ $s = 1 ]; then wait; fi
done
wait
echo "selection benches done $(date)" >> runs/s13f/chain.log
python -m training.fleet_select select runs/s13f/sel_0.json runs/s13f/sel_1.json \
  runs/s13f/sel_2.json --score share --out runs/s13f/choice.json > runs/s13f/choice.log 2>&1
picked=$(python -c "import json; d=json.load(open('runs/s13f/choice.json')); print(' '.join('runs/s13_com_%s/checkpoints/%s' % (k.split('_')[-1], v['selected']) for k, v in sorted(d.items()) if isinstance(v, dict)))")
echo "selected: $picked" >> runs/s13f/chain.log
python bench/bench_fleet_rl.py --models $picked runs/s12_seq_0/checkpoints/s12_seq_0_p3000320 runs/s12_seq_1/checkpoints/s12_seq_1_p5002240 runs/s12_seq_2/checkpoints/s12_seq_2_p5504000 \
  --ticks 2000 --eval-seeds 837 838 839 840 841 842 --split validation --stores 13x13 \
  --shields pibt --bare-stores --out runs/s13f/decide.json > runs/s13f/decide.log 2>&1
new=$(for p in $picked; do basename $p; done | tr '\n' ' ')
python -m training.fleet_select decide runs/s13f/decide.json --new $new \
  --old s12_seq_0_p3000320 s12_seq_1_p5002240 s12_seq_2_p5504000 --out runs/s13f/verdict.json > runs/s13f/verdict.log 2>&1
echo "verdict done $(date)" >> runs/s13f/chain.log
