#!/bin/bash
# session 18: rule runs/s18/rule_temp.txt, step 1 (screen) and step 2 (decision)
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
M="runs/s17_por_0/checkpoints/s17_por_0_p3000320 runs/s17_por_1/checkpoints/s17_por_1_p3000320 runs/s17_por_2/checkpoints/s17_por_2_p3000320"
common="--ticks 2000 --split validation --stores 13x13 --shields pibt --lookahead --jobs 2"
echo "screen start $(date)" >> runs/s18/temp.log
python bench/bench_fleet_rl.py --models $M $common --eval-seeds 5 6 7 8 9 10 --planners prioritized \
  --out runs/s18/scr_t1.json > runs/s18/scr_t1.log 2>&1
python bench/bench_fleet_rl.py --models $M $common --eval-seeds 5 6 7 8 9 10 --planners --temperature 0.7 \
  --out runs/s18/scr_t07.json > runs/s18/scr_t07.log 2>&1
python bench/bench_fleet_rl.py --models $M $common --eval-seeds 5 6 7 8 9 10 --planners --temperature 0.5 \
  --out runs/s18/scr_t05.json > runs/s18/scr_t05.log 2>&1
python bench/bench_fleet_rl.py --models $M $common --eval-seeds 5 6 7 8 9 10 --planners --deterministic \
  --out runs/s18/scr_det.json > runs/s18/scr_det.log 2>&1
echo "screen done $(date)" >> runs/s18/temp.log
python runs/s18/temp_compare.py screen --out runs/s18/screen.json >> runs/s18/temp.log 2>&1
