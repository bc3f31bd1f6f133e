# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Choose the sampling temperature of a sampled policy on validation (never on test).

Every seed model of one configuration (``bench/models/<stem>_s<seed>.onnx``; default the
shipped PPO configuration ``v3_200k``) is sampled at each temperature on the validation
stores and validation pick-lists, 3 and 10 items; the figures go to a JSON file and a
table. The rule that picks the temperature: no collision on any seed (and, with
``--min-success S``, a mean success of at least S at 3 and at 10 items), then the lowest
mean steps / optimal at 10 items. If no temperature passes, none is chosen (exit status 1).
Run: ``python -m training.sweep_temperature [--stem v3_200k] [--temperatures 0.2 0.3 0.5 0.7]
[--episodes 50] [--min-success 0.999] [--stores validation:48]``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys

import numpy as np

from training import ensure_workspace_path, ROOT

ensure_workspace_path()

from darkstore_picker.policy import make_policy  # noqa: E402
from training.evaluate import evaluate_stores, resolve_stores  # noqa: E402

MODELS = ROOT / 'bench' / 'models'


def sweep(temperatures: list[float], episodes: int, seeds: list[int], stem: str = 'v3_200k',
          min_success: float | None = None, stores_name: str = 'validation') -> dict:
    """Return ``{T: {items: [per-seed figures]}}`` and the chosen temperature."""
    if stores_name.partition(':')[0] != 'validation':
        raise ValueError(f'a temperature is chosen on validation stores only, not {stores_name!r}')
    stores = resolve_stores(stores_name)
    out: dict = {}
    for t in temperatures:
        for items in (3, 10):
            for s in seeds:
                pol = make_policy('ppo_sampled', MODELS / f'{stem}_s{s}.onnx', t, 0)
                r = evaluate_stores('ppo_sampled', stores, items, episodes, split='validation',
                                    policy=pol)
                row = {k: r[k] for k in ('success_rate', 'steps_over_optimal_mean',
                                         'collisions_per_episode')}
                out.setdefault(str(t), {}).setdefault(str(items), []).append(dict(row, seed=s))
                print(t, items, s, row, flush=True)
    pick = choose(out, min_success)
    return {'figures': out, 'chosen': pick, 'stem': stem, 'min_success': min_success,
            'stores': [fs.name for fs in stores], 'episodes_per_store': episodes,
            'rule': ' '.join(__doc__.split('The rule')[1].split('.\n')[0].split())}


def choose(figures: dict, min_success: float | None = None) -> float | None:
    """Apply the rule to ``{T: {'3' | '10': [per-seed figures]}}``; ``None`` if no T passes.

    No fallback: a temperature that collides, or misses ``min_success``, is never chosen.
    """
    ok = [t for t in figures if all(r['collisions_per_episode'] == 0
                                    for rows in figures[t].values() for r in rows)]
    if min_success is not None:
        ok = [t for t in ok if all(np.mean([r['success_rate'] for r in rows]) >= min_success
                                   for rows in figures[t].values())]
    if not ok:
        return None
    return float(min(ok, key=lambda t: np.mean([r['steps_over_optimal_mean']
                                                for r in figures[t]['10']])))


def main(argv: list[str] | None = None) -> int:
    """Run the sweep; print the table; write the JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--temperatures', type=float, nargs='+', default=[0.2, 0.3, 0.5, 0.7])
    p.add_argument('--episodes', type=int, default=50, help='validation lists per store')
    p.add_argument('--seeds', type=int, nargs='+', default=[0, 1, 2])
    p.add_argument('--stem', default='v3_200k',
                   help='seed models bench/models/<stem>_s<seed>.onnx')
    p.add_argument('--min-success', type=float, help='mean success a temperature must reach')
    p.add_argument('--stores', default='validation',
                   help='validation or validation:N (the named set extended to N stores)')
    p.add_argument('--out', type=Path, default=ROOT / 'runs' / 'temperature_sweep.json')
    args = p.parse_args(argv)
    res = sweep(args.temperatures, args.episodes, args.seeds, args.stem, args.min_success,
                args.stores)
    print('| T | 3 items: success, steps/opt, coll/ep | 10 items: success, steps/opt, coll/ep |')
    print('|---|---|---|')
    for t, by in res['figures'].items():
        cells = []
        for items in ('3', '10'):
            rows = by[items]
            m = {k: (np.mean([r[k] for r in rows]), np.std([r[k] for r in rows]))
                 for k in ('success_rate', 'steps_over_optimal_mean', 'collisions_per_episode')}
            cells.append(f'{100 * m["success_rate"][0]:.2f} ± {100 * m["success_rate"][1]:.2f} %, '
                         f'{m["steps_over_optimal_mean"][0]:.4f} ± '
                         f'{m["steps_over_optimal_mean"][1]:.4f}, '
                         f'{m["collisions_per_episode"][0]:.4f}')
        print(f'| {t} | {cells[0]} | {cells[1]} |')
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=2) + '\n')
    if res['chosen'] is None:
        print('chosen: none -- no temperature has 0 collisions on every seed'
              + (f' and a mean success >= {args.min_success}' if args.min_success else '')
              + f'; figures in {args.out}', file=sys.stderr)
        return 1
    print(f'chosen: {res["chosen"]}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
