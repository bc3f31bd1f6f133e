# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Procedural store families and the named train / validation / test store sets.

A :class:`StoreSpec` describes one store of the family: its size, the rows that
are cross aisles, the depot's column on the front aisle and the aisle cells that
are blocked (a pallet, a pillar: impassable, never a slot that holds a SKU).
Shelves follow the standard aisle pattern of :meth:`Store.standard` (back-to-back
shelf columns, one-cell aisles, front and rear aisles). Every grid is built
through the :class:`~darkstore_sim.store.Store` constructor, which checks it.

Splits
------
Which split a store belongs to is decided by the store itself, not by the order
it was drawn in: :func:`store_split` hashes the grid and depot
(:func:`store_key`) into ten buckets (0–7 train, 8 validation, 9 test), except
the :data:`RESERVED_TEST` stores (the paper's 13 x 13 store and a larger store
with cross aisles), which are always ``'test'``. :func:`sample_spec` draws
specs until one falls in the asked split, so a training sampler never produces
a validation or test store, whichever seed it runs with.

:func:`store_set` returns the named, deterministic set of a split
(:data:`SET_SIZES` stores, or any size up to :data:`MAX_SET_SIZE`, from
:data:`FAMILY_SEED`; a larger set extends a smaller one); the test set starts with
the reserved stores. :func:`family_layout` stores SKUs ``1..n`` in the real
(non-blocked) shelf slots in slot order. ROS-free.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
import hashlib

import numpy as np

from darkstore_sim.layout import Layout, SkuInfo
from darkstore_sim.store import Cell, CellType, Store, StoreGeometryError

SPLITS = ('train', 'validation', 'test')
"""Names of the store splits."""

FAMILY_SEED = 20261216
"""Seed of the named store sets (:func:`store_set`)."""

SET_SIZES = {'train': 96, 'validation': 8, 'test': 8}
"""Number of generated stores in each named set (the test set adds the reserved ones)."""

MAX_SET_SIZE = 500
"""Largest set :func:`store_set` builds (a validation or test set of ``split:N`` stores)."""

ROWS = (9, 21)
"""Inclusive range of store rows the family draws from."""

COLS = (9, 24)
"""Inclusive range of store columns the family draws from."""

MAX_CROSS_AISLES = 2
"""At most this many cross aisles per store."""

MAX_BLOCKED = 3
"""At most this many blocked aisle cells per store."""


@dataclass(frozen=True)
class StoreSpec:
    """One member of the store family.

    Attributes:
        rows: grid rows (row 0 is the front aisle, the last row the rear aisle).
        cols: grid columns.
        cross_aisles: interior rows that are floor across the whole width.
        depot_col: the depot's column on row 0.
        blocked: aisle cells that are impassable (never hold a SKU).
        name: a readable label (not part of the identity of the store).
    """

    rows: int
    cols: int
    cross_aisles: tuple[int, ...] = ()
    depot_col: int | None = None
    blocked: tuple[Cell, ...] = ()
    name: str = ''

    def grid(self) -> np.ndarray:
        """Return the grid (``CellType`` values) of this spec; raises ``StoreGeometryError``."""
        if not (3 <= self.rows <= 200 and 3 <= self.cols <= 200):
            raise StoreGeometryError(f'store size {self.rows}x{self.cols} is outside 3..200')
        base = Store.standard(self.rows, self.cols)
        grid = np.array(base.grid, dtype=np.int8)
        grid[grid == CellType.DEPOT] = CellType.FLOOR
        for r in self.cross_aisles:
            if not 1 <= r <= self.rows - 2:
                raise StoreGeometryError(f'cross aisle row {r} must be in 1..{self.rows - 2}')
            grid[r, :] = CellType.FLOOR
        for cell in self.blocked:
            r, c = int(cell[0]), int(cell[1])
            if not (0 <= r < self.rows and 0 <= c < self.cols) or grid[r, c] != CellType.FLOOR:
                raise StoreGeometryError(f'blocked cell {cell} is not an aisle cell')
            grid[r, c] = CellType.SHELF
        return grid

    @property
    def depot(self) -> Cell:
        """The depot cell: ``(0, depot_col)``, by default the middle of the front aisle."""
        return (0, self.cols // 2 if self.depot_col is None else int(self.depot_col))

    def build(self) -> Store:
        """Build the :class:`Store` (its constructor checks the geometry)."""
        if self.depot in {(int(r), int(c)) for r, c in self.blocked}:
            raise StoreGeometryError(f'blocked cell {self.depot} is the depot')
        return Store(self.grid(), self.depot)


RESERVED_TEST: tuple[StoreSpec, ...] = (
    StoreSpec(13, 13, name='paper_13x13'),
    StoreSpec(21, 19, cross_aisles=(7, 14), name='large_21x19_cross'),
)
"""Stores that are always in the test split, whatever their hash."""


def store_key(store: Store) -> str:
    """Return a canonical key of a store: SHA-256 of its shape, grid cells and depot."""
    h = hashlib.sha256()
    h.update(np.asarray(store.shape, dtype=np.int64).tobytes())
    h.update(np.ascontiguousarray(store.grid, dtype=np.int8).tobytes())
    h.update(np.asarray(store.depot, dtype=np.int64).tobytes())
    return h.hexdigest()


@lru_cache(maxsize=None)
def _reserved_keys() -> frozenset[str]:
    return frozenset(store_key(spec.build()) for spec in RESERVED_TEST)


def store_split(store: Store) -> str:
    """Return the split (``'train'``, ``'validation'`` or ``'test'``) a store belongs to."""
    key = store_key(store)
    if key in _reserved_keys():
        return 'test'
    bucket = int(key[:8], 16) % 10
    return 'train' if bucket < 8 else ('validation' if bucket == 8 else 'test')


def random_spec(rng: np.random.Generator) -> StoreSpec:
    """Draw one spec of the family (any split); the store may still fail to build."""
    rows = int(rng.integers(ROWS[0], ROWS[1] + 1))
    cols = int(rng.integers(COLS[0], COLS[1] + 1))
    n_cross = int(rng.integers(0, MAX_CROSS_AISLES + 1))
    interior = list(range(3, rows - 3))
    cross: tuple[int, ...] = ()
    if n_cross and interior:
        picks = rng.choice(len(interior), size=min(n_cross, len(interior)), replace=False)
        chosen = sorted(interior[int(i)] for i in picks)
        kept = [r for i, r in enumerate(chosen) if i == 0 or r - chosen[i - 1] > 2]
        cross = tuple(kept)
    depot_col = int(rng.integers(0, cols))
    spec = StoreSpec(rows, cols, cross, depot_col)
    grid = spec.grid()
    floor = [(int(r), int(c)) for r, c in np.argwhere(grid == CellType.FLOOR)
             if r != 0]  # the front aisle stays open: the depot lives there
    n_blocked = int(rng.integers(0, MAX_BLOCKED + 1))
    blocked: list[Cell] = []
    for i in rng.permutation(len(floor))[:n_blocked * 4]:
        if len(blocked) == n_blocked:
            break
        trial = StoreSpec(rows, cols, cross, depot_col, tuple(blocked + [floor[int(i)]]))
        try:
            trial.build()
        except StoreGeometryError:
            continue  # it would cut off a pick face or floor: not this cell
        blocked.append(floor[int(i)])
    return StoreSpec(rows, cols, cross, depot_col, tuple(sorted(blocked)),
                     name=f'{rows}x{cols}_x{len(cross)}_b{len(blocked)}_d{depot_col}')


def sample_spec(rng: np.random.Generator, split: str, max_draws: int = 1000) -> StoreSpec:
    """Draw specs until one builds and belongs to ``split``; raises ``ValueError``."""
    if split not in SPLITS:
        raise ValueError(f'unknown split {split!r}; choose from {SPLITS}')
    for _ in range(int(max_draws)):
        spec = random_spec(rng)
        try:
            store = spec.build()
        except StoreGeometryError:
            continue
        if store_split(store) == split:
            return spec
    raise ValueError(f'no {split} store in {max_draws} draws')


@dataclass(frozen=True)
class FamilyStore:
    """A named store of a set: its spec, the built store and its layout."""

    name: str
    spec: StoreSpec
    store: Store
    layout: Layout


def family_layout(spec: StoreSpec, store: Store | None = None) -> Layout:
    """Return the layout with SKUs ``1..n`` in the real shelf slots of ``spec`` (slot order)."""
    store = store or spec.build()
    blocked = {(int(r), int(c)) for r, c in spec.blocked}
    real = [s.index for s in store.slots if s.cell not in blocked]
    assignment = {idx: SkuInfo(sku=k + 1, name=f'sku-{k + 1}') for k, idx in enumerate(real)}
    return Layout(store, assignment, method='sequential',
                  objective={'store': spec.name or f'{spec.rows}x{spec.cols}'})


def _family_store(spec: StoreSpec) -> FamilyStore:
    store = spec.build()
    return FamilyStore(spec.name, spec, store, family_layout(spec, store))


@lru_cache(maxsize=None)
def store_set(split: str, size: int | None = None) -> tuple[FamilyStore, ...]:
    """Return the named store set of ``split`` (deterministic; built once per process).

    ``size`` generated stores (default :data:`SET_SIZES`); the test set starts with
    :data:`RESERVED_TEST`. The stores are drawn in one fixed sequence per split, so a
    larger set extends a smaller one: ``store_set('validation', 48)[:8]`` is
    ``store_set('validation')``. Stores within a set are distinct.
    """
    if split not in SPLITS:
        raise ValueError(f'unknown split {split!r}; choose from {SPLITS}')
    if size is None:
        size = SET_SIZES[split]
    if not isinstance(size, int) or isinstance(size, bool) or not 1 <= size <= MAX_SET_SIZE:
        raise ValueError(f'store set size must be an integer in 1..{MAX_SET_SIZE}, got {size!r}')
    rng = np.random.default_rng(np.random.SeedSequence(FAMILY_SEED,
                                                       spawn_key=(SPLITS.index(split),)))
    out: list[FamilyStore] = []
    seen: set[str] = set()
    if split == 'test':
        for spec in RESERVED_TEST:
            fs = _family_store(spec)
            out.append(fs)
            seen.add(store_key(fs.store))
    target = len(out) + size
    while len(out) < target:
        spec = sample_spec(rng, split)
        prefix = {'train': 'tr', 'validation': 'va', 'test': 'te'}[split]
        spec = StoreSpec(spec.rows, spec.cols, spec.cross_aisles, spec.depot_col, spec.blocked,
                         name=f'{prefix}{len(out):02d}_{spec.name}')
        fs = _family_store(spec)
        key = store_key(fs.store)
        if key not in seen:
            seen.add(key)
            out.append(fs)
    return tuple(out)


def set_holding(name: str) -> tuple[str, int] | None:
    """Return ``(split, size)`` of the smallest generated set that holds store ``name``.

    Names of generated stores are ``va<index>_…`` / ``te<index>_…`` (two digits, three
    from index 100); ``None`` for any other name or a size beyond :data:`MAX_SET_SIZE`.
    """
    prefixes = {'va': 'validation', 'te': 'test'}
    index = name[2:].split('_', 1)[0]
    if name[:2] not in prefixes or not index.isdigit():
        return None
    split = prefixes[name[:2]]
    size = int(index) + 1 - (len(RESERVED_TEST) if split == 'test' else 0)
    return (split, size) if 1 <= size <= MAX_SET_SIZE else None


def store_by_name(name: str) -> FamilyStore:
    """Return the store of any named set by its name; ``ValueError`` lists the names."""
    for split in SPLITS:
        for fs in store_set(split):
            if fs.name == name:
                return fs
    held = set_holding(name)                  # a store of a larger set: its index says which
    if held is not None:
        split, size = held
        for fs in store_set(split, max(size, SET_SIZES[split])):
            if fs.name == name:
                return fs
    names = [fs.name for s in ('validation', 'test') for fs in store_set(s)]
    raise ValueError(f'unknown store {name!r}; validation and test stores: {names}')
