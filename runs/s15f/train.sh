#!/bin/bash
# session 15, rule runs/s15f/rule.txt: train U, three seeds side by side (2 cores)
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
C=training/configs/experiments/s15_xit.yaml
for s in 0 1 2; do
  I=$(ls -d runs/s12_seq_${s}/checkpoints/s12_seq_${s}_p* | grep -E 'p3000320|p5002240|p5504000')
  python -m training.fleet_imitation --config $C --seed $s --init $I > runs/s15f/train_$s.log 2>&1 &
done
wait
echo "U training done $(date)" >> runs/s15f/chain.log
