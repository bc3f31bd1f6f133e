#!/bin/bash
# session 16, rule runs/s16f/rule.txt step 3 (a diagnostic): larger fleets on 13x13
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
Q="runs/s12_seq_0/checkpoints/s12_seq_0_p3000320 runs/s12_seq_1/checkpoints/s12_seq_1_p5002240 runs/s12_seq_2/checkpoints/s12_seq_2_p5504000"
python bench/bench_fleet_rl.py --models $Q --ticks 1000 --robots 12 16 --eval-seeds 884 885 886 \
  --split validation --stores 13x13 --shields pibt --lookahead --bare-stores \
  --planners prioritized pibt prioritized_orders --jobs 2 --out runs/s16f/big.json > runs/s16f/big.log 2>&1
echo "P big fleets done $(date)" >> runs/s16f/chain.log
