#!/bin/bash
# session 15, rule runs/s15f/rule.txt step 1: selection of U's checkpoints on S13
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
M=$(ls -d runs/s15_xit_*/checkpoints/s15_xit_*_d*)
python bench/bench_fleet_rl.py --models $M --ticks 1000 --eval-seeds 871 872 873 874 875 876 \
  --split validation --stores 13x13 --shields pibt --lookahead --bare-stores \
  --jobs 2 --out runs/s15f/sel.json > runs/s15f/sel.log 2>&1
python -m training.fleet_select select runs/s15f/sel.json --score share \
  --out runs/s15f/choice.json > runs/s15f/choice.log 2>&1
echo "U selection done $(date)" >> runs/s15f/chain.log
