#!/bin/bash
# session 15, rule runs/s15f/rule.txt step 1: selection of U's checkpoints on S13
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
for s in 0 1 2; do   # the rule: every checkpoint d4 ... d24 of every seed
  n=$(ls -d runs/s15_xit_$s/checkpoints/s15_xit_${s}_d* | wc -l)
  [ "$n" -eq 6 ] || { echo "seed $s has $n checkpoints, not 6: no selection" >> runs/s15f/chain.log; exit 1; }
done
M=$(ls -d runs/s15_xit_*/checkpoints/s15_xit_*_d*)
python bench/bench_fleet_rl.py --models $M --ticks 1000 --eval-seeds 871 872 873 874 875 876 \
  --split validation --stores 13x13 --shields pibt --lookahead --bare-stores \
  --jobs 2 --out runs/s15f/sel.json > runs/s15f/sel.log 2>&1
python -m training.fleet_select select runs/s15f/sel.json --score share \
  --out runs/s15f/choice.json > runs/s15f/choice.log 2>&1
echo "U selection done $(date)" >> runs/s15f/chain.log
