#!/bin/bash
# session 9: candidate Y (runs/s9f/rule_y.txt), seeds 0 1 2 side by side, once single-robot
# candidate B's trainings are done (B's rule caps their wall time; Y must not slow them)
cd /work/main && source env.sh
while ! grep -q "B seed 2 done" runs/s9s/chain.log 2>/dev/null; do sleep 20; done
echo "Y trainings start $(date)" >> runs/s9f/chain.log
for s in 0 1 2; do
  python -m training.fleet_imitation --config training/configs/experiments/s9_lam.yaml --seed $s > runs/s9f/train_y_$s.log 2>&1 &
done
wait
echo "Y seeds 0 1 2 done $(date)" >> runs/s9f/chain.log
