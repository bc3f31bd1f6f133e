#!/bin/bash
# session 12, rule runs/s12f/rule.txt step 3 (Q shipped): the fleet test bench, once, on the
# fresh test order seeds 1013-1018 (the bench default), the three selected Q networks
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
python bench/bench_fleet_rl.py --models runs/s12_seq_0/checkpoints/s12_seq_0_p3000320 \
  runs/s12_seq_1/checkpoints/s12_seq_1_p5002240 runs/s12_seq_2/checkpoints/s12_seq_2_p5504000 \
  > runs/s12f/test_bench.log 2>&1
echo "test bench done $(date)" >> runs/s12f/chain.log
