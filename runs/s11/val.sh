#!/bin/bash
# Session 11 step 1 (rule.txt): the temperature sweep on validation:48 in two halves side by
# side, then the argmax of each seed for information. Run from the repo root, under the heavy lock.
set -euo pipefail
PY=.venv/bin/python
$PY -m training.sweep_temperature --stem dagger_prev_2m --stores validation:48 \
    --temperatures 0.1 0.2 --episodes 60 --min-success 0.999 --out runs/s11/sweep_a.json \
    > runs/s11/sweep_a.log 2>&1 &
$PY -m training.sweep_temperature --stem dagger_prev_2m --stores validation:48 \
    --temperatures 0.35 0.5 --episodes 60 --min-success 0.999 --out runs/s11/sweep_b.json \
    > runs/s11/sweep_b.log 2>&1 &
wait || true
for items in 3 10; do
  for s in 0 1 2; do
    .venv/bin/darkstore eval --policy ppo --model bench/models/dagger_prev_2m_s$s.onnx \
        --stores validation:48 --split validation --items $items --episodes 60 \
        --json runs/s11/argmax_s${s}_i$items.json > runs/s11/argmax_s${s}_i$items.log 2>&1 &
    if [ $s = 1 ]; then wait; fi
  done
  wait
done
