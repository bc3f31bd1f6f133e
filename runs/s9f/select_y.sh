#!/bin/bash
# session 9: the selection and decision benches of runs/s9f/rule_y.txt, as the runs finish
cd /work/main && source env.sh
sel() {  # $1 = seed
  while [ ! -f runs/s9_lam_$1/model.json ]; do sleep 20; done
  python bench/bench_fleet_rl.py --models runs/s9_lam_$1/checkpoints/* --ticks 2000 \
    --eval-seeds 949 950 951 952 953 954 --split validation --stores 13x13 \
    --shields pibt --bare-stores --out runs/s9f/sel_y_$1.json > runs/s9f/sel_y_$1.log 2>&1
  echo "Y select $1 done $(date)" >> runs/s9f/chain.log
}
sel 0; sel 1; sel 2
python -m training.fleet_select select runs/s9f/sel_y_0.json runs/s9f/sel_y_1.json \
  runs/s9f/sel_y_2.json --out runs/s9f/choice_y.json > runs/s9f/choice_y.log 2>&1
picked=$(python -c "import json; d=json.load(open('runs/s9f/choice_y.json')); print(' '.join('runs/s9_lam_%s/checkpoints/%s' % (k.split('_')[-1], v['selected']) for k, v in sorted(d.items()) if isinstance(v, dict)))")
echo "Y selected: $picked" >> runs/s9f/chain.log
python bench/bench_fleet_rl.py --models $picked runs/s8_es_0/checkpoints/s8_es_0_p4500480 runs/s8_es_1/checkpoints/s8_es_1_p5504000 runs/s8_es_2/checkpoints/s8_es_2_p6000640 \
  --ticks 2000 --eval-seeds 955 956 957 958 959 960 --split validation --stores 13x13 \
  --shields pibt --bare-stores --out runs/s9f/decide_y.json > runs/s9f/decide_y.log 2>&1
new=$(for p in $picked; do basename $p; done | tr '\n' ' ')
python -m training.fleet_select decide runs/s9f/decide_y.json --new $new \
  --old s8_es_0_p4500480 s8_es_1_p5504000 s8_es_2_p6000640 --out runs/s9f/verdict_y.json > runs/s9f/verdict_y.log 2>&1
echo "Y verdict done $(date)" >> runs/s9f/chain.log
