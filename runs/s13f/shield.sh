#!/bin/bash
# session 13, rule runs/s13f/rule_s.txt (candidate S, the ranked PIBT shield): one benchmark of
# the shipped Q* networks through both shields on C11, then the paired decision
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
Q="runs/s12_seq_0/checkpoints/s12_seq_0_p3000320 runs/s12_seq_1/checkpoints/s12_seq_1_p5002240 runs/s12_seq_2/checkpoints/s12_seq_2_p5504000"
python bench/bench_fleet_rl.py --models $Q --ticks 2000 --eval-seeds 849 850 851 852 853 854 \
  --split validation --stores 13x13 --shields pibt pibt_ranked --bare-stores \
  --out runs/s13f/s_decide.json > runs/s13f/s_decide.log 2>&1
python -m training.fleet_select decide runs/s13f/s_decide.json \
  --new s12_seq_0_p3000320 s12_seq_1_p5002240 s12_seq_2_p5504000 \
  --old s12_seq_0_p3000320 s12_seq_1_p5002240 s12_seq_2_p5504000 \
  --variant 'mappo + ranked pibt shield' --old-variant 'mappo + pibt shield' \
  --out runs/s13f/s_verdict.json > runs/s13f/s_verdict.log 2>&1
echo "S verdict done $(date)" >> runs/s13f/chain.log
