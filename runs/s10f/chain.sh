#!/bin/bash
# session 10: candidate Z (runs/s10f/rule.txt): three trainings side by side, then the
# selection and decision benches, all under the heavy-job lock (CI runs take it too)
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
echo "Z trainings start $(date)" >> runs/s10f/chain.log
for s in 0 1 2; do
  python -m training.fleet_imitation --config training/configs/experiments/s10_lam7.yaml --seed $s > runs/s10f/train_$s.log 2>&1 &
done
wait
echo "Z seeds 0 1 2 done $(date)" >> runs/s10f/chain.log
for s in 0 1 2; do
  python bench/bench_fleet_rl.py --models runs/s10_lam7_$s/checkpoints/* --ticks 2000 \
    --eval-seeds 961 962 963 964 965 966 --split validation --stores 13x13 \
    --shields pibt --bare-stores --out runs/s10f/sel_$s.json > runs/s10f/sel_$s.log 2>&1
  echo "Z select $s done $(date)" >> runs/s10f/chain.log
done
python -m training.fleet_select select runs/s10f/sel_0.json runs/s10f/sel_1.json \
  runs/s10f/sel_2.json --out runs/s10f/choice.json > runs/s10f/choice.log 2>&1
picked=$(python -c "import json; d=json.load(open('runs/s10f/choice.json')); print(' '.join('runs/s10_lam7_%s/checkpoints/%s' % (k.split('_')[-1], v['selected']) for k, v in sorted(d.items()) if isinstance(v, dict)))")
echo "Z selected: $picked" >> runs/s10f/chain.log
python bench/bench_fleet_rl.py --models $picked runs/s8_es_0/checkpoints/s8_es_0_p4500480 runs/s8_es_1/checkpoints/s8_es_1_p5504000 runs/s8_es_2/checkpoints/s8_es_2_p6000640 \
  --ticks 2000 --eval-seeds 967 968 969 970 971 972 --split validation --stores 13x13 \
  --shields pibt --bare-stores --out runs/s10f/decide.json > runs/s10f/decide.log 2>&1
new=$(for p in $picked; do basename $p; done | tr '\n' ' ')
python -m training.fleet_select decide runs/s10f/decide.json --new $new \
  --old s8_es_0_p4500480 s8_es_1_p5504000 s8_es_2_p6000640 --out runs/s10f/verdict.json > runs/s10f/verdict.log 2>&1
echo "Z verdict done $(date)" >> runs/s10f/chain.log
