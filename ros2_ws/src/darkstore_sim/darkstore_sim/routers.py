# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Picker routing on the store grid: the exact optimum and the classic heuristics.

Every router takes ``(store, items, start, return_to=None)`` and returns a
:class:`Route`: the walk as cells and moves, the order in which the items are
visited and the pick face used for each. ``items`` holds, per item, the pick
face cells of its slot (``store.slots[i].faces``); an item is picked when the
robot stands on any one of them (the :class:`~darkstore_sim.twin.Twin` rule).
A SKU with several facings is one item whose faces are those of all its slots
(:meth:`darkstore_sim.layout.Layout.pick_items`): the exact and nearest-neighbour
routers pick it at the nearest one, and :func:`resolve_pick_list` says which
slot each SKU of a pick-list is picked from.
With ``return_to`` set, the walk ends there after the last pick; otherwise it
ends on the face of the last item. Walking distances and paths come from
:class:`~darkstore_sim.store.Store` only.

Routers
-------
``optimal``
    Held-Karp dynamic programming over visit orders *and* pick-face choices,
    vectorised with numpy over all subsets of one size at a time. Exact; up
    to :data:`MAX_EXACT_ITEMS` items (12 items take a few milliseconds).
``nearest``
    Nearest neighbour: always walk to the nearest face of an unvisited item.
``sshape``, ``largest_gap``, ``return``
    The classic aisle policies of the order-picking literature (Hall 1993;
    Roodbergen and de Koster 2001), adapted to the grid as follows.

Aisle adaptation
----------------
The aisle structure is read off the grid, so it fits every
``Store.standard(rows, cols, cross_aisle_every)`` store. A *cross aisle* is a
row that is walkable across the whole width (the front row 0, the rear row and
every cross-aisle row). Consecutive cross aisles bound a *block*; an *aisle* of
a block is a column walkable over all the block's rows (in the standard store
the columns ``c % 3 == 0``); one aisle within one block is a *segment*. Each
item is served from its face inside a segment (every standard slot has exactly
one such face; faces on a cross aisle are not used by these policies).

Blocks holding picks are visited one after another; each block is worked as
a single-block warehouse whose *front* is the cross aisle the robot is nearer
to when it gets there, and the sweep across the aisles alternates direction
from block to block. Within a block:

* **S-shape** traverses every segment with picks completely, alternating
  front-to-back and back-to-front.
* **Largest gap** traverses the first and the last segment with picks
  completely; every segment between is entered from the front up to the pick
  before its largest gap and from the back down to the pick after it (the gap
  measured between consecutive picks and between each end pick and its cross
  aisle). A block with a single picking segment is walked from the front
  through its picks.
* **Return** enters each segment with picks from the front, walks to the
  deepest pick and comes back to the front.

The policy fixes a list of waypoints (picks and segment ends); the walk joins
them with shortest paths (:meth:`Store.path`), so it is always a valid walk.
The walk to the next block, from the last pick home, and from the start to the
first pick are shortest paths: the final segment is therefore never walked to
its end for nothing (this includes the classic "return in the last aisle when
the number of picking aisles is odd"). Without ``return_to`` the walk stops at
the last pick. Each policy is evaluated for both sweep directions and both
block orders (front-to-back and back-to-front) and the shortest walk is kept;
with a central depot this is the usual convention.
"""

from __future__ import annotations

from dataclasses import dataclass
import itertools
from typing import Any, Callable, Sequence

import numpy as np

from darkstore_sim.store import Cell, Direction, Store

MAX_EXACT_ITEMS = 16
"""Largest pick-list the exact router accepts (memory grows as ``2**n``)."""

Items = Sequence[Sequence[Cell]]


@dataclass
class Route:
    """A picker walk.

    Attributes:
        cells: the cells walked, ``start`` first; consecutive cells are neighbours.
        moves: the moves that walk ``cells`` (``len(cells) - 1`` of them).
        length: number of moves, ``len(moves)``.
        visit_order: item indices in the order the route serves them.
        faces: the pick face used for each item of ``visit_order``.
    """

    cells: list[Cell]
    moves: list[Direction]
    length: int
    visit_order: list[int]
    faces: list[Cell]


# --------------------------------------------------------------------- checks
def _cell(store: Store, cell: Sequence[int], what: str) -> Cell:
    if len(cell) != 2:
        raise ValueError(f'{what} must be a (row, col) cell, got {cell!r}')
    out = (int(cell[0]), int(cell[1]))
    if not store.is_walkable(out):
        raise ValueError(f'{what} {out} is not a walkable cell of {store!r}')
    return out


def _check_items(store: Store, items: Items) -> list[list[Cell]]:
    out = []
    for i, faces in enumerate(items):
        cells = [_cell(store, f, f'pick face of item {i}') for f in faces]
        if not cells:
            raise ValueError(f'item {i} has no pick face')
        out.append(list(dict.fromkeys(cells)))
    return out


def _build_route(store: Store, start: Cell, waypoints: Sequence[tuple[Cell, int | None]],
                 return_to: Cell | None) -> Route:
    """Join waypoints (cell, item index or ``None``) with shortest paths."""
    cells = [start]
    order: list[int] = []
    faces: list[Cell] = []
    points = list(waypoints)
    if return_to is not None:
        points.append((return_to, None))
    for cell, item in points:
        if cell != cells[-1]:
            cells.extend(store.path(cells[-1], cell)[1:])
        if item is not None:
            order.append(item)
            faces.append(cell)
    moves = Store.directions(cells)
    return Route(cells, moves, len(moves), order, faces)


# ---------------------------------------------------------------- Held-Karp
class _Nodes:
    """The (item, face) nodes of a pick-list with their distance tables."""

    def __init__(self, store: Store, items: list[list[Cell]]) -> None:
        self.cells = [f for faces in items for f in faces]
        self.item = np.array([i for i, faces in enumerate(items) for _ in faces], dtype=np.int64)
        self.index = np.array([store.cell_index(c) for c in self.cells], dtype=np.int64)
        self.n = len(items)
        dm = store.distance_matrix
        self.dist = dm[np.ix_(self.index, self.index)].astype(np.int64)

    def from_cell(self, store: Store, cell: Cell) -> np.ndarray:
        """Distance from ``cell`` to every node."""
        return store.distance_matrix[store.cell_index(cell), self.index].astype(np.int64)


def _held_karp(nodes: _Nodes, init: np.ndarray,
               keep_parent: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """Exact DP over subsets of items and face choices.

    ``cost[S, v]`` is the least cost of a walk that serves exactly the items
    of the bit set ``S`` and ends on node ``v`` (whose item is in ``S``); a
    walk that first serves node ``v`` costs ``init[v]``. Entries with
    ``v``'s item outside ``S`` are a large sentinel. ``parent[S, v]`` is the
    node served before ``v`` (-1 for the first). Subsets of one size are
    processed together, so the inner work is one numpy reduction per size.
    """
    n, m = nodes.n, len(nodes.cells)
    full = 1 << n
    big = np.iinfo(np.int64).max // 4
    cost = np.full((full, m), big, dtype=np.int64)
    parent = np.full((full, m), -1, dtype=np.int16) if keep_parent else None
    bit = (1 << nodes.item).astype(np.int64)
    cost[bit, np.arange(m)] = init
    subsets = np.arange(full, dtype=np.int64)
    popcount = np.zeros(full, dtype=np.int64)
    for i in range(n):
        popcount += (subsets >> i) & 1
    dist = nodes.dist
    chunk = max(1, (1 << 21) // (m * m))  # bounds the (subsets, m, m) temporary
    for size in range(2, n + 1):
        whole = subsets[popcount == size]
        for lo in range(0, len(whole), chunk):
            layer = whole[lo:lo + chunk]
            # member[s, w]: node w's item belongs to subset layer[s]
            member = (layer[:, None] & bit[None, :]) != 0
            prev = np.where(member, layer[:, None] ^ bit[None, :], 0)  # subset before w
            # cand[s, w, v] = cost[prev(s, w), v] + dist[v, w]
            cand = cost[prev] + dist.T[None, :, :]
            best = cand.argmin(axis=2)
            value = np.take_along_axis(cand, best[:, :, None], axis=2)[:, :, 0]
            cost[layer] = np.where(member, value, big)
            if parent is not None:
                parent[layer] = np.where(member, best, -1)
    return cost, parent


def _limit(n: int) -> None:
    if n > MAX_EXACT_ITEMS:
        raise ValueError(f'the exact router takes at most {MAX_EXACT_ITEMS} items, got {n}')


def optimal_route(store: Store, items: Items, start: Cell,
                  return_to: Cell | None = None) -> Route:
    """Return a shortest walk from ``start`` serving every item (exact Held-Karp).

    Minimises over the visit order and the pick face used for each item; with
    ``return_to`` the walk ends there. Raises ``ValueError`` for more than
    :data:`MAX_EXACT_ITEMS` items, an item without faces or a cell that is
    not walkable.
    """
    start = _cell(store, start, 'start')
    ret = None if return_to is None else _cell(store, return_to, 'return_to')
    checked = _check_items(store, items)
    _limit(len(checked))
    if not checked:
        return _build_route(store, start, [], ret)
    nodes = _Nodes(store, checked)
    cost, parent = _held_karp(nodes, nodes.from_cell(store, start), keep_parent=True)
    full = (1 << nodes.n) - 1
    total = cost[full] + (0 if ret is None else nodes.from_cell(store, ret))
    v = int(total.argmin())
    seq = []
    subset = full
    while v >= 0:
        seq.append(v)
        prev = int(parent[subset, v])
        subset ^= 1 << int(nodes.item[v])
        v = prev
    seq.reverse()
    waypoints = [(nodes.cells[v], int(nodes.item[v])) for v in seq]
    return _build_route(store, start, waypoints, ret)


def optimal_length(store: Store, items: Items, start: Cell,
                   return_to: Cell | None = None) -> int:
    """Return the length of :func:`optimal_route` without building the walk."""
    start = _cell(store, start, 'start')
    ret = None if return_to is None else _cell(store, return_to, 'return_to')
    checked = _check_items(store, items)
    _limit(len(checked))
    if not checked:
        return 0 if ret is None else store.distance(start, ret)
    nodes = _Nodes(store, checked)
    cost, _ = _held_karp(nodes, nodes.from_cell(store, start), keep_parent=False)
    tail = 0 if ret is None else nodes.from_cell(store, ret)
    return int((cost[(1 << nodes.n) - 1] + tail).min())


class DistanceToGo:
    """Exact remaining route length from any cell for any set of unpicked items.

    One Held-Karp table per pick-list answers ``to_go(cell, remaining)`` in
    microseconds: by symmetry of walking distances, a shortest walk from
    ``cell`` serving the items of ``remaining`` (and then going to
    ``return_to``) is the reverse of a walk that starts at ``return_to`` (or
    anywhere, at no cost, without a return), serves ``remaining`` and ends in
    ``cell``. The environment uses it for potential-based reward shaping.

    Args:
        store: the geometry.
        items: pick faces per item, as for the routers.
        return_to: where the walk must end, or ``None``.
    """

    def __init__(self, store: Store, items: Items, return_to: Cell | None = None) -> None:
        self.store = store
        self.return_to = None if return_to is None else _cell(store, return_to, 'return_to')
        checked = _check_items(store, items)
        _limit(len(checked))
        self.n = len(checked)
        if checked:
            self._nodes = _Nodes(store, checked)
            init = (np.zeros(len(self._nodes.cells), dtype=np.int64) if self.return_to is None
                    else self._nodes.from_cell(store, self.return_to))
            self._cost, _ = _held_karp(self._nodes, init, keep_parent=False)
            dm = store.distance_matrix
            self._node_to_cell = dm[self._nodes.index].astype(np.int64)  # (nodes, cells)

    def to_go(self, cell: Cell, remaining: Sequence[bool] | int) -> int:
        """Return the shortest walk length from ``cell`` serving ``remaining``.

        ``remaining`` is a bool per item (True = still to pick) or a bit mask.
        """
        if isinstance(remaining, (int, np.integer)):
            mask = int(remaining)
        else:
            if len(remaining) != self.n:
                raise ValueError(f'remaining has {len(remaining)} flags for {self.n} items')
            mask = sum(1 << i for i, r in enumerate(remaining) if r)
        if not 0 <= mask < (1 << self.n):
            raise ValueError(f'remaining mask {mask} is out of range for {self.n} items')
        col = self.store.cell_index(cell)
        if mask == 0:
            return 0 if self.return_to is None else int(
                self.store.distance_matrix[col, self.store.cell_index(self.return_to)])
        return int((self._cost[mask] + self._node_to_cell[:, col]).min())


# ------------------------------------------------------------ nearest neighbour
def nearest_neighbour_route(store: Store, items: Items, start: Cell,
                            return_to: Cell | None = None) -> Route:
    """Return the nearest-neighbour walk: always on to the nearest face of an unserved item.

    Ties go to the lower item index, then to the first face.
    """
    start = _cell(store, start, 'start')
    ret = None if return_to is None else _cell(store, return_to, 'return_to')
    checked = _check_items(store, items)
    dm = store.distance_matrix
    face_idx = [[store.cell_index(f) for f in faces] for faces in checked]
    here = start
    left = set(range(len(checked)))
    waypoints: list[tuple[Cell, int | None]] = []
    while left:
        row = dm[store.cell_index(here)]
        best = min(((int(row[fi]), i, k) for i in sorted(left)
                    for k, fi in enumerate(face_idx[i])))
        _, i, k = best
        here = checked[i][k]
        waypoints.append((here, i))
        left.remove(i)
    return _build_route(store, start, waypoints, ret)


# -------------------------------------------------------------- aisle policies
@dataclass(frozen=True)
class AisleStructure:
    """The aisles of a store grid, as read by :func:`aisle_structure`.

    Attributes:
        cross_rows: rows walkable over the whole width, ascending.
        blocks: per block, ``(front_row, back_row, aisle_columns)``: the two
            cross aisles bounding it and the columns walkable between them.
    """

    cross_rows: tuple[int, ...]
    blocks: tuple[tuple[int, int, tuple[int, ...]], ...]

    def segment_of(self, cell: Cell) -> tuple[int, int] | None:
        """Return ``(block, column)`` of the segment holding ``cell``, or ``None``."""
        r, c = cell
        for b, (top, bottom, cols) in enumerate(self.blocks):
            if top < r < bottom and c in cols:
                return (b, c)
        return None


def aisle_structure(store: Store) -> AisleStructure:
    """Read cross aisles, blocks and aisle columns off the grid.

    Raises ``ValueError`` when the grid has fewer than two cross aisles (it is
    not an aisle layout the heuristics understand).
    """
    walk = store.walkable
    cross = tuple(int(r) for r in np.flatnonzero(walk.all(axis=1)))
    if len(cross) < 2:
        raise ValueError(f'{store!r} has {len(cross)} full-width cross aisle(s); the aisle '
                         'heuristics need at least a front and a rear one')
    blocks = []
    for top, bottom in zip(cross, cross[1:]):
        if bottom - top < 2:
            continue
        cols = tuple(int(c) for c in np.flatnonzero(walk[top + 1:bottom].all(axis=0)))
        blocks.append((top, bottom, cols))
    return AisleStructure(cross, tuple(blocks))


def _segment_picks(store: Store, items: list[list[Cell]],
                   aisles: AisleStructure) -> dict[tuple[int, int], list[tuple[int, int]]]:
    """Map segment ``(block, column)`` → ``[(row, item), ...]`` of the picks served there."""
    out: dict[tuple[int, int], list[tuple[int, int]]] = {}
    for i, faces in enumerate(items):
        seg = next(((aisles.segment_of(f), f) for f in faces
                    if aisles.segment_of(f) is not None), None)
        if seg is None:
            raise ValueError(f'item {i} (faces {faces}) has no pick face inside an aisle; '
                             'the aisle heuristics cannot serve it')
        (block, col), face = seg
        out.setdefault((block, col), []).append((face[0], i))
    for picks in out.values():
        picks.sort()
    return out


Policy = Callable[[int, int, list[int], dict[int, list[tuple[int, int]]]],
                  list[tuple[Cell, int | None]]]
"""A block policy: ``(front_row, back_row, columns in sweep order, picks per column)``
→ waypoints; picks are ``(row, item)``."""


def _along(picks: list[tuple[int, int]], col: int, front: int, back: int
           ) -> list[tuple[Cell, int | None]]:
    """Order the picks of one segment from the ``front`` row towards the ``back`` row."""
    ordered = sorted(picks, key=lambda p: abs(p[0] - front))
    return [((r, col), i) for r, i in ordered]


def _sshape_block(front: int, back: int, cols: list[int],
                  picks: dict[int, list[tuple[int, int]]]) -> list[tuple[Cell, int | None]]:
    out: list[tuple[Cell, int | None]] = []
    here, there = front, back
    for col in cols:
        out.extend(_along(picks[col], col, here, there))
        out.append(((there, col), None))
        here, there = there, here
    return out


def _return_block(front: int, back: int, cols: list[int],
                  picks: dict[int, list[tuple[int, int]]]) -> list[tuple[Cell, int | None]]:
    out: list[tuple[Cell, int | None]] = []
    for col in cols:
        out.extend(_along(picks[col], col, front, back))
        out.append(((front, col), None))
    return out


def _largest_gap_split(rows: list[int], front: int, back: int) -> int:
    """Return how many picks (ordered from the front) are served from the front."""
    ordered = sorted(rows, key=lambda r: abs(r - front))
    stops = [front] + ordered + [back]
    gaps = [abs(b - a) for a, b in zip(stops, stops[1:])]
    return int(np.argmax(gaps))  # gap k lies after the k-th pick from the front


def _largest_gap_block(front: int, back: int, cols: list[int],
                       picks: dict[int, list[tuple[int, int]]]) -> list[tuple[Cell, int | None]]:
    if len(cols) == 1:
        return _along(picks[cols[0]], cols[0], front, back)
    first, middle, last = cols[0], cols[1:-1], cols[-1]
    out = _along(picks[first], first, front, back) + [((back, first), None)]
    split = {}
    for col in middle:
        ordered = sorted(picks[col], key=lambda p: abs(p[0] - front))
        k = _largest_gap_split([r for r, _ in ordered], front, back)
        split[col] = (ordered[:k], ordered[k:])
    for col in middle:
        from_back = split[col][1]
        if from_back:
            out.extend(_along(from_back, col, back, front))
            out.append(((back, col), None))
    out.extend(_along(picks[last], last, back, front))
    out.append(((front, last), None))
    for col in reversed(middle):
        from_front = split[col][0]
        if from_front:
            out.extend(_along(from_front, col, front, back))
            out.append(((front, col), None))
    return out


def _aisle_route(policy: Policy, store: Store, items: Items, start: Cell,
                 return_to: Cell | None) -> Route:
    start = _cell(store, start, 'start')
    ret = None if return_to is None else _cell(store, return_to, 'return_to')
    checked = _check_items(store, items)
    if not checked:
        return _build_route(store, start, [], ret)
    aisles = aisle_structure(store)
    segments = _segment_picks(store, checked, aisles)
    blocks = sorted({b for b, _ in segments})
    best: Route | None = None
    for block_order, first_sweep in itertools.product((1, -1), (1, -1)):
        waypoints: list[tuple[Cell, int | None]] = []
        here_row = start[0]
        sweep = first_sweep
        for b in blocks[::block_order]:
            top, bottom, _ = aisles.blocks[b]
            front, back = (top, bottom) if abs(here_row - top) <= abs(here_row - bottom) \
                else (bottom, top)
            cols = sorted((c for bb, c in segments if bb == b), key=lambda c: sweep * c)
            block_points = policy(front, back, cols, {c: segments[(b, c)] for c in cols})
            waypoints.extend(block_points)
            here_row = block_points[-1][0][0]
            sweep = -sweep
        if ret is None:
            while waypoints and waypoints[-1][1] is None:
                waypoints.pop()
        route = _build_route(store, start, waypoints, ret)
        if best is None or route.length < best.length:
            best = route
    return best


def s_shape_route(store: Store, items: Items, start: Cell,
                  return_to: Cell | None = None) -> Route:
    """Return the S-shape (traversal) walk; see the module docstring for the grid adaptation."""
    return _aisle_route(_sshape_block, store, items, start, return_to)


def largest_gap_route(store: Store, items: Items, start: Cell,
                      return_to: Cell | None = None) -> Route:
    """Return the largest-gap walk; see the module docstring for the grid adaptation."""
    return _aisle_route(_largest_gap_block, store, items, start, return_to)


def return_route(store: Store, items: Items, start: Cell,
                 return_to: Cell | None = None) -> Route:
    """Return the return-policy walk: each picking aisle entered from the front and left there."""
    return _aisle_route(_return_block, store, items, start, return_to)


Router = Callable[..., Route]

ROUTERS: dict[str, Router] = {
    'optimal': optimal_route,
    'nearest': nearest_neighbour_route,
    'sshape': s_shape_route,
    'largest_gap': largest_gap_route,
    'return': return_route,
}
"""Router name → function ``(store, items, start, return_to=None) -> Route``."""


@dataclass
class PickPlan:
    """A pick-list of SKUs resolved on a layout.

    Attributes:
        route: the walk (:class:`Route`; its ``visit_order`` indexes the pick-list).
        slots: per SKU of the pick-list (pick-list order), the slot it is picked
            from: with several facings, the one whose face the route uses.
    """

    route: Route
    slots: list[int]


def resolve_pick_list(layout: Any, skus: Sequence[int], start: Cell,
                      return_to: Cell | None = None, router: str = 'optimal') -> PickPlan:
    """Route a pick-list of SKUs on ``layout`` and say which facing serves each SKU.

    ``layout`` is a :class:`darkstore_sim.layout.Layout`. Every SKU is one item
    with the faces of all its slots, so the exact router (default) picks it at
    the facing that makes the whole walk shortest. Raises ``ValueError`` for an
    unknown router, a SKU listed twice or not stored (``LayoutError``), or a
    start / end cell that is not walkable.
    """
    if router not in ROUTERS:
        raise ValueError(f'unknown router {router!r}, expected one of {", ".join(ROUTERS)}')
    skus = [int(s) for s in skus]
    if len(set(skus)) != len(skus):
        raise ValueError('a pick-list lists a SKU twice')
    items = layout.pick_items(skus)
    route = ROUTERS[router](layout.store, items, start, return_to)
    slots = [-1] * len(skus)
    for i, face in zip(route.visit_order, route.faces):
        slots[i] = layout.slot_of_face(skus[i], face)
    return PickPlan(route, slots)
