#!/bin/bash
# session 16, rule runs/s16f/rule.txt step 1: prioritized_orders (P) and the planners on the order
# seeds of C12 and C13 (2,000 ticks, validation lists); T's rows are runs/s14f/decide.json and
# runs/s15f/decide.json; runs/s16f/val.py pairs them
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
python bench/bench_fleet_rl.py --ticks 2000 --eval-seeds 862 863 864 865 866 867 877 878 879 880 881 882 \
  --split validation --stores 13x13 --bare-stores --planners independent prioritized pibt prioritized_orders \
  --jobs 2 --out runs/s16f/val.json > runs/s16f/val.log 2>&1
python runs/s16f/val.py > runs/s16f/val_verdict.log 2>&1
echo "P validation done $(date)" >> runs/s16f/chain.log
