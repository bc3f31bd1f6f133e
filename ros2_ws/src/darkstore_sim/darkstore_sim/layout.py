# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""``layout.json``: the versioned contract between slotting and the digital twin.

Schema (version 3)::

    {
      "schema": "darkstore.layout",   # fixed tag, rejects unrelated JSON
      "version": 3,                   # SCHEMA_VERSION; 1 and 2 are still read, others refused
      "grid": {                       # the store geometry (darkstore_sim.store)
        "rows": 13, "cols": 13,
        "cells": [".....SDS.....", ...]   # one string per row: '.' floor, '#' shelf,
      },                                  # 'D' depot, 'S' packing-station cell
      "depot": [0, 6],                # (row, col); must be the 'D' cell
      "stations": [[0, 5], [0, 6], [0, 7]],  # packing-station cells, sorted: the depot
                                      # and every 'S' cell (pick-lists end with a drop-off)
      "slots": [                      # one entry per shelf cell, in any order
        {"cell": [1, 1],              # (row, col) of the shelf cell
         "sku": 24852,                # product id, or null for an empty slot; a SKU may
                                      # stand in several slots (its facings), every
                                      # entry with the same name, abc and frequency
         "name": "Banana",            # product name ('' when empty)
         "abc": "A",                  # velocity class 'A' | 'B' | 'C' ('' when empty)
         "frequency": 0.147}          # share of orders containing the SKU (0..1)
      ],
      "method": "route",              # what produced the assignment
      "objective": {...},             # free-form figures of the method (travel, gap, ...)
      "hash": "sha256 hex"            # content hash of everything above (see content_hash)
    }

Version 2 is version 3 with one slot per SKU (a SKU listed twice is an
error). Version 1 is version 2 without ``stations`` and without ``'S'``
cells: its depot is the one station cell. Both are read as they are (their
hashes still check); :meth:`Layout.save` always writes version 3.

Facings
-------
A fast mover may take several slots. :attr:`Layout.sku_slots` lists every
slot of a SKU; :meth:`Layout.faces_of` and :meth:`Layout.pick_items` give the
pick faces of all of them, so a router (:mod:`darkstore_sim.routers`) picks
the SKU at the nearest face, and :func:`darkstore_sim.routers.resolve_pick_list`
says which slot each SKU of a pick-list is picked from.
:attr:`Layout.sku_slot` keeps one slot per SKU, the *primary* facing (the one
nearest the depot; ties: the lower slot index).

The running system (the twin, the sim and fleet sim nodes, the picker, the
dispatcher, the Gymnasium environment) targets one slot per SKU of a
pick-list. :meth:`Layout.pick_slots` is the one place that chooses it: it
resolves the pick-list once, at intake, from the robot's cell, picking each SKU
at the facing of the shortest route (exact Held-Karp over visit order and
facings up to :data:`INTAKE_EXACT_ITEMS` items, nearest
face greedy above). On a layout without facings every SKU has one slot and the
answer is :attr:`Layout.sku_slot`, so nothing routes.

Load with :func:`load_layout` (validates and raises :class:`LayoutError` with the
reason); write with :meth:`Layout.save`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
import hashlib
import json
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

from darkstore_sim.routers import resolve_pick_list
from darkstore_sim.store import Cell, Store, StoreGeometryError

INTAKE_EXACT_ITEMS = 12
"""Largest pick-list whose facings :meth:`Layout.pick_slots` chooses exactly (Held-Karp over
order and facings: milliseconds); above it, the nearest face. Intake runs inside ROS service
callbacks, and the exact search grows as ``2**n`` (about 1 s at 16 SKUs with facings)."""

SCHEMA_TAG = 'darkstore.layout'
SCHEMA_VERSION = 3
READ_VERSIONS = (1, 2, 3)
"""Schema versions :func:`layout_from_dict` accepts (version 1: the depot is the one station;
versions 1 and 2: one slot per SKU)."""
FACINGS_VERSION = 3
"""First schema version in which a SKU may stand in several slots."""
ABC_CLASSES = ('A', 'B', 'C')


class LayoutError(ValueError):
    """A layout that must not be used; the message says why."""


@dataclass(frozen=True)
class SkuInfo:
    """The SKU stored in a slot.

    Attributes:
        sku: product id (non-negative integer).
        name: product name.
        abc: velocity class, one of ``'A'``, ``'B'``, ``'C'``.
        frequency: share of orders that contain the SKU, in ``[0, 1]``.
    """

    sku: int
    name: str = ''
    abc: str = 'C'
    frequency: float = 0.0


@dataclass
class Layout:
    """A store geometry plus the SKU in each slot.

    Attributes:
        store: the geometry.
        assignment: slot index (into ``store.slots``) → :class:`SkuInfo`; slots
            not present are empty. A SKU may fill several slots (facings), each
            with an equal :class:`SkuInfo`.
        method: what produced the assignment (``'ilp_swap'``, ``'abc'``, ...).
        objective: figures of that method (free-form, JSON-serialisable).
    """

    store: Store
    assignment: dict[int, SkuInfo] = field(default_factory=dict)
    method: str = 'unknown'
    objective: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.validate()

    # ----------------------------------------------------------- checks
    def validate(self) -> None:
        """Raise :class:`LayoutError` for a bad slot index or SKU, or facings that disagree.

        A SKU in several slots (facings) must carry the same name, class and
        frequency in each.
        """
        seen: dict[int, int] = {}
        n = len(self.store.slots)
        for idx, info in self.assignment.items():
            if not 0 <= idx < n:
                raise LayoutError(f'slot index {idx} is outside the {n} slots of the store')
            if not isinstance(info.sku, int) or info.sku < 0:
                raise LayoutError(f'slot {self.store.slots[idx].cell}: sku must be a '
                                  f'non-negative integer, got {info.sku!r}')
            if info.abc not in ABC_CLASSES:
                raise LayoutError(f'slot {self.store.slots[idx].cell}: abc class must be one of '
                                  f'{ABC_CLASSES}, got {info.abc!r}')
            if not (isinstance(info.frequency, (int, float)) and math.isfinite(info.frequency)
                    and 0.0 <= info.frequency <= 1.0):
                raise LayoutError(f'slot {self.store.slots[idx].cell}: frequency must be in '
                                  f'[0, 1], got {info.frequency!r}')
            if info.sku in seen and self.assignment[seen[info.sku]] != info:
                raise LayoutError(f'sku {info.sku} is stored in two slots with different '
                                  f'name, class or frequency: '
                                  f'{self.store.slots[seen[info.sku]].cell} and '
                                  f'{self.store.slots[idx].cell}')
            seen.setdefault(info.sku, idx)

    # ---------------------------------------------------------- lookups
    @cached_property
    def sku_slots(self) -> dict[int, tuple[int, ...]]:
        """SKU → every slot index holding it (its facings), ascending (computed once)."""
        out: dict[int, list[int]] = {}
        for idx in sorted(self.assignment):
            out.setdefault(self.assignment[idx].sku, []).append(idx)
        return {sku: tuple(v) for sku, v in out.items()}

    @cached_property
    def sku_slot(self) -> dict[int, int]:
        """SKU → its primary slot: the facing nearest the depot (ties: the lower index).

        With one slot per SKU this is that slot. Computed once: a layout's
        assignment is not edited in place.
        """
        depot = self.store.slot_depot_distance
        return {sku: min(slots, key=lambda j: (int(depot[j]), j))
                for sku, slots in self.sku_slots.items()}

    @property
    def skus(self) -> list[int]:
        """Every stored SKU once, in the order of its first slot."""
        return list(self.sku_slots)

    @property
    def has_facings(self) -> bool:
        """Whether some SKU stands in more than one slot."""
        return len(self.sku_slots) < len(self.assignment)

    def facings(self, sku: int) -> int:
        """Return how many slots hold ``sku`` (0 if it is not stored)."""
        return len(self.sku_slots.get(sku, ()))

    def faces_of(self, sku: int) -> tuple[Cell, ...]:
        """Return the pick faces of every slot holding ``sku``, each face once.

        The primary facing's faces come first, then the other facings' in slot
        order. The exact and nearest-neighbour routers given these faces pick
        the SKU at the nearest facing; the aisle heuristics use the first face
        inside an aisle (the primary facing's). ``KeyError`` if not stored.
        """
        first = self.sku_slot[sku]
        order = (first,) + tuple(j for j in self.sku_slots[sku] if j != first)
        return tuple(dict.fromkeys(f for j in order for f in self.store.slots[j].faces))

    def pick_items(self, skus: Sequence[int]) -> list[tuple[Cell, ...]]:
        """Return the router items of a pick-list: per SKU, the faces of all its facings.

        Raises :class:`LayoutError` naming the first SKU that is not stored.
        """
        out = []
        for sku in skus:
            if sku not in self.sku_slots:
                raise LayoutError(f'sku {sku} is not stored in this layout')
            out.append(self.faces_of(sku))
        return out

    def pick_slots(self, skus: Sequence[int], start: Cell,
                   return_to: Cell | None = None) -> list[int]:
        """Return, per SKU of a pick-list (in its order), the slot it is picked from.

        The one resolution of a pick-list for everything that runs it: each SKU
        is picked at the facing that makes the route ``start`` → every SKU (→
        ``return_to``) shortest, exact up to :data:`INTAKE_EXACT_ITEMS` SKUs and nearest face
        greedy above (:func:`darkstore_sim.routers.resolve_pick_list`). A SKU
        with one slot gets that slot; a pick-list without a SKU of several
        facings is answered from :attr:`sku_slot` without routing. The same
        inputs give the same slots. Raises :class:`LayoutError` for a SKU that is
        not stored and ``ValueError`` for a SKU listed twice or a start / end
        cell that is not walkable.
        """
        skus = [int(s) for s in skus]
        missing = [s for s in skus if s not in self.sku_slots]
        if missing:
            raise LayoutError(f'sku {missing[0]} is not stored in this layout')
        if len(set(skus)) != len(skus):
            raise ValueError('a pick-list lists a SKU twice')
        if all(len(self.sku_slots[s]) == 1 for s in skus):
            return [self.sku_slots[s][0] for s in skus]
        router = 'optimal' if len(skus) <= INTAKE_EXACT_ITEMS else 'nearest'
        return resolve_pick_list(self, skus, start, return_to, router).slots

    def slot_of_face(self, sku: int, face: Cell) -> int:
        """Return the slot of ``sku`` picked from ``face``.

        The primary facing if ``face`` serves it, else the lowest-index facing
        that has the face. Raises :class:`LayoutError` if the SKU is not stored
        or no facing has the face.
        """
        if sku not in self.sku_slots:
            raise LayoutError(f'sku {sku} is not stored in this layout')
        face = (int(face[0]), int(face[1]))
        first = self.sku_slot[sku]
        for j in (first,) + self.sku_slots[sku]:
            if face in self.store.slots[j].faces:
                return j
        raise LayoutError(f'{face} is not a pick face of sku {sku}')

    # ------------------------------------------------------- serialise
    def to_dict(self) -> dict[str, Any]:
        """Return the ``layout.json`` document, hash included."""
        slots = []
        for slot in self.store.slots:
            info = self.assignment.get(slot.index)
            slots.append({
                'cell': list(slot.cell),
                'sku': None if info is None else info.sku,
                'name': '' if info is None else info.name,
                'abc': '' if info is None else info.abc,
                'frequency': 0.0 if info is None else float(info.frequency),
            })
        doc = {
            'schema': SCHEMA_TAG,
            'version': SCHEMA_VERSION,
            'grid': {'rows': self.store.rows, 'cols': self.store.cols,
                     'cells': self.store.grid_rows()},
            'depot': list(self.store.depot),
            'stations': [list(c) for c in self.store.stations],
            'slots': slots,
            'method': self.method,
            'objective': self.objective,
        }
        doc['hash'] = content_hash(doc)
        return doc

    @property
    def hash(self) -> str:
        """The content hash (SHA-256 of the canonical JSON without the hash field)."""
        return self.to_dict()['hash']

    def save(self, path: str | Path) -> Path:
        """Write ``layout.json`` to ``path`` and return the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.to_dict(), indent=1) + '\n')
        return path

    @classmethod
    def empty(cls, store: Store) -> 'Layout':
        """Return a layout with no SKUs stored (geometry only)."""
        return cls(store, {}, method='empty')


def content_hash(doc: Mapping[str, Any]) -> str:
    """Return the SHA-256 of the canonical JSON of ``doc`` without its ``hash`` field."""
    body = {k: v for k, v in doc.items() if k != 'hash'}
    text = json.dumps(body, sort_keys=True, separators=(',', ':'))
    return hashlib.sha256(text.encode()).hexdigest()


def _need(doc: Mapping[str, Any], key: str, kind: type | tuple[type, ...], where: str) -> Any:
    if key not in doc:
        raise LayoutError(f'{where}: missing field {key!r}')
    value = doc[key]
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise LayoutError(f'{where}: field {key!r} has the wrong type '
                          f'({type(value).__name__})')
    return value


def _cell(value: Any, where: str) -> Cell:
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
        raise LayoutError(f'{where}: a cell must be [row, col] integers, got {value!r}')
    return (value[0], value[1])


def _assignment(store: Store, entries: list[tuple[str, Cell, SkuInfo | None]]
                ) -> dict[int, SkuInfo]:
    """Check slot entries ``(where, cell, info or None)`` against the grid; slot → SKU.

    Every shelf cell must be listed exactly once and nothing else may be.
    """
    assignment: dict[int, SkuInfo] = {}
    listed: set[Cell] = set()
    for where, cell, info in entries:
        if not store.inside(cell):
            raise LayoutError(f'{where}: cell {cell} is off the {store.rows}x{store.cols} grid')
        slot = store.slot_at(cell)
        if slot is None:
            raise LayoutError(f'{where}: cell {cell} is not a shelf cell')
        if cell in listed:
            raise LayoutError(f'{where}: slot {cell} is listed twice (overlapping slots)')
        listed.add(cell)
        if info is not None:
            assignment[slot.index] = info
    missing = [s.cell for s in store.slots if s.cell not in listed]
    if missing:
        raise LayoutError(f'{len(missing)} shelf cells have no slot entry, first {missing[0]}')
    return assignment


def _one_slot_per_sku(store: Store, assignment: dict[int, SkuInfo], version: int) -> None:
    """Refuse a SKU in two slots below :data:`FACINGS_VERSION`."""
    if version >= FACINGS_VERSION:
        return
    seen: dict[int, int] = {}
    for idx in sorted(assignment):
        sku = assignment[idx].sku
        if sku in seen:
            raise LayoutError(f'sku {sku} is stored in two slots: {store.slots[seen[sku]].cell} '
                              f'and {store.slots[idx].cell} (several facings need layout '
                              f'schema version {FACINGS_VERSION}, this is version {version})')
        seen[sku] = idx


def layout_from_dict(doc: Any, check_hash: bool = True) -> Layout:
    """Validate a ``layout.json`` document and build the :class:`Layout`.

    Raises :class:`LayoutError` naming the first problem found: wrong schema tag
    or version, a grid that is not a store (unreachable shelves or floor), slots
    off the grid, not on a shelf, listed twice or missing, a SKU stored twice
    (version 1 or 2) or with facings that disagree (version 3), or a hash that
    does not match the content.
    """
    if not isinstance(doc, dict):
        raise LayoutError('layout must be a JSON object')
    if doc.get('schema') != SCHEMA_TAG:
        raise LayoutError(f'not a darkstore layout: schema is {doc.get("schema")!r}, '
                          f'expected {SCHEMA_TAG!r}')
    version = doc.get('version')
    if version not in READ_VERSIONS or isinstance(version, bool):
        raise LayoutError(f'unsupported layout schema version {version!r} '
                          f'(this build reads versions {READ_VERSIONS})')
    grid = _need(doc, 'grid', dict, 'layout')
    rows = _need(grid, 'rows', int, 'grid')
    cols = _need(grid, 'cols', int, 'grid')
    cells = _need(grid, 'cells', list, 'grid')
    if len(cells) != rows or any(not isinstance(r, str) or len(r) != cols for r in cells):
        raise LayoutError(f'grid: cells must be {rows} strings of {cols} characters')
    if version == 1 and any('S' in r for r in cells):
        raise LayoutError("grid: station cells ('S') need layout schema version 2")
    try:
        store = Store.from_rows(cells)
    except StoreGeometryError as exc:
        raise LayoutError(f'grid: {exc}') from None
    depot = _cell(_need(doc, 'depot', list, 'layout'), 'depot')
    if depot != store.depot:
        raise LayoutError(f"depot {depot} is not the grid's depot cell {store.depot}")
    if version >= 2:
        listed = [_cell(c, 'stations') for c in _need(doc, 'stations', list, 'layout')]
        for cell in listed:
            if not store.inside(cell):
                raise LayoutError(f'stations: cell {cell} is off the {store.rows}x{store.cols} '
                                  f'grid')
            if not store.is_walkable(cell):
                raise LayoutError(f'stations: cell {cell} is on a shelf: a station must be '
                                  f'walkable')
        if sorted(set(listed)) != list(store.stations) or len(listed) != len(set(listed)):
            raise LayoutError(f"stations {listed} are not the grid's station cells "
                              f"{[list(c) for c in store.stations]} (the depot and every 'S')")
    slot_docs = _need(doc, 'slots', list, 'layout')
    entries = []
    for k, d in enumerate(slot_docs):
        where = f'slots[{k}]'
        if not isinstance(d, dict):
            raise LayoutError(f'{where}: must be an object')
        cell = _cell(_need(d, 'cell', list, where), where)
        sku = d.get('sku')
        if sku is not None and (not isinstance(sku, int) or isinstance(sku, bool)):
            raise LayoutError(f'{where}: sku must be an integer or null, got {sku!r}')
        freq = d.get('frequency', 0.0)
        if not isinstance(freq, (int, float)) or isinstance(freq, bool):
            raise LayoutError(f'{where}: frequency must be a number, got {freq!r}')
        info = None if sku is None else SkuInfo(sku=sku, name=str(d.get('name', '')),
                                                abc=str(d.get('abc', 'C')),
                                                frequency=float(freq))
        entries.append((where, cell, info))
    assignment = _assignment(store, entries)
    _one_slot_per_sku(store, assignment, version)
    if check_hash and 'hash' in doc and doc['hash'] != content_hash(doc):
        raise LayoutError('hash does not match the layout content (file edited or corrupt)')
    objective = doc.get('objective', {})
    return Layout(store, assignment, method=str(doc.get('method', 'unknown')),
                  objective=objective if isinstance(objective, dict) else {})


SKU_EMPTY = -1
"""SKU value of an empty slot in ``darkstore_msgs/Slot`` (``Slot.SKU_EMPTY``)."""


def layout_from_message_fields(msg: Any) -> Layout:
    """Rebuild a :class:`Layout` from a ``darkstore_msgs/Layout`` message object.

    Duck-typed: works for rclpy messages and for messages decoded from a bag by
    ``rosbags`` alike (same field names). :class:`LayoutError` says what is wrong.
    """
    if msg.schema_version not in READ_VERSIONS:
        raise LayoutError(f'layout message has schema version {msg.schema_version}, '
                          f'this build reads {READ_VERSIONS}')
    rows, cols = int(msg.rows), int(msg.cols)
    cells = [int(v) for v in msg.cells]
    if len(cells) != rows * cols:
        raise LayoutError(f'layout message has {len(cells)} cells for a {rows}x{cols} grid')
    grid = [cells[r * cols:(r + 1) * cols] for r in range(rows)]
    try:
        store = Store(grid, (int(msg.depot_row), int(msg.depot_col)))
    except StoreGeometryError as exc:
        raise LayoutError(f'layout message: {exc}') from None
    entries = [(f'layout message slot {k}', (int(m.row), int(m.col)),
                None if int(m.sku) == SKU_EMPTY else
                SkuInfo(int(m.sku), str(m.name), str(m.abc_class) or 'C', float(m.frequency)))
               for k, m in enumerate(msg.slots)]
    assignment = _assignment(store, entries)
    _one_slot_per_sku(store, assignment, int(msg.schema_version))
    return Layout(store, assignment, method=str(msg.method),
                  objective={'objective': float(msg.objective)})


def load_layout(path: str | Path) -> Layout:
    """Read and validate ``layout.json``; :class:`LayoutError` says what is wrong."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise LayoutError(f'layout file not found: {path}') from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise LayoutError(f'{path}: not valid JSON ({exc})') from None
    except OSError as exc:   # a folder, no permission, an I/O error: refused, not a crash
        raise LayoutError(f'layout file cannot be read: {path} ({exc.strerror or exc})') from None
    return layout_from_dict(doc)
