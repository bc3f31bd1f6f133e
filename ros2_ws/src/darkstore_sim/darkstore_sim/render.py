# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Pictures of the store: a fast RGB array, a Figure-5 style PNG and trajectory GIFs.

:func:`grid_rgb` needs numpy only (the environment's ``rgb_array`` render).
:func:`render_store_png` draws with matplotlib's Agg canvas (no display, no
pyplot state); :func:`trajectory_gif` writes an animated GIF with Pillow.
Targets are given as slot indices (into ``store.slots``) or as shelf cells.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from darkstore_sim.layout import Layout
from darkstore_sim.store import Cell, CellType, Store

COLOURS: dict[str, tuple[int, int, int]] = {
    'floor': (245, 245, 240),
    'shelf': (120, 100, 80),
    'depot': (60, 120, 220),
    'station': (40, 170, 160),
    'face': (225, 225, 200),
    'target': (220, 50, 50),
    'picked': (60, 170, 80),
    'trail': (250, 200, 120),
    'robot': (20, 20, 20),
    'line': (200, 200, 195),
}
"""RGB colour of each picture element."""

Target = int | Cell


def _store_of(store_or_layout: Store | Layout) -> tuple[Store, Layout | None]:
    if isinstance(store_or_layout, Layout):
        return store_or_layout.store, store_or_layout
    if isinstance(store_or_layout, Store):
        return store_or_layout, None
    raise ValueError(f'expected a Store or a Layout, got {type(store_or_layout).__name__}')


def _target_slots(store: Store, targets: Sequence[Target] | None) -> list[int]:
    out = []
    for t in targets or ():
        if isinstance(t, (int, np.integer)):
            if not 0 <= int(t) < len(store.slots):
                raise ValueError(f'target slot {t} is outside the {len(store.slots)} slots')
            out.append(int(t))
        else:
            slot = store.slot_at((int(t[0]), int(t[1])))
            if slot is None:
                raise ValueError(f'target {tuple(t)} is not a shelf cell')
            out.append(slot.index)
    return out


def _picked_flags(picked: Sequence[bool] | None, n: int) -> list[bool]:
    flags = [False] * n if picked is None else [bool(p) for p in picked]
    if len(flags) != n:
        raise ValueError(f'{len(flags)} picked flags for {n} targets')
    return flags


def grid_rgb(store: Store, robot: Cell | None = None, targets: Sequence[Target] | None = None,
             picked: Sequence[bool] | None = None, trail: Sequence[Cell] | None = None,
             cell_px: int = 16) -> np.ndarray:
    """Return an ``(rows * cell_px, cols * cell_px, 3)`` uint8 picture of the store.

    Shelves brown, floor light, pick faces of targets pale yellow, stations teal, depot blue,
    unpicked targets red, picked targets green, trail orange, robot a dark
    square. Numpy only; fast enough for every environment step.
    """
    if cell_px < 1:
        raise ValueError(f'cell_px must be >= 1, got {cell_px}')
    slots = _target_slots(store, targets)
    flags = _picked_flags(picked, len(slots))
    img = np.empty((store.rows, store.cols, 3), dtype=np.uint8)
    img[:] = COLOURS['floor']
    img[store.grid == CellType.SHELF] = COLOURS['shelf']
    for s, done in zip(slots, flags):
        if not done:
            for f in store.slots[s].faces:
                img[f] = COLOURS['face']
    if trail is not None and len(trail):
        tr = np.asarray(trail, dtype=np.int64).reshape(-1, 2)
        img[tr[:, 0], tr[:, 1]] = COLOURS['trail']
    for cell in store.stations:
        img[cell] = COLOURS['station']
    img[store.depot] = COLOURS['depot']
    for s, done in zip(slots, flags):
        img[store.slots[s].cell] = COLOURS['picked' if done else 'target']
    big = np.repeat(np.repeat(img, cell_px, axis=0), cell_px, axis=1)
    if cell_px >= 4:
        big[::cell_px, :] = COLOURS['line']
        big[:, ::cell_px] = COLOURS['line']
    if robot is not None:
        r, c = int(robot[0]), int(robot[1])
        if not store.inside((r, c)):
            raise ValueError(f'robot cell {(r, c)} is off the grid')
        pad = max(0, cell_px // 4)
        big[r * cell_px + pad:(r + 1) * cell_px - pad,
            c * cell_px + pad:(c + 1) * cell_px - pad] = COLOURS['robot']
    return big


def render_store_png(store_or_layout: Store | Layout, path: str | Path,
                     robot: Cell | None = None, targets: Sequence[Target] | None = None,
                     trail: Sequence[Cell] | None = None, title: str | None = None,
                     dpi: int = 120) -> Path:
    """Draw the store as in Figure 5 of the paper and save it as a PNG; return the path.

    Shelves are brown squares (labelled with their SKU when a :class:`Layout`
    is given and the grid is at most 30 x 30), pick faces small dots, drop-off
    stations teal squares (``S``), the depot a blue square; targets red, the
    trail an orange line, the robot a black dot.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    store, layout = _store_of(store_or_layout)
    slots = set(_target_slots(store, targets))
    size = max(4.0, min(14.0, 0.45 * max(store.rows, store.cols)))
    fig = Figure(figsize=(size * store.cols / max(store.rows, store.cols) + 0.5,
                          size * store.rows / max(store.rows, store.cols) + 0.5))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)

    def rgb(name: str) -> tuple[float, float, float]:
        return tuple(v / 255 for v in COLOURS[name])

    label = store.rows <= 30 and store.cols <= 30 and layout is not None
    faces: set[Cell] = set()
    for slot in store.slots:
        colour = 'target' if slot.index in slots else 'shelf'
        ax.add_patch(Rectangle((slot.cell[1], slot.cell[0]), 1, 1, facecolor=rgb(colour),
                               edgecolor='white', linewidth=0.5))
        faces.update(slot.faces)
        info = layout.assignment.get(slot.index) if label else None
        if info is not None:
            ax.text(slot.cell[1] + 0.5, slot.cell[0] + 0.5, str(info.sku), ha='center',
                    va='center', fontsize=5, color='white')
    if faces:
        fr = np.array(sorted(faces), dtype=float)
        ax.scatter(fr[:, 1] + 0.5, fr[:, 0] + 0.5, s=2, color=rgb('line'), zorder=2)
    for st in store.stations:
        ax.add_patch(Rectangle((st[1], st[0]), 1, 1, facecolor=rgb('station'), zorder=3))
        ax.text(st[1] + 0.5, st[0] + 0.5, 'S', ha='center', va='center', color='white',
                fontsize=7, zorder=4)
    d = store.depot
    ax.add_patch(Rectangle((d[1], d[0]), 1, 1, facecolor=rgb('depot'), zorder=3))
    ax.text(d[1] + 0.5, d[0] + 0.5, 'D', ha='center', va='center', color='white',
            fontsize=7, zorder=4)
    if trail:
        tr = np.array(trail, dtype=float)
        ax.plot(tr[:, 1] + 0.5, tr[:, 0] + 0.5, color=rgb('trail'), linewidth=2, zorder=5)
    if robot is not None:
        ax.scatter([robot[1] + 0.5], [robot[0] + 0.5], s=60, color=rgb('robot'), zorder=6)
    ax.set_xlim(0, store.cols)
    ax.set_ylim(store.rows, 0)
    ax.set_aspect('equal')
    ax.set_xticks(range(0, store.cols + 1, max(1, store.cols // 13)))
    ax.set_yticks(range(0, store.rows + 1, max(1, store.rows // 13)))
    ax.tick_params(labelsize=6)
    ax.set_xlabel('col')
    ax.set_ylabel('row')
    if title:
        ax.set_title(title, fontsize=9)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path


def trajectory_gif(store: Store, cells: Sequence[Cell], path: str | Path,
                   targets: Sequence[Target] | None = None, fps: int = 4,
                   cell_px: int = 16) -> Path:
    """Write an animated GIF of the robot walking ``cells``; return the path.

    One frame per cell; a target turns green once the robot has stood on one
    of its pick faces (the twin's pick rule).
    """
    from PIL import Image

    if not cells:
        raise ValueError('cells must hold at least the start cell')
    if fps < 1:
        raise ValueError(f'fps must be >= 1, got {fps}')
    slots = _target_slots(store, targets)
    faces = [set(store.slots[s].faces) for s in slots]
    picked = [False] * len(slots)
    frames = []
    for k, cell in enumerate(cells):
        cell = (int(cell[0]), int(cell[1]))
        picked = [p or cell in f for p, f in zip(picked, faces)]
        rgb = grid_rgb(store, cell, slots, picked, trail=cells[:k + 1], cell_px=cell_px)
        frames.append(Image.fromarray(rgb))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    frames[0].save(path, save_all=True, append_images=frames[1:],
                   duration=max(1, round(1000 / fps)), loop=0)
    return path
