#!/bin/bash
# session 14, rule runs/s14f/rule.txt step 2: T (the chosen look-ahead) against the pibt shield on C12
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
Q="runs/s12_seq_0/checkpoints/s12_seq_0_p3000320 runs/s12_seq_1/checkpoints/s12_seq_1_p5002240 runs/s12_seq_2/checkpoints/s12_seq_2_p5504000"
N="s12_seq_0_p3000320 s12_seq_1_p5002240 s12_seq_2_p5504000"
H=$(python -c "import json; print(json.load(open('runs/s14f/choice.json'))['ticks'])")
K=$(python -c "import json; print(json.load(open('runs/s14f/choice.json'))['rollouts'])")
V="mappo + pibt shield + look-ahead ${H}x${K}"
python bench/bench_fleet_rl.py --models $Q --ticks 2000 --eval-seeds 862 863 864 865 866 867 \
  --split validation --stores 13x13 --shields pibt --lookahead $H:$K --bare-stores \
  --jobs 2 --out runs/s14f/decide.json > runs/s14f/decide.log 2>&1
python -m training.fleet_select decide runs/s14f/decide.json --new $N --old $N \
  --variant "$V" --old-variant 'mappo + pibt shield' \
  --out runs/s14f/verdict.json > runs/s14f/verdict.log 2>&1
python -m training.fleet_select decide runs/s14f/decide.json --new $N --old prioritized \
  --variant "$V" --old-variant prioritized \
  --out runs/s14f/vs_prioritized.json > runs/s14f/vs_prioritized.log 2>&1
echo "T decision done $(date)" >> runs/s14f/chain.log
