#!/bin/bash
# session 17, rule runs/s17/rule.txt step 1: P' (prioritized_orders, cost fixed) and prioritized on
# session 16's validation sample; runs/s17/compare.py pairs it with P (runs/s16f/val.json) and T
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
python bench/bench_fleet_rl.py --ticks 2000 --eval-seeds 862 863 864 865 866 867 877 878 879 880 881 882 \
  --split validation --stores 13x13 --bare-stores --planners prioritized prioritized_orders \
  --jobs 2 --out runs/s17/val.json > runs/s17/val.log 2>&1
python runs/s17/compare.py --new runs/s17/val.json --before runs/s16f/val.json \
  --t runs/s14f/decide.json runs/s15f/decide.json --store 13x13 \
  --out runs/s17/val_verdict.json > runs/s17/val_verdict.log 2>&1
echo "P' validation done $(date)" >> runs/s17/chain.log
