#!/bin/bash
# session 9: candidate X, seeds 0 and 1 side by side, then seed 2 (runs/s9f/rule.txt)
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock; flock 9
for s in 0 1; do
  python -m training.fleet_imitation --config training/configs/experiments/s9_sight.yaml --seed $s > runs/s9f/train_$s.log 2>&1 &
done
wait
echo "seeds 0 1 done $(date)" >> runs/s9f/chain.log
python -m training.fleet_imitation --config training/configs/experiments/s9_sight.yaml --seed 2 > runs/s9f/train_2.log 2>&1
echo "seed 2 done $(date)" >> runs/s9f/chain.log
