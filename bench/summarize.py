# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Render the README's "Measured" tables from ``bench/results/*.json``.

``python bench/summarize.py`` prints Markdown; ``--write-readme`` puts it between
the README's ``<!-- figures:begin -->`` and ``<!-- figures:end -->`` markers. Every
number comes from the JSON the benchmarks wrote (rerun them with ``make bench``);
none is typed by hand, and a test keeps the README equal to this rendering.
"""

from __future__ import annotations

import json
from pathlib import Path
import re
import statistics
import sys

RESULTS = Path(__file__).resolve().parent / 'results'
ROOT = Path(__file__).resolve().parents[1]


def _load(name: str) -> dict | None:
    path = RESULTS / f'{name}.json'
    return json.loads(path.read_text()) if path.is_file() else None


def _pct(x: float) -> str:
    return f'{100 * x:.1f} %'


_SLOT_LABELS = {
    'random': 'random',
    'abc': 'ABC classes (random within a class)',
    'frequency': 'frequency sort',
    'ilp': 'ILP (top-k pair surrogate, HiGHS stopped at its gap)',
    'ilp_swap': 'ILP + pair-model swaps',
    'swap': 'pair-model swaps from the frequency sort, exact pair supports',
    'swap_lift': 'pair-model swaps, lift-weighted Apriori pairs',
    'route': 'route search (annealing on the route) from the exact-support swaps',
    'route_lift': 'route search from the lift-weighted swaps',
    'route_ilp': 'route search from the ILP + swaps',
    'clairvoyant': 'clairvoyant bound (slotted with the held-out orders)',
}


def _ends(setup: dict) -> str:
    """Return the route's ends as the benchmark ran it (older results: depot both ways)."""
    if len(setup.get('stations', [])) > 1:
        return 'station → picks → nearest station'
    return 'depot → picks → depot'


SLOTTING_NODE_DEFAULT = 'route'
"""The slotting node's and ``darkstore slot``'s default ``method`` (``SlottingParams().method``;
tests/test_bench_slotting.py checks that the two agree)."""


def _iv(d: dict) -> str:
    """Return a paired difference with its 95 % interval: ``+0.15 [-0.22, +0.52]``."""
    return f'{d["mean"]:+.2f} [{d["ci95"][0]:+.2f}, {d["ci95"][1]:+.2f}]'


def slotting(d: dict) -> list[str]:
    q = d['quality']
    st = q['setup']
    rel = q['relative_improvement']
    out = ['### Slotting (`python bench/bench_slotting.py [--data DIR] [--full-scale]` → '
           '`slotting.json`)',
           '',
           f'Held-out quality: {st["orders"]:,} {st["data"]} orders, split by each user\'s '
           f'last order; every method slots the top {st["skus"]} SKUs of the '
           f'{st["train_orders"]:,} training orders ({st["store"]}); score: the mean optimal '
           f'route {_ends(st)} over the {st["scored_orders"]:,} held-out orders '
           f'with at least 2 slotted items ({st["scored_orders_nearest_neighbour"]} of them '
           f'above 12 items, routed by nearest neighbour). The route search minimises the '
           f'same route over a sample of {st["train_sample"]:,} training orders '
           f'({st["moves"]:,} moves, exact up to {st["objective_exact_max"]} items).', '',
           '| layout | mean held-out route (steps) | ratio to the clairvoyant bound |',
           '|---|---|---|']
    ap = q['apriori']
    sel = q.get('selection')
    main = sel['chosen'] if sel else ('route_lift' if ap['kept'] == 'lift-weighted'
                                      else 'route')
    node = SLOTTING_NODE_DEFAULT
    for k in ('random', 'abc', 'frequency', 'ilp', 'ilp_swap', 'swap', 'route',
              'route_ilp', 'swap_lift', 'route_lift', 'clairvoyant'):
        if k in q:
            tags = [t for t, on in (('chosen on validation', k == main and sel),
                                    ('the default method', k == main and not sel),
                                    ("the nodes' default", k == node and sel)) if on]
            label = (f'**{_SLOT_LABELS[k]} ({", ".join(tags)})**' if tags
                     else _SLOT_LABELS[k])
            out.append(f'| {label} | {q[k]["held_out_route_mean"]:.2f} | '
                       f'{q[k]["ratio_to_bound"]:.3f} |')
    ilp = q['ilp']
    best = q[main]['held_out_route_mean']
    what = 'The method chosen on validation' if sel else 'The default method'

    def shorter(base: str) -> str:
        return _pct((q[base]['held_out_route_mean'] - best) / q[base]['held_out_route_mean'])

    out.append('')
    if sel:
        vr = sel['validation_route']
        out += [f'The method is chosen on validation, never on the held-out orders '
                f"(`select_method`): each user's last training order "
                f'({sel["validation_scored_orders"]:,} scored) is a validation order, every '
                f'candidate is fitted on the other {sel["fit_orders"]:,} training orders, and '
                f'the shortest mean validation route wins (the rule was fixed before it ran): '
                + ', '.join(f'{_SLOT_LABELS[k]} {v:.2f}' for k, v in vr.items())
                + f'. Chosen: {_SLOT_LABELS[main]}.']
        pv = sel.get('paired_vs_chosen')
        if pv:
            ties = [k for k, d in pv.items() if not d['excludes_zero']]
            lift = sel['lift_minus_support']
            out[-1] += (' Paired per validation order, steps against the chosen method with '
                        'a 95 % bootstrap interval: '
                        + ', '.join(f'{_SLOT_LABELS[k]} {_iv(d)}' for k, d in pv.items())
                        + ('; ' + ', '.join(_SLOT_LABELS[k] for k in ties)
                           + (' is' if len(ties) == 1 else ' are')
                           + ' within the spread of the orders' if ties else '')
                        + f'. The lift-weighted warm start against the exact supports, both '
                        f'with the route search: {_iv(lift)}.')
        out[-1] += ' The same validation routes decide the Apriori question.'
        out.append('')
    stop = (f'HiGHS stopped with "{ilp["solver_status"]}", gap {_pct(ilp["gap"] or 0)} on that '
            f'surrogate' + (f' (its stop is a {_pct(st["ilp_gap"])} gap, a point of its '
                            f'deterministic search, so the same data give the same layout on '
                            f'any machine; the {st["ilp_time_limit_s"]:.0f} s time limit is a '
                            f'cap)' if st.get('ilp_gap') else ''))
    out += [f'{what} is {shorter("abc")} shorter than ABC and '
            f'{shorter("random")} shorter than random, '
            f'{_pct(q[main]["ratio_to_bound"] - 1)} above the clairvoyant bound '
            f'(aims: within 3 % of the bound, ≥ 15 % shorter than ABC; the bound itself is '
            f'{_pct(rel["clairvoyant_vs_abc"])} shorter than ABC). The ILP models '
            f'{ilp["n_pairs_model"]} of {ilp["n_pairs_full"]} pairs; {stop}; its bound is '
            f"the surrogate's, not the route's. Apriori: with the "
            f'lift-weighted rules as the pair term the route search reaches '
            f'{ap["lift_weighted_route"]:.2f} against {ap["exact_support_route"]:.2f} with '
            f'the exact pair supports (the warm start alone: '
            f'{ap["lift_weighted_warm_start"]:.2f} against '
            f'{ap["exact_support_warm_start"]:.2f} on these held-out orders); '
            + (f'{ap["kept_by"]} (they were {_iv(sel["lift_minus_support"])} steps), so the '
               f'optimiser keeps the {ap["kept"]}' if sel and 'kept_by' in ap
               and 'validation_lift_minus_support' in ap
               else f'kept as the default: {ap["kept"]} (one data set, one seed)')
            + ("; the mined rules are the analysts' view in the report."
               if ap['kept'] == 'exact supports' else '.'), '']
    if sel and main != node:
        out += [f'The nodes and `darkstore slot` keep the route search as their default '
                f'(`method: route`, {_pct(q[node]["ratio_to_bound"] - 1)} above the bound '
                f'here): it is the method that places facings (below) and the one measured '
                f'at 1,000 SKUs (below). For a store whose every slot holds one SKU, '
                f'`method: {main}` is the measured choice.', '']
    rc = q.get('reachability')
    if rc:
        table = q['abc']['held_out_route_mean']
        seeds = rc['abc_seeds']
        better = sum(v < table - 1e-9 for v in seeds)
        vs_table = (table - best) / table
        bound_table = rel['clairvoyant_vs_abc']
        if vs_table >= 0.15:
            verdict = 'the aim is met.'
        elif rc['default_vs_abc_mean'] >= 0.15:
            verdict = ('met against the ABC mean, not against the one ABC layout of the table'
                       + (', the best of the seeds' if better == 0 else '')
                       + ': the 15 % aim lies inside the spread of the baseline itself.')
        elif rc['reachable_by_the_bound'] or bound_table >= 0.15:
            verdict = ('only a layout that knew the held-out orders gets there; from training '
                       f'orders {what.lower()} stops short of it.')
        else:
            verdict = ('not even the clairvoyant bound gets there: with these baskets no '
                       'layout of these SKUs measured 15 % shorter than ABC.')
        out += [f'Is "≥ 15 % shorter than ABC" reachable? ABC is random within a class: over '
                f'{len(seeds)} seeds its held-out route is {rc["abc_mean"]:.2f} ± '
                f'{rc["abc_std"]:.2f} (the table\'s ABC layout, seed 0: {table:.2f}; '
                f'{better} of the {len(seeds)} are shorter). Against the ABC mean '
                f'{what.lower()} is {_pct(rc["default_vs_abc_mean"])} shorter and the '
                f'clairvoyant bound '
                f'{_pct(rc["bound_vs_abc_mean"])} (with three times the annealing work '
                f'{_pct(rc["bound_3x_vs_abc_mean"])}); against the table\'s layout '
                f'{_pct(vs_table)} and {_pct(bound_table)}. So the aim is ' + verdict, '']
    sk = q.get('stock')
    if sk:
        out += [f'Stock: the top {sk["stocked"]} SKUs by lines (of {sk["catalogue_train"]:,} '
                f'in the training orders) fill {_pct(sk["held_out_line_share"])} of the held-out '
                f'order lines and {_pct(sk["held_out_whole_order_share"])} of the held-out '
                f'orders entirely.', '']
    fc = d.get('facings')
    if fc:
        fs = fc['setup']
        out += [f'Facings ({fs["store"]}): the stock trimmed to leave k slots spare; the route '
                f'search ({fs["moves"]:,} moves) followed either by {fs["facing_moves"]:,} more '
                f'moves with one face per SKU or by {fs["facing_moves"]:,} moves that turn the '
                f'spare slots into extra faces (at most {fs["max_faces"]} slots per SKU); both '
                f'scored on the same held-out orders, each SKU picked at its nearest face. The '
                f'full stock with one face each is the route search of the first table.', '',
                '| spare slots k | SKUs stocked | held-out lines / whole orders filled | '
                'held-out route, one face | with extra faces | shorter by | extra faces '
                '(SKUs; on the top 10) |', '|---|---|---|---|---|---|---|']
        for c in fc['cases']:
            f = c.get('facings')
            out.append(f'| {c["spare_slots"]} | {c["skus"]} | '
                       f'{_pct(c["held_out_line_share"])} / '
                       f'{_pct(c["held_out_whole_order_share"])} | '
                       f'{c["one_face"]["held_out_route"]:.2f} | '
                       + (f'{f["held_out_route"]:.2f} | {_pct(c["facings_shorter_by"])} | '
                          f'{f["extra_faces"]} ({f["skus_with_extra_faces"]}; '
                          f'{f["extra_faces_on_top10_skus"]}) |' if f else '– | – | – |'))
        full = (q.get('stock') or {}).get('held_out_line_share')
        parts = []
        for c in fc['cases']:
            f = c.get('facings')
            if not f:
                continue
            gain = (c['one_face']['train_route'] - f['train_route']) / c['one_face']['train_route']
            parts.append(f'k = {c["spare_slots"]}: {_pct(c["facings_shorter_by"])} shorter '
                         f'held-out routes (training sample {_pct(gain)})'
                         + (f' for {100 * (full - c["held_out_line_share"]):.1f} points fewer '
                            f'held-out lines filled than the full stock'
                            if full is not None else ''))
        if parts:
            out += ['', 'A spare slot is a SKU not stocked, so facings trade fill for walking: '
                    + '; '.join(parts) + ' (one data set, one seed). With more slots than the '
                    'catalogue has SKUs the spare slots cost nothing.']
        out.append('')
    rs = q.get('reslot')
    if rs:
        target = _SLOT_LABELS.get(rs['target'], rs['target'])
        out += [f'Weekly re-slot from the ABC layout towards the layout of the {target} (which '
                f'is {rs["budgets"][0]["moves_target"]} SKU moves away), at most K SKU moves, '
                'greedy by route saved per move:', '',
                '| K | moves used | held-out route | saved per move (steps) |',
                '|---|---|---|---|']
        for b in rs['budgets']:
            per = b['held_out_saved_per_move']
            out.append(f'| {b["budget"]} | {b["moves"]} | {b["held_out_route"]:.2f} | '
                       f'{"–" if per is None else f"{per:.3f}"} |')
        out.append('')
    sp = d['speed']
    f = sp['frequency_only_88']
    out.append(f'Frequency-only ILP, 88 SKUs: {f["status"]}, gap {f["gap"]:.2g}, '
               f'{f["build_s"] + f["solve_s"]:.2f} s, equal to the frequency sort: '
               f'{"yes" if f["equals_frequency_sort"] else "no"}.')
    rows = [sp[k] for k in sorted(sp, key=lambda k: (len(k), k)) if k.startswith('route_')]
    if rows:
        out += ['', '| route method | store | training sample (NN-routed) | moves | '
                    'warm start | annealing | total | held-out route: route / warm start / '
                    'frequency / ABC |', '|---|---|---|---|---|---|---|---|']
        for r in rows:
            h = r['held_out_route']
            out.append(f'| {r["skus"]} SKUs | {r["store"]} | {r["train_sample"]:,} '
                       f'({r["train_sample_nearest_neighbour"]:,} above '
                       f'{r["objective_exact_max"]} items) | {r["moves"]:,} | '
                       f'{r["warm_start_s"]:.1f} s | {r["anneal_s"]:.1f} s | '
                       f'{r["total_s"]:.1f} s | {h["route"]:.2f} / {h["warm_start"]:.2f} / '
                       f'{h["frequency"]:.2f} / {h["abc"]:.2f} |')
    full = d.get('full_scale')
    if full:
        m = full['mining']
        out += ['', f'Instacart scale: {m["orders"]:,} orders / {m["lines"]:,} lines '
                    f'(generated in {full["generate_s"]:.0f} s) mined in '
                    f'{m["times"]["total_s"]:.1f} s, peak RSS {m["peak_rss_mb"] / 1024:.2f} GB '
                    f'(load + validate {m["times"]["load_validate_s"]:.1f} s, Apriori '
                    f'{m["times"]["apriori_rules_s"]:.1f} s).']
    return out


def sim(d: dict) -> list[str]:
    out = ['### Twin and routers (`python bench/bench_sim.py` → `sim.json`)', '']
    eps = d['env_steps_per_second']
    out.append(f'Environment steps per second (one process): {eps["distance"]:,.0f} '
               f'(`distance` observation), {eps["paper"]:,.0f} (`paper`).')
    for a in d['all_pairs_distances']:
        out.append(f'All-pairs walking distances {a["rows"]}×{a["cols"]} '
                   f'({a["walkable_cells"]} walkable cells): '
                   f'{1e3 * a["all_pairs_s_median"]:.2f} ms.')
    t = d['optimal_router_time']
    out.append('Optimal (Held–Karp) route: ' + ', '.join(
        f'{k} items {1e3 * v["optimal_route_s_median"]:.2f} ms' for k, v in t.items()) + '.')
    out += ['', '| pick-lists (1,000 random) | optimal mean | nearest | sshape | largest_gap | '
                'return |', '|---|---|---|---|---|---|']
    for k, v in d['heuristic_vs_optimal'].items():
        out.append(f'| {k.replace("_", " ")} | {v["optimal_mean_length"]:.1f} | ' + ' | '.join(
            f'{v[h]["mean_ratio"]:.3f}×' for h in ('nearest', 'sshape', 'largest_gap',
                                                  'return')) + ' |')
    return out


def _pm(spread: dict, key: str, fmt: str, scale: float = 1.0) -> str:
    """Return ``mean ± std`` of one figure over seeds."""
    f = spread[key]
    return f'{format(f["mean"] * scale, fmt)} ± {format(f["std"] * scale, fmt)}'


PICKER_ROWS = (('ppo', 'ppo (bare; shipped config, 200k steps = paper budget)'),
               ('ppo_sampled', 'ppo_sampled (bare, sampled at T = {T})'),
               ('dagger', 'DAgger from the exact router (bare network; 500k steps)'),
               ('dagger_sampled', 'DAgger from the exact router, sampled at T = {T} (bare '
                                  'network; 500k steps)'),
               ('dagger_200k', 'DAgger from the exact router (bare network; 200k steps = '
                               'paper budget)'),
               ('dagger_prev', 'DAgger, previous move in the move logits (bare network; '
                               '1M steps)'),
               ('dagger_prev_sampled', 'DAgger, previous move in the move logits, sampled at '
                                       'T = {T} (bare network; 1M steps)'),
               ('dagger_prev_2m', 'DAgger, previous move in the move logits (bare network; '
                                  '2M steps; mean of the seeds, seed 0 is served as '
                                  '`policy:=dagger`)'),
               ('dagger_prev_2m_sampled', 'DAgger, previous move in the move logits, sampled '
                                          'at T = {T} (bare network; 2M steps; mean of the '
                                          'seeds, seed 0 is served as '
                                          '`policy:=dagger_sampled`)'),
               ('ppo_v2_500k', 'ppo v2 (bare; no previous move, 500k steps)'),
               ('ppo_masked', 'ppo_masked (variant: shelf + revisit masks; one network, the '
                              'shipped `ppo` seed 2)'),
               ('paper', 'paper (trained on the 13×13 store before the splits existed: '
                         'paper_13x13 was its training store)'),
               ('distance_rule', 'distance rule (no learning)'),
               ('nearest', 'nearest'), ('optimal', 'optimal'), ('sshape', 'sshape'),
               ('largest_gap', 'largest_gap'), ('return', 'return'))


PICKER_AIMS = {'test_3': (0.999, 1.02), 'test_10': (0.999, 1.04)}
"""Issue 11's aims for a bare learned policy on the test split: (success, steps / optimal)."""


def wilson(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Return the 95 % Wilson score interval of a success rate."""
    if n <= 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * ((p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def pooled_success(rows: dict, key: str) -> tuple[int, int] | None:
    """Return (successes, lists) of a seed group's rows pooled over its seeds."""
    per = [rows[k] for k in sorted(rows) if re.fullmatch(rf'{re.escape(key)}_s\d+', k)]
    if not per or any('episodes' not in r for r in per):
        return None
    n = sum(int(r['episodes']) for r in per)
    return sum(round(r['success_rate'] * int(r['episodes'])) for r in per), n


def picker_aims(d: dict) -> list[str]:
    """Return one line per learned row (seed means): which of the test aims it meets.

    A row that meets them all gets its success pooled over the seeds with a 95 % Wilson
    interval: the aims are read from point estimates, and the interval says how far that
    carries (the seeds share their lists, so the true interval is wider still).
    """
    lines = []
    for key, _ in PICKER_ROWS:
        figures = {c: d['conditions'].get(c, {}).get(key) for c in PICKER_AIMS}
        if not all(f and 'seeds' in f for f in figures.values()):
            continue
        missed = []
        for cond, (floor, ratio) in PICKER_AIMS.items():
            f, items = figures[cond], cond.split('_')[1]
            if f['success_rate']['mean'] < floor:
                missed.append(f'success {100 * f["success_rate"]["mean"]:.2f} % at {items}')
            if f['steps_over_optimal_mean']['mean'] > ratio:
                missed.append(f'{f["steps_over_optimal_mean"]["mean"]:.4f}× at {items}')
            if f['collisions_per_episode']['mean'] > 0:
                missed.append(f'collisions at {items}')
        nearest = d['conditions'].get('test_10', {}).get('nearest')
        if nearest and (figures['test_10']['steps_over_optimal_mean']['mean']
                        >= nearest['steps_over_optimal_mean']):
            missed.append('not shorter than nearest at 10')
        if missed:
            lines.append(f'`{key}`: missed: ' + ', '.join(missed))
            continue
        spans = []
        for cond in PICKER_AIMS:
            pooled = pooled_success(d['conditions'].get(cond, {}), key)
            if pooled:
                lo, hi = wilson(*pooled)
                spans.append(f'{100 * pooled[0] / pooled[1]:.2f} % [{100 * lo:.2f}–'
                             f'{100 * hi:.2f}] of {pooled[1]:,} at {cond.split("_")[1]}')
        lines.append(f'`{key}`: every aim met as a point estimate'
                     + (f' (success pooled over seeds, 95 % interval: {", ".join(spans)})'
                        if spans else ''))
    if not lines:
        return []
    return ['', 'Aims for a bare learned policy on test (issue 11; seed means): ≥ 99.9 % '
                'success and 0 collisions at 3 and at 10 items, ≤ 1.02× optimal at 3 and '
                '≤ 1.04× at 10, shorter than nearest at 10. ' + '; '.join(lines) + '.']


def picker(d: dict) -> list[str]:
    """Render the learned-picker section from ``picker.json``."""
    stores = d['stores']
    names = [s['name'] for s in stores]
    shown = (', '.join(names) if len(names) <= 12 else
             f'{", ".join(names[:10])}, … and {len(names) - 10} more of the same family, '
             f'`--stores {d.get("store_set", "test")}`; every name in `picker.json`')
    out = ['### Learned picker (`python bench/bench_picker.py` → `picker.json`)', '',
           f'Test split only: {len(stores)} test stores never trained on (except by the '
           '`paper` row, below) '
           f'({shown}), {d["episodes_per_store"]} test '
           'pick-lists per store and row (their SKU sets hash to the test bucket; training '
           'never samples one). Every policy is driven through `darkstore_picker.policy` as '
           'the picker node runs it; steps / optimal is per episode over all episodes '
           '(a failure counts the steps to its cap, max(100 or 200, 3 × optimal)). Learned '
           'rows run from ONNX with onnxruntime. The `ppo` and `ppo_sampled` rows are mean '
           f'± std over {d["conditions"]["test_3"].get("ppo", {}).get("seeds", 0)} training '
           'seeds (the same networks; `ppo_sampled` draws each move at the temperature '
           'chosen on validation). The DAgger rows are the same network (observation and '
           'architecture) trained by imitation of the exact router instead of PPO '
           '(`training/imitation.py`), mean ± std over its training seeds, run bare: the '
           'router is the expert at training time only. '
           'The aisle heuristics refuse lists on stores whose geometry they cannot serve '
           '(an item with no pick face inside an aisle); a refused list counts as a failure.',
           '',
           '| items | policy | success | steps/optimal mean | p95 | collisions/ep | '
           'decision ms | masks changed |', '|---|---|---|---|---|---|---|---|']
    for cond, label in (('test_3', '3'), ('test_10', '10')):
        rows = d['conditions'].get(cond, {})
        for key, name in PICKER_ROWS:
            r = rows.get(key)
            if not r:
                continue
            name = name.format(T=d.get('group_temperature', {}).get(
                key, d.get('sampling_temperature', '?')))
            if 'seeds' in r:
                lat = statistics.median([rows[f'{key}_s{i}']['decision_latency_ms_median']
                                 for i in range(3) if f'{key}_s{i}' in rows])
                out.append(f'| {label} | {name} | {_pm(r, "success_rate", ".2f", 100)} % | '
                           f'{_pm(r, "steps_over_optimal_mean", ".4f")} | '
                           f'{_pm(r, "steps_over_optimal_p95", ".3f")} | '
                           f'{_pm(r, "collisions_per_episode", ".4f")} | {lat:.3f} | – |')
                continue
            over = r.get('overrides_per_decision')
            masks = ('–' if over is None or not r.get('masked')
                     else f'{100 * over:.2f} % of decisions')
            refused = f' ({r["refused"]} refused)' if r.get('refused') else ''
            out.append(f'| {label} | {name} | {_pct(r["success_rate"])}{refused} | '
                       f'{r["steps_over_optimal_mean"]:.4f} | {r["steps_over_optimal_p95"]:.3f} '
                       f'| {r["collisions_per_episode"]:.4f} | '
                       f'{r["decision_latency_ms_median"]:.3f} | {masks} |')
    out += picker_aims(d)
    rt = d.get('runtime', {})
    if rt:
        out += ['', '| shipped policy runtime | decision ms (median) | p99 | '
                'picker node RSS ready → after 20 lists (MB) |', '|---|---|---|---|']
        for backend, label in (('onnx', 'ONNX (onnxruntime, no torch)'),
                               ('torch', 'torch (zip, weights_only)')):
            r = rt.get(backend)
            if not r:
                continue
            mem = r.get('picker_node_rss')
            mem_s = f'{mem["ready_mb"]:.0f} → {mem["after_mb"]:.0f}' if mem else 'not measured'
            out.append(f'| {label} | {r["decision_latency_ms_median"]:.3f} | '
                       f'{r["decision_latency_ms_p99"]:.3f} | {mem_s} |')
    return out


def graph(d: dict) -> list[str]:
    lat, b = d['latency'], d['burst']
    cmd = d.get('command', 'bench/bench_graph.py').replace(
        str(Path(__file__).resolve().parents[1]), '.')
    out = [f'### The graph over DDS (`python {cmd}` → `graph.json`)', '',
           f'Policy `{d["policy"]}`, all nodes and the recorder as processes on one machine.',
           '',
           f'- pick-list → first `Move`: median {lat["first_move_latency_ms_median"]:.1f} ms, '
           f'p95 {lat["first_move_latency_ms_p95"]:.1f} ms ({lat["measured"]} pick-lists);',
           f'- moves per second while a pick-list runs: median '
           f'{lat["steps_per_second_median"]:.0f}, 5th percentile '
           f'{lat["steps_per_second_p5"]:.0f};',
           f'- burst of {b["pick_lists"]:,} pick-lists ({b["invalid_sent"]} invalid): '
           f'{b["completed"]:,} completed, {b["rejected"]} rejected, {b["failed"]} failed, '
           f'**{b["lost"]} lost**, {b["more_than_one_final"]} with more than one final status; '
           f'all final after {b["all_final_s"]:.0f} s '
           f'(capacity {b["capacity_pick_lists_per_s"]:.1f} pick-lists/s);']
    mem = b['memory_rss_mb']
    out.append('- node memory (RSS, MB) start → end: ' + ', '.join(
        f'{n} {mem["start"][n]:.0f} → {mem["end"][n]:.0f}' for n in mem['start']) + ';')
    rec = d['recorded_vs_published']
    out.append('- recorded / published or received by the benchmark client: ' + ', '.join(
        f'`{t}` {v["recorded"]:,} / {v["published_or_received"]:,}' for t, v in rec.items())
        + ' (the recorder goes on after the client stops listening, so it may hold more);')
    r = d['recorder']
    out.append(f'- recorder alone: lossless up to {r["max_lossless_messages_per_s"]:,.0f} '
               'messages/s (' + ', '.join(f'{x["achieved_rate"]:,.0f}/s → {x["lost"]} lost'
                                         for x in r['runs']) + ').')
    if b.get('failed_reasons'):
        out.append(f'- failure reasons in the burst: {"; ".join(b["failed_reasons"])};')
    soak_run = _load('graph_soak')
    for label, run in (('this run', d), ('`graph_soak.json`', soak_run)):
        if run and 'soak' in run:
            s = run['soak']
            cmd = run.get('command', '').replace(str(Path(__file__).resolve().parents[1]), '.')
            out.append(f'- soak ({label}: `{cmd}`): {s["seconds"]:.0f} s at {s["rate"]:.1f} '
                       f'pick-lists/s (80 % of that run\'s burst capacity): {s["sent"]} sent, '
                       f'{s["completed"]} completed, {s["lost"]} without a final status when '
                       'the client stopped waiting; RSS per node stayed within '
                       f'{_spread(s["memory_rss_mb_samples"])} MB.')
    return out


def _best(runs: list[dict], robots: int) -> dict | None:
    """Return the run without humans at ``robots`` with the largest share of the bound."""
    rows = [r for r in runs if r['robots'] == robots and not r['humans']]
    return max(rows, key=lambda r: r['share_of_bound'] or 0) if rows else None


def _live_additions(d: dict) -> list[dict]:
    """Return the ``--add-to`` records whose rows are still in the file, newest rows' own.

    A record's variants count as replaced once a later record names them in ``replaced``:
    the later command made the rows the file has now.
    """
    out = []
    records = d.get('added', [])
    for k, a in enumerate(records):
        later = {v for b in records[k + 1:] for v in b.get('replaced', [])}
        kept = [v for v in a['variants'] + a.get('replaced', []) if v not in later]
        kept = list(dict.fromkeys(kept))
        if kept:
            out.append({**a, 'variants': kept})
    return out


def _quartiles(env: dict, n: int) -> str:
    """`` [q1–q3]`` of the paired env-speed ratio at ``n`` robots, if measured in rounds."""
    q = env.get(f'ratio_{n}_quartiles')
    return f' [{q[0]:.1f}–{q[1]:.1f}]' if q else ''


def _compile_sentence(env: dict) -> str:
    """Return the numba kernels' first-start cost, if the env-speed section measured it."""
    kc = env.get('kernel_compile')
    if not kc:
        return ''
    return (" The env and the twin's conflict rule are numba kernels: in a fresh process, "
            f'importing the env takes {kc["cold"]["import_s"]:.1f} s and building, resetting '
            f'and stepping it once {kc["cold"]["build_reset_step_s"]:.1f} s with an empty numba '
            f'cache (compiling), {kc["cached"]["build_reset_step_s"]:.2f} s with the cache '
            'filled (every later start).')


def fleet(d: dict) -> list[str]:
    st = d['settings']
    env = d['env_speed']
    out = ['### Fleet (`python bench/bench_fleet.py` → `fleet.json`)', '',
           f'Each run: up to {st["ticks"]:,} synchronous ticks (a run that passes '
           f'{st["run_budget_s"]:.0f} s of wall time stops early; the ticks column says), '
           f'{st["pick_ticks"]} tick per item picked, {st["drop_ticks"]} tick per drop-off, '
           f'dispatcher {st["dispatcher"]}, every robot kept busy; deadlock = no robot '
           f'moved, picked or dropped for {st["deadlock_ticks"]} ticks. Throughput per hour '
           "at 1 s per tick (1 m cells at 1 m/s) and at 5 s per tick (TA-RWARE's pick rate); "
           'cycle = assignment to drop-off; blocked = share of robot-ticks with a task spent '
           'neither moving nor picking; collisions = shelf bumps plus any rule violation an '
           'independent check of every tick finds; share = throughput / no-blocking bound '
           '(N × single-robot throughput, capped by the station capacity).', '',
           'Environment speed (one process, random legal actions): PettingZoo fleet env '
           f'{env["darkstore_fleet_4"]["agent_steps_per_s"]:,.0f} agent-steps/s at N = 4 '
           f'({env["ratio_4"]:.1f}×{_quartiles(env, 4)} `rware-tiny-4ag-v2` at '
           f'{env["rware-tiny-4ag-v2"]["agent_steps_per_s"]:,.0f}), '
           f'{env["darkstore_fleet_8"]["agent_steps_per_s"]:,.0f} at N = 8 '
           f'({env["ratio_8"]:.1f}×{_quartiles(env, 8)} `rware-small-8ag-v2` at '
           f'{env["rware-small-8ag-v2"]["agent_steps_per_s"]:,.0f}); aim 5×'
           + (f'. Medians of {env["rounds"]} rounds in which every env runs in turn (every '
              "other round in reverse), the ratio paired within a round, [quartiles] (the "
              "host's speed drifts by up to 2× within minutes)" if 'rounds' in env else '')
           + '.' + _compile_sentence(env)]
    for sec in d['stores'].values():
        su = sec['setup']
        out += ['', f'**{su["store"]}** ({su["slots"]} slots, {su["aisles"]} aisles, '
                    f'{len(su["stations"])} station cells; {su["pick_lists"]:,} pick-lists '
                    f'from a generated order history, mean {su["mean_lines"]:.1f} lines, '
                    f'slotted by {su["slotting"]}): single robot '
                    f'{sec["single_robot_pick_lists_per_tick"] * 3600:,.0f} pick-lists/h at '
                    f'1 s per tick, station capacity '
                    f'{sec["station_capacity_per_tick"] * 3600:,.0f}/h.', '',
                '| planner | robots | humans | ticks | pick-lists/h (1 s) | lines/h (1 s) | '
                'pick-lists/h (5 s) | cycle (ticks) | blocked | deadlocks | collisions | '
                'plan ms p50 / p99 | share of bound |',
                '|---|---|---|---|---|---|---|---|---|---|---|---|---|']
        for r in sec['runs']:
            one, five = r['throughput']['1s_per_tick'], r['throughput']['5s_per_tick']
            cyc = '–' if r['cycle_ticks_mean'] is None else f'{r["cycle_ticks_mean"]:.1f}'
            dl = f'{r["deadlocks"]}' + (' (unresolved)' if r['unresolved_deadlock_at_end']
                                         else '')
            out.append(f'| {r["planner"]} | {r["robots"]} | {r["humans"]} | {r["ticks"]:,} | '
                       f'{one["pick_lists_per_hour"]:,.0f} | {one["lines_per_hour"]:,.0f} | '
                       f'{five["pick_lists_per_hour"]:,.0f} | {cyc} | '
                       f'{_pct(r["blocked_share"])} | {dl} | {r["collisions"]} | '
                       f'{r["plan_ms_p50"]:.2f} / {r["plan_ms_p99"]:.2f} | '
                       f'{_pct(r["share_of_bound"])} |')
        b4, b8 = _best(sec['runs'], 4), _best(sec['runs'], 8)
        if b4 and b8:
            out += ['', f'Best share of the bound: {b4["planner"]} {_pct(b4["share_of_bound"])} '
                        f'at N = 4, {b8["planner"]} {_pct(b8["share_of_bound"])} at N = 8 '
                        '(aims on 13×13: 85 % and 65 %).']
        out.append('Order batching (exact closed tours depot → items → depot of the first '
                   f'{sec["batching"][0]["pick_lists"]} pick-lists, seed/savings rule): '
                   + ', '.join(f'B = {b["batch_size"]}: {b["saving_per_line"]:.2f} steps saved '
                               f'per line ({b["unbatched_steps"]:,} → {b["batched_steps"]:,} '
                               f'steps, {b["tours"]} tours)' for b in sec['batching']) + '.')
    return out


def _pm_seeds(s: dict, key: str, fmt: str = '.1f') -> str:
    """Return ``mean ± std`` (std only over several training seeds)."""
    m, sd = s[key], s.get(key + '_std')
    if m is None:
        return '–'
    return f'{m:{fmt}}' + ('' if sd is None else f' ± {sd:{fmt}}')


def _config_of(card: dict) -> str:
    """Return the config file a fleet model card's command trained with."""
    words = card.get('command', '').split()
    if '--config' in words[:-1]:
        return words[words.index('--config') + 1]
    if 'training.fleet_imitation' in words:
        return 'training/configs/mappo_fleet_dagger.yaml'
    return 'training/configs/mappo_fleet.yaml'


def training_stores(card: dict) -> list[str]:
    """Return the training stores of a fleet model card (``fleet_train.store_pool`` names).

    Benchmarks since session 9 record them (``training_stores``); for an older JSON they
    are read from the training config the card's command names (in the repo), whose
    missing ``stores`` key means the default, ``['13x13']``.
    """
    if 'training_stores' in card:
        return list(card['training_stores'])
    import yaml

    path = ROOT / _config_of(card)
    doc = yaml.safe_load(path.read_text()) if path.is_file() else None
    if not doc:
        raise ValueError(f'{card.get("command")}: no training config to read its stores from')
    return list(next(iter(doc.values())).get('stores', ['13x13']))


def ppo_steps(card: dict) -> tuple[int, int]:
    """Return a fleet card's (PPO agent-steps, value warm-up steps before them).

    A DAgger run's ``finetune`` names the two apart (``None``: DAgger only, no PPO);
    a PPO-only card has ``timesteps`` and no warm-up.
    """
    if 'finetune' not in card:
        return int(card['timesteps']), 0
    stage2 = card['finetune'] or {}
    return int(stage2.get('ppo_timesteps', 0)), int(stage2.get('value_warmup', 0))


def lineage(card: dict) -> tuple[str, int, int]:
    """Return a fleet card's (training method, PPO agent-steps, value warm-up steps).

    A run started from another run's weights (``init_of``, :mod:`training.fleet_imitation`'s
    ``init``) carries that run's training: its method and PPO steps come first, then the
    run's own stage (the network it distils named as "that network").
    """
    init = card.get('init_of')
    if not init:
        return (card.get('method', 'PPO'), *ppo_steps(card))
    base = Path(str(card.get('init', ''))).name
    own = re.sub(r', starting from [^\s,]+', '', card.get('method', 'DAgger'))
    if base:   # the teacher's network is the one the run started from
        own = own.replace(f' over {base}', ' over that network')
    own = own.replace('from lookahead', 'from the look-ahead')
    steps, warm = ppo_steps(init)
    more, more_warm = ppo_steps(card)
    return (f"{init.get('method', 'PPO')}, then {own} from its weights", steps + more,
            warm + more_warm)


def early_stopping(cards: dict) -> str:
    """Return the README's words for cards that are checkpoints chosen per seed, else ''.

    A card with ``checkpoint_of`` is a checkpoint of that run (``checkpoint_every``); the
    benchmark is given the one chosen on validation (``training.fleet_select``). The
    benchmark JSON keeps no ``config`` of a card, so the run's budget is not read here.
    """
    if not any(c.get('checkpoint_of') for c in cards.values()):
        return ''
    return ("; each seed's checkpoint chosen on validation among its run's (early stopping, "
            '`python -m training.fleet_select select`)')


def _ahead_cells(r: dict, ahead: dict) -> str:
    """Return a fleet row's look-ahead override share and plan time (only with look-ahead rows)."""
    if not ahead:
        return ''
    share = (_pct(r['lookahead_override_share']) if 'look-ahead' in r['variant']
             and r.get('lookahead_override_share') is not None else '–')
    return f' {share} | {r["plan_ms_mean"]:.2f} |'


def fleet_rl(d: dict) -> list[str]:
    st = d['settings']
    seeds = sorted(c['seed'] for c in d['models'].values())
    by_seed = sorted(d['models'].values(), key=lambda c: c['seed'])
    steps = [lineage(c)[1] for c in by_seed]   # one per training seed, in seed order
    warm = sorted({lineage(c)[2] for c in d['models'].values()} - {0})
    methods = sorted({lineage(c)[0] for c in d['models'].values()})
    configs = sorted({_config_of(c) for c in d['models'].values()})
    trained_on = sorted({s for c in d['models'].values() for s in training_stores(c)})
    chosen = early_stopping(d['models'])
    out = ['### Learned fleet policy (`python bench/bench_fleet_rl.py --models ...` → '
           '`fleet_rl.json`)', '',
           f'Shared-parameter MaskablePPO policy trained by {" / ".join(methods)} '
           f'(`{"`, `".join(configs)}`, '
           f'{" / ".join(f"{x:,}" for x in steps)} agent-steps of PPO'
           + (f' after a value warm-up of {", ".join(f"{x:,}" for x in warm)} (actor frozen)'
              if warm else '') + chosen + ', training seeds '
           f'{", ".join(map(str, seeds))}; a teacher, if any, acts in training only, at run '
           f'time each robot acts on its own observation; trained on '
           f'{", ".join(x.replace("x", "×") for x in trained_on)} only, on '
           'pick-lists of the train bucket of `training.splits`; configuration chosen on the '
           'validation bucket, '
           "`training/EXPERIMENTS.md`) against the planners in `bench_fleet`'s loop and "
           f'metrics: {st["ticks"]:,} ticks per run, dispatcher {st["dispatcher"]}, '
           f'pick-lists of the **{st.get("split", "test")}** bucket from generated order '
           f'histories with seeds {", ".join(map(str, st["eval_seeds"]))} (on a training '
           'store a test list is a new set of slots, each of which training visits; only a '
           'store never trained on tests unseen goals and geometry). Planner rows: mean '
           'over evaluation seeds; policy rows: mean ± std over training seeds of the mean '
           'over evaluation seeds. `mappo` samples its actions (seeded) through the safety '
           f'layer, {st["safety_layer"]}; "mask overrides" = decisions of a robot free to move '
           'where the mask changed the action the bare policy would have taken with the same '
           'random draw (the policy was trained with the mask, so it never learned to avoid '
           'masked moves: the share says how often the mask is load-bearing, not how often '
           'the policy errs). `mappo + pibt shield` is the same draw through the mask and then '
           "PIBT, which takes every robot's move as its first choice and resolves the conflicts "
           'between robots (CS-PIBT); "shield overrides" = decisions where PIBT gave a robot '
           'another move than its masked choice. `mappo (bare)` has no mask: its illegal moves '
           'are shelf bumps (collisions). Deadlocks and collisions are totals over all runs of '
           'the row.']
    ahead = st.get('lookahead') or {}
    if ahead:
        out[-1] += (' `mappo + pibt shield + look-ahead HxK` is the same policy and shield with '
                    'the look-ahead layer (`planner_lookahead` H, `planner_rollouts` K): each '
                    'tick the best of K draws of the policy through the shield, each scored by '
                    'the work the fleet gets done when that draw and then the policy play H ticks '
                    'on a copy of the twin; a centralised planning layer (it reads the whole '
                    'twin, as `prioritized` does), not the robots\' own decisions. "look-ahead '
                    'overrides" = decisions it changed from the tick\'s own draw through the '
                    'shield; "plan ms" = mean time per tick for the whole fleet'
                    + ('. `distance rule β=B` rows put the one-line rule (each move scored '
                       '+B when it shortens the way to the goal, −B when it lengthens it, 0 '
                       "for waiting, sampled with the same draws) in the network's place, "
                       'through the same shield and look-ahead: what those layers do with a '
                       'base that learned nothing; they count among the planners'
                       if st.get('rule_betas') else '')
                    + (f' ({st["jobs"]} benchmark processes on the 2 cores)'
                       if st.get('jobs', 1) > 1 else '') + '.')
    if any(r['variant'] == 'prioritized_orders' for sec in d['stores'].values()
           for r in sec['summary']):
        out[-1] += (' `prioritized_orders` is `prioritized` given a like time budget: each time '
                    'it plans (a new task, someone off plan) it also replans every robot in 63 '
                    'random priority orders and keeps the joint plan that ends soonest in sum '
                    '(`planner_orders` 64, fixed by its mean plan time before any throughput '
                    'run, `runs/s16f/rule.txt`); a planner row, run on the same seeds'
                    + ''.join(f' ({", ".join(a["variants"])} added by '
                              f'`{a["command"]}`)' for a in _live_additions(d)) + '.')
    for name, sec in d['stores'].items():
        su = sec['setup'][0]
        unseen = name not in trained_on and 'family-train' not in trained_on
        out += ['', f'**{su["store"]}**{" (never seen in training)" if unseen else ""}'
                    f' ({su["slots"]} slots, mean {su["mean_lines"]:.1f} lines per pick-list):',
                '', '| policy | robots | pick-lists / 1,000 ticks | blocked (share) | deadlocks | '
                'collisions | mask overrides | shield overrides |'
                + (' look-ahead overrides | plan ms |' if ahead else ''),
                '|---|---|---|---|---|---|---|---|' + ('---|---|' if ahead else '')]
        for r in sec['summary']:
            ov = sh = '–'
            share = r.get('mask_override_share', r.get('override_share'))
            if share is not None:
                ov = f'{_pct(share)} of {r["decisions"]:,}'
            if r.get('shield_override_share') is not None and r['variant'] != 'mappo':
                sh = _pct(r['shield_override_share'])
            rate = _pm_seeds(r, 'pick_lists_per_1000_ticks')
            out.append(f'| {r["variant"]} | {r["robots"]} | {rate}'
                       f' | {_pm_seeds(r, "blocked_share", ".3f")} | {r["deadlocks_total"]} | '
                       f'{r["collisions_total"]} | {ov} | {sh} |' + _ahead_cells(r, ahead))
        aims = []
        for n in sorted({r['robots'] for r in sec['summary']}):
            rows = [r for r in sec['summary'] if r['robots'] == n]
            plan = [r for r in rows if not r['variant'].startswith('mappo')]
            pols = [r for r in rows if r['variant'].startswith('mappo')
                    and r['variant'] != 'mappo (bare)']
            if not plan or not pols:
                continue
            best = max(plan, key=lambda r: r['pick_lists_per_1000_ticks'])
            theirs = best['pick_lists_per_1000_ticks']
            for p in pols:
                mine = p['pick_lists_per_1000_ticks']
                ok = mine >= theirs and not p['deadlocks_total'] and not p['collisions_total']
                aim = (f': aim (≥ best planner, 0 collisions, 0 deadlocks) '
                       f'{"reached" if ok else "not reached"}' if name == '13x13' else '')
                if 'look-ahead' in p['variant'] and aim:
                    # it reads the whole twin: the aim asks for the robots' own decisions
                    aim = (f': {"" if ok else "not "}≥ the best planner with 0 collisions and 0 '
                           "deadlocks as a centralised layer over the policy, not by the "
                           "robots' own decisions")
                aims.append(f'N = {n}: `{p["variant"]}` {mine:.1f} against the best planner '
                            f'(`{best["variant"]}`) {theirs:.1f} pick-lists / 1,000 ticks '
                            f'({mine / theirs:.0%}){aim}')
        if aims:
            out += ['', '; '.join(aims) + '.']
    idle = [r['idle_waits'] for sec in d['stores'].values() for r in sec['summary']
            if 'idle_waits' in r]
    if idle:
        out += ['', 'With the PIBT shield a robot without a pick-list hands PIBT a wait '
                    'instead of its draw (the policy never trained in that state; PIBT still '
                    'pushes it aside when another robot needs its cell): that rule changed '
                    f'{sum(idle):,} decisions in these runs (`idle_waits`; the dispatcher keeps '
                    'every robot busy).']
    sh = d.get('shipped')
    if sh:
        shield = f' (shield `{sh["shield"]}`)' if sh.get('shield') else ''
        served = ('through its safety layer' if sh.get('onnx_lookahead')
                  else 'as the fleet sim runs it')
        out += ['', f'The shipped `mappo_fleet.onnx` {served}{shield}, '
                    f'{sh["store"]}, N = {sh["robots"]}, {sh["ticks"]} ticks: onnxruntime '
                    f'{sh["onnx"]["plan_ms_mean"]:.3f} ms per tick (the observations and '
                    f'the network for every robot), torch {sh["torch"]["plan_ms_mean"]:.3f} '
                    f'ms; {sh["onnx"]["pick_lists"]} and {sh["torch"]["pick_lists"]} '
                    'pick-lists delivered (the same seeded draws).']
        la = sh.get('onnx_lookahead')
        if la:
            out[-1] += (' As the fleet sim serves it by default, with the look-ahead '
                        f'({la["ticks"]} ticks × {la["rollouts"]} draws), onnxruntime: '
                        f'{la["plan_ms_mean"]:.1f} ms per tick (p99 {la["plan_ms_p99"]:.1f} ms), '
                        f'{la["pick_lists"]} pick-lists (these timings: one process alone).')
    return out


def _spread(samples: list[dict[str, float]]) -> str:
    """Return the largest max-min RSS spread over the nodes, as text."""
    names = samples[0].keys()
    return f'{max(max(x[n] for x in samples) - min(x[n] for x in samples) for n in names):.1f}'


def console(d: dict) -> list[str]:
    """Render ``console.json`` (bench/bench_console.py)."""
    cmd = d.get('command', 'bench/bench_console.py').replace(
        str(Path(__file__).resolve().parents[1]), '.')
    pl, mem = d['pick_lists'], d['memory']
    out = [f'### The web console (`python {cmd}` → `console.json`)', '',
           f'A {d["seconds"] / 60:.0f}-minute run ({d["seconds"]:.0f} s: the first half with one '
           f'headless Chromium page open, the second with {d["phases"][-1]["pages"]}) against '
           f'{d["driver"]}; {d["outstanding"]} pick-lists kept open ({pl["sent"]:,} sent, '
           f'{pl["completed"]:,} completed); the console capped at '
           f'{d["rate_cap_per_page"]:.0f} updates/s per page. Lag is a robot\'s `robot_state` '
           'header stamp → the page receiving the update that carries it (every robot of '
           'every update, all pages). Graph speed from the `fleet_state` counters: moves made '
           '(target ≥ 400/s) and `robot_state` messages into the console. The pages stand for '
           "operators' browsers and share the 2 cores, so they run at nice "
           f'{d["browser_nice"]} (CPU columns: share of one core).', '',
           '| pages | lag p50 | lag p95 | lag max | stamp → server render p50 / p95 | '
           'updates/s per page | graph moves/s | robot_state/s | console CPU | '
           'Chromium CPU | graph CPU | load avg (1 min) |',
           '|---|---|---|---|---|---|---|---|---|---|---|---|']
    for ph in d['phases']:
        reached = '' if ph['reached_400_moves_per_s'] else ' (below 400)'
        out.append(f'| {ph["pages"]} | {ph["lag_ms_p50"]:.1f} ms | {ph["lag_ms_p95"]:.1f} ms | '
                   f'{ph["lag_ms_max"]:.0f} ms | {ph["to_server_render_ms_p50"]:.1f} / '
                   f'{ph["to_server_render_ms_p95"]:.1f} ms | '
                   f'{ph["updates_per_s_per_page_mean"]:.1f} | {ph["moves_per_s"]:.0f}{reached} | '
                   f'{ph["robot_states_per_s"]:.0f} | '
                   f'{100 * ph["server_cpu_share_of_one_core"]:.0f} % | '
                   f'{100 * ph["browser_cpu_share_of_one_core"]:.0f} % | '
                   f'{100 * ph["graph_cpu_share_of_one_core"]:.0f} % | '
                   f'{ph["load_average_1m"][0]:.1f} → {ph["load_average_1m"][1]:.1f} |')
    last = d['phases'][-1]
    per_update = 1e3 * last['browser_cpu_share_of_one_core'] / max(
        1e-9, last['pages'] * last['updates_per_s_per_page_mean'])
    out += ['', f'With {last["pages"]} pages the browsers are what is short of CPU: they got '
                f'{100 * last["browser_cpu_share_of_one_core"]:.0f} % of one core between them, '
                f'about {per_update:.0f} ms of CPU per update drawn, so each page acked and drew '
                f'{last["updates_per_s_per_page_mean"]:.1f} updates/s instead of '
                f'{d["rate_cap_per_page"]:.0f} — each one the newest state, never a backlog '
                f'(the part of the lag before the server rendered it: p50 '
                f'{last["to_server_render_ms_p50"]:.1f} ms, p95 '
                f'{last["to_server_render_ms_p95"]:.1f} ms).']
    out += ['', f'Console memory (RSS, every 5 s over the {d["seconds"] / 60:.0f} minutes): '
                f'{mem["start_mb"]:.0f} MB at the start, {mem["end_mb"]:.0f} MB at the end, '
                f'{mem["max_mb"]:.0f} MB at most ({len(mem["samples"])} samples).']
    return out

MISSING = {'fleet_rl': 'train with `python -m training.fleet_train --seed S` and run '
                        '`python bench/bench_fleet_rl.py --models runs/mappo_fleet_S ...`'}
BEGIN, END = '<!-- figures:begin -->', '<!-- figures:end -->'
README = Path(__file__).resolve().parents[1] / 'README.md'


def render() -> str:
    """Return the Markdown of every benchmark's figures."""
    parts = []
    for name, fn in (('slotting', slotting), ('sim', sim), ('picker', picker),
                     ('graph', graph), ('fleet', fleet), ('fleet_rl', fleet_rl),
                     ('console', console)):
        data = _load(name)
        if data is None:
            how = MISSING.get(name, 'run `make bench`')
            parts.append(f'(`bench/results/{name}.json` missing: {how})')
        else:
            parts.append('\n'.join(fn(data)))
    return '\n\n'.join(parts)


def readme_block(text: str) -> str:
    """Return what stands between the README's figure markers."""
    start, end = text.index(BEGIN) + len(BEGIN), text.index(END)
    return text[start:end].strip('\n')


def main() -> int:
    """Print the figures, or write them into the README with ``--write-readme``."""
    out = render()
    if '--write-readme' in sys.argv[1:]:
        text = README.read_text()
        start, end = text.index(BEGIN) + len(BEGIN), text.index(END)
        README.write_text(text[:start] + '\n' + out + '\n' + text[end:])
        print(f'updated {README}')
    else:
        print(out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
