#!/bin/bash
# fresh validation sample for the 2M-vs-1M decision (runs/s7/rule.txt)
cd /work/main && source env.sh
for net in dagger_prev_1m_s0 dagger_prev_1m_s1 dagger_prev_1m_s2 dagger_prev_2m_s0 dagger_prev_2m_s1 dagger_prev_2m_s2; do
  for items in 3 10; do
    out=runs/s7/${net}_i${items}.json
    [ -f $out ] && continue
    darkstore eval --policy ppo --model bench/models/$net.onnx --stores validation --split validation \
      --items $items --episodes 250 --seed 7 --json $out > runs/s7/${net}_i${items}.log 2>&1 &
    if [ $(jobs -r | wc -l) -ge 2 ]; then wait -n; fi
  done
done
wait
echo done
