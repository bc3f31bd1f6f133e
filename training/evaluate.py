# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Evaluate picking policies the way the picker node runs them.

Every policy, learned or router, is built by :func:`darkstore_picker.policy.make_policy`
and driven through ``Policy.start`` / ``Policy.act`` while a
:class:`~darkstore_sim.env.DarkStoreEnv` (whose :class:`~darkstore_sim.twin.Twin`
is the same authority the sim node uses) applies the moves. An episode
succeeds when every item is picked (and, in ``'return'`` mode, the robot is
back on the depot) within the step cap.

Splits
------
Pick-lists come from one split of :mod:`training.splits` (``'validation'`` for
model selection and experiments, ``'test'`` for the README): a list's split is
a hash of its sorted SKU set, and training only ever samples ``'train'`` lists,
so evaluation lists are never trained on. Stores come from the named sets of
:mod:`darkstore_sim.store_families` (``--stores validation`` / ``test``, or one
store by name; ``standard`` is the 13 x 13 paper store, itself a test store).
The lists are drawn from
``numpy.random.default_rng(SeedSequence(seed, spawn_key=(EVAL_STREAM, ...)))``;
the same ``seed`` gives the same lists to every policy.

Figures (per policy)
--------------------
``success_rate``; ``steps_over_optimal_mean`` / ``_p95``: steps walked over
the exact optimal length, over *all* episodes (a failed episode counts the
steps it made up to the cap), with ``steps_over_optimal_mean_success`` over the
successful ones; ``collisions_per_episode``; ``decision_latency_ms_median``
(and ``_p99``): wall time of one ``Policy.act`` call (a router plans its whole route
in ``Policy.start``, timed as ``start_latency_ms_median``, then pops one move per
``act``); for learned policies
``refused``: lists a router refused at ``Policy.start`` (an aisle heuristic that
cannot serve a store's geometry): failures, left out of the steps figures.
``shelf_overrides`` / ``revisit_overrides`` per episode and per decision (how often
the ``ppo_masked`` variant's rules replaced the network's move; 0 for the bare
policy). Step cap: ``max(100 or 200, 3 x optimal)`` per episode (200 above 5
items) unless given.

Pick-list sources: random distinct SKUs (``items`` each); ``--orders``: baskets
of a synthetic order history from :mod:`darkstore_slotting.generator`
(Zipf-skewed popularity, co-purchase bundles), each basket's distinct SKUs,
at most ``items`` of them (a random subset of larger baskets); ``--reslot``:
the default store with its SKUs permuted over the same slots by a seeded
permutation (no retraining).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
import tempfile
import time
from typing import Any, Sequence

import numpy as np

from training import ensure_workspace_path

ensure_workspace_path()

from darkstore_picker.policy import (  # noqa: E402
    BASELINE_POLICIES,
    LEARNED_POLICIES,
    LearnedPolicy,
    make_policy,
    PolicyError,
    ROUTER_POLICIES,
    SAMPLED_POLICIES,
)
from darkstore_sim.env import DarkStoreEnv, default_layout  # noqa: E402
from darkstore_sim.layout import Layout  # noqa: E402
from darkstore_sim.routers import MAX_EXACT_ITEMS  # noqa: E402
from darkstore_sim.store_families import (  # noqa: E402
    FamilyStore,
    store_by_name,
    store_set,
    store_split,
)
from training.splits import list_split, sample_pick_list  # noqa: E402

EVAL_STREAM = 0xE7A1
"""Spawn key of the evaluation seed stream (see the module docstring)."""

DEFAULT_SEED = 2026
ALL_POLICIES = tuple(LEARNED_POLICIES) + tuple(BASELINE_POLICIES) + tuple(ROUTER_POLICIES)
EVAL_SPLITS = ('validation', 'test')
"""Pick-list splits an evaluation may use (never ``'train'``)."""
KEYS = ('success_rate', 'steps_over_optimal_mean', 'steps_over_optimal_p95',
        'collisions_per_episode', 'episodes', 'decision_latency_ms_median')
"""Keys every evaluation result holds (plus the override counts for learned ones)."""


def store_seed(seed: int, k: int) -> int:
    """Return the pick-list seed of the ``k``-th store of a multi-store evaluation.

    One rule for every caller (``darkstore eval``, the bench, ``training.show_failures``),
    so a diagnostic replays exactly the lists an evaluation scored.
    """
    return int(seed) + 7919 * int(k)


def eval_rng(seed: int, purpose: int = 0) -> np.random.Generator:
    """Return the held-out random stream of ``seed`` (``purpose`` separates draws)."""
    return np.random.default_rng(np.random.SeedSequence(int(seed),
                                                        spawn_key=(EVAL_STREAM, int(purpose))))


def reslotted_layout(seed: int, base: Layout | None = None) -> Layout:
    """Return the same shelves with the SKUs permuted over the occupied slots by ``seed``."""
    base = base or default_layout()
    slots = sorted(base.assignment)
    perm = eval_rng(seed, purpose=1).permutation(len(slots))
    assignment = {slots[int(j)]: base.assignment[slots[i]] for i, j in enumerate(perm)}
    return Layout(base.store, assignment, method='reslotted',
                  objective={'permutation_seed': int(seed)})


def order_history(seed: int, layout: Layout | None = None, n_orders: int = 3000
                  ) -> tuple[list[list[int]], str]:
    """Baskets of a synthetic order history over the layout's SKUs; returns (baskets, source).

    Uses :func:`darkstore_slotting.generator.generate_instacart` (products
    ``1..n`` mapped to the stored SKUs in slot order) and reads the files back
    with :func:`darkstore_slotting.transactions.load_instacart`.
    """
    layout = layout or default_layout()
    skus = layout.skus
    from darkstore_slotting.generator import generate_instacart
    from darkstore_slotting.transactions import load_instacart

    with tempfile.TemporaryDirectory(prefix='darkstore-orders-') as tmp:
        generate_instacart(tmp, n_orders=n_orders, n_products=len(skus),
                           seed=int(eval_rng(seed, 2).integers(2**31)),
                           bundle_ranks=(5, len(skus)))
        lines = load_instacart(tmp).lines
    baskets = [[skus[int(p) - 1] for p in dict.fromkeys(group.tolist())]
               for _, group in lines.groupby('order_id', sort=True)['sku']]
    return [b for b in baskets if b], 'darkstore_slotting.generator.generate_instacart'


def pick_lists(layout: Layout, items: int, episodes: int, seed: int,
               orders: Sequence[Sequence[int]] | None = None, split: str = 'test'
               ) -> list[list[int]]:
    """Return ``episodes`` pick-lists of ``split``: random distinct SKUs, or from ``orders``.

    Random lists hold ``items`` SKUs; an order basket keeps at most ``items``
    of its SKUs (a random subset of a larger one). A list whose canonical key
    is not in ``split`` is redrawn (:func:`training.splits.list_split`).
    """
    if split not in EVAL_SPLITS:
        raise ValueError(f'evaluation split must be one of {EVAL_SPLITS}, got {split!r}')
    rng = eval_rng(seed)
    stored = sorted(layout.skus)  # by SKU, not slot: a re-slotted layout moves the same lists
    if orders is None:
        if items > len(stored):
            raise ValueError(f'items={items} exceeds the {len(stored)} stored SKUs')
        return [sample_pick_list(rng, stored, items, split) for _ in range(episodes)]
    stocked = layout.sku_slots
    usable = [list(dict.fromkeys(int(s) for s in b if int(s) in stocked)) for b in orders]
    usable = [b for b in usable if b]
    if not usable:
        raise ValueError('no basket in orders holds a SKU stored in the layout')
    out: list[list[int]] = []
    for _ in range(100 * episodes):
        if len(out) == episodes:
            break
        basket = usable[int(rng.integers(len(usable)))]
        if len(basket) > items:
            keep = np.sort(rng.choice(len(basket), items, replace=False))
            basket = [basket[int(k)] for k in keep]
        if list_split(basket) == split:
            out.append(basket)
    if len(out) < episodes:
        raise ValueError(f'found only {len(out)} {split} baskets of {episodes}')
    return out


def resolve_stores(name: str) -> list[FamilyStore]:
    """Return the stores of ``--stores``: a set, a larger set, a store name or standard.

    A set is ``validation`` or ``test``; a larger set of the same split is ``validation:48``
    (the named set's stores first, then more of the same fixed sequence; ``test:N`` adds the
    reserved test stores).
    """
    if name in EVAL_SPLITS:
        return list(store_set(name))
    split, sep, size = name.partition(':')
    if sep and split in EVAL_SPLITS:
        if not size.isdigit():
            raise ValueError(f'--stores {name!r}: the size after ":" must be a whole number')
        return list(store_set(split, int(size)))
    if name == 'train':
        raise ValueError('evaluation never runs on the training stores; use validation or test')
    if name == 'standard':
        name = 'paper_13x13'
    return [store_by_name(name)]


def default_step_cap(items: int, optimal: int = 0) -> int:
    """Step cap of an episode: 100 moves up to 5 items, 200 beyond, at least 3 x optimal."""
    return max(100 if items <= 5 else 200, 3 * int(optimal))


def evaluate(policy_name: str, model_path: str | Path | None = None, items: int = 3,
             episodes: int = 1000, seed: int = DEFAULT_SEED, mode: str = 'no_depot',
             orders: Sequence[Sequence[int]] | None = None, layout: Layout | None = None,
             max_steps: int | None = None, policy: Any = None, split: str = 'test',
             lists: Sequence[Sequence[int]] | None = None,
             keep_ratios: bool = False) -> dict[str, Any]:
    """Run ``episodes`` pick-lists of ``split`` with one policy; return its figures.

    ``lists`` gives the pick-lists directly (then ``episodes`` is their number);
    ``keep_ratios`` keeps the per-episode ratios (``'ratios'``) for :func:`pool`.

    ``policy`` may be an already built policy (to evaluate one loaded model
    several times); otherwise ``make_policy(policy_name, model_path)`` builds it.
    Raises ``ValueError`` (``PolicyError``) for bad arguments.
    """
    if not 1 <= int(items) <= MAX_EXACT_ITEMS:
        raise ValueError(f'items must be in 1..{MAX_EXACT_ITEMS}, got {items}')
    if int(episodes) < 1:
        raise ValueError(f'episodes must be >= 1, got {episodes}')
    items, episodes = int(items), int(episodes)
    layout = layout or default_layout()
    if policy is None:   # a learned policy's default file: make_policy's (one place)
        policy = make_policy(policy_name, model_path)
    learned = isinstance(policy, LearnedPolicy)
    if learned and items > policy.max_items:
        raise ValueError(f'{policy_name} was trained with max_items={policy.max_items}; '
                         f'cannot evaluate {items}-item lists')
    if lists is None:
        lists = pick_lists(layout, items, episodes, seed, orders, split=split)
    lists = [list(p) for p in lists]
    episodes = len(lists)
    env = DarkStoreEnv(layout=layout, n_items=1, max_items=max(items, 10), mode=mode,
                       max_steps=10**9, observation='paper', reward='sparse')
    ratios, ratios_ok, steps_all, optimal_all = [], [], [], []
    successes = collisions = shelf = revisit = refused = 0
    refusal = ''
    caps: list[int] = []
    latencies: list[float] = []
    starts: list[float] = []
    for pick_list in lists:
        env.max_steps = 10**9
        _, info = env.reset(options={'pick_list': pick_list})
        env.max_steps = (int(max_steps) if max_steps is not None
                         else default_step_cap(items, info['optimal_length']))
        caps.append(env.max_steps)
        targets = env.targets  # resolved once by the env (the nearest facing's slot)
        sku_slot = dict(zip(pick_list, targets))
        t0 = time.perf_counter()
        try:
            policy.start(env.store, info['cell'], targets)
        except ValueError as exc:  # a heuristic that cannot serve this store's geometry
            if learned:
                raise
            refused += 1
            refusal = str(exc)
            continue
        starts.append(time.perf_counter() - t0)
        before = (getattr(policy, 'shelf_overrides', 0), getattr(policy, 'revisit_overrides', 0))
        done = bool(info['is_success'])
        while not done:
            picked = set(info['picked'])
            remaining = [sku_slot[s] for s in pick_list if s not in picked]
            t0 = time.perf_counter()
            move = policy.act(info['cell'], remaining)
            latencies.append(time.perf_counter() - t0)
            _, _, terminated, truncated, info = env.step(int(move))
            done = terminated or truncated
        ok = bool(info['is_success'])
        successes += ok
        collisions += int(info['collisions'])
        shelf += getattr(policy, 'shelf_overrides', 0) - before[0]
        revisit += getattr(policy, 'revisit_overrides', 0) - before[1]
        steps, opt = int(info['steps']), int(info['optimal_length'])
        ratio = steps / opt if opt > 0 else 1.0
        ratios.append(ratio)
        if ok:
            ratios_ok.append(ratio)
        steps_all.append(steps)
        optimal_all.append(opt)
    lat_ms = np.array(latencies) * 1e3 if latencies else np.zeros(1)
    if not ratios:
        ratios, steps_all, optimal_all = [float('nan')], [0], [0]
    if not starts:
        starts = [0.0]
    result: dict[str, Any] = {
        'policy': policy_name,
        'episodes': episodes,
        'items': items,
        'mode': mode,
        'seed': int(seed),
        'pick_lists': 'order_history' if orders is not None else 'random',
        'layout': layout.method,
        'split': split,
        'store': str(layout.objective.get('store', f'{layout.store.rows}x{layout.store.cols}')),
        'step_cap_max': int(max(caps)),
        'success_rate': successes / episodes,
        'refused': refused,
        'refusal': refusal,
        'steps_over_optimal_mean': float(np.mean(ratios)),
        'steps_over_optimal_p95': float(np.percentile(ratios, 95)),
        'steps_over_optimal_mean_success': float(np.mean(ratios_ok)) if ratios_ok else None,
        'steps_mean': float(np.mean(steps_all)),
        'optimal_length_mean': float(np.mean(optimal_all)),
        'items_mean': float(np.mean([len(p) for p in lists])),
        'collisions_per_episode': collisions / episodes,
        'decisions': len(latencies),
        'decision_latency_ms_median': float(np.median(lat_ms)),
        'decision_latency_ms_p99': float(np.percentile(lat_ms, 99)),
        'start_latency_ms_median': float(np.median(starts) * 1e3),
    }
    if keep_ratios:
        result['ratios'] = np.asarray(ratios)
    if learned:
        decisions = max(1, len(latencies))
        result['masked'] = bool(policy.masked)
        result['backend'] = policy.backend
        result['shelf_overrides_per_episode'] = shelf / episodes
        result['revisit_overrides_per_episode'] = revisit / episodes
        result['overrides_per_decision'] = (shelf + revisit) / decisions
        result['model'] = {'path': str(policy.card.path), 'sha256': policy.card.sha256,
                           'algo': policy.card.algo, 'observation': policy.card.observation}
    return result


def pool(results: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Pool per-store results of one policy into one result (episode-weighted)."""
    if not results:
        raise ValueError('nothing to pool')
    n = sum(r['episodes'] for r in results)

    def mean(key: str) -> float:
        return float(sum(r[key] * r['episodes'] for r in results) / n)

    all_ratios = np.concatenate([np.asarray(r['ratios'], dtype=float) for r in results])
    out = dict(results[0])
    out.update({
        'episodes': n, 'store': f'{len(results)} stores',
        'stores': [r['store'] for r in results],
        'success_rate': mean('success_rate'),
        'refused': int(sum(r.get('refused', 0) for r in results)),
        'steps_over_optimal_mean': float(np.nanmean(all_ratios)),
        'steps_over_optimal_p95': float(np.nanpercentile(all_ratios, 95)),
        'collisions_per_episode': mean('collisions_per_episode'),
        'steps_mean': mean('steps_mean'), 'optimal_length_mean': mean('optimal_length_mean'),
        'decisions': int(sum(r['decisions'] for r in results)),
        'decision_latency_ms_median': float(np.median(
            [r['decision_latency_ms_median'] for r in results])),
        'per_store': {r['store']: {k: r[k] for k in ('success_rate', 'steps_over_optimal_mean',
                                                     'collisions_per_episode', 'episodes')}
                      for r in results},
    })
    ok = [r for r in results if r['steps_over_optimal_mean_success'] is not None]
    out['steps_over_optimal_mean_success'] = (
        float(np.average([r['steps_over_optimal_mean_success'] for r in ok],
                         weights=[r['success_rate'] * r['episodes'] for r in ok]))
        if ok and any(r['success_rate'] for r in ok) else None)
    for key in ('shelf_overrides_per_episode', 'revisit_overrides_per_episode'):
        if key in results[0]:
            out[key] = mean(key)
    if 'overrides_per_decision' in results[0]:
        over = sum((r['shelf_overrides_per_episode'] + r['revisit_overrides_per_episode'])
                   * r['episodes'] for r in results)
        out['overrides_per_decision'] = float(over / max(1, out['decisions']))
    out.pop('ratios', None)
    return out


def evaluate_stores(policy_name: str, stores: Sequence[FamilyStore], items: int,
                    episodes: int, seed: int = DEFAULT_SEED, split: str = 'test',
                    policy: Any = None, model_path: str | Path | None = None,
                    orders_for: Any = None, mode: str = 'no_depot') -> dict[str, Any]:
    """Evaluate one policy on ``episodes`` lists of ``split`` on each store; return the pool.

    ``orders_for`` (optional) maps a layout to an order history; then the lists
    are its baskets (at most ``items`` SKUs each).
    """
    if policy is None:   # a learned policy's default file: make_policy's (one place)
        policy = make_policy(policy_name, model_path)
    per = []
    for k, fs in enumerate(stores):
        orders = orders_for(fs.layout) if orders_for is not None else None
        r = evaluate(policy_name, items=items, episodes=episodes, seed=store_seed(seed, k),
                     layout=fs.layout, policy=policy, split=split, orders=orders, mode=mode,
                     keep_ratios=True)
        r['store'] = fs.name
        per.append(r)
    return pool(per)


def format_table(results: Sequence[dict[str, Any]]) -> str:
    """One line per result: the headline figures."""
    head = (f'{"policy":<13} {"items":>5} {"lists":<13} {"store":<22} {"success":>8} '
            f'{"steps/opt":>9} {"p95":>6} {"coll/ep":>7} {"lat ms":>7} {"overr/dec":>9}')
    rows = [head, '-' * len(head)]
    for r in results:
        over = r.get('overrides_per_decision')
        lists = r['pick_lists'] + '/' + r['split']
        rows.append(f'{r.get("row", r["policy"]):<13} {r["items"]:>5} {lists:<13} '
                    f'{r["store"][:22]:<22} {r["success_rate"]:>8.3%} '
                    f'{r["steps_over_optimal_mean"]:>9.4f} {r["steps_over_optimal_p95"]:>6.3f} '
                    f'{r["collisions_per_episode"]:>7.3f} '
                    f'{r["decision_latency_ms_median"]:>7.3f} '
                    f'{"-" if over is None else f"{over:.4f}":>9}')
    return '\n'.join(rows)


def eval_main(argv: Sequence[str] | None = None) -> int:
    """``darkstore eval --policy NAME [...]``: print one table, optionally write JSON."""
    parser = argparse.ArgumentParser(prog='darkstore eval',
                                     description='Evaluate picking policies on validation or '
                                                 'test pick-lists and stores, as the picker '
                                                 'node runs them.')
    parser.add_argument('--policy', action='append', required=True,
                        help=f'one of {", ".join(ALL_POLICIES)} or all (repeatable); ppo is '
                             'the bare policy, ppo_masked its variant with shelf and revisit '
                             'masks')
    parser.add_argument('--model', help='.onnx (onnxruntime) or SB3 .zip (torch) for a learned '
                                        'policy (default: its shipped file)')
    parser.add_argument('--temperature', type=float,
                        help='sampling temperature of ppo_sampled / dagger_sampled (default: '
                             "each one's validated temperature, "
                             'darkstore_picker.policy.SAMPLING_TEMPERATURES)')
    parser.add_argument('--sample-seed', type=int, default=0,
                        help='seed of the draw of ppo_sampled / dagger_sampled')
    parser.add_argument('--items', type=int, default=3, help='items per pick-list (max)')
    parser.add_argument('--episodes', type=int, default=1000,
                        help='pick-lists per store')
    parser.add_argument('--seed', type=int, default=DEFAULT_SEED)
    parser.add_argument('--split', default='test', choices=EVAL_SPLITS,
                        help='pick-list split (validation for model selection, test to report)')
    parser.add_argument('--stores', default='standard',
                        help='validation or test (the store sets), validation:N or test:N (a '
                             'larger set: the named one extended to N generated stores), a '
                             'store name, or standard (the 13 x 13 paper store)')
    parser.add_argument('--mixed-splits', action='store_true',
                        help='run stores of another split than --split (e.g. validation lists '
                             'on test stores); refused without it, so that a selection never '
                             'touches a test store by accident')
    parser.add_argument('--mode', default='no_depot', choices=('no_depot', 'return'))
    parser.add_argument('--max-steps', type=int,
                        help='step cap (default max(100 or 200 above 5 items, 3 x optimal))')
    parser.add_argument('--json', help='write {policy: result} here')
    parser.add_argument('--orders', action='store_true',
                        help='pick-lists from a synthetic order history')
    parser.add_argument('--reslot', action='store_true',
                        help='SKUs permuted over the same shelves (seeded), no retraining '
                             '(standard store only)')
    args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    names: list[str] = []
    for name in args.policy:
        for n in (ALL_POLICIES if name == 'all' else (name,)):
            if n not in ALL_POLICIES:
                sys.stderr.write(f'darkstore eval: unknown policy {n!r}; choose from '
                                 f'{", ".join(ALL_POLICIES)} or all\n')
                return 2
            if n not in names:
                names.append(n)
    if args.temperature is not None and not set(names) & set(SAMPLED_POLICIES):
        sys.stderr.write(f'darkstore eval: --temperature applies to '
                         f'{" and ".join(SAMPLED_POLICIES)}\n')
        return 2
    networks = {n.split('_')[0] for n in names if n in LEARNED_POLICIES}
    if args.model and len(networks) > 1:
        sys.stderr.write('darkstore eval: --model applies to one network (ppo, ppo_sampled '
                         'and ppo_masked share it; dagger and dagger_sampled share another; '
                         'paper is a third)\n')
        return 2
    try:
        stores = resolve_stores(args.stores)
        store_splits = sorted({store_split(fs.store) for fs in stores})
        if store_splits != [args.split] and not args.mixed_splits:
            raise ValueError(
                f'--stores {args.stores} holds {" and ".join(store_splits)} stores but '
                f'--split is {args.split}: select on validation stores and lists, report on '
                'test stores and lists; give --mixed-splits to run the combination anyway')
        if args.reslot:
            if len(stores) != 1:
                raise ValueError('--reslot needs one store')
            fs = stores[0]
            stores = [FamilyStore(fs.name + '-reslotted', fs.spec, fs.store,
                                  reslotted_layout(args.seed, fs.layout))]
        orders_for = ((lambda layout: order_history(args.seed, layout)[0])
                      if args.orders else None)
        results = []
        for n in names:
            policy = None
            if n in SAMPLED_POLICIES:
                policy = make_policy(n, args.model, args.temperature, args.sample_seed)
            if args.max_steps is not None:
                raise_cap = int(args.max_steps)
                per = [evaluate(n, model_path=args.model if n in LEARNED_POLICIES else None,
                                items=args.items, episodes=args.episodes,
                                seed=store_seed(args.seed, k), mode=args.mode,
                                orders=orders_for(fs.layout) if orders_for else None,
                                layout=fs.layout, max_steps=raise_cap, split=args.split,
                                keep_ratios=True, policy=policy)
                       for k, fs in enumerate(stores)]
                for r, fs in zip(per, stores):
                    r['store'] = fs.name
                results.append(pool(per))
            else:
                results.append(evaluate_stores(
                    n, stores, args.items, args.episodes, seed=args.seed, split=args.split,
                    model_path=args.model if n in LEARNED_POLICIES else None,
                    orders_for=orders_for, mode=args.mode, policy=policy))
    except (ValueError, OSError) as exc:  # PolicyError is a ValueError
        sys.stderr.write(f'darkstore eval: {exc}\n')
        return 2
    for r in results:
        r['store_splits'] = store_splits
    print(format_table(results))
    if args.json:
        Path(args.json).write_text(json.dumps({r['policy']: r for r in results}, indent=2,
                                              sort_keys=True) + '\n')
    return 0


__all__ = ['KEYS', 'PolicyError', 'evaluate', 'evaluate_stores', 'eval_main', 'order_history',
           'pick_lists', 'pool', 'reslotted_layout', 'resolve_stores']

if __name__ == '__main__':
    raise SystemExit(eval_main())
