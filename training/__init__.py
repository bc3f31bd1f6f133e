# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Training, evaluation and plots of the learned picking policy (PPO, Stable-Baselines3).

``training.train``: ``darkstore train --config FILE``; ``training.evaluate``:
``darkstore eval --policy ...``; ``training.plots``: training curves and a
trajectory GIF. The modules put the workspace packages on ``sys.path`` when
they are not installed (:func:`ensure_workspace_path`).
"""

from __future__ import annotations

from pathlib import Path
import sys

ROOT = Path(__file__).resolve().parents[1]
"""The repository checkout."""

PACKAGES = ('darkstore_sim', 'darkstore_slotting', 'darkstore_picker', 'darkstore_bag')


def ensure_workspace_path() -> None:
    """Make the workspace packages importable from the source tree if not installed."""
    for pkg in PACKAGES:
        src = ROOT / 'ros2_ws' / 'src' / pkg
        try:
            __import__(pkg)
        except ImportError:
            if str(src) not in sys.path:
                sys.path.insert(0, str(src))


def model_zip(path: str | Path) -> Path:
    """Return the ``model.zip`` of a run folder (or the file itself when given one)."""
    path = Path(path)
    return path / 'model.zip' if path.is_dir() else path
