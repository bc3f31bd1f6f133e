#!/bin/bash
# session 18: the fleet env's speed before (1d792d6, numpy) and after (numba kernels), the same paired
# measurement (bench_fleet.env_speed: 20 rounds, ratios paired within a round); needs a worktree
# of 1d792d6: git worktree add /tmp/wt_old 1d792d6
cd /work/main && source env.sh
set -euo pipefail
for i in 1 2; do
  for code in old new; do
    if [ $code = old ]; then pp=/tmp/wt_old/ros2_ws/src/darkstore_sim:/tmp/wt_old/ros2_ws/src/darkstore_slotting:$PYTHONPATH; else pp=$PYTHONPATH; fi
    PYTHONPATH=$pp python - <<PY 2>/dev/null
import sys
sys.path.insert(0, 'bench'); sys.path.insert(0, '.')
import bench_fleet, darkstore_sim.fleet_env as f
r = bench_fleet.env_speed(20000, 0, 20)
print('$code', f.__file__.split('/ros2_ws')[0], 'N=4 %.0f agent-steps/s, %.2fx [%.2f-%.2f]; N=8 %.2fx' % (
    r['darkstore_fleet_4']['agent_steps_per_s'], r['ratio_4'], *r['ratio_4_quartiles'], r['ratio_8']))
PY
  done
done
