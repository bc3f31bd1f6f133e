# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Write a result's JSON (a benchmark's, a selection's) so that a reader never sees half a file.

The one writer of every ``bench/`` result and of ``training.fleet_select``'s choices and
verdicts.
"""

from __future__ import annotations

from datetime import datetime, timezone
import json
from pathlib import Path
from typing import Any


def write_result(path: Path, result: dict[str, Any], **dumps: Any) -> Path:
    """Write ``result`` as JSON to ``path`` atomically (a temp file, then rename).

    The file gets ``generated_at`` (UTC, ISO 8601, to the second) unless ``result``
    has one: so a reader can tell when a figure was produced, e.g. against the
    commit time of a rule written before it. ``dumps`` go to :func:`json.dumps`
    (default ``indent=1``).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    stamped = {'generated_at': datetime.now(timezone.utc).isoformat(timespec='seconds'),
               **result}
    tmp = path.with_suffix('.json.tmp')
    tmp.write_text(json.dumps(stamped, **{'indent': 1, **dumps}) + '\n')
    tmp.replace(path)
    return path
