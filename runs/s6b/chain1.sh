#!/bin/bash
# one lock, two cores: B seed 0 on one, the A evaluations then B seed 1 on the other
source env.sh
python -m training.imitation --config training/configs/experiments/dagger_prev2_gated.yaml --timesteps 2000000 --seed 0 --out runs/s6b/prev2_s0 > runs/s6b/prev2_s0.log 2>&1 &
( runs/s6b/eval.sh runs/s6b/gated2m_s0; date > runs/s6b/gated2m_s0/eval_done
  runs/s6b/eval.sh runs/s6b/gated2m_s1
  python -m training.imitation --config training/configs/experiments/dagger_prev2_gated.yaml --timesteps 2000000 --seed 1 --out runs/s6b/prev2_s1 > runs/s6b/prev2_s1.log 2>&1 ) &
wait
# appended 13:06 UTC, runs after the two B trainings, in the same lock
( python -m training.imitation --config training/configs/experiments/dagger_prev_gated.yaml --timesteps 2000000 --seed 2 --out runs/s6b/gated2m_s2 > runs/s6b/gated2m_s2.log 2>&1
  runs/s6b/eval.sh runs/s6b/gated2m_s2; date > runs/s6b/gated2m_s2/eval_done ) &
( runs/s6b/eval.sh runs/s6b/prev2_s0; runs/s6b/eval.sh runs/s6b/prev2_s1; date > runs/s6b/prev2_s0/eval_done
  if python3 runs/s6b/qualifies.py runs/s6b/prev2_s0 > runs/s6b/prev2_s0/qualifies.txt; then
    python -m training.imitation --config training/configs/experiments/dagger_prev2_gated.yaml --timesteps 2000000 --seed 2 --out runs/s6b/prev2_s2 > runs/s6b/prev2_s2.log 2>&1
    runs/s6b/eval.sh runs/s6b/prev2_s2
  fi
  make setup > runs/s6b/setup.log 2>&1
  python -m pytest tests/ -x -q -k "picker or policy or checkpoint or export or imitation or pointer or observation or env" > runs/s6b/pytest.log 2>&1 ) &
wait
date > runs/s6b/chain1_done
