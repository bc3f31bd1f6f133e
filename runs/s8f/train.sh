#!/bin/bash
# session 8: candidate E, seeds 0 and 1 side by side, then seed 2 (runs/s8f/rule.txt)
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock; flock 9
for s in 0 1; do
  python -m training.fleet_imitation --config training/configs/experiments/s8_es.yaml --seed $s > runs/s8f/train_$s.log 2>&1 &
done
wait
echo "seeds 0 1 done $(date)" >> runs/s8f/chain.log
python -m training.fleet_imitation --config training/configs/experiments/s8_es.yaml --seed 2 > runs/s8f/train_2.log 2>&1
echo "seed 2 done $(date)" >> runs/s8f/chain.log
