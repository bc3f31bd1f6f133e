#!/bin/bash
# unloaded re-runs: the picker bench (runtime + memory were measured under load in session 7)
# and the fleet bench's shipped-backend timing (measured next to a pytest run above)
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock; flock 9
python bench/bench_picker.py > runs/s8f/rebench_picker.log 2>&1
echo "picker done $(date)" >> runs/s8f/chain.log
python bench/bench_fleet_rl.py --models runs/s8_es_0/checkpoints/s8_es_0_p4500480 runs/s8_es_1/checkpoints/s8_es_1_p5504000 runs/s8_es_2/checkpoints/s8_es_2_p6000640 > runs/s8f/rebench_fleet.log 2>&1
echo "fleet done $(date)" >> runs/s8f/chain.log
