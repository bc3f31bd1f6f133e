# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Benchmark of the learned fleet policy (shared-parameter MaskablePPO) against the planners.

Writes ``bench/results/fleet_rl.json``. The loop, dispatcher and every metric are
:func:`bench_fleet.run_fleet`'s (nearest idle robot, every robot kept busy,
deadlock K = 50, collisions = shelf bumps + rule violations found by an
independent check of every tick). Each store is slotted by frequency from a
generated order history whose seed is an *evaluation seed* (default 1025 … 1030, from session
17, runs/s17/rule_s.txt; 1019 … 1024 in sessions 14–16; 1013 … 1018 in sessions 12–13;
1007 … 1012 in sessions 10–11;
1001 … 1006 until session 10, looked at by sessions 3–9, runs/s9f/rule_test.txt):
only the lists of the ``--split`` bucket of :mod:`training.splits` are served
(keyed on their slots; ``validation`` for model selection, ``test`` for the
README), and the training only ever draws ``train`` lists
(:mod:`training.fleet_train`), so no evaluated list was trained on. The stores
the training used are in each model's config; the 22 × 31 store (11 aisles) is
never one of them.

Rows per store, fleet size N and evaluation seed: ``independent``,
``prioritized``, ``pibt``, and per trained model (one per training seed)
``mappo`` (sampled actions through the env's action mask: the safety layer; the
decisions where the mask changed the bare policy's action are counted) and
``mappo + pibt shield`` (the mask, then PIBT takes each robot's sampled move as
its first choice and resolves the conflicts; the decisions it changed are counted
as ``shield_overrides``) and ``mappo (bare)`` (no mask: an illegal move is a
shelf bump, a collision; on the ``--bare-stores``, 13 × 13 by default), and
``mappo + pibt shield + look-ahead HxK`` per ``--lookahead H:K`` (by default the one the
fleet sim serves, :data:`~darkstore_sim.fleet_planners.DEFAULT_LOOKAHEAD`; the decisions it
changed are ``lookahead_overrides``). ``--rule-betas`` adds the one-line distance rule
(:class:`DistanceRule`) in the network's place, through the pibt shield and each look-ahead.
Figures are means over evaluation seeds, then mean ± std over training seeds.

Run: ``python bench/bench_fleet_rl.py --models runs/mappo_fleet_0 runs/mappo_fleet_1 ...
[--jobs 2]``.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
import json
from pathlib import Path
import platform
import sys
import time
from typing import Any, Sequence

ROOT = Path(__file__).resolve().parents[1]
for p in (ROOT, ROOT / 'bench'):
    if str(p) not in sys.path:
        sys.path.insert(0, str(p))

from training import ensure_workspace_path  # noqa: E402

ensure_workspace_path()

from bench_fleet import run_fleet, slotted_store, STORES  # noqa: E402
import numpy as np  # noqa: E402

from darkstore_picker.fleet_policy import FleetPolicyPlanner  # noqa: E402
from darkstore_sim.fleet_env import DISTANCE_CHANGE  # noqa: E402
from darkstore_sim.fleet_planners import (  # noqa: E402
    DEFAULT_LOOKAHEAD,
    DEFAULT_SHIELD,
    parse_lookahead,
    PLANNERS,
)
from training.results_io import write_result  # noqa: E402
from training.splits import check_order_seeds, list_split  # noqa: E402

VARIANTS = {'mask': 'mappo', 'pibt': 'mappo + pibt shield',
            'pibt_ranked': 'mappo + ranked pibt shield'}
"""Row name of the learned policy per safety layer (`fleet_planners.SHIELDS`)."""
METRICS = ('pick_lists_per_1000_ticks', 'blocked_share', 'refused_share', 'deadlocks',
           'collisions', 'cycle_ticks_mean', 'plan_ms_mean')


def lookahead_variant(spec: str) -> tuple[str, int, int]:
    """Return ``(row name, ticks, rollouts)`` of a ``--lookahead`` spec ``H:K`` (pibt shield)."""
    try:
        h, k = parse_lookahead(spec)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return f'{VARIANTS[DEFAULT_SHIELD]} + look-ahead {h}x{k}', h, k


class DistanceRule:
    """The one-line rule as logits: ``beta`` per step a move shortens the walk to the goal.

    A baseline actor for :class:`FleetPolicyPlanner` in place of the network: moves that
    shorten the way get ``+beta``, moves that lengthen it ``-beta``, WAIT (and an illegal
    move) 0, read from the observation's :data:`DISTANCE_CHANGE` scalars. Sampled with the
    same Gumbel draws, through the same shield and look-ahead: what those layers do with a
    base that learned nothing.
    """

    def __init__(self, beta: float) -> None:
        self.beta = float(beta)

    def logits(self, obs: np.ndarray) -> np.ndarray:
        """Return the rule's logits ``(N, 5)`` for observations ``(N, obs_size)``."""
        out = np.zeros((obs.shape[0], 5))
        out[:, :4] = -self.beta * obs[:, DISTANCE_CHANGE]
        return out


def rule_variant(beta: float, ahead: tuple[str, int, int] | None = None) -> str:
    """Return the row name of the distance rule (through the pibt shield, and a look-ahead)."""
    return (f'distance rule β={beta:g} + pibt shield'
            + (f' + look-ahead {ahead[1]}x{ahead[2]}' if ahead else ''))


def rule_planner(beta: float, seed: int, lookahead: int = 0, rollouts: int = 2
                 ) -> FleetPolicyPlanner:
    """Return the distance rule as a fleet planner (the shipped card's observation)."""
    return FleetPolicyPlanner(None, seed=seed, lookahead=lookahead, rollouts=rollouts,
                              actor=DistanceRule(beta))


PLANNER_COUNTERS = ('replans', 'full_replans', 'failures', 'make_ways', 'planning_ticks',
                    'order_changes', 'order_overrides')
"""A planner's own counters kept in its rows (``prioritized_orders``' changed orders)."""
SAME_RUN = ('ticks', 'pick_lists', 'deadlocks', 'collisions', 'blocked_share', 'refused_share')
"""What must equal in a row run again by ``--add-to`` (the check that the setup is the same)."""


def _row(r: dict[str, Any]) -> dict[str, Any]:
    keep = {k: r[k] for k in ('planner', 'robots', 'ticks', 'pick_lists', 'blocked_share',
                              'refused_share', 'deadlocks', 'collisions', 'cycle_ticks_mean',
                              'plan_ms_mean', 'plan_ms_p99', 'unresolved_deadlock_at_end')}
    keep.update({k: r[k] for k in PLANNER_COUNTERS if k in r})
    keep['pick_lists_per_1000_ticks'] = 1000 * r['pick_lists_per_tick']
    return keep


def _mean(rows: list[dict[str, Any]]) -> dict[str, float]:
    out = {}
    for k in METRICS:
        vals = [r[k] for r in rows if r.get(k) is not None]
        out[k] = float(np.mean(vals)) if vals else None
    return out


def _counts(pol: FleetPolicyPlanner) -> dict[str, Any]:
    """Return a learned (or rule) planner's decision counters for its row."""
    return {'decisions': pol.decisions, 'overrides': pol.overrides,
            'mask_overrides': pol.mask_overrides, 'shield_overrides': pol.shield_overrides,
            'idle_waits': pol.idle_waits, 'lookahead_overrides': pol.lookahead_overrides,
            'override_share': pol.overrides / pol.decisions if pol.decisions else None}


def _seed_runs(name: str, es: int, args: argparse.Namespace, models: dict[str, Path]
               ) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Every run of one store and order seed: ``(setup, rows)``."""
    spec = STORES[name]
    per_seed: list[dict[str, Any]] = []
    layout, lists, info = slotted_store(spec['rows'], spec['cols'], es, args.orders)
    lists = [x for x in lists if list_split(x) == args.split]
    setup = dict(info, eval_seed=es, split=args.split, split_lists=len(lists))
    store = layout.store
    for n in args.robots:
        for planner in args.planners:
            r = _row(run_fleet(store, lists, planner, n, 0, args.ticks, 1e9, es))
            per_seed.append(dict(r, eval_seed=es, model=None, variant=planner))
            print(name, es, json.dumps(per_seed[-1]), flush=True)
        for beta in args.rule_betas:
            for ahead in [None, *args.lookahead]:
                h, k = (ahead[1], ahead[2]) if ahead else (0, 2)
                pol = rule_planner(beta, es, h, k)
                r = _row(run_fleet(store, lists, pol, n, 0, args.ticks, 1e9, es))
                r.update(eval_seed=es, model=None, variant=rule_variant(beta, ahead),
                         **_counts(pol))
                per_seed.append(r)
                print(name, es, json.dumps(r), flush=True)
        for mname, model in models.items():
            variants = [(VARIANTS[sh], True, sh, 0, 2) for sh in args.shields]
            variants += [(v, True, DEFAULT_SHIELD, h, k) for v, h, k in args.lookahead]
            if name in args.bare_stores:
                variants.append(('mappo (bare)', False, 'mask', 0, 2))
            for variant, masked, shield, ahead, rollouts in variants:
                pol = FleetPolicyPlanner(model, masked=masked, seed=es,
                                         temperature=args.temperature, shield=shield,
                                         deterministic=args.deterministic,
                                         lookahead=ahead, rollouts=rollouts)
                r = _row(run_fleet(store, lists, pol, n, 0, args.ticks, 1e9, es))
                r.update(eval_seed=es, model=mname, variant=variant, **_counts(pol))
                per_seed.append(r)
                print(name, es, json.dumps(r), flush=True)
    return setup, per_seed


def summarize(per_seed: list[dict[str, Any]], robots: list[int], variants: list[str],
              learned: set[str]) -> list[dict[str, Any]]:
    """Return the summary rows of one store's runs: per fleet size and variant, in order.

    Means over evaluation seeds, then mean ± std over training seeds; ``learned``: the
    variants with a safety layer, whose overrides are summed.
    """
    summary = []
    for n in robots:
        for v in variants:
            rows = [r for r in per_seed if r['robots'] == n and r['variant'] == v]
            if not rows:
                continue
            by_model: dict[Any, list] = {}
            for r in rows:
                by_model.setdefault(r['model'], []).append(r)
            means = [_mean(rs) for rs in by_model.values()]
            s: dict[str, Any] = {'variant': v, 'robots': n, 'training_seeds': len(means)
                                 if v.startswith('mappo') else 0}
            for k in METRICS:
                vals = [m[k] for m in means if m[k] is not None]
                s[k] = float(np.mean(vals)) if vals else None
                s[k + '_std'] = float(np.std(vals)) if len(vals) > 1 else None
            s['deadlocks_total'] = int(sum(r['deadlocks'] for r in rows))
            s['collisions_total'] = int(sum(r['collisions'] for r in rows))
            for k in PLANNER_COUNTERS:
                if all(k in r for r in rows):
                    s[k + '_total'] = int(sum(r[k] for r in rows))
            if v in learned:
                dec = sum(r['decisions'] for r in rows)
                s['overrides'] = int(sum(r['overrides'] for r in rows))
                s['mask_overrides'] = int(sum(r['mask_overrides'] for r in rows))
                s['mask_override_share'] = s['mask_overrides'] / dec if dec else None
                s['shield_overrides'] = int(sum(r['shield_overrides'] for r in rows))
                s['shield_override_share'] = s['shield_overrides'] / dec if dec else None
                s['idle_waits'] = int(sum(r.get('idle_waits', 0) for r in rows))
                s['lookahead_overrides'] = int(sum(r.get('lookahead_overrides', 0)
                                                   for r in rows))
                s['lookahead_override_share'] = (s['lookahead_overrides'] / dec if dec
                                                 else None)
                s['decisions'] = int(dec)
                s['override_share'] = s['overrides'] / dec if dec else None
            summary.append(s)
    return summary


def add_to(old: dict[str, Any], new: dict[str, Any],
           replace: Sequence[str] = ()) -> dict[str, Any]:
    """Return benchmark ``old`` with the rows of ``new`` (``--add-to``), summaries redone.

    Both must have the same settings that decide a row (ticks, orders, fleet sizes, order
    seeds, split, sampling) and ``new``'s stores must be in ``old``. A row of ``new`` whose
    variant and model ``old`` already has is not added: it must equal ``old``'s row (what
    :data:`SAME_RUN` names), a check that the two ran the same setup. ``ValueError``
    with the reason otherwise. ``old``'s rows are kept as they are, except those of the
    variants in ``replace`` (``--replace``: a planner whose code changed), which ``new``
    must have: in the stores ``new`` covers they are dropped and ``new``'s take their place.
    """
    keys = ('ticks', 'orders', 'robots', 'eval_seeds', 'split', 'temperature', 'deterministic',
            'pick_ticks', 'drop_ticks', 'deadlock_ticks', 'dispatcher')
    diff = [k for k in keys if old['settings'].get(k) != new['settings'].get(k)]
    if diff:
        raise ValueError('--add-to needs the same settings; they differ in ' + ', '.join(
            f"{k} ({old['settings'].get(k)!r} there, {new['settings'].get(k)!r} here)"
            for k in diff))
    out = json.loads(json.dumps(old))
    added: list[str] = []
    for name, there in old['stores'].items():   # a replaced variant goes everywhere at once
        left = [v for v in replace if name not in new['stores']
                and any(r['variant'] == v for r in there['runs'])]
        if left:
            raise ValueError(f'--replace: store {name} has rows of {", ".join(left)} that this '
                             'run does not replace (run it on every store that has them)')
    for name, store in new['stores'].items():
        missing = [v for v in replace if not any(r['variant'] == v for r in store['runs'])]
        if missing:
            raise ValueError(f'--replace: this run has no rows of {", ".join(missing)} on '
                             f'store {name}')
        if name not in out['stores']:
            raise ValueError(f'--add-to: store {name} is not in the file '
                             f'(it has {sorted(out["stores"])})')
        mine = out['stores'][name]
        if mine['setup'] != store['setup']:
            raise ValueError(f'--add-to: store {name} was set up otherwise there (its layouts, '
                             'order histories or list split differ): not the same setup')
        mine['runs'] = [r for r in mine['runs'] if r['variant'] not in replace]
        index = {(r['variant'], r['model'], r['robots'], r['eval_seed']): r
                 for r in mine['runs']}
        for r in store['runs']:
            key = (r['variant'], r['model'], r['robots'], r['eval_seed'])
            if key in index:
                there = index[key]
                bad = [k for k in SAME_RUN if there.get(k) != r.get(k)]
                if bad:
                    raise ValueError(f'--add-to: {key} differs from the file in '
                                     f'{", ".join(bad)}: not the same setup')
                continue
            mine['runs'].append(r)
            if r['variant'] not in added:
                added.append(r['variant'])
        order = [v for v in PLANNERS if any(r['variant'] == v for r in mine['runs'])]
        order += [s['variant'] for s in mine['summary'] if s['variant'] not in order]
        order += [v for v in added if v not in order]
        order = list(dict.fromkeys(order))
        # as evaluate(): the learned variants with a safety layer (the bare policy has none)
        learned = {r['variant'] for r in mine['runs']
                   if 'decisions' in r and r['variant'] != 'mappo (bare)'}
        mine['summary'] = summarize(mine['runs'], out['settings']['robots'], order, learned)
    out.setdefault('added', []).append({'variants': added, 'replaced': list(replace),
                                        'command': new['settings']['command'],
                                        'wall_time_s': new.get('wall_time_s')})
    out['models'] = {**out.get('models', {}), **new.get('models', {})}
    return out


def evaluate(args: argparse.Namespace) -> dict[str, Any]:
    """Every row of the module docstring; return the JSON body."""
    models = {Path(m).name: Path(m) / 'model.zip' for m in args.models}
    cards = {}
    for m in args.models:
        card = json.loads((Path(m) / 'model.json').read_text())
        cards[Path(m).name] = {k: v for k, v in card.items() if k != 'config'}
        # the stores it trained on (the README's "never seen in training" is read from these)
        env_cfg = next(iter((card.get('config') or {}).values()), {})
        if 'stores' in env_cfg:
            cards[Path(m).name]['training_stores'] = sorted(env_cfg['stores'])
    stores: dict[str, Any] = {}
    for name in args.stores:
        units = [(name, es, args, models) for es in args.eval_seeds]
        if args.jobs > 1:   # one order seed per worker process (each single-threaded)
            with ProcessPoolExecutor(max_workers=args.jobs) as pool:
                done = list(pool.map(_seed_runs, *zip(*units)))
        else:
            done = [_seed_runs(*u) for u in units]
        setups = [setup for setup, _ in done]
        per_seed = [r for _, rows in done for r in rows]
        rules = [rule_variant(b, a) for b in args.rule_betas for a in [None, *args.lookahead]]
        learned = ([VARIANTS[sh] for sh in args.shields] + [v for v, _, _ in args.lookahead]
                   + rules)
        variants = (list(args.planners) + rules + learned[:len(learned) - len(rules)]
                    + ['mappo (bare)'])
        summary = summarize(per_seed, args.robots, variants, set(learned))
        stores[name] = {'setup': setups, 'runs': per_seed, 'summary': summary}
    return {'stores': stores, 'models': cards}


def shipped_backends(args: argparse.Namespace) -> dict[str, Any]:
    """Time the shipped policy with onnxruntime and with torch on the same run.

    13 x 13, N = 8, the first evaluation seed, 500 ticks each; both backends draw
    the same seeded samples, so they also make the same decisions.
    """
    from darkstore_picker.policy import shipped_model_path

    es = args.eval_seeds[0]
    layout, lists, _ = slotted_store(13, 13, es, args.orders)
    lists = [x for x in lists if list_split(x) == args.split]
    onnx = shipped_model_path('mappo_fleet')
    out: dict[str, Any] = {'store': '13x13', 'robots': 8, 'ticks': 500, 'eval_seed': es,
                           'shield': DEFAULT_SHIELD}
    for backend, path in (('onnx', onnx), ('torch', onnx.with_suffix('.zip'))):
        pol = FleetPolicyPlanner(path, seed=es)
        r = run_fleet(layout.store, lists, pol, 8, 0, 500, 1e9, es)
        out[backend] = {'plan_ms_mean': r['plan_ms_mean'], 'pick_lists': r['pick_lists']}
    for _, h, k in args.lookahead[:1]:   # as the fleet sim serves it by default
        pol = FleetPolicyPlanner(onnx, seed=es, lookahead=h, rollouts=k)
        r = run_fleet(layout.store, lists, pol, 8, 0, 500, 1e9, es)
        out['onnx_lookahead'] = {'ticks': h, 'rollouts': k, 'plan_ms_mean': r['plan_ms_mean'],
                                 'plan_ms_p99': r['plan_ms_p99'], 'pick_lists': r['pick_lists']}
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the evaluation and write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--models', nargs='*', type=Path, default=[],
                        help='run folders of training.fleet_train (model.zip + model.json); '
                             'none: the planners and the --rule-betas rows only')
    parser.add_argument('--out', type=Path, default=ROOT / 'bench/results/fleet_rl.json')
    parser.add_argument('--ticks', type=int, default=2000)
    parser.add_argument('--orders', type=int, default=3000)
    parser.add_argument('--robots', nargs='+', type=int, default=[4, 8])
    parser.add_argument('--eval-seeds', nargs='+', type=int, default=list(range(1025, 1031)))
    parser.add_argument('--split', choices=('validation', 'test'), default='test',
                        help='which bucket of training.splits the pick-lists come from '
                             '(model selection: validation; the README: test)')
    parser.add_argument('--stores', nargs='+', default=list(STORES), choices=list(STORES))
    parser.add_argument('--temperature', type=float, default=1.0,
                        help='sampling temperature of the learned policy (1: as trained)')
    parser.add_argument('--deterministic', action='store_true',
                        help="the policy's most likely action instead of a seeded sample")
    parser.add_argument('--shields', nargs='+', default=['mask', 'pibt'], choices=list(VARIANTS),
                        help="the policy's safety layers to measure (mask: the action mask; "
                             'pibt: the mask, then PIBT resolving conflicts; pibt_ranked: '
                             "the same with the policy's order of moves after its choice)")
    parser.add_argument('--lookahead', nargs='*', type=lookahead_variant,
                        default=[lookahead_variant('{}:{}'.format(*DEFAULT_LOOKAHEAD))],
                        metavar='TICKS:ROLLOUTS',
                        help='rows of the pibt-shielded policy with the look-ahead layer '
                             '(FleetPolicyPlanner lookahead / rollouts), one per spec')
    parser.add_argument('--rule-betas', nargs='*', type=float, default=[],
                        help='rows of the one-line distance rule (DistanceRule, sampled at '
                             'each beta) through the pibt shield and each --lookahead')
    parser.add_argument('--jobs', type=int, default=1,
                        help='worker processes, one order seed each (plan_ms then shares '
                             'the cores: time with --jobs 1)')
    parser.add_argument('--bare-stores', nargs='*', default=['13x13'], choices=list(STORES),
                        help='stores on which the bare (unmasked) policy is measured too')
    parser.add_argument('--planners', nargs='*', choices=list(PLANNERS), default=None,
                        help='planner rows (default: every built-in planner)')
    parser.add_argument('--add-to', type=Path, default=None, metavar='FILE',
                        help="add this run's rows to the benchmark FILE (same settings; rows "
                             'it has already must come out equal, and are kept) and write '
                             'the result to --out')
    parser.add_argument('--replace', nargs='+', default=[], metavar='VARIANT',
                        help="with --add-to: drop the file's rows of these variants (a planner "
                             "whose code changed) and put this run's in their place")
    args = parser.parse_args(argv)
    if args.replace and args.add_to is None:
        parser.error('--replace needs --add-to')
    if not args.models and not args.rule_betas and args.planners is None:
        parser.error('give --models, --rule-betas, --planners or several')
    if args.planners is None:
        args.planners = list(PLANNERS)
    if args.add_to is not None and not args.add_to.is_file():
        parser.error(f'--add-to: no such file: {args.add_to}')
    if args.jobs < 1:
        parser.error(f'--jobs must be >= 1, got {args.jobs}')
    names = [v for v, _, _ in args.lookahead]
    if len(set(names)) != len(names):
        parser.error('--lookahead names a look-ahead twice')
    try:   # a validation run on test histories (or the reverse) is refused
        check_order_seeds(args.split, args.eval_seeds)
    except ValueError as exc:
        parser.error(str(exc))
    for m in args.models:
        if not (m / 'model.zip').is_file() or not (m / 'model.json').is_file():
            raise SystemExit(f'{m}: no model.zip and model.json '
                             '(train with python -m training.fleet_train)')
    started = time.perf_counter()
    result: dict[str, Any] = {
        'benchmark': 'darkstore fleet, learned policy vs planners',
        'python': platform.python_version(),
        'settings': {'ticks': args.ticks, 'orders': args.orders, 'robots': args.robots,
                     'eval_seeds': args.eval_seeds, 'split': args.split,
                     'temperature': args.temperature, 'deterministic': args.deterministic,
                     'pick_ticks': 1, 'drop_ticks': 1,
                     'deadlock_ticks': 50,
                     'dispatcher': 'nearest (first come, nearest idle robot)',
                     'safety_layer': "the env's action mask (shelf / off-grid moves; any move "
                                     "while picking or dropping); with the pibt shield, then "
                                     "PIBT with each robot's masked move as its first choice",
                     'shields': {VARIANTS[sh]: sh for sh in args.shields},
                     'lookahead': {v: {'ticks': h, 'rollouts': k} for v, h, k in args.lookahead},
                     'jobs': args.jobs,
                     'rule_betas': args.rule_betas,
                     'command': 'python bench/bench_fleet_rl.py ' + ' '.join(
                         str(a) for a in (argv if argv is not None else sys.argv[1:]))},
    }
    result.update(evaluate(args))
    if args.add_to is None:
        result['shipped'] = shipped_backends(args)
    result['wall_time_s'] = time.perf_counter() - started
    if args.add_to is not None:
        try:
            result = add_to(json.loads(args.add_to.read_text()), result, args.replace)
        except ValueError as exc:
            raise SystemExit(f'bench_fleet_rl.py: {exc}') from None
    write_result(args.out, result)
    print(f'wrote {args.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
