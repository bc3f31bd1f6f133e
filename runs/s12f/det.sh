#!/bin/bash
# session 12 diagnostic (chooses nothing): the shipped Q network's most likely action against its
# sampled draw, on fresh validation order seeds 813-818 (for the README's planner_deterministic row)
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
m=runs/s12_seq_1/checkpoints/s12_seq_1_p5002240
python bench/bench_fleet_rl.py --models $m --ticks 2000 --eval-seeds 813 814 815 816 817 818 \
  --split validation --stores 13x13 --shields pibt --deterministic --bare-stores \
  --out runs/s12f/val_det.json > runs/s12f/val_det.log 2>&1 &
python bench/bench_fleet_rl.py --models $m --ticks 2000 --eval-seeds 813 814 815 816 817 818 \
  --split validation --stores 13x13 --shields pibt --bare-stores \
  --out runs/s12f/val_sampled.json > runs/s12f/val_sampled.log 2>&1 &
wait
