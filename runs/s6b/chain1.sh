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
# appended 13:20 UTC: the ship decision, and only if A ships its temperature sweep (validation)
python -m training.export runs/s6b/gated2m_s2/dagger_picker.zip --out bench/models --no-zip --name dagger_prev_2m_s2 > runs/s6b/export_s2.log 2>&1
python -m training.show_failures runs/s6b/prev2_s0/dagger_picker.zip --items 10 > runs/s6b/prev2_s0/failures_10.txt 2>&1
if python3 runs/s6b/ships.py gated2m > runs/s6b/ships.txt 2>&1; then
  python -m training.sweep_temperature --stem dagger_prev_2m --temperatures 0.1 0.2 0.35 --episodes 50 --min-success 0.999 --out runs/s6b/sweep_lo.json > runs/s6b/sweep_lo.log 2>&1 &
  python -m training.sweep_temperature --stem dagger_prev_2m --temperatures 0.5 0.7 1.0 --episodes 50 --min-success 0.999 --out runs/s6b/sweep_hi.json > runs/s6b/sweep_hi.log 2>&1
  wait
  python3 runs/s6b/pick_t.py runs/s6b/sweep_lo.json runs/s6b/sweep_hi.json > runs/s6b/chosen_t.txt 2> runs/s6b/sweep_table.md
  python3 runs/s6b/ship_edits.py $(cat runs/s6b/chosen_t.txt)
  date > runs/s6b/bench_start
  python bench/bench_picker.py > runs/s6b/bench.log 2>&1
fi
wait
date > runs/s6b/chain2_done
# appended 13:30 UTC after ships.py said "does not ship" on the 3-item guard only (see rule.txt):
# the sweep and the test bench of A, so the lead can decide with the figures in hand
python -m training.sweep_temperature --stem dagger_prev_2m --temperatures 0.1 0.2 0.35 --episodes 50 --min-success 0.999 --out runs/s6b/sweep_lo.json > runs/s6b/sweep_lo.log 2>&1 &
python -m training.sweep_temperature --stem dagger_prev_2m --temperatures 0.5 0.7 1.0 --episodes 50 --min-success 0.999 --out runs/s6b/sweep_hi.json > runs/s6b/sweep_hi.log 2>&1
wait
python3 runs/s6b/pick_t.py runs/s6b/sweep_lo.json runs/s6b/sweep_hi.json > runs/s6b/chosen_t.txt 2> runs/s6b/sweep_table.md
python3 runs/s6b/ship_edits.py $(cat runs/s6b/chosen_t.txt)
date > runs/s6b/bench_start
python bench/bench_picker.py > runs/s6b/bench.log 2>&1
date > runs/s6b/chain3_done
