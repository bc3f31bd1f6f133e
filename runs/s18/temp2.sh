#!/bin/bash
# session 18: rule runs/s18/rule_temp.txt, amendment 1 (the screen re-run on 56cd566) and step 2
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
M="runs/s17_por_0/checkpoints/s17_por_0_p3000320 runs/s17_por_1/checkpoints/s17_por_1_p3000320 runs/s17_por_2/checkpoints/s17_por_2_p3000320"
common="--ticks 2000 --split validation --stores 13x13 --shields pibt --lookahead --jobs 2"
mkdir -p runs/s18/recheck
echo "recheck start $(date) at $(git rev-parse --short HEAD)" >> runs/s18/temp.log
python bench/bench_fleet_rl.py --models $M $common --eval-seeds 5 6 7 8 9 10 --planners prioritized \
  --out runs/s18/recheck/scr_t1.json > runs/s18/recheck/scr_t1.log 2>&1
python bench/bench_fleet_rl.py --models $M $common --eval-seeds 5 6 7 8 9 10 --planners --temperature 0.7 \
  --out runs/s18/recheck/scr_t07.json > runs/s18/recheck/scr_t07.log 2>&1
python bench/bench_fleet_rl.py --models $M $common --eval-seeds 5 6 7 8 9 10 --planners --temperature 0.5 \
  --out runs/s18/recheck/scr_t05.json > runs/s18/recheck/scr_t05.log 2>&1
python bench/bench_fleet_rl.py --models $M $common --eval-seeds 5 6 7 8 9 10 --planners --deterministic \
  --out runs/s18/recheck/scr_det.json > runs/s18/recheck/scr_det.log 2>&1
python runs/s18/temp_compare.py recheck --out runs/s18/recheck/screen.json >> runs/s18/temp.log 2>&1
chosen=$(python -c "import json; print(json.load(open('runs/s18/recheck/screen.json'))['chosen'])")
echo "step 2 with $chosen $(date)" >> runs/s18/temp.log
flag=$(python -c "print({'t07': '--temperature 0.7', 't05': '--temperature 0.5', 'det': '--deterministic'}['$chosen'])")
python bench/bench_fleet_rl.py --models $M $common --eval-seeds 11 12 13 14 15 16 --planners prioritized pibt \
  --out runs/s18/dec_t1.json > runs/s18/dec_t1.log 2>&1
python bench/bench_fleet_rl.py --models $M $common --eval-seeds 11 12 13 14 15 16 --planners $flag \
  --out runs/s18/dec_$chosen.json > runs/s18/dec_$chosen.log 2>&1
python runs/s18/temp_compare.py decide --chosen $chosen --out runs/s18/decision.json >> runs/s18/temp.log 2>&1
echo "step 2 done $(date)" >> runs/s18/temp.log
