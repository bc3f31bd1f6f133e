#!/bin/bash
# session 10: rule share (runs/s10f/rule_share.txt): re-select Y's checkpoints by share of
# prioritized on S6, decide against E* on C6; under the heavy-job lock
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
for s in 0 1 2; do
  python bench/bench_fleet_rl.py --models runs/s9_lam_$s/checkpoints/* --ticks 2000 \
    --eval-seeds 973 974 975 976 977 978 --split validation --stores 13x13 \
    --shields pibt --bare-stores --out runs/s10f/share_sel_$s.json > runs/s10f/share_sel_$s.log 2>&1
  echo "share select $s done $(date)" >> runs/s10f/chain.log
done
python -m training.fleet_select select runs/s10f/share_sel_0.json runs/s10f/share_sel_1.json \
  runs/s10f/share_sel_2.json --score share --out runs/s10f/share_choice.json > runs/s10f/share_choice.log 2>&1
picked=$(python -c "import json; d=json.load(open('runs/s10f/share_choice.json')); print(' '.join('runs/s9_lam_%s/checkpoints/%s' % (k.split('_')[-1], v['selected']) for k, v in sorted(d.items()) if isinstance(v, dict)))")
echo "share selected: $picked" >> runs/s10f/chain.log
python bench/bench_fleet_rl.py --models $picked runs/s8_es_0/checkpoints/s8_es_0_p4500480 runs/s8_es_1/checkpoints/s8_es_1_p5504000 runs/s8_es_2/checkpoints/s8_es_2_p6000640 \
  --ticks 2000 --eval-seeds 979 980 981 982 983 984 --split validation --stores 13x13 \
  --shields pibt --bare-stores --out runs/s10f/share_decide.json > runs/s10f/share_decide.log 2>&1
new=$(for p in $picked; do basename $p; done | tr '\n' ' ')
python -m training.fleet_select decide runs/s10f/share_decide.json --new $new \
  --old s8_es_0_p4500480 s8_es_1_p5504000 s8_es_2_p6000640 --out runs/s10f/share_verdict.json > runs/s10f/share_verdict.log 2>&1
echo "share verdict done $(date)" >> runs/s10f/chain.log
