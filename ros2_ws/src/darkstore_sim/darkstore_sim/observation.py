# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Observation builders shared by the Gymnasium environment and the picker node.

Each builder is a pure function of the store, the robot cell, the target slots
(indices into ``store.slots``, in pick-list order), their picked flags and the
padding size ``max_items``; it returns a flat ``float32`` vector. The picker
node computes the same vector from the twin's state, so a policy trained in
:class:`~darkstore_sim.env.DarkStoreEnv` runs unchanged on the robot.

Modes (:data:`OBSERVATIONS`)
----------------------------
``'paper'`` (size ``2 + 3 * max_items``, values in ``[-1, 1]``)
    The reference paper's observation: robot ``row, col`` normalised by
    ``rows - 1`` and ``cols - 1``; per item slot the shelf cell's normalised
    ``row, col`` (``-1, -1`` for padding); per item slot the picked flag
    (``1`` for padding: nothing left to do there).
``'distance'`` (size ``4 + 8 * max_items + max_items * (max_items - 1) / 2 + 6``,
values in ``[0, 1]``)
    Everything needed to route near-optimally without a router in the loop,
    all walking distances divided by the store's largest distance:

    * ``blocked[4]``: whether UP, RIGHT, DOWN, LEFT collide;
    * ``to_item[5, max_items]``: distance to each item's nearest pick face
      from the cell each move leads to (UP, RIGHT, DOWN, LEFT; a blocked move
      leads to the robot's own cell) and from the robot's cell (WAIT);
      ``0`` for picked items and padding;
    * ``present[max_items]`` and ``picked[max_items]`` flags;
    * ``item_item``: the upper triangle (row-major, ``i < j``) of the
      slot-to-slot distances among the items still to pick (``0`` otherwise);
    * ``item_depot[max_items]``: each unpicked item's distance to the depot;
    * ``to_depot[5]``: distance to the depot from the same five cells;
    * ``return_flag``: ``1`` when the episode ends back at the depot.

``'ranked'`` (size ``4 + 6 * max_items + max_items * (max_items - 1) / 2 + max_items + 6``,
values in ``[-1, 1]``)
    The items still to pick in a canonical order, nearest (walking distance from
    the robot) first, so the same situation always looks the same whatever
    the pick-list order; picked items and padding are zero:

    * ``blocked[4]``;
    * per item slot: ``present``, distance from the robot's cell, and for each
      of UP, RIGHT, DOWN, LEFT the change in that distance the move brings
      (``+1`` one step closer, ``0``, ``-1`` one step away; a blocked move ``0``);
    * ``item_item``: upper triangle of the distances among those items;
    * ``item_depot[max_items]``;
    * distance to the depot and its change per move (4), and ``return_flag``.

``'ranked_prev'`` (size of ``'ranked'`` + 4, values in ``[-1, 1]``)
    ``'ranked'`` followed by the previous move as a one-hot vector over UP, RIGHT,
    DOWN, LEFT (all zero before the first move of a pick-list). The robot knows
    what it did last; with it a memoryless policy can learn to keep a heading
    instead of reversing at a tie between two items.
``'ranked_prev2'`` (size of ``'ranked'`` + 8, values in ``[-1, 1]``)
    ``'ranked_prev'`` followed by the move before the previous one, one-hot the
    same way (all zero before the second move): a two-move memory, so a
    deterministic policy can tell a move that undoes the one before (a 2-cycle
    in the making) from a step back after a detour.

Every builder takes ``last_move`` and ``move_before`` (the move before
``last_move``; :class:`~darkstore_sim.store.Direction` values or ``None``);
``'ranked_prev'`` uses the first, ``'ranked_prev2'`` both, the others neither
(:attr:`ObservationMode.moves` says how many past moves a mode sees).

All builders validate their input and raise ``ValueError`` with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable, Sequence, TYPE_CHECKING
import weakref

import numpy as np

from darkstore_sim.store import Cell, MOVE_DIRECTIONS, Store

if TYPE_CHECKING:  # pragma: no cover - typing only
    from gymnasium.spaces import Box


class _Tables:
    """Per-store lookup tables for the distance observation."""

    def __init__(self, store: Store) -> None:
        dm = store.distance_matrix
        width = max(len(s.faces) for s in store.slots) if store.slots else 1
        faces = np.array([[store.cell_index(s.faces[min(k, len(s.faces) - 1)])
                           for k in range(width)] for s in store.slots], dtype=np.int64)
        # cell_slot[c, s]: distance from walkable cell c to slot s's nearest face
        self.cell_slot = (dm[:, faces].min(axis=2).astype(np.float32) if store.slots
                          else np.zeros((dm.shape[0], 0), dtype=np.float32))
        self.faces = faces  # (slots, width): cell indices of each slot's faces, padded
        self.scale = float(max(1, int(dm.max())))
        self.slot_depot = self.cell_slot[store.cell_index(store.depot)]
        self.cell_depot = dm[:, store.cell_index(store.depot)].astype(np.float32)
        # next_cell[c, k]: index of the cell move k (UP, RIGHT, DOWN, LEFT, WAIT) leads to
        nxt = np.zeros((dm.shape[0], 5), dtype=np.int64)
        blocked = np.zeros((dm.shape[0], 4), dtype=np.float32)
        for i, cell in enumerate(store.walkable_cells):
            for k, d in enumerate(MOVE_DIRECTIONS):
                new, hit = store.step(cell, d)
                nxt[i, k] = store.cell_index(new)
                blocked[i, k] = float(hit)
            nxt[i, 4] = i
        self.next_cell = nxt
        self.blocked = blocked


_TABLES: 'weakref.WeakKeyDictionary[Store, _Tables]' = weakref.WeakKeyDictionary()


def _tables(store: Store) -> _Tables:
    tables = _TABLES.get(store)
    if tables is None:
        tables = _Tables(store)
        _TABLES[store] = tables
    return tables


def _check(store: Store, robot_cell: Cell, target_slots: Sequence[int],
           picked: Sequence[bool], max_items: int) -> tuple[Cell, np.ndarray, np.ndarray]:
    if int(max_items) < 1:
        raise ValueError(f'max_items must be >= 1, got {max_items}')
    if len(target_slots) > max_items:
        raise ValueError(f'{len(target_slots)} target slots exceed max_items={max_items}')
    if len(picked) != len(target_slots):
        raise ValueError(f'{len(picked)} picked flags for {len(target_slots)} target slots')
    cell = (int(robot_cell[0]), int(robot_cell[1]))
    if not store.is_walkable(cell):
        raise ValueError(f'robot cell {cell} is not a walkable cell of {store!r}')
    targets = np.asarray(target_slots, dtype=np.int64).reshape(-1)
    n = len(store.slots)
    if targets.size and (targets.min() < 0 or targets.max() >= n):
        raise ValueError(f'target slots {list(targets)} are outside the {n} slots')
    return cell, targets, np.asarray(picked, dtype=bool).reshape(-1)


def paper_observation(store: Store, robot_cell: Cell, target_slots: Sequence[int],
                      picked: Sequence[bool], max_items: int,
                      return_to_depot: bool = False,
                      last_move: int | None = None) -> np.ndarray:
    """Return the paper's observation (module docstring); ``return_to_depot`` is unused."""
    cell, targets, done = _check(store, robot_cell, target_slots, picked, max_items)
    norm = np.array([max(1, store.rows - 1), max(1, store.cols - 1)], dtype=np.float32)
    out = np.empty(2 + 3 * max_items, dtype=np.float32)
    out[:2] = np.array(cell, dtype=np.float32) / norm
    where = np.full((max_items, 2), -1.0, dtype=np.float32)
    k = len(targets)
    if k:
        where[:k] = np.array([store.slots[t].cell for t in targets], dtype=np.float32) / norm
    flags = np.ones(max_items, dtype=np.float32)
    flags[:k] = done
    out[2:2 + 2 * max_items] = where.reshape(-1)
    out[2 + 2 * max_items:] = flags
    return out


@lru_cache(maxsize=None)
def _upper(m: int) -> tuple[np.ndarray, np.ndarray]:
    return np.triu_indices(m, 1)


def _distance_size(max_items: int) -> int:
    return 4 + 8 * max_items + max_items * (max_items - 1) // 2 + 6


def distance_observation(store: Store, robot_cell: Cell, target_slots: Sequence[int],
                         picked: Sequence[bool], max_items: int,
                         return_to_depot: bool = False,
                         last_move: int | None = None) -> np.ndarray:
    """Return the distance observation (see the module docstring)."""
    cell, targets, done = _check(store, robot_cell, target_slots, picked, max_items)
    tab = _tables(store)
    m, k = max_items, len(targets)
    here = store.cell_index(cell)
    cells5 = tab.next_cell[here]
    todo = np.zeros(m, dtype=bool)
    todo[:k] = ~done
    out = np.zeros(_distance_size(m), dtype=np.float32)
    out[:4] = tab.blocked[here]
    pos = 4
    to_item = np.zeros((5, m), dtype=np.float32)
    if k:
        to_item[:, :k] = tab.cell_slot[cells5[:, None], targets[None, :]]
    to_item[:, ~todo] = 0.0
    out[pos:pos + 5 * m] = (to_item / tab.scale).reshape(-1)
    pos += 5 * m
    out[pos:pos + k] = 1.0
    pos += m
    out[pos:pos + k] = done
    pos += m
    pair = np.zeros((m, m), dtype=np.float32)
    if k:
        # nearest face to nearest face: min over the faces of i of cell_slot[face, j]
        pair[:k, :k] = tab.cell_slot[tab.faces[targets][:, :, None],
                                     targets[None, None, :]].min(axis=1)
    pair *= todo[:, None] & todo[None, :]
    iu = _upper(m)
    out[pos:pos + len(iu[0])] = pair[iu] / tab.scale
    pos += len(iu[0])
    depot = np.zeros(m, dtype=np.float32)
    if k:
        depot[:k] = tab.slot_depot[targets]
    depot[~todo] = 0.0
    out[pos:pos + m] = depot / tab.scale
    pos += m
    out[pos:pos + 5] = tab.cell_depot[cells5] / tab.scale
    out[pos + 5] = float(bool(return_to_depot))
    return out


def _ranked_size(max_items: int) -> int:
    return 4 + 6 * max_items + max_items * (max_items - 1) // 2 + max_items + 6


def ranked_observation(store: Store, robot_cell: Cell, target_slots: Sequence[int],
                       picked: Sequence[bool], max_items: int,
                       return_to_depot: bool = False,
                       last_move: int | None = None) -> np.ndarray:
    """Return the ranked observation (see the module docstring)."""
    cell, targets, done = _check(store, robot_cell, target_slots, picked, max_items)
    tab = _tables(store)
    m = max_items
    here = store.cell_index(cell)
    cells5 = tab.next_cell[here]
    todo = targets[~done] if len(targets) else targets
    if len(todo):
        dist_here = tab.cell_slot[here, todo]
        todo = todo[np.argsort(dist_here, kind='stable')]  # nearest first: a canonical order
    k = len(todo)
    out = np.zeros(_ranked_size(m), dtype=np.float32)
    out[:4] = tab.blocked[here]
    pos = 4
    per = np.zeros((m, 6), dtype=np.float32)
    if k:
        d5 = tab.cell_slot[cells5[:, None], todo[None, :]]  # (5, k): moves then WAIT
        per[:k, 0] = 1.0
        per[:k, 1] = d5[4] / tab.scale
        per[:k, 2:6] = (d5[4][None, :] - d5[:4]).T  # +1: the move gets one step closer
    out[pos:pos + 6 * m] = per.reshape(-1)
    pos += 6 * m
    pair = np.zeros((m, m), dtype=np.float32)
    if k:
        pair[:k, :k] = store.slot_distance_matrix[todo[:, None], todo[None, :]]
    iu = _upper(m)
    out[pos:pos + len(iu[0])] = pair[iu] / tab.scale
    pos += len(iu[0])
    if k:
        out[pos:pos + k] = tab.slot_depot[todo] / tab.scale
    pos += m
    depot5 = tab.cell_depot[cells5]
    out[pos] = depot5[4] / tab.scale
    out[pos + 1:pos + 5] = depot5[4] - depot5[:4]
    out[pos + 5] = float(bool(return_to_depot))
    return out


def _one_hot_move(move: int | None, name: str) -> np.ndarray:
    out = np.zeros(4, dtype=np.float32)
    if move is not None:
        k = int(move)
        if not 0 <= k < 4:
            raise ValueError(f'{name} must be a move direction 0..3 or None, got {move!r}')
        out[k] = 1.0
    return out


def ranked_prev_observation(store: Store, robot_cell: Cell, target_slots: Sequence[int],
                            picked: Sequence[bool], max_items: int,
                            return_to_depot: bool = False,
                            last_move: int | None = None,
                            move_before: int | None = None) -> np.ndarray:
    """Return the ranked observation plus the previous move, one-hot (module docstring)."""
    base = ranked_observation(store, robot_cell, target_slots, picked, max_items,
                              return_to_depot=return_to_depot)
    return np.concatenate([base, _one_hot_move(last_move, 'last_move')])


def ranked_prev2_observation(store: Store, robot_cell: Cell, target_slots: Sequence[int],
                             picked: Sequence[bool], max_items: int,
                             return_to_depot: bool = False,
                             last_move: int | None = None,
                             move_before: int | None = None) -> np.ndarray:
    """Return ``'ranked_prev'`` plus the move before the previous one, one-hot (see above)."""
    if move_before is not None and last_move is None:
        raise ValueError('move_before needs last_move: the earlier move cannot be known '
                         'without the later one')
    base = ranked_prev_observation(store, robot_cell, target_slots, picked, max_items,
                                   return_to_depot=return_to_depot, last_move=last_move)
    return np.concatenate([base, _one_hot_move(move_before, 'move_before')])


@dataclass(frozen=True)
class ObservationMode:
    """One observation mode.

    Attributes:
        build: the builder ``(store, robot_cell, target_slots, picked, max_items,
            return_to_depot=False, last_move=None[, move_before=None]) -> float32 array``.
        size: vector length for a given ``max_items``.
        low: lower bound of every entry.
        high: upper bound of every entry.
        moves: how many past moves the mode sees (0, 1 = ``last_move``, 2 = also
            ``move_before``).
    """

    build: Callable[..., np.ndarray]
    size: Callable[[int], int]
    low: float
    high: float
    moves: int = 0


OBSERVATIONS: dict[str, ObservationMode] = {
    'paper': ObservationMode(paper_observation, lambda m: 2 + 3 * m, -1.0, 1.0),
    'distance': ObservationMode(distance_observation, _distance_size, 0.0, 1.0),
    'ranked': ObservationMode(ranked_observation, _ranked_size, -1.0, 1.0),
    'ranked_prev': ObservationMode(ranked_prev_observation, lambda m: _ranked_size(m) + 4,
                                   -1.0, 1.0, moves=1),
    'ranked_prev2': ObservationMode(ranked_prev2_observation, lambda m: _ranked_size(m) + 8,
                                    -1.0, 1.0, moves=2),
}
"""Observation mode name → :class:`ObservationMode`."""


def _mode(mode: str) -> ObservationMode:
    if mode not in OBSERVATIONS:
        raise ValueError(f'unknown observation mode {mode!r}; choose from {sorted(OBSERVATIONS)}')
    return OBSERVATIONS[mode]


def observation_size(mode: str, max_items: int) -> int:
    """Return the vector length of ``mode`` for ``max_items`` item slots."""
    if int(max_items) < 1:
        raise ValueError(f'max_items must be >= 1, got {max_items}')
    return _mode(mode).size(int(max_items))


def observation_space(mode: str, max_items: int) -> 'Box':
    """Return the ``gymnasium.spaces.Box`` of ``mode`` (imports gymnasium lazily)."""
    from gymnasium.spaces import Box

    spec = _mode(mode)
    n = observation_size(mode, max_items)
    return Box(low=spec.low, high=spec.high, shape=(n,), dtype=np.float32)


def build_observation(mode: str, store: Store, robot_cell: Cell, target_slots: Sequence[int],
                      picked: Sequence[bool], max_items: int,
                      return_to_depot: bool = False, last_move: int | None = None,
                      move_before: int | None = None) -> np.ndarray:
    """Return the observation of ``mode`` (dispatch over :data:`OBSERVATIONS`).

    ``move_before`` (the move before ``last_move``) reaches only a mode that sees two
    past moves (``'ranked_prev2'``); every other mode ignores it, as it ignores
    ``last_move`` unless it sees one.
    """
    spec = _mode(mode)
    if spec.moves >= 2:
        return spec.build(store, robot_cell, target_slots, picked, max_items,
                          return_to_depot=return_to_depot, last_move=last_move,
                          move_before=move_before)
    return spec.build(store, robot_cell, target_slots, picked, max_items,
                      return_to_depot=return_to_depot, last_move=last_move)


def observation_moves(mode: str) -> int:
    """Return how many past moves ``mode`` sees (0, 1 or 2)."""
    return _mode(mode).moves

