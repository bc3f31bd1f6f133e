#!/bin/bash
# session 11: rule runs/s11f/rule.txt (candidate W): train 3 seeds side by side, select on S7,
# decide on C7 against Y'*; under the heavy-job lock (after the single-robot test bench)
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
echo "W trainings start $(date)" >> runs/s11f/chain.log
for s in 0 1 2; do
  python -m training.fleet_imitation --config training/configs/experiments/s11_dwell.yaml --seed $s > runs/s11f/train_$s.log 2>&1 &
done
wait
echo "W seeds 0 1 2 done $(date)" >> runs/s11f/chain.log
for s in 0 1 2; do
  python bench/bench_fleet_rl.py --models runs/s11_dwell_$s/checkpoints/* --ticks 2000 \
    --eval-seeds 985 986 987 988 989 990 --split validation --stores 13x13 \
    --shields pibt --bare-stores --out runs/s11f/sel_$s.json > runs/s11f/sel_$s.log 2>&1
  echo "select $s done $(date)" >> runs/s11f/chain.log
done
python -m training.fleet_select select runs/s11f/sel_0.json runs/s11f/sel_1.json \
  runs/s11f/sel_2.json --score share --out runs/s11f/choice.json > runs/s11f/choice.log 2>&1
picked=$(python -c "import json; d=json.load(open('runs/s11f/choice.json')); print(' '.join('runs/s11_dwell_%s/checkpoints/%s' % (k.split('_')[-1], v['selected']) for k, v in sorted(d.items()) if isinstance(v, dict)))")
echo "selected: $picked" >> runs/s11f/chain.log
python bench/bench_fleet_rl.py --models $picked runs/s9_lam_0/checkpoints/s9_lam_0_p5504000 runs/s9_lam_1/checkpoints/s9_lam_1_p5504000 runs/s9_lam_2/checkpoints/s9_lam_2_p6000640 \
  --ticks 2000 --eval-seeds 991 992 993 994 995 996 --split validation --stores 13x13 \
  --shields pibt --bare-stores --out runs/s11f/decide.json > runs/s11f/decide.log 2>&1
new=$(for p in $picked; do basename $p; done | tr '\n' ' ')
python -m training.fleet_select decide runs/s11f/decide.json --new $new \
  --old s9_lam_0_p5504000 s9_lam_1_p5504000 s9_lam_2_p6000640 --out runs/s11f/verdict.json > runs/s11f/verdict.log 2>&1
echo "verdict done $(date)" >> runs/s11f/chain.log
