# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The store geometry: grid, cell types, shelf slots, pick faces, walking distances.

This module is the one home of the store's geometry. Slotting, the digital twin,
the routers, the Gymnasium environment, the picker and the bag analysis all use
it; none of them computes a distance or a collision of its own.

Coordinates
-----------
A cell is ``(row, col)``: ``row`` grows downwards from 0 at the front aisle,
``col`` grows to the right from 0. Every module of darkstore uses this order.
Where a ROS message needs metric ``x, y`` (``geometry_msgs/Pose``,
``nav_msgs/OccupancyGrid``), the conversion is ``x = col``, ``y = row`` in cells
(see :func:`cell_to_xy`), done only in the node modules.

Packing station
---------------
Pick-lists of a fleet end with a drop-off at a *station cell*
(:attr:`Store.stations`): the depot is always one, and the grid may mark more
(:attr:`CellType.STATION`, ``'S'``), walkable cells along the front aisle by
default (``Store.standard(stations=3)`` puts the depot and its two front-aisle
neighbours). A single-robot store file of schema version 1 has the depot as its
only station.

Moves
-----
The robot moves one cell per step in one of four :class:`Direction` s (or
waits). A move into a shelf or off the grid leaves the robot where it is and is
a *collision* (:meth:`Store.step`). This rule is shared by the environment and
the sim node.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from functools import cached_property
from typing import Iterable, Sequence

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

Cell = tuple[int, int]
"""A grid cell as ``(row, col)``."""

UNREACHABLE = -1
"""Distance value for a pair of cells with no walkable path between them."""


class CellType(IntEnum):
    """What a grid cell holds. Values match ``darkstore_msgs/Layout`` constants."""

    FLOOR = 0
    SHELF = 1
    DEPOT = 2
    STATION = 3


CELL_CHARS = {CellType.FLOOR: '.', CellType.SHELF: '#', CellType.DEPOT: 'D',
              CellType.STATION: 'S'}
"""One character per cell type, as written in ``layout.json`` grid rows."""

CHAR_CELLS = {ch: ct for ct, ch in CELL_CHARS.items()}


class Direction(IntEnum):
    """Robot commands. Values match ``darkstore_msgs/Move`` constants."""

    UP = 0
    RIGHT = 1
    DOWN = 2
    LEFT = 3
    WAIT = 4


DELTAS: dict[Direction, Cell] = {
    Direction.UP: (-1, 0),
    Direction.RIGHT: (0, 1),
    Direction.DOWN: (1, 0),
    Direction.LEFT: (0, -1),
    Direction.WAIT: (0, 0),
}
"""Cell offset of each direction, in ``(row, col)``."""

MOVE_DIRECTIONS = (Direction.UP, Direction.RIGHT, Direction.DOWN, Direction.LEFT)


class StoreGeometryError(ValueError):
    """A grid that cannot be a store: bad cells, no depot, unreachable slots or floor.

    Also a station cell off the grid or on a shelf.
    """


@dataclass(frozen=True)
class Slot:
    """One shelf slot: a shelf cell and the walkable cells a robot picks it from.

    Attributes:
        index: position of the slot in :attr:`Store.slots` (row-major order).
        cell: the shelf cell ``(row, col)``.
        faces: the walkable 4-neighbours of ``cell`` (its pick faces), sorted.
    """

    index: int
    cell: Cell
    faces: tuple[Cell, ...]


def cell_to_xy(cell: Cell, resolution: float = 1.0) -> tuple[float, float]:
    """Return the metric centre ``(x, y)`` of a cell: ``x`` along columns, ``y`` along rows."""
    row, col = cell
    return ((col + 0.5) * resolution, (row + 0.5) * resolution)


class Store:
    """An immutable store grid with its slots, pick faces and walking distances.

    Args:
        grid: 2-D integer array of :class:`CellType` values, shape ``(rows, cols)``.
        depot: the depot cell; it is marked :attr:`CellType.DEPOT` in the grid.
        stations: extra packing-station cells, marked :attr:`CellType.STATION`
            in the grid (cells the grid already marks as stations are kept).
            The depot is always a station cell.

    Every shelf cell is a slot. Raises :class:`StoreGeometryError` when the grid
    has unknown cell values, the depot or a station cell is off the grid or on a
    shelf, a slot has no pick face, or some walkable cell cannot be reached from
    the depot.
    """

    def __init__(self, grid: np.ndarray | Sequence[Sequence[int]], depot: Cell,
                 stations: Iterable[Cell] = ()) -> None:
        arr = np.array(grid, dtype=np.int8)
        if arr.ndim != 2 or arr.shape[0] < 1 or arr.shape[1] < 1:
            raise StoreGeometryError(f'grid must be a non-empty 2-D array, got shape {arr.shape}')
        bad = ~np.isin(arr, [int(c) for c in CellType])
        if bad.any():
            r, c = map(int, np.argwhere(bad)[0])
            raise StoreGeometryError(f'unknown cell value {int(arr[r, c])} at ({r}, {c})')
        depot = (int(depot[0]), int(depot[1]))
        if not self._inside(arr.shape, depot):
            raise StoreGeometryError(
                f'depot {depot} is off the {arr.shape[0]}x{arr.shape[1]} grid')
        if arr[depot] == CellType.SHELF:
            raise StoreGeometryError(f'depot {depot} is on a shelf cell')
        others = np.argwhere(arr == CellType.DEPOT)
        for r, c in others:
            if (int(r), int(c)) != depot:
                raise StoreGeometryError(
                    f'grid marks a second depot at ({int(r)}, {int(c)}); depot is {depot}')
        for cell in stations:
            cell = (int(cell[0]), int(cell[1]))
            if not self._inside(arr.shape, cell):
                raise StoreGeometryError(
                    f'station cell {cell} is off the {arr.shape[0]}x{arr.shape[1]} grid')
            if arr[cell] == CellType.SHELF:
                raise StoreGeometryError(
                    f'station cell {cell} is on a shelf: a station must be walkable')
            if cell != depot:
                arr[cell] = CellType.STATION
        arr[depot] = CellType.DEPOT
        arr.setflags(write=False)
        self.grid: np.ndarray = arr
        self.depot: Cell = depot
        self.rows, self.cols = (int(s) for s in arr.shape)
        self.walkable: np.ndarray = arr != CellType.SHELF
        self.walkable.setflags(write=False)
        self._cells: list[Cell] = [(int(r), int(c)) for r, c in np.argwhere(self.walkable)]
        self._index: dict[Cell, int] = {cell: i for i, cell in enumerate(self._cells)}
        self.slots: tuple[Slot, ...] = self._build_slots()
        self.stations: tuple[Cell, ...] = tuple(sorted(
            [depot] + [(int(r), int(c)) for r, c in np.argwhere(arr == CellType.STATION)]))
        """Packing-station cells (the depot included), sorted."""
        self._check_reachable()

    # ------------------------------------------------------------------ build
    @staticmethod
    def _inside(shape: tuple[int, ...], cell: Cell) -> bool:
        return 0 <= cell[0] < shape[0] and 0 <= cell[1] < shape[1]

    def inside(self, cell: Cell) -> bool:
        """Return whether ``cell`` lies on the grid."""
        return self._inside(self.grid.shape, cell)

    def is_walkable(self, cell: Cell) -> bool:
        """Return whether a robot may stand on ``cell`` (floor, depot or station, on the grid)."""
        return self.inside(cell) and bool(self.walkable[cell])

    def neighbours(self, cell: Cell) -> list[Cell]:
        """Return the walkable 4-neighbours of ``cell`` in :data:`MOVE_DIRECTIONS` order."""
        out = []
        for d in MOVE_DIRECTIONS:
            dr, dc = DELTAS[d]
            nxt = (cell[0] + dr, cell[1] + dc)
            if self.is_walkable(nxt):
                out.append(nxt)
        return out

    def _build_slots(self) -> tuple[Slot, ...]:
        slots = []
        for r, c in np.argwhere(self.grid == CellType.SHELF):
            cell = (int(r), int(c))
            faces = tuple(sorted(self.neighbours(cell)))
            if not faces:
                raise StoreGeometryError(f'shelf slot {cell} has no walkable pick face')
            slots.append(Slot(len(slots), cell, faces))
        return tuple(slots)

    def _check_reachable(self) -> None:
        from_depot = self.distances_from(self.depot)
        for cell in self._cells:
            if from_depot[self._index[cell]] == UNREACHABLE:
                kind = 'a pick face' if any(cell in s.faces for s in self.slots) else 'floor'
                raise StoreGeometryError(
                    f'cell {cell} ({kind}) cannot be reached from the depot {self.depot}')

    # ------------------------------------------------------------- geometry
    @property
    def shape(self) -> tuple[int, int]:
        """Grid shape ``(rows, cols)``."""
        return (self.rows, self.cols)

    @property
    def walkable_cells(self) -> list[Cell]:
        """Every walkable cell, row-major; position ``i`` is row/column ``i`` of the matrix."""
        return list(self._cells)

    def cell_index(self, cell: Cell) -> int:
        """Return the row of ``cell`` in :attr:`distance_matrix`; ``KeyError`` if not walkable."""
        return self._index[(int(cell[0]), int(cell[1]))]

    def slot_at(self, cell: Cell) -> Slot | None:
        """Return the slot on shelf ``cell``, or ``None``."""
        return self._slot_by_cell.get((int(cell[0]), int(cell[1])))

    @cached_property
    def _slot_by_cell(self) -> dict[Cell, Slot]:
        return {s.cell: s for s in self.slots}

    def step(self, cell: Cell, direction: Direction | int) -> tuple[Cell, bool]:
        """Apply one move: the collision rule of the whole project.

        Returns ``(new_cell, collided)``. Moving into a shelf or off the grid
        keeps the robot on ``cell`` and reports a collision; ``WAIT`` never
        collides. Raises ``ValueError`` for a value that is not a direction.
        """
        d = Direction(int(direction))
        dr, dc = DELTAS[d]
        nxt = (cell[0] + dr, cell[1] + dc)
        if self.is_walkable(nxt):
            return nxt, False
        return cell, True

    # ------------------------------------------------------------ distances
    @cached_property
    def _graph(self) -> csr_matrix:
        rows, cols = [], []
        for i, cell in enumerate(self._cells):
            for nb in self.neighbours(cell):
                rows.append(i)
                cols.append(self._index[nb])
        n = len(self._cells)
        return csr_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(n, n))

    @cached_property
    def distance_matrix(self) -> np.ndarray:
        """All-pairs walking distances (steps) between walkable cells, computed once.

        Entry ``[i, j]`` is the distance from ``walkable_cells[i]`` to
        ``walkable_cells[j]``, or :data:`UNREACHABLE`. Breadth-first search
        (``scipy.sparse.csgraph.shortest_path``, unweighted) from every cell.
        """
        d = shortest_path(self._graph, method='D', unweighted=True, directed=False)
        out = np.where(np.isinf(d), UNREACHABLE, d).astype(np.int32)
        out.setflags(write=False)
        return out

    def distances_from(self, cell: Cell) -> np.ndarray:
        """Return the distance from ``cell`` to every walkable cell (a row of the matrix)."""
        if 'distance_matrix' in self.__dict__:
            return self.distance_matrix[self.cell_index(cell)]
        d = shortest_path(self._graph, method='D', unweighted=True, directed=False,
                          indices=self.cell_index(cell))
        return np.where(np.isinf(d), UNREACHABLE, d).astype(np.int32)

    def distance(self, a: Cell, b: Cell) -> int:
        """Return the walking distance in steps between two walkable cells."""
        return int(self.distance_matrix[self.cell_index(a), self.cell_index(b)])

    def distance_grid(self, cell: Cell) -> np.ndarray:
        """Return a ``(rows, cols)`` array of distances from ``cell``; shelves are -1."""
        out = np.full(self.shape, UNREACHABLE, dtype=np.int32)
        d = self.distances_from(cell)
        for i, c in enumerate(self._cells):
            out[c] = d[i]
        return out

    @cached_property
    def slot_depot_distance(self) -> np.ndarray:
        """Distance from the depot to the nearest pick face of each slot, shape ``(n_slots,)``."""
        return self.cell_slot_distance[self.cell_index(self.depot)].astype(np.int32)

    @cached_property
    def slot_distance_matrix(self) -> np.ndarray:
        """Walking distance between slots (nearest faces), shape ``(n_slots, n_slots)``."""
        out = self.cell_slot_distance[self.face_index].min(axis=1)
        np.fill_diagonal(out, 0)
        out = out.astype(np.int32)
        out.setflags(write=False)
        return out

    @cached_property
    def face_index(self) -> np.ndarray:
        """Walkable-cell index of each slot's faces, shape ``(n_slots, max_faces)``.

        Slots with fewer faces repeat their first face, so a ``min`` over axis 1
        is a minimum over the real faces.
        """
        width = max((len(s.faces) for s in self.slots), default=1)
        out = np.array([[self._index[s.faces[min(k, len(s.faces) - 1)]] for k in range(width)]
                        for s in self.slots], dtype=np.int64).reshape(len(self.slots), width)
        out.setflags(write=False)
        return out

    @cached_property
    def cell_slot_distance(self) -> np.ndarray:
        """Distance from every walkable cell to each slot's nearest face, ``(cells, slots)``."""
        out = self.distance_matrix[:, self.face_index].min(axis=2)
        out.setflags(write=False)
        return out

    # ------------------------------------------------------------------ paths
    def path(self, start: Cell, goal: Cell) -> list[Cell]:
        """Return a shortest walkable path ``[start, …, goal]`` (ties: direction order)."""
        if self.distance(start, goal) == UNREACHABLE:
            raise StoreGeometryError(f'no walkable path from {start} to {goal}')
        to_goal = self.distance_matrix[:, self.cell_index(goal)]
        cell, out = start, [start]
        while cell != goal:
            here = to_goal[self._index[cell]]
            cell = next(nb for nb in self.neighbours(cell)
                        if to_goal[self._index[nb]] == here - 1)
            out.append(cell)
        return out

    @staticmethod
    def directions(path: Sequence[Cell]) -> list[Direction]:
        """Return the moves that walk ``path`` (consecutive cells must be 4-neighbours)."""
        inverse = {v: k for k, v in DELTAS.items() if k != Direction.WAIT}
        out = []
        for a, b in zip(path, path[1:]):
            delta = (b[0] - a[0], b[1] - a[1])
            if delta not in inverse:
                raise ValueError(f'cells {a} and {b} are not neighbours')
            out.append(inverse[delta])
        return out

    # --------------------------------------------------------------- serialise
    def grid_rows(self) -> list[str]:
        """Return the grid as text rows (``.`` floor, ``#`` shelf, ``D`` depot, ``S`` station)."""
        return [''.join(CELL_CHARS[CellType(v)] for v in row) for row in self.grid]

    @classmethod
    def from_rows(cls, rows: Iterable[str]) -> 'Store':
        """Build a store from text rows as written by :meth:`grid_rows`."""
        rows = list(rows)
        if not rows or any(len(r) != len(rows[0]) for r in rows):
            raise StoreGeometryError('grid rows must be non-empty and of equal length')
        try:
            grid = [[int(CHAR_CELLS[ch]) for ch in r] for r in rows]
        except KeyError as exc:
            raise StoreGeometryError(f'unknown grid character {exc.args[0]!r}') from None
        depots = [(r, c) for r, row in enumerate(grid) for c, v in enumerate(row)
                  if v == CellType.DEPOT]
        if len(depots) != 1:
            raise StoreGeometryError(f'grid must mark exactly one depot, found {len(depots)}')
        return cls(grid, depots[0])

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Store) and self.depot == other.depot
                and np.array_equal(self.grid, other.grid))

    def __hash__(self) -> int:
        return hash((self.depot, self.grid.tobytes(), self.shape))

    def __repr__(self) -> str:
        return f'Store({self.rows}x{self.cols}, depot={self.depot}, slots={len(self.slots)})'

    def __getstate__(self) -> dict:
        return {'grid': np.array(self.grid), 'depot': self.depot}  # stations are in the grid

    def __setstate__(self, state: dict) -> None:
        self.__init__(state['grid'], state['depot'])

    # ----------------------------------------------------------- generators
    @classmethod
    def standard(cls, rows: int = 13, cols: int = 13, depot: Cell | None = None,
                 cross_aisle_every: int = 0, stations: int = 3) -> 'Store':
        """Build the standard aisle layout (the paper's store by default).

        Shelves stand in back-to-back pairs of columns separated by one-cell
        aisles: column ``c`` is a shelf when ``c % 3 != 0`` (except a last
        column that would have no aisle beside it). Row 0 (the front
        aisle, with the depot) and the last row (the rear aisle) are floor.
        With ``cross_aisle_every = k > 0``, every ``(k + 1)``-th row is a cross
        aisle, so shelf runs are at most ``k`` long. ``stations`` station
        cells lie on the depot's row (the front aisle): the depot and its
        nearest walkable neighbours along the row, alternately left and right.
        The default 13 x 13 store has 88 slots, its depot at ``(0, 6)`` and
        stations at ``(0, 5)``, ``(0, 6)``, ``(0, 7)``.
        """
        if rows < 3 or cols < 3:
            raise StoreGeometryError(
                f'a standard store needs at least 3x3 cells, got {rows}x{cols}')
        if cross_aisle_every < 0:
            raise StoreGeometryError('cross_aisle_every must be >= 0')
        grid = np.zeros((rows, cols), dtype=np.int8)
        for r in range(1, rows - 1):
            if cross_aisle_every and r % (cross_aisle_every + 1) == 0:
                continue
            for c in range(cols):
                # A shelf column on the right edge would face only the wall: keep it floor.
                if c % 3 != 0 and not (c == cols - 1 and c % 3 == 2):
                    grid[r, c] = CellType.SHELF
        if depot is None:
            depot = (0, cols // 2)
        depot = (int(depot[0]), int(depot[1]))
        if stations < 1:
            raise StoreGeometryError(f'a store needs at least 1 station cell, got {stations}')
        row = depot[0]
        along = sorted((c for c in range(cols)
                        if 0 <= row < rows and grid[row, c] != CellType.SHELF and c != depot[1]),
                       key=lambda c: (abs(c - depot[1]), c))
        if stations - 1 > len(along):
            raise StoreGeometryError(
                f'{stations} station cells do not fit on row {row} '
                f'({len(along) + 1} walkable cells)')
        return cls(grid, depot, stations=[(row, c) for c in along[:stations - 1]])
