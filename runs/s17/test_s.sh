#!/bin/bash
# session 17, rule runs/s17/rule_s.txt step 3 (S shipped): the fleet test bench, once, on the fresh
# test order seeds 1025-1030 (the bench default now), the three selected S networks, the bench's
# defaults otherwise (the look-ahead rows and every planner included)
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
echo "S test bench starts $(date)" >> runs/s17/chain.log
python bench/bench_fleet_rl.py --models runs/s17_por_0/checkpoints/s17_por_0_p3000320 \
  runs/s17_por_1/checkpoints/s17_por_1_p3000320 runs/s17_por_2/checkpoints/s17_por_2_p3000320 \
  --jobs 2 > runs/s17/test_bench.log 2>&1
echo "S test bench done $(date)" >> runs/s17/chain.log
