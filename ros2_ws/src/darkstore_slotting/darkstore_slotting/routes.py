# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Pick-route lengths of many orders at once: the objective the slotting search minimises.

An order is a set of items; its route is the shortest walk start → a pick face
of every item → end (the depot both ways unless told), the walk that
:func:`darkstore_sim.routers.optimal_route` returns. An item is a SKU, and a
SKU may stand in several slots (*facings*): its pick faces are the faces of all
of them, and the route picks at the nearest one (the Held-Karp recursion
chooses the face). ``start`` and ``end`` may each be several cells (the store's
packing stations): the route starts from the best of them and ends at the
nearest one. Slotting needs that
length for thousands of orders, and the local search needs it again for the
few hundred orders each move touches, so :class:`RouteLengths` runs the same
Held-Karp recursion over (item, pick face) nodes as :mod:`darkstore_sim.routers`
compiled with numba, one order after another, on the store's own distances
(``Store.distance_matrix`` between pick faces, ``Store.face_index`` for the
faces of each slot). The tests check every length against
:func:`darkstore_sim.routers.optimal_length`.

Orders with more than ``exact_max`` distinct slots (time grows as
``2**m * m**2``) are routed by the named fallback *nearest neighbour*, the
walk of :func:`darkstore_sim.routers.nearest_neighbour_route` (ties to the
lower slot index, then the first face); :meth:`RouteLengths.n_heuristic`
counts them so reports can say how many there were.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from darkstore_sim.compiled import njit_cached
from darkstore_sim.store import Cell, Store

DEFAULT_EXACT_MAX = 12
"""Largest order (distinct slots) routed exactly; larger ones use nearest neighbour."""

MAX_EXACT = 16
"""Upper limit of ``exact_max`` (the DP table has ``2**m`` rows)."""

_BIG = 1 << 40


@njit_cached
def _route_one(slots: np.ndarray, m: int, face: np.ndarray, dist: np.ndarray,
               from_start: np.ndarray, to_end: np.ndarray, exact_max: int,
               node_face: np.ndarray, node_bit: np.ndarray,
               cost: np.ndarray) -> int:  # pragma: no cover (compiled)
    """Route length of one order: ``m`` items, item ``k`` the slots ``slots[k]`` (``-1`` pads).

    An item's nodes are the distinct faces of all its slots, in slot order.
    ``node_face``, ``node_bit`` and ``cost`` are scratch buffers large enough
    for every node and ``2**min(m, exact_max)`` subsets.
    """
    width = face.shape[1]
    n = 0
    for k in range(m):
        first = n
        for q in range(slots.shape[1]):
            j = slots[k, q]
            if j < 0:
                break
            for f in range(width):
                fid = face[j, f]
                dup = False
                for g in range(first, n):
                    if node_face[g] == fid:
                        dup = True
                if not dup:
                    node_face[n] = fid
                    node_bit[n] = 1 << k
                    n += 1
    if m > exact_max:  # nearest neighbour (ties: lower item, then first face)
        done = 0
        total = 0
        cur = -1
        for _ in range(m):
            best = _BIG
            best_node = -1
            for v in range(n):
                if done & node_bit[v]:
                    continue
                d = from_start[node_face[v]] if cur < 0 else dist[cur, node_face[v]]
                if d < best:
                    best = d
                    best_node = v
            total += best
            cur = node_face[best_node]
            done |= node_bit[best_node]
        return total + to_end[cur]
    full = (1 << m) - 1
    for s in range(full + 1):
        for v in range(n):
            cost[s, v] = _BIG
    for v in range(n):
        cost[node_bit[v], v] = from_start[node_face[v]]
    for s in range(3, full + 1):
        if s & (s - 1) == 0:
            continue
        for w in range(n):
            bw = node_bit[w]
            if s & bw == 0:
                continue
            prev = s ^ bw
            drow = dist[:, node_face[w]]
            best = _BIG
            for v in range(n):
                if prev & node_bit[v]:
                    c = cost[prev, v] + drow[node_face[v]]
                    if c < best:
                        best = c
            cost[s, w] = best
    out = _BIG
    for v in range(n):
        c = cost[full, v] + to_end[node_face[v]]
        if c < out:
            out = c
    return out


@njit_cached
def _route_batch(which: np.ndarray, ptr: np.ndarray, items: np.ndarray, slot_of: np.ndarray,
                 face: np.ndarray, dist: np.ndarray, from_start: np.ndarray,
                 to_end: np.ndarray, start_end: int, exact_max: int,
                 out: np.ndarray) -> None:  # pragma: no cover (compiled)
    """Lengths of orders ``which`` (rows of the CSR ``ptr``/``items`` of SKU indices).

    SKU ``i`` stands in the slots ``slot_of[i]`` (a row: its facings, ``-1``
    padding after them; ``slot_of[i, 0] == -1``: not stocked, skipped). SKUs of
    an order whose first slot is the same count once (a slot holding several
    SKUs is one stop). Items are routed in the order of their first slot.
    """
    longest = 1
    for r in range(which.shape[0]):
        o = which[r]
        longest = max(longest, ptr[o + 1] - ptr[o])
    width = face.shape[1]
    depth = slot_of.shape[1]
    key = np.empty(longest, dtype=np.int64)
    sku = np.empty(longest, dtype=np.int64)
    buf = np.empty((longest, depth), dtype=np.int64)
    node_face = np.empty(longest * width * depth, dtype=np.int64)
    node_bit = np.empty(longest * width * depth, dtype=np.int64)
    cost = np.empty((1 << min(longest, exact_max), longest * width * depth), dtype=np.int64)
    for r in range(which.shape[0]):
        o = which[r]
        m = 0
        for k in range(ptr[o], ptr[o + 1]):
            j = slot_of[items[k], 0]
            if j < 0:
                continue
            seen = False
            for q in range(m):
                if key[q] == j:
                    seen = True
            if not seen:
                key[m] = j
                sku[m] = items[k]
                m += 1
        if m == 0:
            out[r] = start_end
        else:
            order = np.argsort(key[:m])
            for q in range(m):
                buf[q, :] = slot_of[sku[order[q]], :]
            out[r] = _route_one(buf, m, face, dist, from_start, to_end, exact_max,
                                node_face, node_bit, cost)


def _cells(store: Store, value: Cell | Sequence[Cell], name: str) -> list[Cell]:
    """Return ``value`` (one cell or several) as a list of walkable cells."""
    arr = np.asarray(value, dtype=np.int64)
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f'route {name} must be a (row, col) cell or a list of cells, '
                         f'got {value!r}')
    out = [(int(r), int(c)) for r, c in arr]
    for cell in out:
        if not store.inside(cell) or not store.is_walkable(cell):
            raise ValueError(f'route {name} {cell} is not a walkable cell of the store')
    return out


def as_facings(slot_of: np.ndarray) -> np.ndarray:
    """Return SKU → slots as a contiguous ``(n, depth)`` int64 array (1-D: one slot each)."""
    arr = np.asarray(slot_of, dtype=np.int64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise ValueError(f'slot_of must be 1-D or 2-D, got shape {arr.shape}')
    return np.ascontiguousarray(arr)


class RouteLengths:
    """Route lengths of orders on one store: exact up to ``exact_max`` items.

    Args:
        store: the geometry.
        start: where every route starts: a cell or several (the best of them);
            default the depot.
        end: where it ends: a cell or several (the nearest); default ``start``.
        exact_max: orders with more distinct items use nearest neighbour.
    """

    def __init__(self, store: Store, start: Cell | Sequence[Cell] | None = None,
                 end: Cell | Sequence[Cell] | None = None,
                 exact_max: int = DEFAULT_EXACT_MAX) -> None:
        if not 1 <= int(exact_max) <= MAX_EXACT:
            raise ValueError(f'exact_max must be in [1, {MAX_EXACT}], got {exact_max}')
        self.store = store
        self.exact_max = int(exact_max)
        starts = _cells(store, store.depot if start is None else start, 'start')
        ends = starts if end is None else _cells(store, end, 'end')
        self.start, self.end = tuple(starts), tuple(ends)
        faces = np.asarray(store.face_index)                     # (slots, F) cell indices
        cells, inverse = np.unique(faces, return_inverse=True)
        self.face = np.ascontiguousarray(inverse.reshape(faces.shape), dtype=np.int64)
        dm = np.asarray(store.distance_matrix)
        self.dist = np.ascontiguousarray(dm[np.ix_(cells, cells)], dtype=np.int64)
        si = [store.cell_index(c) for c in starts]
        ei = [store.cell_index(c) for c in ends]
        self.from_start = dm[np.ix_(si, cells)].min(axis=0).astype(np.int64)
        self.to_end = dm[np.ix_(cells, ei)].min(axis=1).astype(np.int64)
        self.start_end = int(dm[np.ix_(si, ei)].min())
        self.n_slots = len(store.slots)

    def batch(self, which: np.ndarray, ptr: np.ndarray, items: np.ndarray,
              slot_of: np.ndarray) -> np.ndarray:
        """Return the lengths of orders ``which`` of a CSR table (see :func:`_route_batch`).

        ``slot_of`` is SKU → slot (1-D) or SKU → its facings (2-D, ``-1`` padding).
        """
        out = np.empty(len(which), dtype=np.int64)
        _route_batch(np.asarray(which, dtype=np.int64), ptr, items, as_facings(slot_of),
                     self.face, self.dist, self.from_start, self.to_end, self.start_end,
                     self.exact_max, out)
        return out

    def lengths(self, orders: Sequence[Sequence[int]]) -> np.ndarray:
        """Return the route length of each order, given as slot indices."""
        ptr, items = csr_orders(orders)
        if len(items) and (items.min() < 0 or items.max() >= self.n_slots):
            raise ValueError(f'slot index out of range [0, {self.n_slots})')
        identity = np.arange(self.n_slots, dtype=np.int64)
        return self.batch(np.arange(len(orders)), ptr, items, identity)

    def item_lengths(self, orders: Sequence[Sequence[Sequence[int]]]) -> np.ndarray:
        """Return the route length of each order, an order being items and an item its slots.

        ``[[[3, 40], [7]]]`` is one order of two items: the first may be picked
        at slot 3 or slot 40 (two facings), the second at slot 7.
        """
        groups: list[tuple[int, ...]] = []
        index: dict[tuple[int, ...], int] = {}
        coded = []
        for o in orders:
            row = []
            for item in o:
                key = tuple(sorted(dict.fromkeys(int(j) for j in item)))
                if not key:
                    raise ValueError('an item needs at least one slot')
                if key[0] < 0 or key[-1] >= self.n_slots:
                    raise ValueError(f'slot index out of range [0, {self.n_slots})')
                if key not in index:
                    index[key] = len(groups)
                    groups.append(key)
                row.append(index[key])
            coded.append(row)
        depth = max((len(g) for g in groups), default=1)
        table = np.full((max(1, len(groups)), depth), -1, dtype=np.int64)
        for i, g in enumerate(groups):
            table[i, :len(g)] = g
        ptr, items = csr_orders(coded)
        return self.batch(np.arange(len(orders)), ptr, items, table)

    def n_heuristic(self, orders: Sequence[Sequence[int]]) -> int:
        """Return how many of ``orders`` (slot indices) use the nearest-neighbour fallback."""
        return int(sum(len(set(int(j) for j in o)) > self.exact_max for o in orders))


def csr_orders(orders: Sequence[Sequence[int]]) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(ptr, items)``: the orders as one CSR table of int64 indices."""
    sizes = np.array([len(o) for o in orders], dtype=np.int64)
    ptr = np.zeros(len(orders) + 1, dtype=np.int64)
    np.cumsum(sizes, out=ptr[1:])
    items = (np.concatenate([np.asarray(o, dtype=np.int64) for o in orders])
             if len(orders) and ptr[-1] else np.zeros(0, dtype=np.int64))
    return ptr, items
