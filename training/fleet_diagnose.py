# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Where a fleet planner loses throughput: every robot-tick classified, and where it happens.

The benchmark's own loop (:func:`bench_fleet.run_fleet`: the nearest-idle dispatcher,
the same twin, lists and seeds as ``bench/bench_fleet_rl.py``) runs the planner inside
a :class:`Recorder`, which sees each tick's state and intents and, on the next tick,
where every robot ended up. Each robot-tick is one of :data:`KINDS`:

``progress``
    moved, one cell nearer its goal (the only ticks a shortest route needs);
``detour``
    moved, one cell farther from its goal (on a grid every move changes the
    walking distance by one);
``refused``
    wanted to move, stayed: the twin refused the move (another robot, a human,
    or a swap);
``wait``
    has a goal elsewhere, chose to stay (the planner held it back);
``work``
    WAIT on its goal cell (a pick or drop starts) or dwelling (picking, dropping);
``idle``
    no goal (no pick-list for it yet).

The non-progress, non-work kinds are where throughput is lost (``per_pick_list``:
robot-ticks of each kind per pick-list completed; a detour costs its step back too,
so ``progress - detour`` is the route itself). Each is also counted
by area (:func:`area_of`): the front row near the stations, the rest of the front
row, the aisles, the rear row. Run (validation lists only):
``python -m training.fleet_diagnose --planners prioritized pibt runs/dagger_d2ft_0``
(a run folder or ``.onnx`` means the learned policy, served as the fleet sim serves it: the
PIBT shield unless ``--shield mask``, the look-ahead 16 × 16 unless ``--lookahead 0``; the
default planners are ``prioritized``, ``pibt`` and the shipped fleet network).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
from typing import Any

import numpy as np

from training import ensure_workspace_path, model_zip, ROOT

ensure_workspace_path()
if str(ROOT / 'bench') not in sys.path:
    sys.path.insert(0, str(ROOT / 'bench'))

from darkstore_sim.fleet import FleetTwin, WAIT  # noqa: E402
from darkstore_sim.fleet_planners import graph_of, parse_lookahead  # noqa: E402
from darkstore_sim.planner_plugins import planner_names  # noqa: E402
from darkstore_sim.store import Store  # noqa: E402

KINDS = ('progress', 'detour', 'refused', 'wait', 'work', 'idle')
AREAS = ('front row, stations ±2', 'front row, rest', 'aisles', 'rear row')


def area_of(store: Store, cell: int) -> str:
    """Return the :data:`AREAS` entry of a flat cell (front row = row 0, rear = last row)."""
    r, c = divmod(int(cell), store.cols)
    if r == 0:
        near = min(abs(c - sc) for _, sc in store.stations) <= 2
        return AREAS[0] if near else AREAS[1]
    if r == store.rows - 1:
        return AREAS[3]
    return AREAS[2]


def classify(store: Store, pos: np.ndarray, goal: np.ndarray, frozen: np.ndarray,
             intents: np.ndarray, after: np.ndarray) -> list[str]:
    """Return the :data:`KINDS` entry of each robot for one tick (state, intents, new cells)."""
    g = graph_of(store)
    out = []
    for i in range(pos.size):
        p, q, gl = int(pos[i]), int(after[i]), int(goal[i])
        if gl < 0:
            out.append('idle')
        elif frozen[i] or (p == gl and int(intents[i]) == WAIT):
            out.append('work')
        elif q != p:
            out.append('progress' if g.d(q, gl) < g.d(p, gl) else 'detour')
        elif int(intents[i]) != WAIT:
            out.append('refused')
        else:
            out.append('wait')
    return out


class Recorder:
    """A fleet planner that runs another and counts what every robot-tick was.

    It forwards ``reset``/``plan`` (and every attribute, so the benchmark reads the
    wrapped planner's name and counters); a tick is classified when the next
    :meth:`plan` (or :meth:`finish`) sees where the robots went.
    """

    def __init__(self, planner: Any) -> None:
        self.planner = planner
        self.name = planner.name

    def __getattr__(self, key: str) -> Any:
        return getattr(self.__dict__['planner'], key)

    def reset(self, twin: FleetTwin) -> None:
        """Reset the wrapped planner and the counts."""
        self.planner.reset(twin)
        self.twin = twin
        self.store = twin.store
        self.kinds = {k: 0 for k in KINDS}
        self.where = {k: {a: 0 for a in AREAS} for k in KINDS}
        self._pending: tuple[np.ndarray, ...] | None = None

    def _settle(self) -> None:
        if self._pending is None:
            return
        pos, goal, frozen, intents = self._pending
        for i, kind in enumerate(classify(self.store, pos, goal, frozen, intents,
                                          self.twin.pos)):
            self.kinds[kind] += 1
            self.where[kind][area_of(self.store, pos[i])] += 1
        self._pending = None

    def plan(self, twin: FleetTwin) -> np.ndarray:
        """Classify the last tick, then plan this one with the wrapped planner."""
        self._settle()
        intents = np.asarray(self.planner.plan(twin), dtype=np.int64)
        self._pending = (twin.pos.copy(), twin.goal.copy(), twin.frozen().copy(),
                         intents.copy())
        return intents

    def finish(self) -> dict[str, Any]:
        """Classify the last tick; return the counts and shares (of all robot-ticks)."""
        self._settle()
        total = sum(self.kinds.values())
        return {'robot_ticks': total,
                'share': {k: v / total for k, v in self.kinds.items()},
                'by_area': self.where}


def diagnose(planner: Any, robots: int = 8, ticks: int = 1000, eval_seed: int = 901,
             split: str = 'validation', orders: int = 3000, rows: int = 13,
             cols: int = 13) -> dict[str, Any]:
    """Run the benchmark loop once under a :class:`Recorder`; return its figures."""
    from bench_fleet import make_planner, run_fleet, slotted_store

    from training.splits import list_split

    layout, lists, _ = slotted_store(rows, cols, eval_seed, orders)
    lists = [x for x in lists if list_split(x) == split]
    rec = Recorder(make_planner(planner) if isinstance(planner, str) else planner)
    r = run_fleet(layout.store, lists, rec, robots, 0, ticks, 1e9, eval_seed)
    out = rec.finish()
    done = max(r['pick_lists'], 1)
    out['per_pick_list'] = {k: v / done for k, v in rec.kinds.items()}
    out.update(planner=r['planner'], robots=robots, ticks=r['ticks'], eval_seed=eval_seed,
               split=split, pick_lists=r['pick_lists'],
               pick_lists_per_1000_ticks=1000 * r['pick_lists_per_tick'],
               deadlocks=r['deadlocks'], collisions=r['collisions'],
               twin_blocked_share=r['blocked_share'], twin_refused_share=r['refused_share'])
    return out


def lookahead_spec(text: str) -> tuple[int, int]:
    """Return ``(ticks, rollouts)`` of ``--lookahead``: ``H:K``, or ``0`` for none."""
    try:
        return parse_lookahead(text, off=True)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def main(argv: list[str] | None = None) -> int:
    """Diagnose each planner; print one JSON line each, optionally write them all."""
    from darkstore_picker.fleet_policy import FLEET_MODEL_BASENAME, FleetPolicyPlanner
    from darkstore_picker.policy import PolicyError, shipped_model_path
    from darkstore_sim.fleet_planners import DEFAULT_LOOKAHEAD

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--planners', nargs='+',
                   default=['prioritized', 'pibt', str(shipped_model_path(FLEET_MODEL_BASENAME))],
                   help='planner names, or run folders / .onnx files (the learned policy, '
                        'served as the fleet sim serves it: --shield, --lookahead); default '
                        'prioritized, pibt and the shipped fleet network')
    p.add_argument('--shield', choices=('mask', 'pibt'), default='pibt',
                   help="the learned policy's safety layer")
    p.add_argument('--lookahead', type=lookahead_spec,
                   default=DEFAULT_LOOKAHEAD, metavar='TICKS:ROLLOUTS',
                   help="the learned policy's look-ahead layer (default the fleet sim's, "
                        '{}:{}); 0 for the policy through its safety layer alone'
                        .format(*DEFAULT_LOOKAHEAD))
    p.add_argument('--robots', type=int, default=8)
    p.add_argument('--ticks', type=int, default=1000)
    p.add_argument('--eval-seed', type=int, default=901)
    p.add_argument('--split', choices=('validation', 'test'), default='validation')
    p.add_argument('--out', type=Path, default=None)
    args = p.parse_args(argv)
    ticks, rollouts = args.lookahead
    rows = []
    for spec in args.planners:
        planner: Any = spec
        if spec == 'mappo' or Path(spec).exists():   # the name mappo: the shipped network
            path = (shipped_model_path(FLEET_MODEL_BASENAME) if spec == 'mappo'
                    else model_zip(spec))
            try:
                planner = FleetPolicyPlanner(path, seed=args.eval_seed, shield=args.shield,
                                             lookahead=ticks,
                                             rollouts=rollouts or DEFAULT_LOOKAHEAD[1])
            except PolicyError as exc:
                p.error(f'{spec}: {exc}')
        elif spec not in planner_names():
            p.error(f'{spec!r} is neither a planner ({", ".join(planner_names())}) nor a run '
                    'folder or .onnx file')
        row = diagnose(planner, args.robots, args.ticks, args.eval_seed, args.split)
        row['spec'] = spec
        if planner is not spec:
            row.update(shield=args.shield, lookahead=ticks, rollouts=rollouts)
        else:
            row.update(shield=None, lookahead=None, rollouts=None)
        rows.append(row)
        print(json.dumps(row), flush=True)
    if args.out:
        args.out.write_text(json.dumps(rows, indent=2) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
