#!/bin/bash
# session 16, rule runs/s16f/rule.txt step 2: prioritized_orders (P) added once to the test bench
# (bench/results/fleet_rl.json: test order seeds 1019-1024, both stores, its own settings); the
# prioritized rows run again and must equal the file's (--add-to refuses otherwise)
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
python bench/bench_fleet_rl.py --ticks 2000 --orders 3000 --robots 4 8 \
  --eval-seeds 1019 1020 1021 1022 1023 1024 --split test --stores 13x13 22x31 \
  --planners prioritized prioritized_orders --jobs 2 \
  --add-to bench/results/fleet_rl.json --out bench/results/fleet_rl.json > runs/s16f/test.log 2>&1
for s in 13x13 22x31; do
  python runs/s16f/val.py --new bench/results/fleet_rl.json --old bench/results/fleet_rl.json \
    --store $s --out runs/s16f/test_verdict_$s.json
done > runs/s16f/test_verdict.log 2>&1
echo "P test done $(date)" >> runs/s16f/chain.log
