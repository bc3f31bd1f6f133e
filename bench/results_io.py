# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Write a benchmark's JSON so that a reader never sees half a file."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any


def write_result(path: Path, result: dict[str, Any]) -> Path:
    """Write ``result`` as indented JSON to ``path`` atomically (a temp file, then rename)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix('.json.tmp')
    tmp.write_text(json.dumps(result, indent=1) + '\n')
    tmp.replace(path)
    return path
