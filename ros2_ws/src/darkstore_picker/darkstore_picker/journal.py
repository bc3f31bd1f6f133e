# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The picker's journal: open pick-lists survive a crash of the picker process. ROS-free.

An append-only JSON-lines file: ``{"op": "open", "id", "skus", "priority",
"quantities", "deadline", "robot_id"}`` when a pick-list is accepted (``deadline``:
seconds on the picker's clock, or null for none), ``{"op": "final", "id"}`` when it
got its final status. Lines of older files without the last three read as no
quantities, no deadline and no robot named.
Each line is flushed as it is written, so a killed process (SIGKILL) loses
nothing the operating system has seen. On start the picker replays the file:
the pick-lists still open are resubmitted (validated again, then queued) and
the file is compacted to just those.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any


def _entry(pid: str, rec: dict[str, Any]) -> dict[str, Any]:
    """Return the resumable fields of an ``open`` record (defaults for older files)."""
    deadline = rec.get('deadline')
    return {'id': pid, 'skus': [int(s) for s in rec.get('skus', [])],
            'priority': int(rec.get('priority', 1)),
            'quantities': [int(q) for q in rec.get('quantities') or []],
            'deadline': None if deadline is None else float(deadline),
            'robot_id': str(rec.get('robot_id') or '')}


class Journal:
    """Open pick-lists on disk."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.recovered = self._replay()
        self._compact(self.recovered)
        self._file = open(self.path, 'a', encoding='utf-8')  # noqa: SIM115 - long-lived

    def _replay(self) -> list[dict[str, Any]]:
        if not self.path.is_file():
            return []
        open_: dict[str, dict[str, Any]] = {}
        with open(self.path, encoding='utf-8', errors='replace') as f:
            for line in f:
                try:
                    rec = json.loads(line)
                    op, pid = rec['op'], str(rec['id'])
                except (ValueError, KeyError, TypeError):
                    continue  # a torn last line from a crash
                if op == 'open':
                    try:
                        open_[pid] = _entry(pid, rec)
                    except (ValueError, TypeError):
                        continue  # a record this version cannot read: not resumable
                elif op == 'final':
                    open_.pop(pid, None)
        return list(open_.values())

    def _compact(self, entries: list[dict[str, Any]]) -> None:
        tmp = self.path.with_suffix(self.path.suffix + '.tmp')
        with open(tmp, 'w', encoding='utf-8') as f:
            for e in entries:
                f.write(json.dumps({'op': 'open', **e}) + '\n')
        os.replace(tmp, self.path)

    def opened(self, pick_id: str, skus: list[int], priority: int,
               quantities: list[int] | None = None, deadline: float | None = None,
               robot_id: str = '') -> None:
        """Record an accepted pick-list (``deadline``: node-clock seconds, None = none)."""
        self._write({'op': 'open', 'id': pick_id, 'skus': [int(s) for s in skus],
                     'priority': int(priority), 'quantities': [int(q) for q in quantities or []],
                     'deadline': None if deadline is None else float(deadline),
                     'robot_id': str(robot_id)})

    def closed(self, pick_id: str) -> None:
        """Record a final status."""
        self._write({'op': 'final', 'id': pick_id})

    def _write(self, rec: dict[str, Any]) -> None:
        self._file.write(json.dumps(rec) + '\n')
        self._file.flush()

    def close(self) -> None:
        """Close the file (entries stay for the next start)."""
        self._file.close()
