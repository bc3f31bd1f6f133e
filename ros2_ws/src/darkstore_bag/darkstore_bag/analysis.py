# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Replay analysis of a recorded run: per-pick-list table, figures, plots, a report. ROS-free.

Everything is recomputed from the bag alone (decoded with
:func:`darkstore_bag.bag.typestore`): the layout from the latched ``layout``
topic, pick-lists from ``pick_list``, outcomes from ``pick_list_status``,
moves from ``move`` and the robot's cells from ``robot_state``. Topics are
matched by base name, so a namespaced run works too.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass, field
import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from darkstore_bag.bag import read_messages
from darkstore_sim.layout import Layout, layout_from_message_fields

STATES = {0: 'ACCEPTED', 1: 'REJECTED', 2: 'IN_PROGRESS', 3: 'COMPLETED', 4: 'FAILED',
          5: 'CANCELLED'}
"""``PickListStatus.state`` values (kept equal by a test)."""
FINAL = {'REJECTED', 'COMPLETED', 'FAILED', 'CANCELLED'}


@dataclass
class Run:
    """What a bag says about a run."""

    layout: Layout | None = None
    pick_lists: dict[str, dict[str, Any]] = field(default_factory=dict)
    statuses: dict[str, list[dict[str, Any]]] = field(default_factory=lambda: defaultdict(list))
    first_move_ns: dict[str, int] = field(default_factory=dict)
    moves: int = 0
    cells: list[tuple[int, str, int, int]] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=lambda: defaultdict(int))
    robot_of: dict[str, str] = field(default_factory=dict)
    fleet_robots: dict[str, dict[str, int]] = field(default_factory=dict)
    fleet_span_ns: list[int] = field(default_factory=list)
    fleet_ticks: list[int] = field(default_factory=list)
    blocked_at: list[tuple[int, int]] = field(default_factory=list)


def _base(topic: str) -> str:
    return topic.rsplit('/', 1)[-1]


def load_run(bag: str | Path) -> Run:
    """Read the darkstore topics of a bag into a :class:`Run`."""
    run = Run()
    for topic, _msgtype, stamp, msg in read_messages(bag):
        name = _base(topic)
        run.counts[topic] += 1
        if name == 'layout' and run.layout is None:
            run.layout = layout_from_message_fields(msg)
        elif name == 'pick_list':
            run.pick_lists.setdefault(msg.id, {'skus': [int(s) for s in msg.skus],
                                               'sent_ns': stamp})
        elif name == 'pick_list_status':
            if msg.robot_id:
                run.robot_of[msg.pick_list_id] = msg.robot_id
            run.statuses[msg.pick_list_id].append({
                'state': STATES.get(int(msg.state), str(msg.state)), 'code': int(msg.error_code),
                'reason': msg.reason, 'steps': int(msg.steps),
                'optimal_steps': int(msg.optimal_steps), 'collisions': int(msg.collisions),
                'picks_done': int(msg.picks_done), 'picks_total': int(msg.picks_total),
                'elapsed_s': msg.elapsed.sec + msg.elapsed.nanosec * 1e-9, 'stamp_ns': stamp})
        elif name == 'move':
            run.moves += 1
            run.first_move_ns.setdefault(msg.pick_list_id, stamp)
        elif name == 'robot_state':
            run.cells.append((stamp, msg.active_pick_list, int(msg.row), int(msg.col)))
        elif name == 'fleet_state':
            _fleet_sample(run, stamp, msg)
    return run


MODE_BLOCKED = 3
"""``FleetRobotState.MODE_BLOCKED``."""


def _fleet_sample(run: Run, stamp: int, msg: Any) -> None:
    run.fleet_span_ns = [run.fleet_span_ns[0] if run.fleet_span_ns else stamp, stamp]
    run.fleet_ticks = [run.fleet_ticks[0] if run.fleet_ticks else int(msg.tick), int(msg.tick)]
    for r in msg.robots:
        run.fleet_robots[r.robot_id] = {'steps': int(r.steps),
                                        'blocked_waits': int(r.blocked_waits),
                                        'picks': int(r.picks), 'completed': int(r.completed)}
        if int(r.mode) == MODE_BLOCKED:
            run.blocked_at.append((int(r.row), int(r.col)))


def fleet_summary(run: Run, table: pd.DataFrame) -> dict[str, Any] | None:
    """Per-robot and fleet figures of a fleet run (``fleet_state`` in the bag), else None.

    Throughput is completed pick-lists per hour of recorded time (receive stamps
    of the first and last ``fleet_state``) and per 1,000 ticks; the blocked share
    is blocked waits over blocked waits plus moves, per robot and for the fleet.
    """
    if not run.fleet_robots:
        return None
    done = table[table['outcome'] == 'COMPLETED']
    hours = max(1e-9, (run.fleet_span_ns[1] - run.fleet_span_ns[0]) / 3.6e12)
    ticks = max(1, run.fleet_ticks[1] - run.fleet_ticks[0])
    robots = {}
    for rid, c in sorted(run.fleet_robots.items()):
        mine = done[done['pick_list_id'].map(run.robot_of.get) == rid]
        moves = c['steps'] + c['blocked_waits']
        robots[rid] = {'pick_lists_completed': int(len(mine)), 'steps': c['steps'],
                       'blocked_waits': c['blocked_waits'], 'picks': c['picks'],
                       'blocked_share': (c['blocked_waits'] / moves) if moves else 0.0}
    steps = sum(r['steps'] for r in robots.values())
    blocked = sum(r['blocked_waits'] for r in robots.values())
    return {'robots': robots, 'pick_lists_per_hour': len(done) / hours,
            'pick_lists_per_1000_ticks': 1000.0 * len(done) / ticks, 'ticks': ticks,
            'blocked_share': blocked / (steps + blocked) if steps + blocked else 0.0}


def blocking_heatmap_png(run: Run, path: Path) -> Path:
    """Heatmap of where robots stood blocked (a count per ``fleet_state`` sample)."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    store = run.layout.store
    counts = np.zeros(store.shape)
    for r, c in run.blocked_at:
        counts[r, c] += 1
    shown = np.ma.masked_where(~store.walkable, counts)
    fig, ax = plt.subplots(figsize=(0.45 * store.cols + 2, 0.45 * store.rows + 1))
    ax.imshow(~store.walkable, cmap='Greys', vmin=0, vmax=2.5)
    im = ax.imshow(shown, cmap='magma')
    ax.set_title('where robots waited blocked (samples)')
    fig.colorbar(im, ax=ax, label='blocked samples')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def pick_list_table(run: Run) -> pd.DataFrame:
    """One row per pick-list seen (sent or with a status): outcome and figures."""
    rows = []
    for pid in sorted(set(run.pick_lists) | set(run.statuses)):
        sts = run.statuses.get(pid, [])
        finals = [s for s in sts if s['state'] in FINAL]
        final = finals[-1] if finals else None
        sent = run.pick_lists.get(pid, {}).get('sent_ns')
        first_move = run.first_move_ns.get(pid)
        rows.append({
            'pick_list_id': pid,
            'outcome': final['state'] if final else 'LOST',
            'final_statuses': len(finals),
            'error_code': final['code'] if final else None,
            'reason': final['reason'] if final else '',
            'items': len(run.pick_lists.get(pid, {}).get('skus', [])) or (
                final['picks_total'] if final else 0),
            'steps': final['steps'] if final else None,
            'optimal_steps': final['optimal_steps'] if final else None,
            'collisions': final['collisions'] if final else None,
            'elapsed_s': final['elapsed_s'] if final else None,
            'first_move_latency_ms': (None if sent is None or first_move is None
                                      else (first_move - sent) / 1e6),
        })
    df = pd.DataFrame(rows, columns=['pick_list_id', 'outcome', 'final_statuses', 'error_code',
                                     'reason', 'items', 'steps', 'optimal_steps', 'collisions',
                                     'elapsed_s', 'first_move_latency_ms'])
    done = df['outcome'] == 'COMPLETED'
    ratio = pd.Series(np.nan, index=df.index, dtype=float)
    ok = done & (df['optimal_steps'].fillna(0) > 0)
    ratio[ok] = df.loc[ok, 'steps'].astype(float) / df.loc[ok, 'optimal_steps'].astype(float)
    df['steps_over_optimal'] = ratio
    return df


def _or_none(value: Any) -> float | None:
    """Return a figure, or None when there is none (no list with a known optimum)."""
    return None if value is None or pd.isna(value) else float(value)


def summary(run: Run, table: pd.DataFrame) -> dict[str, Any]:
    """Aggregate figures of a run (every value computed from the bag)."""
    out = table['outcome'].value_counts().to_dict()
    done = table[table['outcome'] == 'COMPLETED']
    lat = table['first_move_latency_ms'].dropna()
    return {
        'pick_lists': int(len(table)),
        'sent': int(len(run.pick_lists)),
        'completed': int(out.get('COMPLETED', 0)),
        'rejected': int(out.get('REJECTED', 0)),
        'failed': int(out.get('FAILED', 0)),
        'cancelled': int(out.get('CANCELLED', 0)),
        'lost': int(out.get('LOST', 0)),
        'more_than_one_final': int((table['final_statuses'] > 1).sum()),
        'steps_over_optimal_mean': _or_none(done['steps_over_optimal'].mean()),
        'steps_over_optimal_p95': _or_none(done['steps_over_optimal'].quantile(0.95)),
        'collisions': int(table['collisions'].fillna(0).sum()),
        'moves': int(run.moves),
        'first_move_latency_ms_median': float(lat.median()) if len(lat) else None,
        'first_move_latency_ms_p95': float(lat.quantile(0.95)) if len(lat) else None,
        'messages': {k: int(v) for k, v in sorted(run.counts.items())},
    }


def visit_counts(run: Run) -> np.ndarray:
    """How often the robot was reported on each cell (robot_state), shape ``(rows, cols)``."""
    if run.layout is None:
        raise ValueError('the bag has no layout message: cannot map cells')
    grid = np.zeros(run.layout.store.shape, dtype=np.int64)
    for _, _, r, c in run.cells:
        if 0 <= r < grid.shape[0] and 0 <= c < grid.shape[1]:
            grid[r, c] += 1
    return grid


def heatmap_png(run: Run, path: Path) -> Path:
    """Heatmap of visited cells over the store (shelves grey, depot marked)."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    counts = visit_counts(run).astype(float)
    store = run.layout.store
    shown = np.ma.masked_where(~store.walkable, np.log1p(counts))
    fig, ax = plt.subplots(figsize=(0.45 * store.cols + 2, 0.45 * store.rows + 1))
    ax.imshow(~store.walkable, cmap='Greys', vmin=0, vmax=2.5)
    im = ax.imshow(shown, cmap='inferno')
    ax.plot(store.depot[1], store.depot[0], 's', color='lime', markersize=10, label='depot')
    ax.set_title('robot visits per cell (log scale)')
    ax.set_xlabel('col')
    ax.set_ylabel('row')
    fig.colorbar(im, ax=ax, label='log(1 + reports)')
    ax.legend(loc='lower right')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def trajectory_of(run: Run, pick_id: str) -> list[tuple[int, int]]:
    """Return the cells of one pick-list's run, in order, consecutive repeats removed."""
    cells = [(r, c) for _, pid, r, c in sorted(run.cells) if pid == pick_id]
    return [c for k, c in enumerate(cells) if k == 0 or c != cells[k - 1]]


def write_report(bag: str | Path, out_dir: str | Path) -> dict[str, Any]:
    """Write ``pick_lists.csv``, ``summary.json``, the heatmap, a GIF and ``report.md/.html``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    run = load_run(bag)
    table = pick_list_table(run)
    figures = summary(run, table)
    table.to_csv(out / 'pick_lists.csv', index=False)
    images = []
    if run.layout is not None and run.cells:
        images.append(heatmap_png(run, out / 'heatmap.png').name)
        done = table[table['outcome'] == 'COMPLETED']
        if len(done):
            pid = str(done.sort_values('items', ascending=False).iloc[0]['pick_list_id'])
            cells = trajectory_of(run, pid)
            if len(cells) > 1:
                from darkstore_sim.render import trajectory_gif

                skus = [s for s in run.pick_lists.get(pid, {}).get('skus', [])
                        if s in run.layout.sku_slots]
                # the twin resolved the facings from where the robot started: the same here
                targets = run.layout.pick_slots(list(dict.fromkeys(skus)), cells[0])
                trajectory_gif(run.layout.store, cells, out / 'trajectory.gif', targets=targets)
                images.append('trajectory.gif')
    fleet = fleet_summary(run, table)
    if fleet is not None:
        figures['fleet'] = fleet
        if run.layout is not None:
            images.append(blocking_heatmap_png(run, out / 'blocking.png').name)
    figures['bag'] = str(bag)
    (out / 'summary.json').write_text(json.dumps(figures, indent=2) + '\n')
    _markdown(figures, table, images, out / 'report.md')
    _html(figures, table, images, out / 'report.html')
    return figures


def _figure_rows(figures: dict[str, Any]) -> list[tuple[str, Any]]:
    keys = ('sent', 'completed', 'rejected', 'failed', 'lost', 'more_than_one_final',
            'steps_over_optimal_mean', 'steps_over_optimal_p95', 'collisions', 'moves',
            'first_move_latency_ms_median', 'first_move_latency_ms_p95')
    return [(k, figures[k]) for k in keys]


def _fmt(v: Any) -> str:
    return f'{v:.4g}' if isinstance(v, float) else str(v)


def _markdown(figures: dict[str, Any], table: pd.DataFrame, images: list[str],
              path: Path) -> None:
    lines = ['# darkstore run report', '', f'Bag: `{figures["bag"]}`', '', '| figure | value |',
             '|---|---|']
    lines += [f'| {k} | {_fmt(v)} |' for k, v in _figure_rows(figures)]
    lines += ['', '## Messages per topic', '', '| topic | messages |', '|---|---|']
    lines += [f'| `{t}` | {n} |' for t, n in figures['messages'].items()]
    lines += ['', '## Pick-lists', '', table.to_markdown(index=False) if _has_tabulate()
              else '```\n' + table.to_string(index=False) + '\n```', '']
    lines += [f'![{name}]({name})' for name in images]
    path.write_text('\n'.join(lines) + '\n')


def _has_tabulate() -> bool:
    try:
        import tabulate  # noqa: F401
    except ImportError:
        return False
    return True


def _html(figures: dict[str, Any], table: pd.DataFrame, images: list[str], path: Path) -> None:
    rows = ''.join(f'<tr><td>{k}</td><td>{_fmt(v)}</td></tr>' for k, v in _figure_rows(figures))
    msgs = ''.join(f'<tr><td>{t}</td><td>{n}</td></tr>' for t, n in figures['messages'].items())
    imgs = ''.join(f'<p><img src="{name}" alt="{name}"></p>' for name in images)
    path.write_text(
        '<!doctype html><html><head><meta charset="utf-8"><title>darkstore run</title>'
        '<style>body{font-family:sans-serif;margin:2em}td,th{padding:2px 8px}'
        'table{border-collapse:collapse}tr:nth-child(even){background:#f3f3f3}</style>'
        f'</head><body><h1>darkstore run report</h1><p>Bag: <code>{figures["bag"]}</code></p>'
        f'<table>{rows}</table><h2>Messages per topic</h2><table>{msgs}</table>{imgs}'
        f'<h2>Pick-lists</h2>{table.to_html(index=False, na_rep="")}</body></html>\n')
