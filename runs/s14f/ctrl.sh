#!/bin/bash
# session 14, runs/s14f/rule_ctrl.txt: the distance rule as the look-ahead's base, on C12
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
H=$(python -c "import json; print(json.load(open('runs/s14f/choice.json'))['ticks'])")
K=$(python -c "import json; print(json.load(open('runs/s14f/choice.json'))['rollouts'])")
python bench/bench_fleet_rl.py --ticks 2000 --eval-seeds 862 863 864 865 866 867 \
  --split validation --stores 13x13 --rule-betas 4 8 --lookahead $H:$K --bare-stores \
  --jobs 2 --out runs/s14f/ctrl.json > runs/s14f/ctrl.log 2>&1
python runs/s14f/ctrl_pick.py runs/s14f/ctrl.json runs/s14f/decide.json runs/s14f/ctrl_pick.json \
  > runs/s14f/ctrl_pick.log 2>&1
echo "rule control done $(date)" >> runs/s14f/chain.log
