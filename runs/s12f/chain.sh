#!/bin/bash
# session 12: rule runs/s12f/rule.txt (candidate Q, sequential decisions): train 3 seeds side by
# side, select on S8, decide on C8 against the shipped network; under the heavy-job lock.
# The shipped network as a run folder (its zip and card from the package):
#   runs/s9_lam_0/checkpoints/s9_lam_0_p5504000/{model.zip,model.json}
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
echo "Q trainings start $(date)" >> runs/s12f/chain.log
for s in 0 1 2; do
  python -m training.fleet_imitation --config training/configs/experiments/s12_seq.yaml --seed $s > runs/s12f/train_$s.log 2>&1 &
done
wait
echo "Q seeds 0 1 2 done $(date)" >> runs/s12f/chain.log
# selection: two benches side by side (2 cores), then the third
for s in 0 1 2; do
  python bench/bench_fleet_rl.py --models runs/s12_seq_$s/checkpoints/* --ticks 2000 \
    --eval-seeds 801 802 803 804 805 806 --split validation --stores 13x13 \
    --shields pibt --bare-stores --out runs/s12f/sel_$s.json > runs/s12f/sel_$s.log 2>&1 &
  if [ $s = 1 ]; then wait; fi
done
wait
echo "selection benches done $(date)" >> runs/s12f/chain.log
python -m training.fleet_select select runs/s12f/sel_0.json runs/s12f/sel_1.json \
  runs/s12f/sel_2.json --score share --out runs/s12f/choice.json > runs/s12f/choice.log 2>&1
picked=$(python -c "import json; d=json.load(open('runs/s12f/choice.json')); print(' '.join('runs/s12_seq_%s/checkpoints/%s' % (k.split('_')[-1], v['selected']) for k, v in sorted(d.items()) if isinstance(v, dict)))")
echo "selected: $picked" >> runs/s12f/chain.log
python bench/bench_fleet_rl.py --models $picked runs/s9_lam_0/checkpoints/s9_lam_0_p5504000 \
  --ticks 2000 --eval-seeds 807 808 809 810 811 812 --split validation --stores 13x13 \
  --shields pibt --bare-stores --out runs/s12f/decide.json > runs/s12f/decide.log 2>&1
new=$(for p in $picked; do basename $p; done | tr '\n' ' ')
python -m training.fleet_select decide runs/s12f/decide.json --new $new \
  --old s9_lam_0_p5504000 --out runs/s12f/verdict.json > runs/s12f/verdict.log 2>&1
echo "verdict done $(date)" >> runs/s12f/chain.log
