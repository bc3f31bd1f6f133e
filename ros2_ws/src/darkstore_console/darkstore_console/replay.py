# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A recorded bag as a timeline of console frames (the same model as live). ROS-free.

The bag is read with :func:`darkstore_bag.bag.read_messages` (closed bags and
bags cut short alike), its messages folded into a :class:`ConsoleState` in
receive-time order, and a snapshot taken every ``step_s`` seconds of bag time
(fewer when the bag is long: at most ``max_frames``), plus one after the last
message. The charts are computed once over the whole bag; the page cuts them
at the frame it shows.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from darkstore_bag.bag import read_messages
from darkstore_console.state import ConsoleState

KINDS = ('layout', 'robot_state', 'fleet_state', 'pick_list_status', 'diagnostics')
"""Base names of the topics the console reads."""


def resolve_bag(root: str | Path, name: str) -> Path:
    """Return the bag folder ``name`` inside ``root``; ``ValueError`` for anything else."""
    root = Path(root).resolve()
    path = (root / name).resolve()
    if path == root or root not in path.parents:
        raise ValueError(f'bag {name!r} is not inside the bag folder {root}')
    if not path.is_dir() or not any(path.glob('*.mcap')):
        raise FileNotFoundError(f'no bag {name!r} in {root} (a folder with an .mcap file)')
    return path


def list_bags(root: str | Path) -> list[dict[str, Any]]:
    """Return the bags under ``root`` (name, size, closed or not), newest first."""
    root = Path(root)
    if not root.is_dir():
        return []
    out = []
    for mcap in root.glob('**/*.mcap'):
        folder = mcap.parent
        out.append({'name': str(folder.relative_to(root)), 'bytes': mcap.stat().st_size,
                    'closed': (folder / 'metadata.yaml').is_file(),
                    'mtime': mcap.stat().st_mtime})
    return sorted(out, key=lambda b: -b['mtime'])


def apply(state: ConsoleState, topic: str, msg: Any, t: float) -> bool:
    """Fold one message of ``topic`` into ``state``; return whether the console reads it."""
    kind = topic.rsplit('/', 1)[-1]
    if kind == 'layout':
        state.on_layout(msg, t)
    elif kind == 'robot_state':
        state.on_robot_state(topic, msg, t)
    elif kind == 'fleet_state':
        state.on_fleet_state(msg, t)
    elif kind == 'pick_list_status':
        state.on_status(msg, t)
    elif kind == 'diagnostics':
        state.on_diagnostics(msg, t)
    else:
        return False
    return True


def replay_frames(path: str | Path, step_s: float = 0.1, max_frames: int = 1500,
                  max_lists: int = 25) -> dict[str, Any]:
    """Return ``{"bag", "duration", "layouts", "frames": [{"t", "state"}], "charts"}``."""
    if step_s <= 0 or max_frames < 2:
        raise ValueError('step_s must be positive and max_frames at least 2')
    messages = sorted(((stamp, topic, msg) for topic, _, stamp, msg in read_messages(path)
                       if topic.rsplit('/', 1)[-1] in KINDS), key=lambda m: m[0])
    if not messages:
        raise ValueError(f'bag {path} holds no message the console reads ({", ".join(KINDS)})')
    start, end = messages[0][0] / 1e9, messages[-1][0] / 1e9
    duration = end - start
    step = max(step_s, duration / (max_frames - 1))
    state = ConsoleState(history_s=max(1, int(math.ceil(duration)) + 2))
    layouts: dict[str, dict[str, Any]] = {}
    frames: list[dict[str, Any]] = []
    next_t = start
    for stamp, topic, msg in messages:
        t = stamp / 1e9
        while t > next_t + 1e-9:
            frames.append(_frame(state, next_t - start, max_lists))
            next_t += step
        apply(state, topic, msg, t)
        if state.layout and state.layout['hash'] not in layouts:
            layouts[state.layout['hash']] = state.layout
    frames.append(_frame(state, duration, max_lists))
    return {'bag': str(path), 'duration': duration, 'start': start, 'layouts': layouts,
            'frames': frames, 'charts': state.charts()}


def _frame(state: ConsoleState, t: float, max_lists: int) -> dict[str, Any]:
    snap = state.snapshot(max_lists=max_lists)
    snap.pop('charts')
    return {'t': round(t, 4), 'state': snap}
