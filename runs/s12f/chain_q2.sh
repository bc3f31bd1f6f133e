#!/bin/bash
# session 12: rule runs/s12f/rule_q2.txt (candidate Q2, consistent DAgger rows): train 3 seeds side by
# side, select on S9, decide on C9 against the shipped Q*; under the heavy-job lock.
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
echo "Q2 trainings start $(date)" >> runs/s12f/chain.log
for s in 0 1 2; do
  python -m training.fleet_imitation --config training/configs/experiments/s12_cons.yaml --seed $s > runs/s12f/q2_train_$s.log 2>&1 &
done
wait
echo "Q2 seeds 0 1 2 done $(date)" >> runs/s12f/chain.log
# selection: two benches side by side (2 cores), then the third
for s in 0 1 2; do
  python bench/bench_fleet_rl.py --models runs/s12_cons_$s/checkpoints/* --ticks 2000 \
    --eval-seeds 819 820 821 822 823 824 --split validation --stores 13x13 \
    --shields pibt --bare-stores --out runs/s12f/q2_sel_$s.json > runs/s12f/q2_sel_$s.log 2>&1 &
  if [ $s = 1 ]; then wait; fi
done
wait
echo "selection benches done $(date)" >> runs/s12f/chain.log
python -m training.fleet_select select runs/s12f/q2_sel_0.json runs/s12f/q2_sel_1.json \
  runs/s12f/q2_sel_2.json --score share --out runs/s12f/q2_choice.json > runs/s12f/q2_choice.log 2>&1
picked=$(python -c "import json; d=json.load(open('runs/s12f/q2_choice.json')); print(' '.join('runs/s12_cons_%s/checkpoints/%s' % (k.split('_')[-1], v['selected']) for k, v in sorted(d.items()) if isinstance(v, dict)))")
echo "selected: $picked" >> runs/s12f/chain.log
python bench/bench_fleet_rl.py --models $picked runs/s12_seq_0/checkpoints/s12_seq_0_p3000320 runs/s12_seq_1/checkpoints/s12_seq_1_p5002240 runs/s12_seq_2/checkpoints/s12_seq_2_p5504000 \
  --ticks 2000 --eval-seeds 825 826 827 828 829 830 --split validation --stores 13x13 \
  --shields pibt --bare-stores --out runs/s12f/q2_decide.json > runs/s12f/q2_decide.log 2>&1
new=$(for p in $picked; do basename $p; done | tr '\n' ' ')
python -m training.fleet_select decide runs/s12f/q2_decide.json --new $new \
  --old s12_seq_0_p3000320 s12_seq_1_p5002240 s12_seq_2_p5504000 --out runs/s12f/q2_verdict.json > runs/s12f/q2_verdict.log 2>&1
echo "verdict done $(date)" >> runs/s12f/chain.log
