# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Task allocation for a fleet: who takes which pick-list, and which lists go together.

ROS-free: the fleet dispatcher node feeds it pick-lists and the fleet twin's idle
robots and gets back one :class:`Assignment` per robot to start.

Policies
--------
``nearest`` (the named baseline)
    First come, first served: the oldest queued pick-list goes to the idle robot
    nearest to it (walking distance from the robot's cell to the nearest pick face
    of any of its items). One pick-list per tour.
``batch``
    Order batching with a seed/savings rule: an idle robot takes the oldest queued
    pick-list as its *seed*, then the queued list with the largest *saving*
    ``tour(batch) + tour(list) - tour(batch + list)`` is added while the saving is
    positive, the batch has fewer than ``batch_size`` lists (B totes) and at most
    ``max_batch_items`` items. Tours are closed tours from the depot station, exact
    (Held–Karp, :func:`darkstore_sim.routers.optimal_length`); candidates are the
    ``window`` oldest queued lists.

A pick-list of SKUs is queued as slots resolved from the depot station
(:meth:`~darkstore_sim.layout.Layout.pick_slots`, start and end at the depot as
the batch tours are): with several facings, the ones of the shortest closed
tour. That is the allocator's estimate only; the fleet sim resolves the
pick-list again from the robot's own cell when the tour starts.

A pick-list may name the robot that must run it (``PickList.robot_id``); a name
the fleet does not have is refused (``UNKNOWN_ROBOT``), nothing else disturbed.
Queued lists are served by priority (``PickList.priority``, larger first), then
arrival: "oldest" above means the first in that order.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from functools import lru_cache
from typing import Sequence

from darkstore_picker.validation import ErrorCode, validate_pick_list, Verdict
from darkstore_sim.layout import Layout
from darkstore_sim.routers import MAX_EXACT_ITEMS, optimal_length
from darkstore_sim.store import Cell, Store

POLICIES = ('nearest', 'batch')


@dataclass(frozen=True)
class QueuedList:
    """A pick-list waiting for a robot.

    Attributes:
        pick_id: the pick-list id.
        slots: slot indices of its items.
        robot: index of the robot that must run it, or -1 for any robot.
        arrived: arrival order (monotonic counter).
        priority: larger is served sooner (``PickList.priority``).
    """

    pick_id: str
    slots: tuple[int, ...]
    robot: int
    arrived: int
    priority: int = 1


@dataclass(frozen=True)
class Assignment:
    """Pick-lists for one robot's next tour."""

    robot: int
    pick_ids: tuple[str, ...]
    slots: tuple[int, ...]
    lines: tuple[int, ...]


class Allocator:
    """Queue pick-lists and assign them to idle robots.

    Args:
        store: the geometry (distances, the depot station for batch tours).
        robot_ids: the fleet's robot names, index = robot number.
        policy: ``'nearest'`` or ``'batch'``.
        batch_size: at most this many pick-lists per tour (B totes), ``>= 1``.
        max_batch_items: at most this many items in a batch (exact tours).
        window: queued lists considered when growing a batch.

    Raises ``ValueError`` for an unknown policy, a batch size below 1, or a batch
    item limit beyond the exact router's.
    """

    def __init__(self, store: Store, robot_ids: Sequence[str], policy: str = 'nearest',
                 batch_size: int = 1, max_batch_items: int = 12, window: int = 12) -> None:
        if policy not in POLICIES:
            raise ValueError(f'unknown allocation policy {policy!r}; known: {list(POLICIES)}')
        if int(batch_size) < 1:
            raise ValueError(f'batch_size must be >= 1, got {batch_size}')
        if not 1 <= int(max_batch_items) <= MAX_EXACT_ITEMS:
            raise ValueError(f'max_batch_items must be in 1..{MAX_EXACT_ITEMS}, '
                             f'got {max_batch_items}')
        if not robot_ids:
            raise ValueError('an allocator needs at least one robot')
        self.store = store
        self.robot_ids = list(robot_ids)
        self.robot_index = {r: k for k, r in enumerate(self.robot_ids)}
        self.policy = policy
        self.batch_size = int(batch_size) if policy == 'batch' else 1
        self.max_batch_items = int(max_batch_items)
        self.window = max(1, int(window))
        self.queue: OrderedDict[str, QueuedList] = OrderedDict()
        self._arrivals = 0

    # ------------------------------------------------------------------ input
    def submit(self, pick_id: str, slots: Sequence[int], robot_id: str = '',
               priority: int = 1, arrived: int | None = None) -> Verdict:
        """Queue a pick-list of slot indices; refuse an unknown robot or a duplicate id.

        ``arrived``: its place in the arrival order when it comes back (a start the fleet
        refused), so that it keeps its turn; by default it arrives now.
        """
        if robot_id and robot_id not in self.robot_index:
            return Verdict(ErrorCode.UNKNOWN_ROBOT,
                           f'robot {robot_id!r} does not exist (fleet: '
                           f'{", ".join(self.robot_ids)})')
        if pick_id in self.queue:
            return Verdict(ErrorCode.DUPLICATE_ID, f'pick-list id {pick_id!r} is already queued')
        slots = tuple(int(s) for s in slots)
        n = len(self.store.slots)
        if not slots:
            return Verdict(ErrorCode.EMPTY, 'pick-list has no items')
        if any(not 0 <= s < n for s in slots):
            return Verdict(ErrorCode.UNKNOWN_SKU, f'a slot is outside the {n} slots')
        if arrived is None:
            arrived = self._arrivals
            self._arrivals += 1
        self.queue[pick_id] = QueuedList(pick_id, slots, self.robot_index.get(robot_id, -1),
                                         int(arrived), int(priority))
        return Verdict()

    def submit_skus(self, layout: Layout, pick_id: str, skus: Sequence[int],
                    robot_id: str = '', quantities: Sequence[int] | None = None,
                    max_items: int = MAX_EXACT_ITEMS, open_ids: Sequence[str] = (),
                    priority: int = 1) -> Verdict:
        """Validate a pick-list of SKUs (the one check of ``validation``) and queue it."""
        verdict = validate_pick_list(pick_id, skus, quantities, layout, max_items,
                                     set(open_ids) | set(self.queue))
        if not verdict.ok:
            return verdict
        return self.submit(pick_id, queue_slots(layout, skus), robot_id, priority)

    def cancel(self, pick_id: str) -> bool:
        """Drop a queued pick-list; return whether it was queued."""
        return self.queue.pop(pick_id, None) is not None

    # ------------------------------------------------------------- decisions
    def assign(self, idle: Sequence[int], cells: Sequence[Cell]) -> list[Assignment]:
        """Assign queued pick-lists to idle robots (``cells[k]``: where robot ``idle[k]`` is)."""
        free = dict(zip((int(i) for i in idle), cells))
        out: list[Assignment] = []
        while free and self.queue:
            seed = self._oldest_for(free)
            if seed is None:
                break
            robot = seed.robot if seed.robot >= 0 else self._nearest(seed, free)
            batch = [seed]
            del self.queue[seed.pick_id]
            if self.batch_size > 1:
                batch += self._grow(batch, robot)
            del free[robot]
            out.append(Assignment(robot, tuple(q.pick_id for q in batch),
                                  tuple(dict.fromkeys(s for q in batch for s in q.slots)),
                                  tuple(len(q.slots) for q in batch)))
        return out

    def ordered(self) -> list[QueuedList]:
        """Return the queue in serving order: priority (larger first), then arrival."""
        return sorted(self.queue.values(), key=lambda q: (-q.priority, q.arrived))

    def _oldest_for(self, free: dict[int, Cell]) -> QueuedList | None:
        for q in self.ordered():
            if q.robot < 0 or q.robot in free:
                return q
        return None

    def _nearest(self, q: QueuedList, free: dict[int, Cell]) -> int:
        store = self.store
        csd = store.cell_slot_distance
        slots = list(q.slots)
        return min(free, key=lambda r: (int(csd[store.cell_index(free[r]), slots].min()), r))

    def _grow(self, batch: list[QueuedList], robot: int) -> list[QueuedList]:
        """Add the queued lists with the largest positive savings (seed/savings rule)."""
        added: list[QueuedList] = []
        slots = tuple(batch[0].slots)
        while len(batch) + len(added) < self.batch_size:
            best, best_saving = None, 0
            here = self.tour(slots)
            for q in self.ordered()[:self.window]:
                if q.robot >= 0 and q.robot != robot:
                    continue
                merged = tuple(dict.fromkeys(slots + q.slots))
                if len(merged) > self.max_batch_items:
                    continue
                saving = here + self.tour(q.slots) - self.tour(merged)
                if saving > best_saving:
                    best, best_saving = q, saving
            if best is None:
                break
            added.append(best)
            del self.queue[best.pick_id]
            slots = tuple(dict.fromkeys(slots + best.slots))
        return added

    def tour(self, slots: Sequence[int]) -> int:
        """Exact closed tour length depot → items → depot (cached)."""
        return _tour(self.store, tuple(sorted(set(int(s) for s in slots))))


def queue_slots(layout: Layout, skus: Sequence[int]) -> list[int]:
    """Return the slots a pick-list of SKUs is queued with: resolved from the depot, back to it."""
    depot = layout.store.depot
    return layout.pick_slots(skus, depot, depot)


@lru_cache(maxsize=65536)
def _tour(store: Store, slots: tuple[int, ...]) -> int:
    return optimal_length(store, [store.slots[s].faces for s in slots], store.depot,
                          store.depot)


def batching_saving(store: Store, pick_lists: Sequence[Sequence[int]], batch_size: int,
                    max_batch_items: int = 12, window: int = 12) -> dict:
    """Measure what batching saves: exact closed tours, unbatched against batched.

    Every pick-list (slot indices) is queued at once and batched by the
    seed/savings rule for one robot at the depot until the queue is empty.
    Returns the total tour steps both ways, the order-lines, the number of tours
    and the saving per line.
    """
    robot = ['robot_0']
    alloc = Allocator(store, robot, 'batch', batch_size, max_batch_items, window)
    lines = 0
    for k, slots in enumerate(pick_lists):
        alloc.submit(f'p{k}', list(dict.fromkeys(int(s) for s in slots)))
        lines += len(set(slots))
    single = sum(alloc.tour(q.slots) for q in alloc.queue.values())
    batched, tours = 0, 0
    while alloc.queue:
        (a,) = alloc.assign([0], [store.depot])
        batched += alloc.tour(a.slots)
        tours += 1
    return {'batch_size': batch_size, 'pick_lists': len(pick_lists), 'lines': lines,
            'tours': tours, 'unbatched_steps': int(single), 'batched_steps': int(batched),
            'saving_per_line': (single - batched) / lines if lines else 0.0}
