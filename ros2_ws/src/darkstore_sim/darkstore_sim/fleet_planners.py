# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Fleet planners: what the fleet twin shows → one intent (a Direction) per robot.

They sit beside the single-robot routers and never move a robot themselves: the
:class:`~darkstore_sim.fleet.FleetTwin` applies the intents with its conflict rule,
so a planner's mistake is a blocked wait, never a collision. Each planner has
``reset(twin)`` and ``plan(twin) -> np.ndarray`` (``Direction`` per robot). Every
robot's route follows the exact tour its task was given (stops in Held–Karp
order, then a station); planners decide only *how* to walk between stops.

``independent``
    Each robot walks its shortest path to its next stop as if alone and waits
    while the next cell is taken (the cost of ignoring each other). Head-on
    meetings in a one-cell aisle never resolve: the deadlock detector counts them.
``prioritized``
    Prioritized planning with a space-time :class:`ReservationTable` over the
    whole remaining task (cooperative A*, Silver 2005): stops and pick/drop
    dwells are reserved, each robot's plan avoids the cells and edges of every
    plan made before it. A robot that gets a new task is planned against the
    others' reservations; a failed search, or any robot off its plan (a human in
    the way), replans every robot, with random-restart priority orders on failure.
``prioritized_orders``
    ``prioritized`` given a time budget like the learned policy's look-ahead: whenever
    it plans, it also replans every robot in random priority orders and keeps the joint
    plan that ends soonest in sum (:class:`PrioritizedOrders`).
``pibt``
    Priority inheritance with backtracking (Okumura et al., 2022), one step per
    tick; a robot standing at a pick face or station keeps top priority.

Humans are seen only as they move: their cells and the cell each is stepping into
are avoided, and a robot standing in that cell moves away if it can.

Planners are found and built by name, with their options, in
:mod:`darkstore_sim.planner_plugins` (built-ins and entry-point plug-ins alike).
"""

from __future__ import annotations

import collections
import copy
from functools import lru_cache
import heapq
import itertools
from typing import Protocol

import numpy as np

from darkstore_sim.fleet import FleetTwin, WAIT
from darkstore_sim.store import Direction, MOVE_DIRECTIONS, Store


class FleetPlanner(Protocol):
    """A fleet planner: ``reset`` once per twin, ``plan`` once per tick."""

    name: str

    def reset(self, twin: FleetTwin) -> None:
        """Forget everything about a previous twin."""

    def plan(self, twin: FleetTwin) -> np.ndarray:
        """Return one :class:`Direction` value per robot for the next tick.

        A planner with a safety layer (``mappo``: the action mask) also keeps
        two integer attributes, zeroed by ``reset``: ``decisions`` (robot
        decisions it made) and ``overrides`` (those where the safety layer
        replaced the action the planner proper chose). Any planner may name
        further integer attributes in a ``counters`` tuple (``prioritized``: its
        replans and failures); see :func:`darkstore_sim.planner_plugins.planner_counters`,
        which puts them in the fleet sim's ``/diagnostics``.
        """


class Graph:
    """The store's walkable cells as flat indices, with neighbours and distances.

    Args:
        store: the geometry; distances come from :attr:`Store.distance_matrix`.
    """

    def __init__(self, store: Store) -> None:
        self.store = store
        self.cols = store.cols
        size = store.rows * store.cols
        self.widx = np.full(size, -1, dtype=np.int64)
        cells = store.walkable_cells
        for i, (r, c) in enumerate(cells):
            self.widx[r * self.cols + c] = i
        self.dist = store.distance_matrix
        self.nbrs: dict[int, list[tuple[int, int]]] = {}
        for r, c in cells:
            f = r * self.cols + c
            self.nbrs[f] = [(nr * self.cols + nc, int(self._dir(f, nr * self.cols + nc)))
                            for nr, nc in store.neighbours((r, c))]
        # next_hop[cell, goal]: the first direction (MOVE order) of a shortest path.
        n = len(cells)
        hop = np.full((n, n), WAIT, dtype=np.int8)
        done = np.eye(n, dtype=bool)
        for d in MOVE_DIRECTIONS:
            nb = np.full(n, -1, dtype=np.int64)
            for f, lst in self.nbrs.items():
                for g, dd in lst:
                    if dd == int(d):
                        nb[self.widx[f]] = self.widx[g]
            ok = nb >= 0
            closer = np.zeros((n, n), dtype=bool)
            closer[ok] = self.dist[nb[ok]] == self.dist[ok] - 1
            take = closer & ~done
            hop[take] = int(d)
            done |= take
        self.next_hop = hop

    def _dir(self, a: int, b: int) -> Direction:
        delta = b - a
        if delta == -self.cols:
            return Direction.UP
        if delta == self.cols:
            return Direction.DOWN
        if delta == 1:
            return Direction.RIGHT
        if delta == -1:
            return Direction.LEFT
        return Direction.WAIT

    def d(self, a: int, b: int) -> int:
        """Return the walking distance between two flat cells."""
        return int(self.dist[self.widx[a], self.widx[b]])


@lru_cache(maxsize=8)
def graph_of(store: Store) -> Graph:
    """Return the :class:`Graph` of a store, built once per store."""
    return Graph(store)


def human_view(twin: FleetTwin) -> tuple[set[int], set[int]]:
    """Return the cells humans hold and the cells they are stepping into."""
    if not twin.humans:
        return set(), set()
    held = set(twin.human_cells.tolist())
    ahead = set(twin.human_next().tolist()) - held
    return held, ahead


# ------------------------------------------------------------------ independent
class IndependentPlanner:
    """Shortest path to the next stop as if alone; wait while blocked (baseline)."""

    name = 'independent'

    def reset(self, twin: FleetTwin) -> None:
        """Build the store's next-hop table (the planner keeps no other state)."""
        self.graph = graph_of(twin.store)

    def plan(self, twin: FleetTwin) -> np.ndarray:
        """Next hop of each robot's shortest path (vectorised); idle robots wait."""
        g = self.graph
        goal = twin.goal
        has = goal >= 0
        out = np.full(twin.n, WAIT, dtype=np.int64)
        if has.any():
            out[has] = g.next_hop[g.widx[twin.pos[has]], g.widx[goal[has]]]
        return out


# ------------------------------------------------------------------------ PIBT
SHIELDS = ('mask', 'pibt', 'pibt_ranked')
"""Safety layers of a learned fleet policy: the action mask alone; the mask then PIBT
(:meth:`PIBTPlanner.plan` with the policy's moves as first choices, PIBT's cost-to-go
order after them); or ``pibt_ranked``, the same with the policy's own order of every
move after the first (``ranking``: CS-PIBT with the learned preferences, Veerapaneni et
al., ICAPS 2024). ``pibt_ranked`` is a run-time layer only (training takes mask or pibt)."""
TRAINING_SHIELDS = ('mask', 'pibt')
"""The safety layers a fleet training run can put between its draws and the twin."""
DEFAULT_SHIELD = 'pibt'
"""The learned fleet policy's safety layer unless told otherwise (chosen on validation:
training/EXPERIMENTS.md, session 6)."""
LOOKAHEAD_TICKS = (0, 64)
"""The learned fleet policy's look-ahead in ticks, off (0) … longest."""
LOOKAHEAD_ROLLOUTS = (2, 64)
"""Candidate draws per tick of a look-ahead, fewest … most."""
PRIORITY_ORDERS = (1, 1024)
"""Priority orders tried per planning tick by ``prioritized_orders``, fewest … most."""
DEFAULT_ORDERS = 64
"""``prioritized_orders``' candidates per planning tick unless told otherwise: the most (a
power of two) whose mean plan time at N = 8 on 13 × 13 stays within that of the served
look-ahead over the learned policy, timed side by side (runs/s16f/rule.txt: 27.5 ms at 64,
35.7 ms at 128, the look-ahead 32.5 ms)."""
DEFAULT_LOOKAHEAD = (16, 16)
"""How the fleet sim serves the learned policy unless told otherwise: ticks and draws of its
look-ahead (chosen on validation and shipped by rule runs/s14f/rule.txt, session 14)."""


def parse_lookahead(spec: str, off: bool = False) -> tuple[int, int]:
    """Return ``(ticks, rollouts)`` of a command line's look-ahead ``TICKS:ROLLOUTS``.

    ``off``: ``0`` is accepted too, as ``(0, 0)`` (no look-ahead). ``ValueError`` with the
    reason otherwise (TICKS >= 1 and ROLLOUTS >= 2; :class:`FleetPolicyPlanner` checks the
    upper bounds, :data:`LOOKAHEAD_TICKS` and :data:`LOOKAHEAD_ROLLOUTS`).
    """
    form = 'TICKS:ROLLOUTS' + (' or 0 for none' if off else '')
    try:
        parts = [int(x) for x in spec.split(':')]
    except ValueError:
        raise ValueError(f'a look-ahead is {form}, got {spec!r}') from None
    if off and parts == [0]:
        return 0, 0
    if len(parts) != 2:
        raise ValueError(f'a look-ahead is {form}, got {spec!r}')
    if parts[0] < 1 or parts[1] < 2:
        raise ValueError(f'a look-ahead needs TICKS >= 1 and ROLLOUTS >= 2, got {spec!r}')
    return parts[0], parts[1]


class PIBTPlanner:
    """PIBT: priority inheritance with backtracking, one step per tick.

    Each tick, robots in decreasing priority choose their next cell among their
    neighbours and their own cell, nearest to their goal first (ties: a free cell
    before one another robot stands on). A robot that wants
    a cell held by a robot not yet decided lends it its priority: that robot must
    move away first (never into the asker's cell, so no swap), and backtracks by
    reporting failure when it cannot, so the asker tries its next choice. A robot
    that is picking or dropping keeps top priority (it stays; everyone routes
    around it). Priorities grow by one each tick a robot is not at its goal and
    reset when it reaches one, so every robot eventually becomes the highest.

    Why every goal is reached here: Okumura et al. (PIBT, AIJ 2022, Thm. 1) show
    that in a graph where every pair of adjacent vertices lies on a simple cycle,
    the robot of highest priority reaches its goal in finite time (it can always
    push the others around the cycle through its next vertex), and with priorities
    that grow until the goal is reached every robot becomes highest in turn, so
    every robot reaches its goal. Our aisle graph is a *ladder*: every aisle runs
    from the front aisle to the rear aisle (or between cross aisles), so every edge
    lies on the cycle aisle → rear aisle → next aisle → front aisle; no dead ends.
    The theorem needs fewer robots than cells and no fixed obstacles on the cycle:
    a robot dwelling at a face is a fixed obstacle for its dwell only (finite), a
    human is not bound by priorities, so with humans the guarantee does not hold
    (the benchmark counts what happens).
    """

    name = 'pibt'

    def __init__(self, seed: int = 0) -> None:
        self.seed = seed

    def reset(self, twin: FleetTwin) -> None:
        """Start priorities over for a new twin."""
        self.graph = graph_of(twin.store)
        self.rng = np.random.default_rng(self.seed)
        self.base = self.rng.random(twin.n) / 2
        self.prio = self.base.copy()
        self.last_goal = np.full(twin.n, -2, dtype=np.int64)

    def fork(self) -> 'PIBTPlanner':
        """Return a copy with this planner's priorities, to plan on a forked twin."""
        new = copy.copy(self)
        new.prio, new.last_goal = self.prio.copy(), self.last_goal.copy()
        return new

    def plan(self, twin: FleetTwin, first: np.ndarray | None = None,
             ranking: np.ndarray | None = None) -> np.ndarray:
        """Decide every robot's next cell with PIBT; return the moves that reach them.

        ``first`` (one Direction per robot) puts that move at the head of each robot's
        candidates, the rest in PIBT's own order (cost-to-go): PIBT as a collision
        shield for another policy's choices (CS-PIBT, Veerapaneni et al., ICAPS 2024).
        ``ranking`` (``(N, 5)``, the place of each Direction in a robot's preference, 0
        first; a row of -1: none) orders all of that robot's candidates instead, ties
        and unranked rows in PIBT's order; with both, ``ranking`` decides where given.
        Priorities, inheritance and the no-swap rule are unchanged, so the result is as
        collision-free as PIBT's own; a robot keeps its choice unless a robot of higher
        priority needs the cell (or the choice is a swap, a shelf or a human's cell).
        """
        if first is not None:
            first = np.asarray(first, dtype=np.int64)
            if first.shape != (twin.n,):
                raise ValueError(f'first must hold one move per robot ({twin.n}), '
                                 f'got shape {first.shape}')
        self._first = first
        if ranking is not None:
            ranking = np.asarray(ranking, dtype=np.int64)
            if ranking.shape != (twin.n, 5):
                raise ValueError(f'ranking must hold 5 places per robot ({twin.n}), '
                                 f'got shape {ranking.shape}')
        self._ranking = ranking
        g = self.graph
        n = twin.n
        pos = twin.pos.tolist()
        goal = twin.goal
        frozen = twin.frozen()
        changed = goal != self.last_goal
        self.prio = np.where(changed | (goal < 0) | (twin.pos == goal), self.base, self.prio + 1)
        self.last_goal = goal.copy()
        held, ahead = human_view(twin)
        blocked = held | ahead
        self._goal = [int(x) if x >= 0 else pos[i] for i, x in enumerate(goal.tolist())]
        self._pos = pos
        self._next: list[int] = [-1] * n
        self._owner_now = {c: i for i, c in enumerate(pos)}
        self._owner_next: dict[int, int] = {}
        self._blocked = blocked
        self._leave = {i for i, c in enumerate(pos) if c in ahead}
        for i in np.flatnonzero(frozen).tolist():
            self._next[i] = pos[i]
            self._owner_next[pos[i]] = i
        prio = np.where(frozen | ((goal >= 0) & (twin.pos == goal)), np.inf, self.prio)
        for i in np.argsort(-prio, kind='stable').tolist():
            if self._next[i] == -1:
                self._pibt(i, -1)
        out = np.empty(n, dtype=np.int64)
        for i in range(n):
            out[i] = int(g._dir(pos[i], self._next[i]))
        return out

    def _pibt(self, i: int, parent_cell: int) -> bool:
        g = self.graph
        here = self._pos[i]
        gi = g.widx[self._goal[i]]
        dist = g.dist
        occupied = self._owner_now
        f = -1 if self._first is None else int(self._first[i])
        rank = None if self._ranking is None or self._ranking[i, 0] < 0 else self._ranking[i]
        if rank is None:
            cands = [(int(d) != f, int(dist[g.widx[c], gi]), c in occupied, k, c)
                     for k, (c, d) in enumerate(g.nbrs[here])]
            stay_first = f != WAIT
        else:
            cands = [(int(rank[int(d)]), int(dist[g.widx[c], gi]), c in occupied, k, c)
                     for k, (c, d) in enumerate(g.nbrs[here])]
            stay_first = int(rank[WAIT])
        stay_cost = int(dist[g.widx[here], gi]) + (1000 if i in self._leave else 0)
        cands.append((99 if i in self._leave else stay_first, stay_cost, False, 9, here))
        cands.sort()
        for *_, v in cands:
            if v in self._owner_next or v == parent_cell or v in self._blocked:
                continue
            k = self._owner_now.get(v, -1)
            if k >= 0 and k != i and self._next[k] == here:
                continue  # k already moves into our cell: taking its cell would be a swap
            self._next[i] = v
            self._owner_next[v] = i
            if k >= 0 and k != i and self._next[k] == -1:
                if not self._pibt(k, here):
                    if self._owner_next.get(v) == i:
                        del self._owner_next[v]
                    self._next[i] = -1
                    continue
            return True
        self._next[i] = here
        self._owner_next[here] = i
        return False


# ---------------------------------------------------------------- prioritized
def _walk_back(parent: dict[tuple[int, int], tuple[int, int] | None],
               state: tuple[int, int]) -> list[int]:
    """Return the cells of a space-time search's path to ``state``, first cell first."""
    path = []
    key: tuple[int, int] | None = state
    while key is not None:
        path.append(key[0])
        key = parent[key]
    return path[::-1]


class ReservationTable:
    """Space-time reservations: which robot holds which cell at which tick.

    A robot holds a cell at tick ``t`` (:meth:`reserve`) or from tick ``t`` on
    (:meth:`reserve_from`). Booking a cell that another robot holds raises
    ``ValueError``: the table never double-books. Edge conflicts (two robots
    swapping cells between ``t`` and ``t + 1``) are found by :meth:`move_free`.
    """

    def __init__(self) -> None:
        self.at: dict[int, dict[int, int]] = {}
        self.forever: dict[int, tuple[int, int]] = {}
        self.keys: dict[int, list[tuple[int, int]]] = {}

    def holder(self, t: int, cell: int) -> int:
        """Return the robot holding ``cell`` at ``t``, or -1."""
        k = self.at.get(cell, {}).get(t, -1)
        if k >= 0:
            return k
        f = self.forever.get(cell)
        return f[1] if f is not None and t >= f[0] else -1

    def free(self, t: int, cell: int, robot: int) -> bool:
        """Return whether ``robot`` may stand on ``cell`` at ``t``."""
        k = self.holder(t, cell)
        return k < 0 or k == robot

    def move_free(self, t: int, a: int, b: int, robot: int) -> bool:
        """Return whether ``robot`` may go ``a`` (at ``t``) → ``b`` (at ``t + 1``): no swap."""
        if not self.free(t + 1, b, robot):
            return False
        k = self.holder(t, b)
        return not (k >= 0 and k != robot and self.holder(t + 1, a) == k)

    def free_from(self, t: int, cell: int, robot: int) -> bool:
        """Return whether nobody else holds ``cell`` at any tick ``>= t``."""
        f = self.forever.get(cell)
        if f is not None and f[1] != robot:
            return False
        return all(tt < t or k == robot for tt, k in self.at.get(cell, {}).items())

    def reserve(self, robot: int, t: int, cell: int) -> None:
        """Hold ``cell`` at ``t`` for ``robot``; ``ValueError`` if another robot holds it."""
        k = self.holder(t, cell)
        if k >= 0 and k != robot:
            raise ValueError(f'cell {cell} at tick {t} is already reserved by robot {k}')
        self.at.setdefault(cell, {})[t] = robot
        self.keys.setdefault(robot, []).append((cell, t))

    def reserve_from(self, robot: int, t: int, cell: int) -> None:
        """Hold ``cell`` for ``robot`` from ``t`` on; ``ValueError`` if anyone else would clash."""
        if not self.free_from(t, cell, robot):
            raise ValueError(f'cell {cell} from tick {t} on is already reserved by another robot')
        self.forever[cell] = (t, robot)
        self.keys.setdefault(robot, []).append((cell, -1))

    def release(self, robot: int) -> None:
        """Drop every reservation of ``robot``."""
        for cell, t in self.keys.pop(robot, []):
            if t < 0:
                if self.forever.get(cell, (0, -1))[1] == robot:
                    del self.forever[cell]
            else:
                slot = self.at.get(cell)
                if slot is not None and slot.get(t) == robot:
                    del slot[t]

    def clear(self) -> None:
        """Drop every reservation."""
        self.at.clear()
        self.forever.clear()
        self.keys.clear()

    def snapshot(self) -> tuple:
        """Return a copy of every reservation, for :meth:`restore` (a trial replan)."""
        return ({c: dict(v) for c, v in self.at.items()}, dict(self.forever),
                {k: list(v) for k, v in self.keys.items()})

    def restore(self, state: tuple) -> None:
        """Put back the reservations of a :meth:`snapshot` (which stays usable)."""
        at, forever, keys = state
        self.at = {c: dict(v) for c, v in at.items()}
        self.forever = dict(forever)
        self.keys = {k: list(v) for k, v in keys.items()}


class PrioritizedPlanner:
    """Prioritized planning: cooperative A* over a space-time reservation table.

    Args:
        restarts: random priority orders tried after a failed full replan.
        rest_ticks: ticks a robot's last cell stays reserved after its plan ends
            (it then gets its next task and replans). A robot without a task holds its
            cell from now on; if the others cannot all be planned round the cells so held,
            the robots without a task make way instead (:meth:`_make_way`, counted in
            ``make_ways``, the plans kept in which one walked): planned last, each steps to
            the nearest cell nobody needs.
        slack: a search gives up after ``distance + slack`` ticks per leg.
        expansions: a search also gives up after this many expanded states.
        backoff: ticks to wait after every priority order failed before trying again
            (meanwhile robots without a plan wait; the twin keeps everyone safe).
        seed: seeds the random restarts.
    """

    name = 'prioritized'
    counters = ('replans', 'failures', 'full_replans', 'make_ways')

    def __init__(self, restarts: int = 3, rest_ticks: int = 0, slack: int = 80,
                 expansions: int = 4000, backoff: int = 4, seed: int = 0) -> None:
        self.restarts, self.rest_ticks, self.slack = restarts, rest_ticks, slack
        self.expansions, self.backoff = expansions, backoff
        self.seed = seed

    def reset(self, twin: FleetTwin) -> None:
        """Drop all plans and reservations."""
        self.graph = graph_of(twin.store)
        self.table = ReservationTable()
        self.rng = np.random.default_rng(self.seed)
        self.plans: list[list[int]] = [[] for _ in range(twin.n)]
        self.start = np.zeros(twin.n, dtype=np.int64)
        self.version = np.full(twin.n, -1, dtype=np.int64)
        self.replans = 0
        self.failures = 0
        self.full_replans = 0
        self.make_ways = 0
        self.wait_until = -1
        self.pending = False

    # ---------------------------------------------------------------- search
    def _astar(self, robot: int, start: int, t0: int, goal: int, dwell: int, final: bool,
               avoid: set[int], horizon: int, pinned: bool = False
               ) -> tuple[list[int], int] | None:
        """Space-time A* from ``(start, t0)`` to ``goal``, then ``dwell`` ticks there.

        Returns the cells from ``t0`` to the end of the dwell (inclusive) and the tick
        of that end, or ``None``. With ``final`` the goal must also be free for
        ``rest_ticks`` after the dwell. ``avoid``: cells to keep off for ``horizon``
        ticks (humans). ``pinned``: the robot is dwelling at ``start == goal`` now.
        """
        g = self.graph
        table = self.table
        gi = g.widx[goal]
        dist = g.dist
        h0 = int(dist[g.widx[start], gi])
        limit = t0 + h0 + self.slack
        tail = dwell + (self.rest_ticks if final else 0)
        counter = itertools.count()
        heap = [(h0, -t0, next(counter), start, t0)]
        parent: dict[tuple[int, int], tuple[int, int] | None] = {(start, t0): None}

        def can_stay(t: int) -> bool:
            return all(table.free(t + k, goal, robot) for k in range(1, tail + 1))

        if pinned and not can_stay(t0):
            return None  # a robot in the middle of a dwell cannot walk away
        budget = self.expansions
        while heap and budget > 0:
            budget -= 1
            _, _, _, cell, t = heapq.heappop(heap)
            if cell == goal and can_stay(t):
                path = _walk_back(parent, (cell, t))
                path.extend([cell] * dwell)
                return path, t + dwell
            if t >= limit:
                continue
            for v in [c for c, _ in g.nbrs[cell]] + [cell]:
                key = (v, t + 1)
                if key in parent:
                    continue
                if t + 1 - t0 <= horizon and v in avoid:
                    continue
                if v == cell:
                    if not table.free(t + 1, v, robot):
                        continue
                elif not table.move_free(t, cell, v, robot):
                    continue
                parent[key] = (cell, t)
                f = t + 1 - t0 + int(dist[g.widx[v], gi])
                heapq.heappush(heap, (f + t0, -(t + 1), next(counter), v, t + 1))
        return None

    def _plan_robot(self, twin: FleetTwin, i: int, now: int, avoid: set[int],
                    first: int | None = None, make_way: bool = False) -> bool:
        """Plan and reserve robot ``i``'s whole remaining task; False if a leg fails.

        ``first``: the cell robot ``i`` is known to stand on at ``now + 1`` (a move it
        has already committed to); the search then starts there, one tick later.
        ``make_way``: a robot without a task that cannot keep its cell walks to the nearest
        one nobody needs from then on (:meth:`_make_way`) instead of failing.
        """
        table = self.table
        table.release(i)
        cell = int(twin.pos[i])
        stops = twin.waypoints(i)
        if (make_way and not stops and first is None and not twin.paused[i]
                and not table.free_from(now, cell, i)):
            path = self._make_way(i, cell, now, avoid)
            if path is None:
                self.plans[i], self.start[i] = [cell], now
                return False
            for k, c in enumerate(path):
                table.reserve(i, now + k, c)
            table.reserve_from(i, now + len(path) - 1, path[-1])
            self.plans[i], self.start[i] = path, now
            return True
        lead = [cell] if first is None else [cell, int(first)]
        if first is not None and not (table.free(now, cell, i)
                                      and table.move_free(now, cell, int(first), i)):
            self.plans[i], self.start[i] = [cell], now
            return False
        if not stops:
            self.plans[i], self.start[i] = lead, now
            if table.free_from(now + len(lead) - 1, lead[-1], i):
                if first is not None:
                    table.reserve(i, now, cell)
                table.reserve_from(i, now + len(lead) - 1, lead[-1])
                return True
            return False
        path, t = lead, now + len(lead) - 1
        pinned = bool(twin.dwell[i] > 0) and first is None
        for k, (goal, dwell) in enumerate(stops):
            found = self._astar(i, path[-1], t, goal, dwell, k == len(stops) - 1, avoid, 3,
                                pinned and k == 0)
            if found is None:
                table.release(i)
                self.plans[i], self.start[i] = [cell], now
                return False
            leg, t = found
            path.extend(leg[1:])
        for k, c in enumerate(path):
            table.reserve(i, now + k, c)
        for k in range(1, self.rest_ticks + 1):
            table.reserve(i, now + len(path) - 1 + k, path[-1])
        self.plans[i], self.start[i] = path, now
        return True

    def _plan_in_order(self, twin: FleetTwin, now: int, avoid: set[int],
                       order: list[int], stop: bool = False) -> bool:
        """Clear the table and plan every robot in ``order``; False if one failed.

        ``stop``: give up at the first robot that fails; the robots after it in the order
        are not planned and keep their old plans without reservations (the table was
        cleared), so the caller must restore both (:meth:`replan_in_order` does). Otherwise
        every robot is planned (those after a failure get theirs).
        """
        self.table.clear()
        frozen = twin.frozen()
        # idle and frozen robots first: they hold their cells, the others go round them
        held = sorted(order, key=lambda i: not (frozen[i] or twin.goal[i] < 0))
        if self._plan_robots(twin, now, avoid, held, stop):
            return True
        idle = [i for i in order if twin.goal[i] < 0 and not frozen[i]]
        if not idle:
            return False
        # an idle robot's cell was in the way (a station cell, the one way along an aisle):
        # the idle robots make way instead. They hold their cells for this tick and the next
        # (they cannot be gone sooner), the others plan, then each idle robot goes to the
        # nearest cell nobody needs from then on (_plan_robot, make_way)
        self.table.clear()
        for i in idle:
            cell = int(twin.pos[i])
            self.table.reserve(i, now, cell)
            self.table.reserve(i, now + 1, cell)
        rest = sorted((i for i in order if i not in idle), key=lambda i: not frozen[i])
        if not self._plan_robots(twin, now, avoid, rest + idle, stop, make_way=True):
            return False
        # counted once per plan kept in which a robot without a task walks out of the way
        self.make_ways += int(any(len(self.plans[i]) > 1 for i in idle))
        return True

    def _plan_robots(self, twin: FleetTwin, now: int, avoid: set[int], order: list[int],
                     stop: bool, make_way: bool = False) -> bool:
        """Plan the robots in ``order`` on the table as it is; False if one failed."""
        if stop:
            return all(self._plan_robot(twin, i, now, avoid, make_way=make_way) for i in order)
        return all([self._plan_robot(twin, i, now, avoid, make_way=make_way) for i in order])

    def _make_way(self, robot: int, cell: int, now: int, avoid: set[int]) -> list[int] | None:
        """Return the cells (from ``now``) of the soonest walk to a cell nobody needs after.

        A space-time breadth-first search over the table from ``(cell, now)``: the first
        state ``(v, t)``, ``t > now``, with ``v`` free from ``t`` on; humans' cells kept off
        for 3 ticks as in :meth:`_astar`; ``None`` past ``slack`` ticks or ``expansions``.
        """
        g, table = self.graph, self.table
        parent: dict[tuple[int, int], tuple[int, int] | None] = {(cell, now): None}
        queue = collections.deque([(cell, now)])
        budget = self.expansions
        while queue and budget > 0:
            budget -= 1
            c, t = queue.popleft()
            if t > now and table.free_from(t, c, robot):
                return _walk_back(parent, (c, t))
            if t >= now + self.slack:
                continue
            for v in [c] + [n for n, _ in g.nbrs[c]]:
                if (v, t + 1) in parent or (t + 1 - now <= 3 and v in avoid):
                    continue
                if not (table.free(t + 1, v, robot) if v == c
                        else table.move_free(t, c, v, robot)):
                    continue
                parent[(v, t + 1)] = (c, t)
                queue.append((v, t + 1))
        return None

    def _replan_all(self, twin: FleetTwin, now: int, avoid: set[int]) -> None:
        """Replan every robot; try random priority orders when one fails."""
        self.full_replans += 1
        frozen = twin.frozen()
        base = sorted(range(twin.n), key=lambda i: (not frozen[i], twin.goal[i] < 0, i))
        orders = [base] + [list(self.rng.permutation(twin.n)) for _ in range(self.restarts)]
        for order in orders:
            if self._plan_in_order(twin, now, avoid, order):
                self.pending = False
                return
            self.failures += 1
        # no order worked: robots without a plan wait; try again after the backoff
        self.pending = True
        self.wait_until = now + self.backoff

    def plan(self, twin: FleetTwin) -> np.ndarray:
        """Follow the reserved plans; plan robots with new tasks; replan when off plan."""
        now = twin.tick_count
        n = twin.n
        held, ahead = human_view(twin)
        avoid = held | ahead
        off = False
        for i in range(n):
            k = now - self.start[i]
            p = self.plans[i]
            expect = p[min(k, len(p) - 1)] if p else -1
            if expect != int(twin.pos[i]):
                off = True
                break
        new = [i for i in range(n) if twin.task_version[i] != self.version[i]]
        if now < self.wait_until:
            pass
        elif (off or self.pending
              or (avoid and any(c in avoid for i in range(n) for c in self._ahead(i, now, 3)))):
            self.version = twin.task_version.copy()
            self._replan_all(twin, now, avoid)
        elif new:
            self.version = twin.task_version.copy()
            self.replans += len(new)
            for i in new:
                if not self._plan_robot(twin, i, now, avoid):
                    self._replan_all(twin, now, avoid)
                    break
        return self._moves(twin)

    def _moves(self, twin: FleetTwin) -> np.ndarray:
        """Return each robot's next step along its reserved plan (WAIT off it or at its end)."""
        now = twin.tick_count
        out = np.full(twin.n, WAIT, dtype=np.int64)
        g = self.graph
        for i in range(twin.n):
            p = self.plans[i]
            k = now - self.start[i]
            if p and k + 1 < len(p) and p[k] == twin.pos[i]:
                out[i] = int(g._dir(p[k], p[k + 1]))
        return out

    def _ahead(self, i: int, now: int, k: int) -> list[int]:
        p = self.plans[i]
        j = now - self.start[i]
        return p[j + 1:j + 1 + k] if p else []

    def fork(self) -> 'PrioritizedPlanner':
        """Return a copy with this planner's plans and reservations, to plan on a forked twin.

        Planning with the copy leaves this planner as it is; it has its own random state.
        """
        new = copy.copy(self)
        new.table = ReservationTable()
        new.table.at, new.table.forever, new.table.keys = self.table.snapshot()
        new.plans = [list(p) for p in self.plans]
        new.start, new.version = self.start.copy(), self.version.copy()
        new.rng = copy.deepcopy(self.rng)
        return new

    def replan_in_order(self, twin: FleetTwin, order: list[int]) -> np.ndarray | None:
        """Replan every robot now in priority ``order``; return the moves, None if one failed.

        On failure the plans are left as they were. A candidate of
        :class:`PrioritizedOrders`.
        """
        state = (self.table.snapshot(), [list(p) for p in self.plans], self.start.copy())
        held, ahead = human_view(twin)
        if not self._plan_in_order(twin, twin.tick_count, held | ahead, order, stop=True):
            table, self.plans, self.start = state
            self.table.restore(table)
            return None
        self.version = twin.task_version.copy()
        self.pending = False
        self.wait_until = -1
        self.full_replans += 1
        return self._moves(twin)


class PrioritizedOrders:
    """``prioritized`` that tries several priority orders whenever it plans: more compute.

    The learned fleet policy is served with a look-ahead that costs tens of milliseconds a
    tick (:class:`darkstore_picker.fleet_policy.FleetPolicyPlanner`); plain prioritized
    planning costs a fraction of one. This spends a like budget on prioritized planning the
    way the planning literature does (random-restart priority orders, keeping the cheapest
    joint plan: Bennewitz, Burgard & Thrun 2002), so the two are compared at a like budget.

    Prioritized planning decides only when it plans (a robot got a new task, or someone is
    off its plan); on the other ticks the robots follow their plans and this does nothing
    more. On a tick when it plans, candidate 0 is what :class:`PrioritizedPlanner` does
    anyway (plan the robots with new tasks around the others' reservations, or replan
    everyone); up to ``orders - 1`` more are full replans of every robot in a random priority
    order (an order that fails to plan everyone is dropped). The candidate kept is the one
    whose plans end soonest in sum (every robot's plan, to the end of its task, a plan that
    ended already counting as ending next tick: :meth:`cost`); ties keep candidate 0, and
    a candidate 0 that left robots without a plan loses to any complete candidate.
    ``order_changes`` counts the ticks it kept another candidate; ``order_overrides`` the
    robot moves that changed.

    Args:
        orders: candidates per planning tick, candidate 0 included (1: plain prioritized).
        seed: seeds the priority orders and the base's restarts.
        restarts, rest_ticks, slack, expansions, backoff: :class:`PrioritizedPlanner`'s.
    """

    name = 'prioritized_orders'
    counters = ('replans', 'failures', 'full_replans', 'make_ways', 'planning_ticks',
                'order_changes', 'order_overrides')

    def __init__(self, orders: int = DEFAULT_ORDERS, seed: int = 0, restarts: int = 3,
                 rest_ticks: int = 0, slack: int = 80, expansions: int = 4000,
                 backoff: int = 4) -> None:
        lo, hi = PRIORITY_ORDERS
        if not lo <= orders <= hi:
            raise ValueError(f'orders must be in {lo}..{hi}, got {orders}')
        self.orders, self.seed = int(orders), seed
        self.base = PrioritizedPlanner(restarts, rest_ticks, slack, expansions, backoff, seed)

    @property
    def plans(self) -> list[list[int]]:
        """The plans kept at the last :meth:`plan` (each robot's cells from its start tick)."""
        return self.base.plans

    def reset(self, twin: FleetTwin) -> None:
        """Drop all plans and reservations; restart the counters and the random orders."""
        self.base.reset(twin)
        self.rng = np.random.default_rng([self.seed, 1])
        self.planning_ticks = 0
        self.order_changes = 0
        self.order_overrides = 0

    replans = property(lambda self: self.base.replans)
    failures = property(lambda self: self.base.failures)
    full_replans = property(lambda self: self.base.full_replans)
    make_ways = property(lambda self: self.base.make_ways)

    @staticmethod
    def cost(planner: PrioritizedPlanner, now: int) -> int:
        """Return the sum over robots of the tick its plan ends, at least ``now + 1``.

        Lower is better. The floor puts a plan that ended before this tick (a robot
        without a task, planned on an earlier tick: candidate 0 keeps that start) level
        with the one-cell plan a full replan gives it now. Without the floor, candidate 0
        cost less by the ticks since, a lean towards what prioritized does (session 16's
        measured form; fixed in session 17: runs/s17/rule.txt).
        """
        return int(sum(max(int(s) + len(p), now + 1)
                       for p, s in zip(planner.plans, planner.start)))

    def plan(self, twin: FleetTwin) -> np.ndarray:
        """Return one Direction per robot: the cheapest candidate's next moves."""
        own_planner = self.base.fork()
        own = own_planner.plan(twin)
        planned = (own_planner.replans + own_planner.full_replans
                   != self.base.replans + self.base.full_replans)
        if self.orders == 1 or not planned:   # it follows its plans: nothing to choose
            self.base = own_planner
            return own
        self.planning_ticks += 1
        best, best_planner = own, own_planner
        now = twin.tick_count
        best_cost = None if own_planner.pending else self.cost(own_planner, now)
        for _ in range(self.orders - 1):
            p = self.base.fork()
            act = p.replan_in_order(twin, [int(i) for i in self.rng.permutation(twin.n)])
            if act is None:
                continue
            c = self.cost(p, now)
            if best_cost is None or c < best_cost:
                best, best_planner, best_cost = act, p, c
        # the base's own counters go on from candidate 0's (the work it did this tick)
        best_planner.replans, best_planner.failures = own_planner.replans, own_planner.failures
        best_planner.full_replans = own_planner.full_replans
        best_planner.make_ways = own_planner.make_ways
        if best_planner is not own_planner:
            self.order_changes += 1
            self.order_overrides += int((~twin.frozen() & (best != own)).sum())
        self.base = best_planner
        return best


PLANNERS = {'independent': IndependentPlanner, 'prioritized': PrioritizedPlanner,
            'pibt': PIBTPlanner, 'prioritized_orders': PrioritizedOrders}
"""The built-in fleet planners by name (search-based; plug-ins come on top,
:mod:`darkstore_sim.planner_plugins`)."""
