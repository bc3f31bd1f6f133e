#!/bin/bash
# session 9: single-robot candidate B (runs/s9s/rule.txt): train, export, validate; A re-measured
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock; flock 9
train() {  # $1 = seed
  python -m training.imitation --config training/configs/experiments/s9_single_e4.yaml \
    --seed $1 --out runs/s9s/b_s$1 > runs/s9s/train_$1.log 2>&1
  python -m training.export runs/s9s/b_s$1/dagger_picker.zip --name dagger_e4_s$1 \
    --out bench/models --no-zip > runs/s9s/export_$1.log 2>&1
  echo "B seed $1 done $(date)" >> runs/s9s/chain.log
}
ev() {  # $1 = net, $2 = items
  out=runs/s9s/$1_i$2.json
  [ -f $out ] && return
  darkstore eval --policy ppo --model bench/models/$1.onnx --stores validation --split validation \
    --items $2 --episodes 250 --seed 8 --json $out > runs/s9s/$1_i$2.log 2>&1
}
train 0 & train 1 & wait
train 2 &
for net in dagger_prev_2m_s0 dagger_prev_2m_s1 dagger_prev_2m_s2 dagger_e4_s0 dagger_e4_s1; do
  for items in 3 10; do ev $net $items; done
done
wait
for items in 3 10; do ev dagger_e4_s2 $items; done
echo "evals done $(date)" >> runs/s9s/chain.log
