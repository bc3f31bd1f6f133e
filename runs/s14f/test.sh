#!/bin/bash
# session 14, rule runs/s14f/rule.txt step 3 (only if T ships): the fleet test bench once, on fresh
# test order seeds 1019-1024 (the bench defaults), both stores; then the README is rendered from
# it (no rule row: runs/s14f/rule_ctrl.txt's amendment moved the control after this run)
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
python -c "import json, sys; sys.exit(0 if json.load(open('runs/s14f/verdict.json'))['ships'] else 1)" \
  || { echo "T refused: no test run" >> runs/s14f/chain.log; exit 0; }
Q="runs/s12_seq_0/checkpoints/s12_seq_0_p3000320 runs/s12_seq_1/checkpoints/s12_seq_1_p5002240 runs/s12_seq_2/checkpoints/s12_seq_2_p5504000"
python bench/bench_fleet_rl.py --models $Q --jobs 2 > runs/s14f/test.log 2>&1
echo "T test bench done $(date)" >> runs/s14f/chain.log
