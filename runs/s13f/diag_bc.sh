#!/bin/bash
# session 13, a diagnostic after R's verdict (chooses nothing, ships nothing): R's DAgger labels
# are far more predictable (held-out agreement 0.77-0.79 against Q's 0.66-0.69), yet after PPO
# R* = Q* within noise. Is the imitation policy itself better, and PPO washes it out? The DAgger
# stage alone (--timesteps 0; the same seed gives the same DAgger stage as the full run, i.e. the
# start PPO began from) of Q and R, seeds 0-2, on fresh validation order seeds 843-848.
cd /work/main && source env.sh
exec 9>/tmp/darkstore-heavy.lock
flock 9
for s in 0 1 2; do
  python -m training.fleet_imitation --config training/configs/experiments/s12_seq.yaml --seed $s --timesteps 0 --name s13_bcq > runs/s13f/bcq_$s.log 2>&1 &
  python -m training.fleet_imitation --config training/configs/experiments/s13_com.yaml --seed $s --timesteps 0 --name s13_bcr > runs/s13f/bcr_$s.log 2>&1 &
  wait
done
python bench/bench_fleet_rl.py --models runs/s13_bcq_0 runs/s13_bcq_1 runs/s13_bcq_2 runs/s13_bcr_0 runs/s13_bcr_1 runs/s13_bcr_2 \
  --ticks 2000 --eval-seeds 843 844 845 846 847 848 --split validation --stores 13x13 \
  --shields pibt --bare-stores --out runs/s13f/diag_bc.json > runs/s13f/diag_bc.log 2>&1
echo "diag_bc done $(date)" >> runs/s13f/chain.log
