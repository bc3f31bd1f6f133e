#!/bin/bash
# session 8: the selection and decision benches of runs/s8f/rule.txt, as the runs finish
cd /work/main && source env.sh
sel() {  # $1 = seed
  while [ ! -f runs/s8_es_$1/model.json ]; do sleep 20; done
  python bench/bench_fleet_rl.py --models runs/s8_es_$1/checkpoints/* --ticks 2000 \
    --eval-seeds 913 914 915 916 917 918 --split validation --stores 13x13 \
    --shields pibt --bare-stores --out runs/s8f/select_$1.json > runs/s8f/select_$1.log 2>&1
  echo "select $1 done $(date)" >> runs/s8f/chain.log
}
sel 0; sel 1; sel 2
python -m training.fleet_select select runs/s8f/select_0.json runs/s8f/select_1.json \
  runs/s8f/select_2.json --out runs/s8f/choice.json > runs/s8f/choice.log 2>&1
picked=$(python -c "import json; d=json.load(open('runs/s8f/choice.json')); print(' '.join('runs/s8_es_%s/checkpoints/%s' % (k.split('_')[-1], v['selected']) for k, v in sorted(d.items())))")
echo "selected: $picked" >> runs/s8f/chain.log
python bench/bench_fleet_rl.py --models $picked runs/s7_long_0 runs/s7_long_1 runs/s7_long_2 \
  --ticks 2000 --eval-seeds 919 920 921 922 923 924 --split validation --stores 13x13 \
  --shields pibt --bare-stores --out runs/s8f/decide.json > runs/s8f/decide.log 2>&1
new=$(for p in $picked; do basename $p; done | tr '\n' ' ')
python -m training.fleet_select decide runs/s8f/decide.json --new $new \
  --old s7_long_0 s7_long_1 s7_long_2 --out runs/s8f/verdict.json > runs/s8f/verdict.log 2>&1
echo "verdict done $(date)" >> runs/s8f/chain.log
