#!/bin/bash
# session 17, rule runs/s17/rule.txt step 2: P' replaces P's rows in the test bench
# (bench/results/fleet_rl.json); P's old rows kept first; the prioritized rows must come out equal
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
python runs/s17/compare.py --keep bench/results/fleet_rl.json --out runs/s17/test_before_rows.json
python bench/bench_fleet_rl.py --ticks 2000 --orders 3000 --robots 4 8 \
  --eval-seeds 1019 1020 1021 1022 1023 1024 --split test --stores 13x13 22x31 \
  --planners prioritized prioritized_orders --jobs 2 \
  --add-to bench/results/fleet_rl.json --replace prioritized_orders \
  --out bench/results/fleet_rl.json > runs/s17/test.log 2>&1
for s in 13x13 22x31; do
  python runs/s17/compare.py --new bench/results/fleet_rl.json --before runs/s17/test_before_rows.json \
    --t bench/results/fleet_rl.json --store $s --out runs/s17/test_verdict_$s.json
done > runs/s17/test_verdict.log 2>&1
echo "P' test done $(date)" >> runs/s17/chain.log
