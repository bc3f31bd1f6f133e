#!/bin/bash
# usage: runs/s6b/eval.sh RUN_DIR   (validation: argmax and sampled at T = 0.5, 3 and 10 items)
set -e
run=$1
for n in 3 10; do
  darkstore eval --policy ppo --policy ppo_sampled --temperature 0.5 --model $run/dagger_picker.zip \
    --stores validation --split validation --items $n --episodes 50 --json $run/val_$n.json > $run/val_$n.txt 2>&1
done
