#!/bin/bash
# session 14, rule runs/s14f/rule.txt step 1 (candidate T, the look-ahead layer): selection on S12
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
Q="runs/s12_seq_0/checkpoints/s12_seq_0_p3000320 runs/s12_seq_1/checkpoints/s12_seq_1_p5002240 runs/s12_seq_2/checkpoints/s12_seq_2_p5504000"
python bench/bench_fleet_rl.py --models $Q --ticks 1000 --eval-seeds 856 857 858 859 860 861 \
  --split validation --stores 13x13 --shields pibt --lookahead 8:4 8:8 16:8 16:16 --bare-stores \
  --jobs 2 --out runs/s14f/sel.json > runs/s14f/sel.log 2>&1
python runs/s14f/pick.py runs/s14f/sel.json runs/s14f/choice.json > runs/s14f/choice.log 2>&1
echo "T selection done $(date)" >> runs/s14f/chain.log
