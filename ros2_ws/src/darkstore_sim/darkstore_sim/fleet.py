# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The fleet twin: N robots (and optional human pickers) on one store, in synchronous ticks.

ROS-free. The sim node ticks it; the fleet planners (:mod:`darkstore_sim.fleet_planners`)
map what it shows to one intent per robot; the dispatcher core
(``darkstore_picker.allocation``) gives robots their pick-lists.

The conflict rule
-----------------
:func:`resolve_moves` is the one place where the intents of a tick are decided,
all robots together (numpy over the robots, no loop per robot):

1. a robot that is picking, dropping, paused or idle-waiting stays;
2. a move into a shelf or off the grid is refused and is a *collision* (the
   store's rule, :meth:`~darkstore_sim.store.Store.step`);
3. a move into a cell a human picker holds (before or after this tick) is
   refused: robots never enter a human's cell;
4. two robots never share a cell: of several robots moving into one cell the
   lowest index gets it, and a robot that stays keeps its cell against all;
5. two robots never swap cells through each other;
6. a robot may follow another into the cell it leaves in the same tick (a chain),
   and robots may rotate around a cycle of four or more cells;
7. rules 3–5 are applied until nothing changes: a refused robot stays, which
   may refuse the robots behind it.

A move refused by 3–7 is a counted *blocked wait*, never a collision.

Tasks and dwell
---------------
A task is one or more pick-lists (a batch) as slot indices. When a robot takes
it, the exact tour from its cell (:func:`plan_tour`) fixes the *stops*: the pick
faces in visit order, each with the items picked there. A robot standing on its
next stop picks that stop's items, ``pick_ticks`` ticks per item, holding its
cell meanwhile (with ``pick_ticks=0`` the pick is instant on arrival, as in the
single-robot :class:`~darkstore_sim.twin.Twin`). Picks follow the tour, so a planner knows
every dwell in advance. A pick (or drop-off) starts when the robot *waits* on
its goal cell: that tick is the first of the dwell; a robot that only passes over
its goal does not stop there. With ``drop_off`` (the fleet default) the task ends with
``drop_ticks`` ticks on a station cell (:attr:`Store.stations`, chosen with the
tour: the nearest to the last stop, penalised by robots already bound there);
without it the task ends at the last pick (the paper's single-robot mode).

Human pickers
-------------
People walk nearest-neighbour routes of random pick-lists, ``human_period`` ticks
per cell, standing ``human_pick_ticks`` at each face. They move before the robots
in a tick, never yield and follow no plan; they wait while a robot or another
person stands in their next cell, and after 10 ticks stuck they step into a free
neighbour cell (or turn towards a robot's cell and wait for it to clear) and start a
new list (people walk around). Robots never enter a cell a person holds before or
after the tick. Planners see where people stand and the cell each is stepping into
(:meth:`FleetTwin.human_next`), not their routes.

Counters
--------
Per robot: ``steps`` (moves made), ``blocked_waits`` (moves refused by rules 3–7),
``collisions`` (rule 2), ``waits`` (ticks with a task, not dwelling, not moving:
blocked or waiting by its planner's choice), ``busy_ticks``, ``picks``,
``completed_count``.

Deadlocks
---------
:class:`DeadlockDetector`: when no robot moved, picked or dropped for ``K``
consecutive ticks while some robot has work, a deadlock is counted (once per stall)
and reported until progress resumes.
"""

from __future__ import annotations

from collections import deque
import copy
from dataclasses import dataclass, field, replace
from enum import IntEnum
import functools
from typing import Sequence

import numpy as np

from darkstore_sim.compiled import njit_cached
from darkstore_sim.routers import MAX_EXACT_ITEMS, nearest_neighbour_route, optimal_route
from darkstore_sim.store import Cell, DELTAS, Direction, Store

DR = np.array([DELTAS[Direction(d)][0] for d in range(5)], dtype=np.int64)
DC = np.array([DELTAS[Direction(d)][1] for d in range(5)], dtype=np.int64)
WAIT = int(Direction.WAIT)


class Mode(IntEnum):
    """What a robot is doing; values equal ``darkstore_msgs/FleetRobotState.MODE_*``."""

    IDLE = 0
    MOVING = 1
    PICKING = 2
    BLOCKED = 3
    DROPPING = 4
    PAUSED = 5


class Phase(IntEnum):
    """Where a robot is in its task."""

    IDLE = 0
    PICK = 1
    TO_STATION = 2


def step_table(store: Store) -> np.ndarray:
    """Return the flat target of every (flat cell, :class:`Direction`); -1 into a shelf or wall.

    Shape ``(rows * cols, 5)``; the WAIT column is the cell itself. This is
    :meth:`Store.step` tabulated once so a tick is one lookup for all robots.
    """
    rows, cols = store.rows, store.cols
    out = np.full((rows * cols, 5), -1, dtype=np.int64)
    for r in range(rows):
        for c in range(cols):
            f = r * cols + c
            out[f, WAIT] = f
            for d in range(4):
                (nr, nc), collided = store.step((r, c), d)
                if not collided:
                    out[f, d] = nr * cols + nc
    out.setflags(write=False)
    return out


def resolve_moves(steps: np.ndarray, cur: np.ndarray, want: np.ndarray, frozen: np.ndarray,
                  forbidden: np.ndarray | None, occ: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Resolve one tick of intents: the conflict rule (see the module docstring).

    Args:
        steps: the store's :func:`step_table`.
        cur: ``(N,)`` flat cells of the robots (distinct).
        want: ``(N,)`` :class:`Direction` values.
        frozen: ``(N,)`` bool, robots that must stay (picking, dropping, paused).
        forbidden: flat bool array of cells no robot may enter (humans), or ``None``.
        occ: flat int array, robot index on each cell of ``cur`` and -1 elsewhere
            (read only).

    Returns:
        ``(new, blocked, collided)``: the flat cells after the tick, the robots whose
        move was refused by another agent (blocked waits) and the robots that
        tried to move into a shelf or off the grid (collisions).

    Raises:
        ValueError: arrays of shapes that do not fit, an intent that is not a
            :class:`Direction` or a cell off the table (the compiled rule
            (:func:`_resolve_core`) does not check its indices).
    """
    cur, want = np.asarray(cur, dtype=np.int64), np.asarray(want, dtype=np.int64)
    frozen, occ = np.asarray(frozen, dtype=np.bool_), np.asarray(occ, dtype=np.int64)
    forbidden = _NO_CELLS if forbidden is None else np.asarray(forbidden, dtype=np.bool_)
    n, cells = cur.size, steps.shape[0]
    # the kernel does not check its indices: a bad one would read or write out of bounds
    if (steps.ndim != 2 or steps.shape[1] != WAIT + 1 or cur.ndim != 1 or want.shape != (n,)
            or frozen.shape != (n,) or occ.shape != (cells,)
            or forbidden.shape not in ((0,), (cells,))):
        raise ValueError(f'resolve_moves: shapes do not fit: steps {steps.shape}, cur '
                         f'{cur.shape}, want {want.shape}, frozen {frozen.shape}, occ '
                         f'{occ.shape}, forbidden {forbidden.shape}')
    if n and (np.count_nonzero(want.view(np.uint64) > WAIT)
              or np.count_nonzero(cur.view(np.uint64) >= cells)):
        raise ValueError(f'resolve_moves: intents must be 0..{WAIT} and cells 0..{cells - 1}')
    new = np.empty(n, dtype=np.int64)
    blocked = np.empty(n, dtype=bool)
    collided = np.empty(n, dtype=bool)
    _resolve_core(steps, cur, want, frozen, forbidden, occ, new, blocked, collided)
    return new, blocked, collided


_NO_CELLS = np.zeros(0, dtype=np.bool_)
"""``forbidden`` of a tick without humans, for :func:`_resolve_core`."""


@functools.cache
def _compile_conflict_rule() -> None:
    """Compile :func:`_resolve_core` (or load it from numba's cache) once per process.

    Called when a twin is built, so that a node compiles at configure time, not inside
    its first tick. Zero robots on a one-cell table: the types of every real call.
    """
    steps = np.full((1, WAIT + 1), -1, dtype=np.int64)
    steps.setflags(write=False)                          # as step_table's
    none = np.zeros(0, dtype=np.int64)
    resolve_moves(steps, none, none, np.zeros(0, dtype=bool), None, np.full(1, -1, np.int64))


@njit_cached
def _resolve_core(steps, cur, want, frozen, forbidden, occ, tgt, blocked,
                  collided):  # pragma: no cover (compiled)
    """:func:`resolve_moves` compiled: fills ``tgt`` (the new cells), ``blocked``, ``collided``.

    One call instead of a few dozen numpy calls on arrays of N robots, whose fixed
    cost was most of a tick (``bench/bench_fleet.py``, env speed). ``forbidden`` of
    length 0: no cell is forbidden. Rounds of refusals until none is left (at most
    N + 1): in a round, a move loses when a robot of lower index moves into the same
    cell or the cell's robot stays; two robots swapping cells both lose; the losers
    stay, which can make more losers next round.
    """
    n = cur.shape[0]
    for i in range(n):
        w = WAIT if frozen[i] else want[i]
        t = steps[cur[i], w]
        collided[i] = t < 0
        if t < 0:
            t = cur[i]
        blocked[i] = False
        if forbidden.shape[0] and w != WAIT and t != cur[i] and forbidden[t]:
            blocked[i] = True
            t = cur[i]
        tgt[i] = t
    if n == 0:
        return
    owner = np.empty(occ.shape[0], dtype=np.int64)
    rev = np.empty(n, dtype=np.bool_)
    for _ in range(n + 1):
        moving = False
        for i in range(n):
            if tgt[i] != cur[i]:
                moving = True
                break
        if not moving:
            break
        for i in range(n):
            owner[tgt[i]] = n
        for i in range(n):
            if tgt[i] != cur[i] and i < owner[tgt[i]]:
                owner[tgt[i]] = i
        for i in range(n):
            if tgt[i] == cur[i]:
                owner[cur[i]] = -1
        refused = False
        for i in range(n):
            r = False
            if tgt[i] != cur[i]:
                if owner[tgt[i]] != i:
                    r = True
                else:
                    j = occ[tgt[i]]
                    r = j >= 0 and tgt[j] == cur[i]
            rev[i] = r
            refused = refused or r
        if not refused:
            break
        for i in range(n):
            if rev[i]:
                tgt[i] = cur[i]
                blocked[i] = True


class DeadlockDetector:
    """Count stalls: no robot progressed for ``k`` ticks while work remained.

    Args:
        k: ticks without progress that make a deadlock (``k >= 1``).
    """

    def __init__(self, k: int = 50) -> None:
        if int(k) < 1:
            raise ValueError(f'the deadlock detector needs k >= 1 ticks, got {k}')
        self.k = int(k)
        self.still = 0
        self.count = 0
        self.deadlocked = False

    def update(self, progress: bool, work: bool) -> bool:
        """Feed one tick; return True when this tick declares a new deadlock."""
        if progress or not work:
            self.still = 0
            self.deadlocked = False
            return False
        self.still += 1
        if self.still >= self.k and not self.deadlocked:
            self.deadlocked = True
            self.count += 1
            return True
        return False


@dataclass
class Task:
    """What one robot carries: one or more pick-lists (a batch).

    Attributes:
        task_ids: the pick-list ids.
        slots: every slot to pick (all lists of the batch).
        stops: ``(flat face, slots picked there)`` in visit order (the exact tour).
        lines: order-lines per pick-list (for throughput).
        assigned: tick at which the robot took the task.
        next_stop: index into ``stops`` of the next face to pick at.
        station: flat station cell of the drop-off (-1 without one).
    """

    task_ids: tuple[str, ...]
    slots: tuple[int, ...]
    stops: list[tuple[int, tuple[int, ...]]]
    lines: tuple[int, ...]
    assigned: int
    next_stop: int = 0
    station: int = -1


@dataclass(frozen=True)
class Completion:
    """A finished task: which robot, when it was assigned and when it ended."""

    robot: int
    task_ids: tuple[str, ...]
    lines: tuple[int, ...]
    assigned: int
    finished: int


def plan_tour(store: Store, slots: Sequence[int], start: Cell) -> tuple[list[int], list[Cell]]:
    """Return the exact visit order (slots) and faces from ``start`` (no return).

    Held–Karp (:func:`~darkstore_sim.routers.optimal_route`) up to
    :data:`~darkstore_sim.routers.MAX_EXACT_ITEMS` items; nearest neighbour
    (the named fallback) beyond.
    """
    slots = list(slots)
    items = [store.slots[s].faces for s in slots]
    router = optimal_route if len(items) <= MAX_EXACT_ITEMS else nearest_neighbour_route
    route = router(store, items, start)
    return [slots[i] for i in route.visit_order], list(route.faces)


@dataclass
class HumanPicker:
    """A person walking their own pick routes at their own pace (never yields).

    Attributes:
        cell: where the person stands.
        period: ticks per cell walked (2: half a robot's speed).
        pick_ticks: ticks standing at a face per pick.
        plan: the cells the person wants to stand on, one per tick, in order.
        last: the cell the person stood on before the last move.
        waited: consecutive ticks the person could not go on.
    """

    cell: int
    period: int = 2
    pick_ticks: int = 3
    plan: deque = field(default_factory=deque)
    last: int = -1
    waited: int = 0


class FleetTwin:
    """N robots and optional human pickers on one store, resolved in synchronous ticks.

    Args:
        store: the geometry (its station cells take the drop-offs).
        n_robots: robots ``robot_0`` … ``robot_{N-1}``.
        starts: start cells, one per robot; by default the walkable cells nearest
            the depot that are not stations (the depot first when there is one robot).
        pick_ticks: ticks per item picked, standing at the face (``>= 0``).
        drop_ticks: ticks of the drop-off on a station cell (``>= 0``).
        drop_off: whether a task ends with a drop-off (False: at the last pick).
        deadlock_ticks: ``K`` of the :class:`DeadlockDetector`.
        humans: number of human pickers.
        human_period: ticks per cell a human walks.
        human_pick_ticks: ticks a human stands at a face per pick.
        human_items: items per human pick-list (uniform over slots).
        seed: seeds the humans' pick-lists and start cells.

    Raises ``ValueError`` for a robot count the store cannot hold (more robots and
    humans than walkable cells), a start cell that is not walkable or shared, or a
    negative tick count.
    """

    def __init__(self, store: Store, n_robots: int, starts: Sequence[Cell] | None = None,
                 pick_ticks: int = 1, drop_ticks: int = 1, drop_off: bool = True,
                 deadlock_ticks: int = 50, humans: int = 0, human_period: int = 2,
                 human_pick_ticks: int = 3, human_items: int = 5, seed: int = 0) -> None:
        self.store = store
        cells = store.walkable_cells
        n_robots, humans = int(n_robots), int(humans)
        if n_robots < 1:
            raise ValueError(f'a fleet needs at least 1 robot, got {n_robots}')
        if humans < 0:
            raise ValueError(f'the number of human pickers must be >= 0, got {humans}')
        if n_robots + humans > len(cells) - 1:
            raise ValueError(f'{n_robots} robots and {humans} humans cannot fit in {store!r}: '
                             f'it has {len(cells)} walkable cells and at least one must stay free')
        for name, v in (('pick_ticks', pick_ticks), ('drop_ticks', drop_ticks)):
            if int(v) < 0:
                raise ValueError(f'{name} must be >= 0, got {v}')
        if int(human_period) < 1 or int(human_pick_ticks) < 0 or int(human_items) < 1:
            raise ValueError('human_period must be >= 1, human_pick_ticks >= 0, '
                             'human_items >= 1')
        self.n = n_robots
        self.cols = store.cols
        self.size = store.rows * store.cols
        self.pick_ticks, self.drop_ticks = int(pick_ticks), int(drop_ticks)
        self.drop_off = bool(drop_off)
        self.walkable = np.ascontiguousarray(store.walkable.ravel())
        self.steps_table = step_table(store)
        _compile_conflict_rule()
        self.station_flat = np.array([self.flat(s) for s in store.stations], dtype=np.int64)
        self.is_station = np.zeros(self.size, dtype=bool)
        self.is_station[self.station_flat] = True
        self.rng = np.random.default_rng(seed)
        self.robot_ids = [f'robot_{k}' for k in range(self.n)]
        self.pos = self._starts(starts)
        self.occ = np.full(self.size, -1, dtype=np.int64)
        self.occ[self.pos] = np.arange(self.n)
        self.dwell = np.zeros(self.n, dtype=np.int64)
        self.phase = np.zeros(self.n, dtype=np.int64)
        self.paused = np.zeros(self.n, dtype=bool)
        self.last_blocked = np.zeros(self.n, dtype=bool)
        self.goal = np.full(self.n, -1, dtype=np.int64)
        self.goal_since = np.zeros(self.n, dtype=np.int64)   # tick the current goal was set
        self.tasks: list[Task | None] = [None] * self.n
        self.task_version = np.zeros(self.n, dtype=np.int64)
        self.steps = np.zeros(self.n, dtype=np.int64)
        self.blocked_waits = np.zeros(self.n, dtype=np.int64)
        self.collisions = np.zeros(self.n, dtype=np.int64)
        self.busy_ticks = np.zeros(self.n, dtype=np.int64)
        self.waits = np.zeros(self.n, dtype=np.int64)
        self.picks = np.zeros(self.n, dtype=np.int64)
        self.completed_count = np.zeros(self.n, dtype=np.int64)
        self.completed: list[Completion] = []
        self.tick_count = 0
        self.detector = DeadlockDetector(deadlock_ticks)
        self.human_items = int(human_items)
        free = [self.flat(c) for c in cells if self.flat(c) not in set(self.pos.tolist())
                and not self.is_station[self.flat(c)]]
        picks = self.rng.choice(len(free), size=humans, replace=False) if humans else []
        self.humans = [HumanPicker(free[int(k)], int(human_period), int(human_pick_ticks))
                       for k in picks]
        self.human_blocked = 0
        self._forbidden = np.zeros(self.size, dtype=bool)

    # ----------------------------------------------------------------- setup
    def flat(self, cell: Cell) -> int:
        """Return the flat index ``row * cols + col`` of a cell."""
        return int(cell[0]) * self.cols + int(cell[1])

    def cell(self, flat: int) -> Cell:
        """Return the ``(row, col)`` of a flat index."""
        return (int(flat) // self.cols, int(flat) % self.cols)

    def _starts(self, starts: Sequence[Cell] | None) -> np.ndarray:
        store = self.store
        if starts is None:
            if self.n == 1:
                return np.array([self.flat(store.depot)], dtype=np.int64)
            order = np.argsort(store.distances_from(store.depot), kind='stable')
            cells = [store.walkable_cells[i] for i in order]
            pick = [c for c in cells if c not in store.stations][:self.n]
            if len(pick) < self.n:
                pick += [c for c in cells if c in store.stations][:self.n - len(pick)]
            starts = pick
        if len(starts) != self.n:
            raise ValueError(f'{len(starts)} start cells for {self.n} robots')
        out = []
        for k, c in enumerate(starts):
            c = (int(c[0]), int(c[1]))
            if not store.is_walkable(c):
                raise ValueError(f'robot {k} cannot start on {c}: not a walkable cell')
            out.append(self.flat(c))
        if len(set(out)) != len(out):
            raise ValueError('two robots cannot start on the same cell')
        return np.array(out, dtype=np.int64)

    # ----------------------------------------------------------------- tasks
    def idle(self) -> list[int]:
        """Return the robots without a task (and not paused)."""
        return [i for i, t in enumerate(self.tasks) if t is None and not self.paused[i]]

    def assign(self, robot: int, task_ids: Sequence[str], slots: Sequence[int],
               lines: Sequence[int] | None = None) -> Task:
        """Give an idle robot a task: pick-lists ``task_ids`` whose items are ``slots``.

        The stops are the exact tour from the robot's cell (:func:`plan_tour`).
        Raises ``ValueError`` for an unknown or busy robot, no slots, a slot out of
        range or a slot listed twice.
        """
        if not 0 <= int(robot) < self.n:
            raise ValueError(f'robot {robot} does not exist (the fleet has {self.n} robots)')
        robot = int(robot)
        if self.tasks[robot] is not None:
            raise ValueError(f'{self.robot_ids[robot]} already runs {self.tasks[robot].task_ids}')
        slots = [int(s) for s in slots]
        if not slots:
            raise ValueError('a task needs at least one slot')
        n_slots = len(self.store.slots)
        bad = [s for s in slots if not 0 <= s < n_slots]
        if bad:
            raise ValueError(f'slot {bad[0]} is outside the {n_slots} slots')
        if len(set(slots)) != len(slots):
            raise ValueError('a task lists a slot twice')
        order, faces = plan_tour(self.store, slots, self.cell(self.pos[robot]))
        stops: dict[int, list[int]] = {}
        for s, f in zip(order, faces):
            stops.setdefault(self.flat(f), []).append(s)
        task = Task(tuple(task_ids), tuple(slots), [(f, tuple(v)) for f, v in stops.items()],
                    tuple(lines) if lines is not None else (len(slots),), self.tick_count)
        if self.drop_off:
            task.station = self._choose_station(task.stops[-1][0], robot)
        self.tasks[robot] = task
        self.task_version[robot] += 1
        self.phase[robot] = Phase.PICK
        self.goal[robot] = task.stops[0][0]
        self.goal_since[robot] = self.tick_count
        self._arrive(np.array([robot]))
        return task

    def goals(self) -> np.ndarray:
        """Return each robot's flat goal cell (-1 when idle): its next stop, then its station."""
        return self.goal.copy()

    def waypoints(self, robot: int) -> list[tuple[int, int]]:
        """Return the remaining ``(flat cell, dwell ticks)`` of a robot's task, in order.

        A robot dwelling now has its current stop first, with the ticks it has left.
        """
        task = self.tasks[robot]
        if task is None:
            return []
        out: list[tuple[int, int]] = []
        if self.phase[robot] == Phase.PICK:
            out = [(f, self.pick_ticks * len(v)) for f, v in task.stops[task.next_stop:]]
        if self.drop_off:
            out.append((task.station, self.drop_ticks))
        if self.dwell[robot] > 0:
            out[0] = (out[0][0], int(self.dwell[robot]))
        return out

    def remaining_work(self) -> np.ndarray:
        """Return, per robot, the ticks its task still needs on an empty store (0 when idle).

        The shortest walk through its remaining :meth:`waypoints` plus every dwell there:
        each tick a robot moves along such a walk or dwells lowers it by one, a step off it
        raises it by one, and a wait leaves it. So the drop of the fleet's sum over a stretch
        of ticks is its net progress (the look-ahead's score,
        :class:`darkstore_picker.fleet_policy.FleetPolicyPlanner`).
        """
        out = np.zeros(self.n, dtype=np.int64)
        dm = self.store.distance_matrix
        index = self.store.cell_index
        for i in range(self.n):
            here = index(self.cell(self.pos[i]))
            total = 0
            for cell, dwell in self.waypoints(i):
                there = index(self.cell(cell))
                total += int(dm[here, there]) + int(dwell)
                here = there
            out[i] = total
        return out

    def fork(self, observed_only: bool = False,
             rng: np.random.Generator | None = None) -> 'FleetTwin':
        """Return a copy to look ahead on: the same store, its own state from here on.

        Ticking, assigning or pausing the copy leaves this twin as it is (and the other
        way round). Its list of completions starts empty.

        Args:
            observed_only: the people keep only what a planner sees of them (where each
                stands and the cell each steps into next, :meth:`human_next`), not their
                routes; past that they walk new random lists in the copy.
            rng: the copy's random state for the people's lists and detours; by default a
                copy of this twin's (then an exact copy replays this twin's future; a
                planner passes its own generator, so it does not learn those draws).
        """
        new = copy.copy(self)
        for name, value in vars(self).items():
            if isinstance(value, np.ndarray) and value.flags.writeable:
                setattr(new, name, value.copy())
        new.tasks = [None if t is None else replace(t, stops=list(t.stops)) for t in self.tasks]
        new.completed = []
        new.detector = copy.copy(self.detector)
        new.rng = copy.deepcopy(self.rng) if rng is None else rng
        new.humans = [replace(h, plan=deque(list(h.plan)[:1] if observed_only else h.plan))
                      for h in self.humans]
        return new

    def _choose_station(self, frm: int, robot: int) -> int:
        """Pick the drop-off station: the nearest, penalised by robots already bound there."""
        store = self.store
        d = store.distance_matrix[store.cell_index(self.cell(frm))]
        best, best_cost = -1, None
        for s in self.station_flat.tolist():
            load = sum(1 for j, t in enumerate(self.tasks)
                       if j != robot and t is not None and t.station == s)
            cost = int(d[store.cell_index(self.cell(s))]) + 4 * load
            if best_cost is None or cost < best_cost:
                best, best_cost = s, cost
        return best

    def cancel(self, robot: int) -> Task | None:
        """End a robot's task where it stands (no drop-off); return the task it had."""
        if not 0 <= int(robot) < self.n:
            raise ValueError(f'robot {robot} does not exist (the fleet has {self.n} robots)')
        robot = int(robot)
        task = self.tasks[robot]
        self.tasks[robot] = None
        self.phase[robot] = Phase.IDLE
        self.goal[robot] = -1
        self.dwell[robot] = 0
        if task is not None:
            self.task_version[robot] += 1
        return task

    def pause(self, robot: int, paused: bool = True) -> None:
        """Pause or resume a robot (a paused robot holds its cell)."""
        if not 0 <= int(robot) < self.n:
            raise ValueError(f'robot {robot} does not exist (the fleet has {self.n} robots)')
        self.paused[int(robot)] = bool(paused)

    # ------------------------------------------------------------------ tick
    @property
    def human_cells(self) -> np.ndarray:
        """Return the flat cells the human pickers hold."""
        return np.array([h.cell for h in self.humans], dtype=np.int64)

    def human_next(self) -> np.ndarray:
        """Return the cell each person is stepping into next (people face where they walk).

        A person standing still (picking, or with nothing planned) gives their own cell.
        """
        return np.array([h.plan[0] if h.plan else h.cell for h in self.humans], dtype=np.int64)

    def frozen(self) -> np.ndarray:
        """Return which robots cannot move this tick (dwelling or paused)."""
        return (self.dwell > 0) | self.paused

    def tick(self, intents: Sequence[int] | np.ndarray) -> dict:
        """Resolve one synchronous tick of robot intents (:class:`Direction` values).

        Returns a dict: ``blocked`` and ``collided`` (bool per robot), ``moved``
        (bool per robot), ``completed`` (the :class:`Completion` s of this tick) and
        ``deadlock`` (True when this tick declared one). Raises ``ValueError`` for a
        wrong number of intents or a value that is not a direction.
        """
        want = np.asarray(intents, dtype=np.int64)
        if want.shape != (self.n,):
            raise ValueError(f'need {self.n} intents, got shape {want.shape}')
        if np.count_nonzero(want.view(np.uint64) > WAIT):     # a negative wraps round, too
            raise ValueError(f'intents must be Direction values 0..{WAIT}')
        forbidden = None
        if self.humans:
            old_humans = self._move_humans()
            forbidden = self._forbidden
            forbidden[:] = False
            forbidden[old_humans] = True
            forbidden[self.human_cells] = True
        frozen = (self.dwell > 0) | self.paused
        goal_before = self.goal.copy()
        cur = self.pos
        new, blocked, collided = resolve_moves(self.steps_table, cur, want, frozen, forbidden,
                                               self.occ)
        moved = new != cur
        movers = moved.nonzero()[0]
        any_moved = bool(movers.size)
        if any_moved:
            self.occ[cur[movers]] = -1
            self.occ[new[movers]] = movers
        self.pos = new
        self.steps += moved
        self.blocked_waits += blocked
        self.collisions += collided
        self.last_blocked = blocked
        has_task = self.phase != 0
        self.busy_ticks += has_task
        free = has_task & ~frozen
        start = free & (want == WAIT) & (new == self.goal)
        self.waits += free & ~(moved | start)
        if np.count_nonzero(start):
            for i in start.nonzero()[0].tolist():
                self.dwell[i] = self._dwell_ticks(i)
        dwelling = self.dwell > 0
        any_dwell = bool(np.count_nonzero(dwelling))
        before = len(self.completed)
        if any_dwell:
            self.dwell = self.dwell - dwelling
            done = np.flatnonzero(dwelling & (self.dwell == 0))
            if done.size:
                self._finish_dwell(done)
        if any_moved and (self.pick_ticks == 0 or self.drop_ticks == 0):
            self._arrive(movers)
        self.tick_count += 1
        self.goal_since[self.goal != goal_before] = self.tick_count
        progress = any_moved or any_dwell
        work = bool(np.count_nonzero(has_task))
        deadlock = self.detector.update(progress, work)
        return {'moved': moved, 'blocked': blocked, 'collided': collided,
                'completed': self.completed[before:], 'deadlock': deadlock}

    def _dwell_ticks(self, robot: int) -> int:
        """Return the ticks the robot's next pick (or drop-off) takes."""
        if self.phase[robot] == Phase.PICK:
            task = self.tasks[robot]
            return self.pick_ticks * len(task.stops[task.next_stop][1])
        return self.drop_ticks

    def _arrive(self, robots: np.ndarray) -> None:
        """Finish at once the instant (0-tick) picks or drops of robots on their goal."""
        here = robots[self.pos[robots] == self.goal[robots]]
        for i in here.tolist():
            if self.phase[i] != Phase.IDLE and self._dwell_ticks(i) == 0:
                self._finish_dwell(np.array([i]))

    def _finish_dwell(self, robots: np.ndarray) -> None:
        for i in robots.tolist():
            if self.phase[i] == Phase.PICK:
                self._pick(i)
            elif self.phase[i] == Phase.TO_STATION:
                self._complete(i)

    def _pick(self, robot: int) -> None:
        task = self.tasks[robot]
        self.picks[robot] += len(task.stops[task.next_stop][1])
        task.next_stop += 1
        if task.next_stop < len(task.stops):
            self.goal[robot] = task.stops[task.next_stop][0]
            self._arrive(np.array([robot]))
        elif self.drop_off:
            self.phase[robot] = Phase.TO_STATION
            self.goal[robot] = task.station
            self._arrive(np.array([robot]))
        else:
            self._complete(robot)

    def _complete(self, robot: int) -> None:
        task = self.tasks[robot]
        self.completed.append(Completion(robot, task.task_ids, task.lines, task.assigned,
                                         self.tick_count + 1))
        self.completed_count[robot] += len(task.task_ids)
        self.tasks[robot] = None
        self.phase[robot] = Phase.IDLE
        self.goal[robot] = -1

    # ---------------------------------------------------------------- humans
    def _human_list(self, h: HumanPicker) -> None:
        """Plan a human's next pick-list: nearest-neighbour walk at the human's pace."""
        store = self.store
        k = min(self.human_items, len(store.slots))
        slots = self.rng.choice(len(store.slots), size=k, replace=False)
        route = nearest_neighbour_route(store, [store.slots[int(s)].faces for s in slots],
                                        self.cell(h.cell))
        faces = {self.flat(f) for f in route.faces}
        for c in route.cells[1:]:
            f = self.flat(c)
            h.plan.extend([f] * h.period)
            if f in faces:
                h.plan.extend([f] * h.pick_ticks)
                faces.discard(f)

    def _move_humans(self) -> np.ndarray:
        """Move every human one tick along its plan; return their cells before the tick."""
        old = self.human_cells
        robots = set(self.pos.tolist())
        held = set(old.tolist())
        for h in self.humans:
            if not h.plan:
                self._human_list(h)
            nxt = h.plan[0]
            if nxt != h.cell and (nxt in robots or nxt in held):
                h.waited += 1
                self.human_blocked += 1
                if h.waited >= 10:
                    self._human_detour(h, held | robots)
                continue
            h.plan.popleft()
            h.waited = 0
            if nxt != h.cell:
                held.discard(h.cell)
                held.add(nxt)
                h.last, h.cell = h.cell, nxt
        return old

    def _human_detour(self, h: HumanPicker, taken: set[int]) -> None:
        """Step a person stuck for 10 ticks aside (people walk around); a new list follows.

        The person steps into a free neighbour cell; with none free, they turn to a
        neighbour a robot holds (not the one they were stuck on) and wait for it to
        clear, as a person backing out of an aisle would.
        """
        wanted = h.plan[0] if h.plan else -1
        nbrs = [self.flat(c) for c in self.store.neighbours(self.cell(h.cell))]
        free = [c for c in nbrs if c not in taken]
        if not free:
            people = {p.cell for p in self.humans}
            free = [c for c in nbrs if c not in people and c != wanted]
        if not free:
            return
        step = free[int(self.rng.integers(len(free)))]
        h.plan.clear()
        h.plan.extend([step] * h.period)
        h.waited = 0

    # ----------------------------------------------------------------- views
    def modes(self) -> np.ndarray:
        """Return the :class:`Mode` of every robot (as ``FleetRobotState.mode``)."""
        out = np.where(self.phase == Phase.IDLE, Mode.IDLE, Mode.MOVING)
        out = np.where(self.last_blocked & (self.phase != Phase.IDLE), Mode.BLOCKED, out)
        out = np.where((self.dwell > 0) & (self.phase == Phase.PICK), Mode.PICKING, out)
        out = np.where((self.dwell > 0) & (self.phase == Phase.TO_STATION), Mode.DROPPING, out)
        return np.where(self.paused, Mode.PAUSED, out).astype(np.int64)

    def robot_state(self, robot: int) -> dict:
        """Return one robot as ``FleetRobotState`` fields (plain Python values)."""
        task = self.tasks[robot]
        r, c = self.cell(self.pos[robot])
        return {'robot_id': self.robot_ids[robot], 'row': r, 'col': c,
                'mode': int(self.modes()[robot]),
                'task_ids': list(task.task_ids) if task else [],
                'steps': int(self.steps[robot]), 'blocked_waits': int(self.blocked_waits[robot]),
                'picks': int(self.picks[robot]), 'completed': int(self.completed_count[robot]),
                'collisions': int(self.collisions[robot])}

    def cells(self) -> list[Cell]:
        """Return every robot's ``(row, col)``."""
        return [self.cell(p) for p in self.pos]

    def conflicts(self, before: np.ndarray) -> int:
        """Count rule violations between ``before`` and now (an independent check).

        Shared cells, swaps and robots on a human's cell; the rule makes this 0.
        """
        now = self.pos
        shared = now.size - np.unique(now).size
        a, b = np.meshgrid(np.arange(self.n), np.arange(self.n))
        swap = int(((before[a] == now[b]) & (before[b] == now[a]) & (a < b)
                    & (before[a] != now[a])).sum())
        human = int(np.isin(now, self.human_cells).sum()) if self.humans else 0
        return int(shared + swap + human)

