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
import sys

RESULTS = Path(__file__).resolve().parent / 'results'


def _load(name: str) -> dict | None:
    path = RESULTS / f'{name}.json'
    return json.loads(path.read_text()) if path.is_file() else None


def _pct(x: float) -> str:
    return f'{100 * x:.1f} %'


def slotting(d: dict) -> list[str]:
    q = d['quality']
    rel = q['relative_improvement']
    out = ['### Slotting (`python bench/bench_slotting.py [--full-scale]` → `slotting.json`)',
           '',
           f'Held-out quality: {q["setup"]["orders"]} generated orders, split by each user\'s '
           f'last order; slotted with the training orders ({q["setup"]["skus"]} SKUs, '
           f'{q["setup"]["store"]}); optimal route depot → picks → depot for every held-out '
           f'order with at least 2 slotted items.', '',
           '| layout | mean held-out route (steps) | orders |', '|---|---|---|']
    for k in ('random', 'abc', 'frequency', 'ilp', 'ilp_swap'):
        out.append(f'| {k} | {q[k]["held_out_route_mean"]:.2f} | {q[k]["orders"]} |')
    out += ['', f'ILP + swap is {_pct(rel["ilp_swap_vs_abc"])} shorter than ABC and '
                f'{_pct(rel["ilp_swap_vs_random"])} shorter than random '
                f'(aims: 10 % and 25 %).', '',
            '| run | status | gap | time |', '|---|---|---|---|']
    sp = d['speed']
    f = sp['frequency_only_88']
    out.append(f'| 88 SKUs, frequency only | {f["status"]} | {f["gap"]:.2g} | '
               f'{f["build_s"] + f["solve_s"]:.2f} s |')
    for n in ('88', '300', '1000'):
        r = sp.get(f'ilp_swap_{n}')
        if r:
            out.append(f'| {n} SKUs, ILP + swap ({r["store"]}, {r["n_pairs_model"]} of '
                       f'{r["n_pairs_full"]} pairs in the ILP) | {r["status"]} | '
                       f'{r["gap"]:.2%} | {r["total_s"]:.1f} s |')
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


def picker(d: dict) -> list[str]:
    out = ['### Learned picker (`python bench/bench_picker.py` → `picker.json`)', '',
           f'{d["episodes"]} held-out episodes per row (seed {d["seed"]}), every policy driven '
           'through `darkstore_picker.policy` as the picker node runs it; steps / optimal is '
           'per episode; latency is one decision.', '',
           '| pick-lists | policy | success | steps/optimal mean | p95 | collisions/ep | '
           'decision ms | loop breaks/ep |', '|---|---|---|---|---|---|---|---|']
    names = {'random_3': 'random 3 items', 'random_5': 'random 5', 'random_10': 'random 10',
             'orders': 'order history (≤ 10)', 'reslot_3': 're-slotted, 3',
             'reslot_orders': 're-slotted, orders'}
    for cond, label in names.items():
        rows = d['conditions'].get(cond, {})
        for pol in ('ppo', 'paper', 'optimal', 'nearest', 'sshape', 'largest_gap', 'return'):
            r = rows.get(pol)
            if not r or 'success_rate' not in r:
                continue  # not run for this condition (e.g. paper: trained for 3 items)
            loops = r.get('loop_breaks_per_episode')
            out.append(f'| {label} | {pol} | {_pct(r["success_rate"])} | '
                       f'{r["steps_over_optimal_mean"]:.4f} | {r["steps_over_optimal_p95"]:.3f} '
                       f'| {r["collisions_per_episode"]:.2f} | '
                       f'{r["decision_latency_ms_median"]:.3f} | '
                       f'{"–" if loops is None else f"{loops:.2f}"} |')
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
           f'({env["ratio_4"]:.1f}× `rware-tiny-4ag-v2` at '
           f'{env["rware-tiny-4ag-v2"]["agent_steps_per_s"]:,.0f}), '
           f'{env["darkstore_fleet_8"]["agent_steps_per_s"]:,.0f} at N = 8 '
           f'({env["ratio_8"]:.1f}× `rware-small-8ag-v2` at '
           f'{env["rware-small-8ag-v2"]["agent_steps_per_s"]:,.0f}); aim 5×.']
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


def _pm(s: dict, key: str, fmt: str = '.1f') -> str:
    """Return ``mean ± std`` (std only over several training seeds)."""
    m, sd = s[key], s.get(key + '_std')
    if m is None:
        return '–'
    return f'{m:{fmt}}' + ('' if sd is None else f' ± {sd:{fmt}}')


def fleet_rl(d: dict) -> list[str]:
    st = d['settings']
    seeds = sorted(c['seed'] for c in d['models'].values())
    steps = sorted({c['timesteps'] for c in d['models'].values()})
    out = ['### Learned fleet policy (`python bench/bench_fleet_rl.py --models ...` → '
           '`fleet_rl.json`)', '',
           f'Shared-parameter MaskablePPO (`training/configs/mappo_fleet.yaml`, '
           f'{", ".join(f"{x:,}" for x in steps)} agent-steps, training seeds '
           f'{", ".join(map(str, seeds))}; trained on 13×13 only, with random pick-lists) '
           f'against the planners in `bench_fleet`\'s loop and metrics: {st["ticks"]:,} ticks '
           f'per run, dispatcher {st["dispatcher"]}, pick-lists from generated order '
           f'histories with evaluation seeds {", ".join(map(str, st["eval_seeds"]))} (never '
           'used in training). Planner rows: mean over evaluation seeds; policy rows: mean ± '
           'std over training seeds of the mean over evaluation seeds. `mappo` samples its '
           f'actions through the safety layer, {st["safety_layer"]}; "mask overrides" = '
           'decisions of a robot free to move where the mask changed the action the bare '
           'policy would have taken with the same random draw. `mappo (bare)` has no mask: '
           'its illegal moves are shelf bumps (collisions). Deadlocks and collisions are '
           'totals over all runs of the row.']
    for name, sec in d['stores'].items():
        su = sec['setup'][0]
        out += ['', f'**{su["store"]}**{" (never seen in training)" if name != "13x13" else ""}'
                    f' ({su["slots"]} slots, mean {su["mean_lines"]:.1f} lines per pick-list):',
                '', '| policy | robots | pick-lists / 1,000 ticks | blocked (share) | deadlocks | '
                'collisions | mask overrides |', '|---|---|---|---|---|---|---|']
        for r in sec['summary']:
            ov = '–'
            if r.get('override_share') is not None:
                ov = f'{_pct(r["override_share"])} of {r["decisions"]:,}'
            out.append(f'| {r["variant"]} | {r["robots"]} | {_pm(r, "pick_lists_per_1000_ticks")}'
                       f' | {_pm(r, "blocked_share", ".3f")} | {r["deadlocks_total"]} | '
                       f'{r["collisions_total"]} | {ov} |')
        aims = []
        for n in sorted({r['robots'] for r in sec['summary']}):
            rows = [r for r in sec['summary'] if r['robots'] == n]
            plan = [r for r in rows if not r['variant'].startswith('mappo')]
            pol = [r for r in rows if r['variant'] == 'mappo']
            if not plan or not pol:
                continue
            best, p = max(plan, key=lambda r: r['pick_lists_per_1000_ticks']), pol[0]
            mine, theirs = p['pick_lists_per_1000_ticks'], best['pick_lists_per_1000_ticks']
            ok = mine >= theirs and not p['deadlocks_total'] and not p['collisions_total']
            aim = (f': aim (≥ best planner, 0 collisions, 0 deadlocks) '
                   f'{"reached" if ok else "not reached"}' if name == '13x13' else '')
            aims.append(f'N = {n}: `mappo` {mine:.1f} against the best planner '
                        f'(`{best["variant"]}`) {theirs:.1f} pick-lists / 1,000 ticks '
                        f'({mine / theirs:.0%}){aim}')
        if aims:
            out += ['', '; '.join(aims) + '.']
    return out


def _spread(samples: list[dict[str, float]]) -> str:
    """Return the largest max-min RSS spread over the nodes, as text."""
    names = samples[0].keys()
    return f'{max(max(x[n] for x in samples) - min(x[n] for x in samples) for n in names):.1f}'



MISSING = {'fleet_rl': 'train with `python -m training.fleet_train --seed S` and run '
                        '`python bench/bench_fleet_rl.py --models runs/mappo_fleet_S ...`'}
BEGIN, END = '<!-- figures:begin -->', '<!-- figures:end -->'
README = Path(__file__).resolve().parents[1] / 'README.md'


def render() -> str:
    """Return the Markdown of every benchmark's figures."""
    parts = []
    for name, fn in (('slotting', slotting), ('sim', sim), ('picker', picker),
                     ('graph', graph), ('fleet', fleet), ('fleet_rl', fleet_rl)):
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
