#!/bin/bash
# session 17, rule runs/s17/rule_s.txt amendment 12:47: end each S training once its checkpoint past
# 3.0M PPO steps is complete (model.zip and model.json there and unchanged for 10 s)
cd /work/main
set -uo pipefail
for s in 0 1 2; do
  (
    while true; do
      d=$(ls -d runs/s17_por_$s/checkpoints/s17_por_${s}_p* 2>/dev/null | awk -F_p '{ if ($NF + 0 >= 3000000) print }' | sort | head -1)
      if [ -n "$d" ] && [ -f "$d/model.zip" ] && [ -f "$d/model.json" ]; then
        a=$(stat -c %s "$d/model.zip" "$d/model.json" | tr '\n' ' '); sleep 10
        b=$(stat -c %s "$d/model.zip" "$d/model.json" | tr '\n' ' ')
        if [ "$a" = "$b" ]; then
          pkill -f "s17_por.yaml --seed $s" && echo "seed $s stopped after $(basename $d) $(date)" >> runs/s17/chain.log
          break
        fi
      fi
      sleep 20
    done
  ) &
done
wait
