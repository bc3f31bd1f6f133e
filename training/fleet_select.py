# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Choose fleet networks on validation: per-seed early stopping and a paired ship decision.

Both read the JSON of ``bench/bench_fleet_rl.py --split validation`` (its per-run rows,
``stores[store]['runs']``), one variant (``mappo + pibt shield`` by default), and never a
test split (a JSON whose order-history setups are not all ``validation`` is refused).

``select``: the benchmark ran a training run's checkpoints
(``runs/<run>/checkpoints/*``, :mod:`training.fleet_imitation`'s ``checkpoint_every``).
A checkpoint's *score* is the mean over the robot counts of its pick-lists per 1,000 ticks,
each averaged over the order seeds; per training run (the card's ``checkpoint_of``) the
highest score is selected, a tie going to fewer PPO steps, then to fewer DAgger iterations
(the card's ``dagger_iteration``: ``checkpoint_iterations`` checkpoints). ``--score share``
(session 10, ``runs/s10f/rule_share.txt``) divides each robot count's mean by the ``prioritized``
planner's on the same benchmark first, so every robot count weighs as a share of the
planner (raw throughput lets N = 8, about 100 against 63, outweigh N = 4).

``decide``: the benchmark ran the *new* and the *old* networks (one per training seed
each) on a fresh sample. Per order seed, each side is averaged over its training seeds;
``d = new - old`` is paired by order seed and ``SE = std(d, ddof=1) / sqrt(seeds)``.
The new side ships if at the deciding robot count ``mean(d) > SE`` and at every other
``mean(d) >= -SE`` (``runs/s8f/rule.txt``), with no collision and no deadlock in any of
its runs (the rules' safety clause; checked here since session 11).

Run: ``python -m training.fleet_select select runs/s8f/select_0.json ... --out FILE``;
``python -m training.fleet_select decide runs/s8f/decide.json --new A B C --old X Y Z``
(exit 0 either way; the verdict is in the JSON and on stdout). ``--out`` writes through
:func:`training.results_io.write_result`: atomically, with a top-level ``generated_at``
beside the runs (since session 9; a reader of a choice skips that key).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
from typing import Any, Mapping, Sequence

import numpy as np

from training.results_io import write_result
from training.splits import check_order_seeds

VARIANT = 'mappo + pibt shield'
METRIC = 'pick_lists_per_1000_ticks'


def _runs(bench: Mapping[str, Any], store: str, variant: str) -> list[dict[str, Any]]:
    if store not in bench.get('stores', {}):
        raise ValueError(f'the benchmark has no store {store!r}')
    runs = [r for r in bench['stores'][store]['runs'] if r.get('variant') == variant]
    if not runs:
        raise ValueError(f'the benchmark has no {variant!r} runs on {store}')
    splits = {s.get('split') for s in bench['stores'][store]['setup']}
    if splits != {'validation'}:
        raise ValueError(f'selection reads validation runs only, got splits {sorted(splits)}')
    check_order_seeds('validation', [r['eval_seed'] for r in runs])
    return runs


def per_model(bench: Mapping[str, Any], store: str = '13x13', variant: str = VARIANT
              ) -> dict[str, dict[int, dict[int, float]]]:
    """Return ``{model: {robots: {order seed: pick-lists per 1,000 ticks}}}``.

    A planner's rows (no model) are under the planner's name.
    """
    out: dict[str, dict[int, dict[int, float]]] = {}
    for r in _runs(bench, store, variant):
        # a planner's rows (no model) go under the planner's name: `--old prioritized`
        # with `--old-variant prioritized` compares the networks with that planner
        key = r['model'] or r['variant']
        out.setdefault(key, {}).setdefault(int(r['robots']), {})[int(r['eval_seed'])] = \
            float(r[METRIC])
    return out


SCORES = ('mean', 'share')
"""Selection scores: raw mean over robot counts, or each count as a share of prioritized."""

REFERENCE = 'prioritized'
"""The planner whose throughput ``--score share`` divides by."""


def score(table: Mapping[int, Mapping[int, float]],
          reference: Mapping[int, float] | None = None) -> float:
    """Mean over robot counts of the mean over order seeds (each / ``reference[n]`` if given)."""
    return float(np.mean([np.mean(list(by_seed.values())) / (reference[n] if reference else 1.0)
                          for n, by_seed in table.items()]))


def reference_means(bench: Mapping[str, Any], store: str, seeds: Mapping[int, Sequence[int]]
                    ) -> dict[int, float]:
    """Return the reference planner's mean per robot count over exactly ``seeds[n]``."""
    by: dict[int, dict[int, float]] = {}
    for r in bench['stores'][store]['runs']:
        if r.get('variant') == REFERENCE:
            by.setdefault(int(r['robots']), {})[int(r['eval_seed'])] = float(r[METRIC])
    out = {}
    for n, want in seeds.items():
        missing = sorted(set(want) - set(by.get(n, {})))
        if missing:
            raise ValueError(f'--score share needs {REFERENCE} at N = {n} on order seeds '
                             f'{missing}; the benchmark has none there')
        out[n] = float(np.mean([by[n][sd] for sd in want]))
        if out[n] <= 0:
            raise ValueError(f'{REFERENCE} completed nothing at N = {n}: no share to take')
    return out


def select(benches: Sequence[Mapping[str, Any]], store: str = '13x13',
           variant: str = VARIANT, score_kind: str = 'mean') -> dict[str, Any]:
    """Return, per training run, every checkpoint's score and the selected one."""
    if score_kind not in SCORES:
        raise ValueError(f'unknown score {score_kind!r}; choose from {SCORES}')
    groups: dict[str, list[dict[str, Any]]] = {}
    for bench in benches:
        tables = per_model(bench, store, variant)
        for name, table in tables.items():
            if name not in bench.get('models', {}):
                raise ValueError(f'{name}: no model card in the benchmark')
            card = bench['models'][name]
            ppo = int((card.get('finetune') or {}).get('ppo_timesteps', card.get('timesteps', 0)))
            run = card.get('checkpoint_of', name)
            ref = (reference_means(bench, store, {n: sorted(by) for n, by in table.items()})
                   if score_kind == 'share' else None)
            groups.setdefault(run, []).append({
                'model': name, 'ppo_timesteps': ppo, 'score': score(table, ref),
                'dagger_iteration': int(card.get('dagger_iteration') or 0),
                'grid': sorted((n, sd) for n, by in table.items() for sd in by),
                'per_robots': {str(n): float(np.mean(list(v.values())))
                               for n, v in sorted(table.items())}})
    out = {}
    for run, rows in sorted(groups.items()):
        grids = {tuple(r.pop('grid')) for r in rows}
        if len(grids) != 1:
            raise ValueError(f'{run}: its checkpoints were not all run on the same robot counts '
                             'and order seeds')
        rows.sort(key=lambda r: (r['ppo_timesteps'], r['dagger_iteration']))
        best = max(rows, key=lambda r: (r['score'], -r['ppo_timesteps'],
                                        -r['dagger_iteration']))
        out[run] = {'selected': best['model'], 'selected_ppo_timesteps': best['ppo_timesteps'],
                    'score': best['score'], 'checkpoints': rows}
    return out


def decide(bench: Mapping[str, Any], new: Sequence[str], old: Sequence[str],
           deciding: int = 8, store: str = '13x13', variant: str = VARIANT,
           old_bench: Mapping[str, Any] | None = None,
           old_variant: str | None = None) -> dict[str, Any]:
    """Return the paired decision of the module docstring; ``ValueError`` if a model is missing.

    ``old_bench``: the old side's runs come from this benchmark instead (the same networks
    run with another setting, e.g. a sampling temperature, on the same order seeds).
    ``old_variant``: the old side is this row of the benchmark instead (the same networks
    through another safety layer, e.g. ``'mappo + pibt shield'`` against a new shield's).
    """
    new_tables = per_model(bench, store, variant)
    old_tables = (new_tables if old_bench is None and old_variant in (None, variant)
                  else per_model(old_bench or bench, store, old_variant or variant))
    missing = ([m for m in new if m not in new_tables]
               + [m for m in old if m not in old_tables])
    if missing:
        raise ValueError(f'not in the benchmark: {missing}')
    sides = (('new', new, new_tables), ('old', old, old_tables))
    counts = sorted({n for _, ms, t in sides for m in ms for n in t[m]})
    if deciding not in counts:
        raise ValueError(f'the deciding robot count {deciding} was not run ({counts})')
    result: dict[str, Any] = {'new': list(new), 'old': list(old), 'deciding_robots': deciding,
                              'per_robots': {}}
    tables = new_tables
    ships = True
    for n in counts:
        seeds = sorted(set.intersection(*(set(t[m][n]) for _, ms, t in sides for m in ms)))
        if len(seeds) < 2:
            raise ValueError(f'N = {n}: a paired decision needs >= 2 common order seeds')
        side = {k: np.array([np.mean([t[m][n][s] for m in ms]) for s in seeds])
                for k, ms, t in sides}
        d = side['new'] - side['old']
        se = float(np.std(d, ddof=1) / np.sqrt(len(d)))
        ok = bool(d.mean() > se) if n == deciding else bool(d.mean() >= -se)
        ships = ships and ok
        result['per_robots'][str(n)] = {
            'order_seeds': seeds, 'new_mean': float(side['new'].mean()),
            'old_mean': float(side['old'].mean()), 'diff_mean': float(d.mean()), 'diff_se': se,
            'test': 'mean(d) > SE' if n == deciding else 'mean(d) >= -SE', 'passes': ok,
            'new_per_model': {m: float(np.mean([tables[m][n][s] for s in seeds])) for m in new}}
    # the rules' safety clause: no collision and no deadlock in any run of the new networks
    runs = [r for r in _runs(bench, store, variant) if r['model'] in set(new)]
    result['new_collisions'] = int(sum(int(r['collisions']) for r in runs))
    result['new_deadlocks'] = int(sum(int(r['deadlocks']) for r in runs))
    result['ships'] = ships and result['new_collisions'] == 0 and result['new_deadlocks'] == 0
    scores = {m: float(np.mean([result['per_robots'][str(n)]['new_per_model'][m]
                                for n in counts])) for m in new}
    result['new_best'] = max(new, key=lambda m: (scores[m], -list(new).index(m)))
    result['new_scores'] = scores
    return result


def main(argv: Sequence[str] | None = None) -> int:
    """Parse the command line, print and write the JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest='cmd', required=True)
    s = sub.add_parser('select', help='per-seed early stopping over checkpoints')
    s.add_argument('benches', nargs='+', type=Path)
    s.add_argument('--score', choices=SCORES, default='mean',
                   help="'mean' (raw throughput) or 'share' (of prioritized, per robot count)")
    d = sub.add_parser('decide', help='paired new-vs-old ship decision')
    d.add_argument('bench', type=Path)
    d.add_argument('--new', nargs='+', required=True)
    d.add_argument('--old', nargs='+', required=True)
    d.add_argument('--deciding', type=int, default=8)
    d.add_argument('--old-bench', type=Path, default=None,
                   help='the old side from this benchmark (same networks, another setting)')
    d.add_argument('--variant', default=VARIANT,
                   help=f'the benchmark row of the new side (default {VARIANT!r})')
    d.add_argument('--old-variant', default=None,
                   help='the row of the old side (default: --variant)')
    for q in (s, d):
        q.add_argument('--store', default='13x13')
        q.add_argument('--out', type=Path, default=None)
    args = p.parse_args(argv)
    try:
        if args.cmd == 'select':
            out = select([json.loads(b.read_text()) for b in args.benches], args.store,
                         score_kind=args.score)
        else:
            out = decide(json.loads(args.bench.read_text()), args.new, args.old,
                         args.deciding, args.store, variant=args.variant,
                         old_bench=(json.loads(args.old_bench.read_text())
                                    if args.old_bench else None),
                         old_variant=args.old_variant)
    except (ValueError, OSError, KeyError) as exc:
        print(f'fleet_select: {exc}', file=sys.stderr)
        return 2
    print(json.dumps(out, indent=2, sort_keys=True))
    if args.out:   # atomic, with generated_at (against the rule's commit time)
        write_result(args.out, out, indent=2, sort_keys=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
