#!/bin/bash
cd /work/main && source env.sh
while ! grep -q "select 1 done" runs/s8f/chain.log; do sleep 10; done
for v in wide deep; do
  python -m training.fleet_imitation --config training/configs/experiments/s8_diag_$v.yaml --seed 0 > runs/s8f/diag_$v.log 2>&1
done
echo "diag done $(date)" >> runs/s8f/chain.log
