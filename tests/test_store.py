# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Unit tests of darkstore_sim.store: geometry, collisions, distances, paths, errors."""

from collections import deque
import pickle
import random

import numpy as np
import pytest

from darkstore_sim.store import (
    cell_to_xy,
    CellType,
    DELTAS,
    Direction,
    MOVE_DIRECTIONS,
    Store,
    StoreGeometryError,
    UNREACHABLE,
)

F, S, D = int(CellType.FLOOR), int(CellType.SHELF), int(CellType.DEPOT)
ORDER = [(-1, 0), (0, 1), (1, 0), (0, -1)]  # UP, RIGHT, DOWN, LEFT


# ------------------------------------------------------------ reference model
def walk_ok(grid, cell):
    r, c = cell
    return 0 <= r < len(grid) and 0 <= c < len(grid[0]) and grid[r][c] != S


def bfs(grid, start):
    """Distances from start over walkable cells (dict), computed independently."""
    dist = {start: 0}
    todo = deque([start])
    while todo:
        r, c = todo.popleft()
        for dr, dc in ORDER:
            nxt = (r + dr, c + dc)
            if walk_ok(grid, nxt) and nxt not in dist:
                dist[nxt] = dist[(r, c)] + 1
                todo.append(nxt)
    return dist


def reference_valid(grid, depot):
    """Whether a grid is a store: every walkable cell reachable, every shelf has a face."""
    cells = [(r, c) for r in range(len(grid)) for c in range(len(grid[0]))]
    walk = [x for x in cells if walk_ok(grid, x)]
    if not walk_ok(grid, depot):
        return False
    reach = bfs(grid, depot)
    if any(x not in reach for x in walk):
        return False
    for r, c in cells:
        if grid[r][c] == S and not any(walk_ok(grid, (r + dr, c + dc)) for dr, dc in ORDER):
            return False
    return True


def random_grids(n, seed, max_rows=6, max_cols=7, shelf_p=0.35):
    rng = random.Random(seed)
    for _ in range(n):
        rows, cols = rng.randint(1, max_rows), rng.randint(1, max_cols)
        grid = [[S if rng.random() < shelf_p else F for _ in range(cols)] for _ in range(rows)]
        floor = [(r, c) for r in range(rows) for c in range(cols) if grid[r][c] == F]
        if not floor:
            continue
        yield grid, rng.choice(floor)


def valid_random_stores(n, seed):
    out = []
    for grid, depot in random_grids(n, seed):
        if reference_valid(grid, depot):
            out.append((grid, depot, Store(grid, depot)))
    return out


RANDOM_STORES = valid_random_stores(400, seed=7)


def test_enough_random_stores_to_mean_something():
    assert len(RANDOM_STORES) >= 100
    assert sum(len(s.slots) for _, _, s in RANDOM_STORES) >= 300


# ---------------------------------------------------------------- standard
def test_standard_store_is_the_documented_13x13():
    store = Store.standard()
    assert store.shape == (13, 13)
    assert store.depot == (0, 6)
    assert len(store.slots) == 88
    rows = store.grid_rows()
    assert rows[0] == '.....SDS.....'
    assert store.stations == ((0, 5), (0, 6), (0, 7))
    assert rows[12] == '.............'
    for r in range(1, 12):
        assert rows[r] == '.##.##.##.##.'
    assert store.grid[0, 6] == CellType.DEPOT


def test_standard_right_edge_column_stays_floor_and_cross_aisles():
    store = Store.standard(rows=7, cols=6, cross_aisle_every=2, stations=1)
    assert store.grid_rows() == [
        '...D..',
        '.##.#.',
        '.##.#.',
        '......',
        '.##.#.',
        '.##.#.',
        '......',
    ]
    assert store.depot == (0, 3)
    assert len(store.slots) == 12


def test_standard_custom_depot_and_bad_arguments():
    assert Store.standard(depot=(12, 0)).depot == (12, 0)
    with pytest.raises(StoreGeometryError):
        Store.standard(rows=2, cols=5)
    with pytest.raises(StoreGeometryError):
        Store.standard(rows=5, cols=2)
    with pytest.raises(StoreGeometryError):
        Store.standard(cross_aisle_every=-1)
    with pytest.raises(StoreGeometryError, match='shelf'):
        Store.standard(depot=(1, 1))


# -------------------------------------------------------------------- step
def test_step_each_direction_and_collisions():
    store = Store.from_rows(['D..',
                             '.#.',
                             '...'])
    assert store.step((1, 0), Direction.UP) == ((0, 0), False)
    assert store.step((1, 0), Direction.DOWN) == ((2, 0), False)
    assert store.step((0, 1), Direction.RIGHT) == ((0, 2), False)
    assert store.step((0, 1), Direction.LEFT) == ((0, 0), False)
    # into the shelf
    assert store.step((1, 0), Direction.RIGHT) == ((1, 0), True)
    assert store.step((0, 1), Direction.DOWN) == ((0, 1), True)
    assert store.step((2, 1), Direction.UP) == ((2, 1), True)
    assert store.step((1, 2), Direction.LEFT) == ((1, 2), True)
    # off the grid on every side
    assert store.step((0, 0), Direction.UP) == ((0, 0), True)
    assert store.step((0, 0), Direction.LEFT) == ((0, 0), True)
    assert store.step((2, 2), Direction.DOWN) == ((2, 2), True)
    assert store.step((2, 2), Direction.RIGHT) == ((2, 2), True)
    # waiting never collides; plain ints are accepted
    assert store.step((0, 0), Direction.WAIT) == ((0, 0), False)
    assert store.step((0, 0), 2) == ((1, 0), False)


@pytest.mark.parametrize('bad', [5, -1, 99])
def test_step_rejects_non_directions(bad):
    store = Store.standard()
    with pytest.raises(ValueError):
        store.step(store.depot, bad)


def test_step_matches_reference_everywhere_on_random_stores():
    for grid, _, store in RANDOM_STORES[:60]:
        for r in range(-1, len(grid) + 1):
            for c in range(-1, len(grid[0]) + 1):
                if not walk_ok(grid, (r, c)):
                    continue
                for d in Direction:
                    dr, dc = DELTAS[d]
                    nxt = (r + dr, c + dc)
                    want = (nxt, False) if walk_ok(grid, nxt) else ((r, c), True)
                    assert store.step((r, c), d) == want


def test_direction_values_and_deltas():
    assert [int(d) for d in Direction] == [0, 1, 2, 3, 4]
    assert MOVE_DIRECTIONS == (Direction.UP, Direction.RIGHT, Direction.DOWN, Direction.LEFT)
    assert [DELTAS[d] for d in MOVE_DIRECTIONS] == ORDER
    assert DELTAS[Direction.WAIT] == (0, 0)


# -------------------------------------------------------------- distances
def test_distance_matrix_equals_bfs_on_random_stores():
    for grid, _, store in RANDOM_STORES:
        cells = store.walkable_cells
        assert cells == sorted(x for x in ((r, c) for r in range(len(grid))
                                           for c in range(len(grid[0]))) if walk_ok(grid, x))
        m = store.distance_matrix
        assert m.shape == (len(cells), len(cells))
        assert m.dtype == np.int32
        for i, a in enumerate(cells):
            ref = bfs(grid, a)
            assert [int(v) for v in m[i]] == [ref[b] for b in cells]
            assert store.cell_index(a) == i


def test_distance_matrix_read_only_and_symmetric():
    store = Store.standard()
    m = store.distance_matrix
    assert not m.flags.writeable
    assert np.array_equal(m, m.T)
    with pytest.raises(ValueError):
        m[0, 0] = 5


def test_distances_from_before_and_after_matrix_is_cached():
    for grid, depot, _ in RANDOM_STORES[:40]:
        fresh = Store(grid, depot)
        ref = bfs(grid, depot)
        before = fresh.distances_from(depot)
        assert 'distance_matrix' not in fresh.__dict__
        assert [int(v) for v in before] == [ref[b] for b in fresh.walkable_cells]
        _ = fresh.distance_matrix
        assert np.array_equal(fresh.distances_from(depot), before)


def test_distance_and_distance_grid():
    store = Store.from_rows(['D..#',
                             '.#..',
                             '....'])
    assert store.distance((0, 0), (0, 2)) == 2
    assert store.distance((0, 0), (1, 3)) == 4
    assert store.distance((0, 0), (2, 3)) == 5
    assert store.distance((2, 3), (2, 3)) == 0
    grid = store.distance_grid((0, 0))
    assert grid.tolist() == [[0, 1, 2, UNREACHABLE],
                             [1, UNREACHABLE, 3, 4],
                             [2, 3, 4, 5]]
    with pytest.raises(KeyError):
        store.distance((0, 0), (1, 1))
    with pytest.raises(KeyError):
        store.cell_index((9, 9))


def test_slots_faces_and_slot_distances_against_reference():
    for grid, depot, store in RANDOM_STORES:
        shelves = [(r, c) for r in range(len(grid)) for c in range(len(grid[0]))
                   if grid[r][c] == S]
        assert [s.cell for s in store.slots] == shelves
        for k, slot in enumerate(store.slots):
            assert slot.index == k
            r, c = slot.cell
            faces = sorted((r + dr, c + dc) for dr, dc in ORDER
                           if walk_ok(grid, (r + dr, c + dc)))
            assert list(slot.faces) == faces
            assert store.slot_at(slot.cell) is slot
        dep = bfs(grid, depot)
        want = [min(dep[f] for f in s.faces) for s in store.slots]
        assert store.slot_depot_distance.tolist() == want
        n = len(store.slots)
        sdm = store.slot_distance_matrix
        assert sdm.shape == (n, n)
        for i, a in enumerate(store.slots):
            from_faces = [bfs(grid, f) for f in a.faces]
            for j, b in enumerate(store.slots):
                want_ij = 0 if i == j else min(d[g] for d in from_faces for g in b.faces)
                assert int(sdm[i, j]) == want_ij
        for cell in store.walkable_cells:
            dc = bfs(grid, cell)
            row = store.cell_slot_distance[store.cell_index(cell)]
            assert row.tolist() == [min(dc[f] for f in s.faces) for s in store.slots]


def test_slot_at_non_shelf_is_none():
    store = Store.standard()
    assert store.slot_at(store.depot) is None
    assert store.slot_at((0, 0)) is None
    assert store.slot_at((1, 1)).cell == (1, 1)
    assert store.slot_at((1, 1)).faces == ((0, 1), (1, 0))


def test_store_without_shelves_has_no_slots():
    store = Store.from_rows(['D.', '..'])
    assert store.slots == ()
    assert store.slot_depot_distance.shape == (0,)
    assert store.slot_distance_matrix.shape == (0, 0)


# ------------------------------------------------------------------- paths
def reference_path(grid, start, goal):
    to_goal = bfs(grid, goal)
    cell, out = start, [start]
    while cell != goal:
        for dr, dc in ORDER:
            nxt = (cell[0] + dr, cell[1] + dc)
            if walk_ok(grid, nxt) and to_goal[nxt] == to_goal[cell] - 1:
                cell = nxt
                break
        out.append(cell)
    return out


def test_path_shortest_with_direction_order_ties_on_random_stores():
    rng = random.Random(3)
    for grid, _, store in RANDOM_STORES:
        cells = store.walkable_cells
        for _ in range(5):
            a, b = rng.choice(cells), rng.choice(cells)
            path = store.path(a, b)
            assert path == reference_path(grid, a, b)
            assert len(path) - 1 == bfs(grid, a)[b]
            moves = Store.directions(path)
            assert len(moves) == len(path) - 1
            cell = a
            for m in moves:
                cell, hit = store.step(cell, m)
                assert not hit
            assert cell == b


def test_path_tie_break_example():
    store = Store.from_rows(['D..',
                             '...'])
    # From (1, 2) to (0, 0): UP is tried before LEFT.
    assert store.path((1, 2), (0, 0)) == [(1, 2), (0, 2), (0, 1), (0, 0)]
    assert store.path((0, 0), (1, 2)) == [(0, 0), (0, 1), (0, 2), (1, 2)]
    assert store.path((0, 0), (0, 0)) == [(0, 0)]


def test_directions():
    path = [(1, 1), (0, 1), (0, 2), (1, 2), (1, 1)]
    assert Store.directions(path) == [Direction.UP, Direction.RIGHT, Direction.DOWN,
                                      Direction.LEFT]
    assert Store.directions([(0, 0)]) == []
    assert Store.directions([]) == []
    for bad in ([(0, 0), (1, 1)], [(0, 0), (0, 0)], [(0, 0), (0, 2)]):
        with pytest.raises(ValueError):
            Store.directions(bad)


# --------------------------------------------------------------- serialise
def test_grid_rows_from_rows_round_trip_random():
    for grid, depot, store in RANDOM_STORES:
        rows = store.grid_rows()
        want = [''.join('D' if (r, c) == depot else '#' if v == S else '.'
                        for c, v in enumerate(line)) for r, line in enumerate(grid)]
        assert rows == want
        back = Store.from_rows(rows)
        assert back == store
        assert hash(back) == hash(store)
        assert back.depot == depot


@pytest.mark.parametrize('rows, match', [
    ([], 'non-empty'),
    (['D..', '..'], 'equal length'),
    (['D.x'], "unknown grid character 'x'"),
    (['...', '...'], 'exactly one depot, found 0'),
    (['D.D'], 'exactly one depot, found 2'),
])
def test_from_rows_rejects(rows, match):
    with pytest.raises(StoreGeometryError, match=match):
        Store.from_rows(rows)


def test_equality_and_hash_distinguish_depot_and_grid():
    a = Store.from_rows(['D..', '.#.', '...'])
    b = Store.from_rows(['.D.', '.#.', '...'])
    c = Store.from_rows(['D..', '.#.', '...'])
    assert a == c and hash(a) == hash(c)
    assert a != b
    assert a != 'D..'
    assert len({a, b, c}) == 2
    assert repr(a) == 'Store(3x3, depot=(0, 0), slots=1)'


def test_pickling_round_trip_keeps_geometry():
    store = Store.standard(rows=9, cols=10, cross_aisle_every=3)
    _ = store.distance_matrix
    back = pickle.loads(pickle.dumps(store))
    assert back == store
    assert back.slots == store.slots
    assert np.array_equal(back.distance_matrix, store.distance_matrix)
    assert not back.grid.flags.writeable
    assert not back.walkable.flags.writeable


def test_grid_is_immutable_and_copied_from_input():
    arr = np.array([[D, F], [S, F]], dtype=np.int64)
    store = Store(arr, (0, 0))
    arr[1, 1] = S
    assert store.grid_rows() == ['D.', '#.']
    with pytest.raises(ValueError):
        store.grid[0, 1] = S
    assert not store.walkable.flags.writeable


def test_depot_is_marked_and_numpy_depot_accepted():
    store = Store([[F, F], [S, F]], (np.int64(0), np.int64(1)))
    assert store.depot == (0, 1)
    assert type(store.depot[0]) is int
    assert store.grid_rows() == ['.D', '#.']


def test_cell_to_xy():
    assert cell_to_xy((2, 5)) == (5.5, 2.5)
    assert cell_to_xy((0, 0), resolution=0.5) == (0.25, 0.25)


def test_inside_and_walkable():
    store = Store.from_rows(['D#'])
    assert store.inside((0, 1)) and not store.inside((1, 0)) and not store.inside((0, -1))
    assert store.is_walkable((0, 0))
    assert not store.is_walkable((0, 1))
    assert not store.is_walkable((-1, 0))
    assert store.neighbours((0, 0)) == []


# ------------------------------------------------------------------ errors
@pytest.mark.parametrize('grid, depot, match', [
    ([[0, 4]], (0, 0), r'unknown cell value 4 at \(0, 1\)'),
    ([[0, -1]], (0, 0), 'unknown cell value -1'),
    ([[0, 0]], (0, 2), 'off the 1x2 grid'),
    ([[0, 0]], (-1, 0), 'off the'),
    ([[0, 1]], (0, 1), 'on a shelf'),
    ([[0, 2, 0]], (0, 0), r'second depot at \(0, 1\)'),
    ([[0, 0, 0], [1, 1, 1], [1, 1, 1]], (0, 0), r'shelf slot \(2, 0\) has no walkable'),
    ([[0, 1, 0]], (0, 0), r'cell \(0, 2\) \(a pick face\) cannot be reached'),
    ([[0, 1, 0], [1, 1, 0]], (0, 0), r'\(a pick face\) cannot be reached'),
    ([[0, 0, 0], [0, 0, 0], [1, 1, 1], [0, 0, 0]], (3, 0),
     r'cell \(0, 0\) \(floor\) cannot be reached from the depot \(3, 0\)'),
    ([], (0, 0), 'non-empty 2-D'),
    ([[]], (0, 0), 'non-empty 2-D'),
    ([0, 0, 0], (0, 0), 'non-empty 2-D'),
])
def test_geometry_errors(grid, depot, match):
    with pytest.raises(StoreGeometryError, match=match):
        Store(grid, depot)


def test_geometry_error_is_a_value_error():
    assert issubclass(StoreGeometryError, ValueError)


def test_store_accepts_exactly_the_valid_random_grids():
    seen_invalid = 0
    for grid, depot in random_grids(400, seed=11):
        if reference_valid(grid, depot):
            Store(grid, depot)
        else:
            seen_invalid += 1
            with pytest.raises(StoreGeometryError):
                Store(grid, depot)
    assert seen_invalid >= 50


# ------------------------------------------------------------ packing station
def test_station_cells_are_walkable_and_include_the_depot():
    store = Store.standard(stations=4)
    assert store.stations == ((0, 4), (0, 5), (0, 6), (0, 7))
    assert all(store.is_walkable(c) for c in store.stations)
    assert store.grid_rows()[0] == '....SSDS.....'
    assert Store.from_rows(store.grid_rows()) == store
    assert Store.standard(stations=1).stations == ((0, 6),)


def test_a_station_on_a_shelf_or_off_the_grid_is_refused():
    grid = Store.standard().grid
    with pytest.raises(StoreGeometryError, match=r'station cell \(1, 1\) is on a shelf'):
        Store(grid, (0, 6), stations=[(1, 1)])
    with pytest.raises(StoreGeometryError, match='off the 13x13 grid'):
        Store(grid, (0, 6), stations=[(0, 13)])
    with pytest.raises(StoreGeometryError, match='at least 1 station'):
        Store.standard(stations=0)
    with pytest.raises(StoreGeometryError, match='do not fit on row 0'):
        Store.standard(rows=3, cols=3, stations=5)
