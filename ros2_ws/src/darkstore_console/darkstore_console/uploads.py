# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Uploaded transaction logs: where they are kept and how they are checked. ROS-free.

An upload is a set of ``.csv`` files written into a fresh folder under the
console's upload directory; :func:`validate_upload` runs the project's one
ingest (:func:`darkstore_slotting.transactions.load_transactions`) on it. A
file that fails validation is never handed to the slotting node, so a bad
upload changes nothing.
"""

from __future__ import annotations

from pathlib import Path
import re
import time
from typing import Any

from darkstore_slotting.transactions import FORMATS, load_transactions, TransactionError

_SAFE_NAME = re.compile(r'^[A-Za-z0-9][A-Za-z0-9_.\-]{0,120}\.csv$')


def safe_file_name(name: str) -> str:
    """Return ``name`` if it is a plain ``*.csv`` file name; ``ValueError`` otherwise."""
    base = Path(name or '').name
    if base != name or not _SAFE_NAME.match(base):
        raise ValueError(f'file name {name!r} refused: expected a plain name ending in .csv '
                         '(letters, digits, "_", "-", ".")')
    return base


def new_upload_dir(root: str | Path) -> Path:
    """Create and return a new, empty folder for one upload under ``root``."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    stem = time.strftime('upload_%Y%m%d_%H%M%S', time.gmtime())
    for k in range(1000):
        folder = root / (stem if k == 0 else f'{stem}_{k}')
        try:
            folder.mkdir()
        except FileExistsError:
            continue
        return folder
    raise ValueError(f'cannot create an upload folder under {root}')


def validate_upload(folder: str | Path, fmt: str) -> dict[str, Any]:
    """Validate the files in ``folder`` as ``fmt``; return the report.

    The report is ``{"ok": bool, "error": str, "orders": int, "lines": int,
    "products": int, "validation": ValidationReport.to_dict(), "summary": str}``;
    ``ok`` is false when the data cannot be used at all (the error says why) or
    when no order line survives validation.
    """
    if fmt not in FORMATS:
        raise ValueError(f'unknown format {fmt!r}; expected one of {", ".join(FORMATS)}')
    try:
        tx = load_transactions(folder, fmt)
    except TransactionError as exc:
        return {'ok': False, 'error': str(exc), 'orders': 0, 'lines': 0, 'products': 0,
                'validation': None, 'summary': ''}
    ok = tx.n_lines > 0
    return {'ok': ok, 'error': '' if ok else 'no order line survived validation',
            'orders': tx.n_orders, 'lines': tx.n_lines, 'products': len(tx.products),
            'validation': tx.report.to_dict(), 'summary': tx.report.summary()}
