"""Session 16, development (runs/s16f/rule.txt): prioritized_orders' plan time by K, beside T.

Fresh order seed 4, 300 ticks, 13x13, N = 8, one process: mean plan ms of prioritized_orders
at K = 1 ... 128 and of the look-ahead 16x16 over Q*_1 (torch, as the bench runs it). K was
fixed from this as the largest power of two whose mean stays within T's (DEFAULT_ORDERS = 64).
Timings depend on the machine and its load. Run: python runs/s16f/orders_timing.py
"""

from pathlib import Path
import sys

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT), str(ROOT / 'bench')]

from training import ensure_workspace_path  # noqa: E402

ensure_workspace_path()

from bench_fleet import run_fleet, slotted_store, STORES  # noqa: E402

from darkstore_picker.fleet_policy import FleetPolicyPlanner  # noqa: E402
from darkstore_sim.fleet_planners import PrioritizedOrders  # noqa: E402
from training.splits import list_split  # noqa: E402

SEED, TICKS, N = 4, 300, 8
Q1 = ROOT / 'runs/s12_seq_1/checkpoints/s12_seq_1_p5002240/model.zip'

spec = STORES['13x13']
layout, lists, _ = slotted_store(spec['rows'], spec['cols'], SEED, 3000)
lists = [x for x in lists if list_split(x) == 'validation']
planners = [(f'prioritized_orders K={k}', PrioritizedOrders(k)) for k in (1, 2, 4, 8, 16, 32,
                                                                          64, 128)]
planners.append(('look-ahead 16x16 over Q*_1',
                 FleetPolicyPlanner(Q1, seed=SEED, lookahead=16, rollouts=16)))
for name, planner in planners:
    r = run_fleet(layout.store, lists, planner, N, 0, TICKS, 1e9, SEED)
    print(f'{name}: plan ms mean {r["plan_ms_mean"]:.1f}, p99 {r["plan_ms_p99"]:.0f}; '
          f'{r["pick_lists"]} pick-lists', flush=True)
