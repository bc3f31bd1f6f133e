#!/bin/bash
# session 15, rule runs/s15f/rule.txt: train U, three seeds side by side (2 cores)
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
C=training/configs/experiments/s15_xit.yaml
I=(runs/s12_seq_0/checkpoints/s12_seq_0_p3000320 runs/s12_seq_1/checkpoints/s12_seq_1_p5002240
   runs/s12_seq_2/checkpoints/s12_seq_2_p5504000)
pids=()
for s in 0 1 2; do
  python -m training.fleet_imitation --config $C --seed $s --init ${I[$s]} > runs/s15f/train_$s.log 2>&1 &
  pids+=($!)
done
for s in 0 1 2; do
  wait ${pids[$s]} || { echo "U training seed $s FAILED $(date)" >> runs/s15f/chain.log; exit 1; }
done
echo "U training done $(date)" >> runs/s15f/chain.log
