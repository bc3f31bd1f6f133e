#!/bin/bash
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock; flock 9
python -m training.fleet_imitation --config training/configs/experiments/s8_es12.yaml --seed 0 > runs/s8f/train_es12.log 2>&1 &
python -m training.fleet_imitation --config training/configs/experiments/s8_team.yaml --seed 0 > runs/s8f/train_team.log 2>&1
echo "team trained $(date)" >> runs/s8f/chain.log
python bench/bench_fleet_rl.py --models runs/s8_team_0/checkpoints/* --ticks 2000 \
  --eval-seeds 913 914 915 916 917 918 --split validation --stores 13x13 \
  --shields pibt --bare-stores --out runs/s8f/diag_team.json > runs/s8f/diag_team.log 2>&1
echo "team benched $(date)" >> runs/s8f/chain.log
wait
echo "es12 trained $(date)" >> runs/s8f/chain.log
late=$(ls -d runs/s8_es12_0/checkpoints/* | awk -F_p '$NF > 6000640')
python bench/bench_fleet_rl.py --models $late --ticks 2000 \
  --eval-seeds 913 914 915 916 917 918 --split validation --stores 13x13 \
  --shields pibt --bare-stores --out runs/s8f/diag_es12.json > runs/s8f/diag_es12.log 2>&1
echo "es12 benched $(date)" >> runs/s8f/chain.log
