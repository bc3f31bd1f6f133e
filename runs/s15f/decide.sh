#!/bin/bash
# session 15, rule runs/s15f/rule.txt step 2: U* (choice.json) against Q* on C13, (a) through the
# PIBT shield alone and (b) with the look-ahead 16x16 over each, one benchmark of 2,000 ticks
cd /work/main && source env.sh
set -euo pipefail
exec 9>/tmp/darkstore-heavy.lock
flock 9
QN="s12_seq_0_p3000320 s12_seq_1_p5002240 s12_seq_2_p5504000"
Q="runs/s12_seq_0/checkpoints/s12_seq_0_p3000320 runs/s12_seq_1/checkpoints/s12_seq_1_p5002240 runs/s12_seq_2/checkpoints/s12_seq_2_p5504000"
UN=$(python -c "import json; c = json.load(open('runs/s15f/choice.json')); print(' '.join(c[f'runs/s15_xit_{s}']['selected'] for s in range(3)))")
U=$(for n in $UN; do echo runs/s15_xit_${n:8:1}/checkpoints/$n; done)
[ $(echo $UN | wc -w) -eq 3 ] || { echo "choice.json names $(echo $UN | wc -w) networks, not 3" >> runs/s15f/chain.log; exit 1; }
for m in $U; do [ -f $m/model.zip ] || { echo "no $m" >> runs/s15f/chain.log; exit 1; }; done
rm -f runs/s15f/verdict_a.json runs/s15f/verdict_b.json runs/s15f/verdict.json
python bench/bench_fleet_rl.py --models $U $Q --ticks 2000 --eval-seeds 877 878 879 880 881 882 \
  --split validation --stores 13x13 --shields pibt --lookahead 16:16 --bare-stores \
  --jobs 2 --out runs/s15f/decide.json > runs/s15f/decide.log 2>&1
L='mappo + pibt shield + look-ahead 16x16'
python -m training.fleet_select decide runs/s15f/decide.json --new $UN --old $QN \
  --out runs/s15f/verdict_a.json > runs/s15f/verdict_a.log 2>&1
python -m training.fleet_select decide runs/s15f/decide.json --new $UN --old $QN --variant "$L" \
  --out runs/s15f/verdict_b.json > runs/s15f/verdict_b.log 2>&1
for v in 'mappo + pibt shield' "$L"; do
  python -m training.fleet_select decide runs/s15f/decide.json --new $UN --old prioritized \
    --variant "$v" --old-variant prioritized
done > runs/s15f/vs_prioritized.log 2>&1
python runs/s15f/verdict.py > runs/s15f/verdict.log 2>&1
echo "U decision done $(date)" >> runs/s15f/chain.log
