# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The route objective and the simulated-annealing search that minimises it.

:class:`RouteObjective` is the expected pick route of a layout: the mean
route length (start → every slotted SKU of the order → end, exact Held-Karp,
:mod:`darkstore_slotting.routes`) over a seeded sample of orders. It keeps
each sampled order's current length, and the orders that hold each SKU, so a
move that relocates a few SKUs re-routes only the orders holding them.

:func:`anneal` is simulated annealing on that objective. A move is either a
swap of two storage units (SKU ↔ SKU or SKU ↔ empty unit) or a 3-cycle of
three SKUs (a → b's unit, b → c's, c → a's); the second unit of a move is,
with probability ``near_share``, one of the ``near`` units closest to the
first SKU's slot, else any unit. The temperature falls geometrically from a
calibrated start (the median uphill delta of the first proposals is accepted
with probability 0.2) to 1/200 of it. The median, not the mean: uphill deltas
are heavy-tailed (a fast mover sent to a far slot lengthens hundreds of
routes), and at 1,000 SKUs on 42 x 42 the mean was ten times the median, so the
search walked at random far above its warm start and never returned below it.
The default work limit is a number of moves, so the same inputs and seed
give the same layout on any machine (lengths are integers, so every accept
decision depends only on them and on the seeded generator); a wall-clock
limit can be given instead or as well. The best layout seen is returned, re-scored from scratch.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import time
from typing import Callable, Sequence

import numpy as np
import pandas as pd

from darkstore_sim.store import Cell
from darkstore_slotting.problem import (
    check_assignment,
    make_result,
    SlottingData,
    SlottingError,
    SlottingResult,
)
from darkstore_slotting.routes import as_facings, csr_orders, DEFAULT_EXACT_MAX, RouteLengths

Progress = Callable[[str, float, float], None]
"""``progress(stage, share, best_objective)``: stage name, share done in [0, 1], best so far."""

DEFAULT_SAMPLE = 3000
"""Training orders in the route objective's sample."""

DEFAULT_MOVES = 20_000
"""Moves of the annealing search (the deterministic work limit)."""


# ------------------------------------------------------------------- objective
class RouteObjective:
    """Mean route length over a fixed set of orders (SKU indices of one :class:`SlottingData`).

    The route is the one the store's robots walk: it starts at a packing station
    (``Store.stations``, where the fleet's robots drop the previous pick-list) and
    ends at the nearest station (the drop-off, as the fleet twin chooses it). A
    store whose only station is the depot gets the depot → items → depot route.

    Args:
        data: the slotting problem (its store and SKU list).
        orders: each order as the indices (into ``data.skus``) of its slotted SKUs.
        exact_max: orders with more slots are routed by nearest neighbour.
        start: start cell(s) of every route (default: the store's stations).
        end: end cell(s), the nearest is used (default: the store's stations).
    """

    def __init__(self, data: SlottingData, orders: list[np.ndarray],
                 exact_max: int = DEFAULT_EXACT_MAX, start: Sequence[Cell] | None = None,
                 end: Sequence[Cell] | None = None) -> None:
        if not orders:
            raise SlottingError('the route objective needs at least one order holding a '
                                'slotted SKU')
        self.data = data
        try:
            self.routes = RouteLengths(
                data.store, start=data.store.stations if start is None else start,
                end=data.store.stations if end is None else end, exact_max=exact_max)
        except ValueError as exc:
            raise SlottingError(str(exc)) from None
        self.ptr, self.items = csr_orders(orders)
        if len(self.items) and (self.items.min() < 0 or self.items.max() >= data.n_skus):
            raise SlottingError('order holds a SKU index outside the slotting problem')
        self.n_orders = len(orders)
        order_of_line = np.repeat(np.arange(self.n_orders), np.diff(self.ptr))
        by_sku = np.lexsort((order_of_line, self.items))
        self.sku_ptr = np.zeros(data.n_skus + 1, dtype=np.int64)
        np.cumsum(np.bincount(self.items, minlength=data.n_skus), out=self.sku_ptr[1:])
        self.sku_orders = order_of_line[by_sku]
        self.sizes = np.array([len(set(o.tolist())) for o in orders], dtype=np.int64)

    @property
    def n_heuristic(self) -> int:
        """Orders above ``exact_max`` slots (nearest-neighbour routed)."""
        return int((self.sizes > self.routes.exact_max).sum())

    def lengths(self, slot_of: np.ndarray) -> np.ndarray:
        """Return the route length of every order for SKU → slot ``slot_of``.

        ``slot_of`` is 1-D (one slot per SKU) or 2-D (each SKU's facings, ``-1``
        padding): the route picks every SKU at its nearest face.
        """
        return self.routes.batch(np.arange(self.n_orders), self.ptr, self.items, slot_of)

    def mean(self, slot_of: np.ndarray) -> float:
        """Return the objective: the mean route length (steps) over the orders (1-D or 2-D)."""
        return float(self.lengths(slot_of).mean())

    def orders_of(self, skus: np.ndarray, changed_only: bool = False) -> np.ndarray:
        """Return the indices of the orders holding any of ``skus`` (sorted, distinct).

        With ``changed_only``, leave out the orders holding *all* of them (at
        least two): a move that permutes ``skus`` among their own slots leaves
        those orders' slot sets, and so their routes, as they were.
        """
        parts = [self.sku_orders[self.sku_ptr[s]:self.sku_ptr[s + 1]] for s in skus]
        if not parts:
            return np.zeros(0, dtype=np.int64)
        if not changed_only or len(parts) < 2:
            return np.unique(np.concatenate(parts))
        orders, counts = np.unique(np.concatenate(parts), return_counts=True)
        return orders[counts < len(parts)]



def start_temperature(trial: Callable[[], float | None], limit: int) -> float:
    """Return the annealing's starting temperature from up to 200 trial moves (not applied).

    ``trial()`` proposes a move and returns its change of the objective (``None``
    when there is none to propose). The median uphill change is accepted with
    probability 1/5 at the start (the median: a few far moves of fast movers
    make the mean many times larger than a typical uphill step).
    """
    ups = []
    for _ in range(min(200, max(limit, 1))):
        d = trial()
        if d is not None and d > 0:
            ups.append(d)
    return float(np.median(ups)) / math.log(5.0) if ups else 1.0


def cooling(t0: float, done: int, limit: int, elapsed: float, moves: int | None,
            time_limit: float | None) -> tuple[float, float]:
    """Return ``(share of the budget used, temperature)``: geometric from t0 to t0 / 200.

    The budget is ``moves`` (then ``done / limit``) or ``time_limit`` seconds; with
    both, whichever is used up faster.
    """
    share = done / limit if moves is not None else min(1.0, elapsed / time_limit)
    if time_limit is not None and moves is not None:
        share = max(share, min(1.0, elapsed / time_limit))
    t_end = t0 / 200.0
    return share, t0 * (t_end / t0) ** share

def orders_for(data: SlottingData, lines: pd.DataFrame, sample: int | None = DEFAULT_SAMPLE,
               seed: int = 0) -> list[np.ndarray]:
    """Return the orders of ``lines`` that hold a slotted SKU, as SKU indices of ``data``.

    Orders are taken in ``order_id`` order; with ``sample`` set and more orders
    than that, a seeded random sample of ``sample`` of them (without replacement).
    """
    index = pd.Index(np.asarray(data.skus, dtype=np.int64))
    col = index.get_indexer(lines['sku'].to_numpy())
    keep = col >= 0
    frame = pd.DataFrame({'o': lines['order_id'].to_numpy()[keep], 's': col[keep]})
    frame = frame.drop_duplicates().sort_values(['o', 's'], kind='stable')
    codes, _ = pd.factorize(frame['o'], sort=True)
    bounds = np.flatnonzero(np.diff(codes)) + 1
    orders = np.split(frame['s'].to_numpy().astype(np.int64), bounds) if len(codes) else []
    if sample is not None and sample < 1:
        raise SlottingError(f'route sample must be >= 1 orders, got {sample}')
    if sample is not None and len(orders) > sample:
        pick = np.sort(np.random.default_rng(seed).choice(len(orders), sample, replace=False))
        orders = [orders[int(i)] for i in pick]
    return orders


# ---------------------------------------------------------------------- search
@dataclass
class AnnealOutcome:
    """Result of :func:`anneal`.

    Attributes:
        slot_of: SKU index → slot of the best layout found.
        objective: its mean route (re-scored from scratch).
        start_objective: mean route of the starting layout.
        moves: moves proposed (the work done).
        accepted: moves accepted.
        improvements: times a new best was found.
        stopped_by: ``'moves'`` or ``'time'``.
        time_s: wall-clock seconds.
        t0: starting temperature (steps summed over the orders).
    """

    slot_of: np.ndarray
    objective: float
    start_objective: float
    moves: int
    accepted: int
    improvements: int
    stopped_by: str
    time_s: float
    t0: float


class _Units:
    """Storage units (``capacity`` per slot) and who holds them."""

    def __init__(self, data: SlottingData, slot_of: np.ndarray, near: int) -> None:
        self.unit_slot = np.repeat(np.arange(data.n_slots), data.capacity)
        n_units = len(self.unit_slot)
        self.holder = np.full(n_units, -1, dtype=np.int64)
        self.unit_of = np.empty(data.n_skus, dtype=np.int64)
        free: dict[int, list[int]] = {}
        for u, j in enumerate(self.unit_slot):
            free.setdefault(int(j), []).append(u)
        for s in range(data.n_skus):
            u = free[int(slot_of[s])].pop(0)
            self.unit_of[s] = u
            self.holder[u] = s
        k = max(1, min(near, n_units - 1))
        d = data.slot_dist[np.ix_(self.unit_slot, self.unit_slot)].astype(np.float64)
        d += np.arange(n_units)[None, :] * 1e-9          # ties by unit index
        np.fill_diagonal(d, np.inf)
        self.near = np.argsort(d, axis=1, kind='stable')[:, :k]

    def move(self, skus: list[int], units: list[int]) -> None:
        """Put ``skus[i]`` into ``units[i]`` (the caller keeps the units consistent)."""
        for s, u in zip(skus, units):
            self.unit_of[s] = u
            self.holder[u] = s


def anneal(objective: RouteObjective, slot_of: np.ndarray, moves: int | None = DEFAULT_MOVES,
           seed: int = 0, time_limit: float | None = None, near: int = 12,
           near_share: float = 0.7, cycle_share: float = 0.3,
           progress: Progress | None = None) -> AnnealOutcome:
    """Run simulated annealing on the route objective from ``slot_of``; never worse.

    Stops after ``moves`` proposals or ``time_limit`` seconds, whichever comes
    first (at least one must be set). ``progress`` is called about every 2 %
    of the work with ``('anneal', share, best mean route)``.
    """
    t_start = time.perf_counter()
    data = objective.data
    if moves is None and time_limit is None:
        raise SlottingError('anneal needs a move limit or a time limit')
    if moves is not None and moves < 0:
        raise SlottingError(f'moves must be >= 0, got {moves}')
    if time_limit is not None and time_limit <= 0:
        raise SlottingError(f'time limit must be positive, got {time_limit}')
    if not (0 <= near_share <= 1 and 0 <= cycle_share <= 1):
        raise SlottingError('near_share and cycle_share must be in [0, 1]')
    check_assignment(data, slot_of)
    rng = np.random.default_rng(seed)
    units = _Units(data, np.asarray(slot_of, dtype=np.int64), near)
    pos = units.unit_slot[units.unit_of].astype(np.int64)
    cur = objective.lengths(pos)
    total = int(cur.sum())
    start_total = total
    best_total, best_pos = total, pos.copy()
    n, n_units = data.n_skus, len(units.unit_slot)
    n_orders = objective.n_orders
    limit = moves if moves is not None else 1 << 62

    def propose() -> tuple[list[int], list[int], list[int]] | None:
        """Return (skus, their new units, units vacated-or-filled by a dummy) or None."""
        a = int(rng.integers(n))
        ua = int(units.unit_of[a])
        if n >= 3 and rng.random() < cycle_share:
            ub = int(units.near[ua, rng.integers(units.near.shape[1])])
            b = int(units.holder[ub])
            if b < 0:
                return None
            uc = int(units.near[ub, rng.integers(units.near.shape[1])])
            c = int(units.holder[uc])
            if c < 0 or c == a:
                return None
            return [a, b, c], [ub, uc, ua], []
        if rng.random() < near_share:
            v = int(units.near[ua, rng.integers(units.near.shape[1])])
        else:
            v = int(rng.integers(n_units))
        if v == ua:
            return None
        b = int(units.holder[v])
        if b < 0:
            return [a], [v], [ua]
        return [a, b], [v, ua], []

    def delta_of(skus: list[int], new_units: list[int]) -> tuple[int, np.ndarray, np.ndarray]:
        old = [int(pos[s]) for s in skus]
        for s, u in zip(skus, new_units):
            pos[s] = units.unit_slot[u]
        aff = objective.orders_of(np.asarray(skus, dtype=np.int64), changed_only=True)
        new = objective.routes.batch(aff, objective.ptr, objective.items, pos)
        for s, j in zip(skus, old):
            pos[s] = j
        return int(new.sum() - cur[aff].sum()), aff, new

    def trial() -> int | None:
        prop = propose()
        return None if prop is None else delta_of(prop[0], prop[1])[0]

    t0 = start_temperature(trial, limit)   # on proposals that are not applied
    done, accepted, improvements = 0, 0, 0
    stopped_by = 'moves'
    step = max(1, limit // 50) if moves is not None else 500
    while done < limit:
        elapsed = time.perf_counter() - t_start
        if time_limit is not None and elapsed > time_limit:
            stopped_by = 'time'
            break
        share, temp = cooling(t0, done, limit, elapsed, moves, time_limit)
        done += 1
        prop = propose()
        if progress is not None and done % step == 0:
            progress('anneal', share, best_total / n_orders)
        if prop is None:
            continue
        skus, new_units, vacated = prop
        d, aff, new = delta_of(skus, new_units)
        if d <= 0 or rng.random() < math.exp(-d / temp):
            for u in vacated:
                units.holder[u] = -1
            units.move(skus, new_units)
            for s, u in zip(skus, new_units):
                pos[s] = units.unit_slot[u]
            cur[aff] = new
            total += d
            accepted += 1
            if total < best_total:
                best_total, best_pos = total, pos.copy()
                improvements += 1
    final = objective.mean(best_pos)
    if abs(final * n_orders - best_total) > 1e-6:
        raise SlottingError('route objective bookkeeping drifted: '
                            f'{final * n_orders} != {best_total}')
    if progress is not None:
        progress('anneal', 1.0, final)
    return AnnealOutcome(best_pos, final, start_total / n_orders, done, accepted,
                         improvements, stopped_by, time.perf_counter() - t_start, t0)


# --------------------------------------------------------------------- facings
DEFAULT_MAX_FACES = 4
"""Most slots (facings) one SKU may take."""


def primary_slots(data: SlottingData, facings: np.ndarray) -> np.ndarray:
    """Return each SKU's *primary* facing: the one nearest the depot (ties: lower slot).

    ``facings`` is SKU → slots (2-D, ``-1`` padding). This is the one slot a
    consumer that routes to a single slot per SKU uses
    (:attr:`darkstore_sim.layout.Layout.sku_slot` follows the same rule).
    """
    f = as_facings(facings)
    key = np.where(f >= 0, data.depot_dist[np.maximum(f, 0)] * (data.n_slots + 1) + f,
                   np.inf)
    return f[np.arange(len(f)), np.argmin(key, axis=1)].astype(np.int64)


@dataclass
class FacingsOutcome:
    """Result of :func:`anneal_facings`.

    Attributes:
        facings: SKU index → its slots, shape ``(n_skus, max_faces)``, each row
            ascending with ``-1`` padding after the slots.
        slot_of: each SKU's primary facing (:func:`primary_slots`).
        objective: mean route of ``facings`` (re-scored from scratch).
        start_objective: mean route of the starting layout (one face per SKU).
        extra_faces: slots holding a second or further face of a SKU.
        moves, accepted, improvements, stopped_by, time_s, t0: as :class:`AnnealOutcome`.
    """

    facings: np.ndarray
    slot_of: np.ndarray
    objective: float
    start_objective: float
    extra_faces: int
    moves: int
    accepted: int
    improvements: int
    stopped_by: str
    time_s: float
    t0: float

    def faces_of(self, data: SlottingData) -> dict[int, list[int]]:
        """Return SKU id → its slots (ascending)."""
        return {data.skus[s]: [int(j) for j in row if j >= 0]
                for s, row in enumerate(self.facings)}


def anneal_facings(objective: RouteObjective, slot_of: np.ndarray, extra_faces: int,
                   moves: int | None = DEFAULT_MOVES, seed: int = 0,
                   time_limit: float | None = None, max_faces: int = DEFAULT_MAX_FACES,
                   near: int = 12, near_share: float = 0.7, face_share: float = 0.4,
                   cycle_share: float = 0.2, progress: Progress | None = None
                   ) -> FacingsOutcome:
    """Run simulated annealing on the route objective where a SKU may take several slots.

    From ``slot_of`` (one slot per SKU, capacity 1), at most ``extra_faces``
    empty slots become extra faces of SKUs (at most ``max_faces`` slots per
    SKU); the route picks every SKU at its nearest face. Moves: a *face move*
    gives a slot to a SKU drawn by its order lines in the sample (busy SKUs
    more often), taking an empty slot (while the budget lasts; half of these
    moves draw one of the empty slots) or a slot that holds another SKU's
    extra face; a *swap* exchanges two slots' contents
    (a face and another SKU's face, or a face and an empty slot); a *3-cycle*
    rotates three SKUs' faces. The same temperature schedule, limits and
    determinism as :func:`anneal`; the best layout seen is returned.
    """
    t_start = time.perf_counter()
    data = objective.data
    if data.capacity != 1:
        raise SlottingError('several facings per SKU need slot capacity 1')
    if extra_faces < 0:
        raise SlottingError(f'extra_faces must be >= 0, got {extra_faces}')
    if max_faces < 1:
        raise SlottingError(f'max_faces must be >= 1, got {max_faces}')
    if moves is None and time_limit is None:
        raise SlottingError('anneal needs a move limit or a time limit')
    if moves is not None and moves < 0:
        raise SlottingError(f'moves must be >= 0, got {moves}')
    if time_limit is not None and time_limit <= 0:
        raise SlottingError(f'time limit must be positive, got {time_limit}')
    if not (0 <= near_share <= 1 and 0 <= face_share <= 1 and 0 <= cycle_share <= 1):
        raise SlottingError('near_share, face_share and cycle_share must be in [0, 1]')
    base = np.asarray(slot_of, dtype=np.int64)
    check_assignment(data, base)
    rng = np.random.default_rng(seed)
    n, n_slots = data.n_skus, data.n_slots
    budget = min(int(extra_faces), n_slots - n)
    limit_faces = n + budget
    holder = np.full(n_slots, -1, dtype=np.int64)
    holder[base] = np.arange(n)
    faces: list[list[int]] = [[int(j)] for j in base]
    pos = np.full((n, max_faces), -1, dtype=np.int64)
    pos[:, 0] = base
    used = n
    k = max(1, min(near, n_slots - 1))
    d = data.slot_dist.astype(np.float64) + np.arange(n_slots)[None, :] * 1e-9
    np.fill_diagonal(d, np.inf)
    near_slots = np.argsort(d, axis=1, kind='stable')[:, :k]
    lines = objective.items                       # SKU of every sampled line
    cur = objective.lengths(pos)
    total = int(cur.sum())
    start_total = total
    best_total, best_pos = total, pos.copy()
    n_orders = objective.n_orders
    limit = moves if moves is not None else 1 << 62

    def row(s: int) -> None:
        f = sorted(faces[s])
        pos[s, :] = -1
        pos[s, :len(f)] = f

    def near_or_any(j: int) -> int:
        if rng.random() < near_share:
            return int(near_slots[j, rng.integers(k)])
        return int(rng.integers(n_slots))

    def propose() -> list[tuple[int, int, int]] | None:
        """Return the changes ``(sku, slot it leaves or -1, slot it takes or -1)`` or None."""
        if budget > 0 and rng.random() < face_share and len(lines):
            b = int(lines[rng.integers(len(lines))])
            if len(faces[b]) >= max_faces:
                return None
            if used < limit_faces and rng.random() < 0.5:
                empty = np.flatnonzero(holder < 0)
                v = int(empty[rng.integers(len(empty))])
            else:
                v = near_or_any(faces[b][int(rng.integers(len(faces[b])))])
            h = int(holder[v])
            if h < 0:
                return [(b, -1, v)] if used < limit_faces else None
            if h != b and len(faces[h]) >= 2:
                return [(h, v, -1), (b, -1, v)]
            return None
        a = int(rng.integers(n))
        ua = faces[a][int(rng.integers(len(faces[a])))]
        if n >= 3 and rng.random() < cycle_share:
            ub = int(near_slots[ua, rng.integers(k)])
            b = int(holder[ub])
            if b < 0 or b == a:
                return None
            uc = int(near_slots[ub, rng.integers(k)])
            c = int(holder[uc])
            if c < 0 or c == a or c == b:
                return None
            return [(a, ua, ub), (b, ub, uc), (c, uc, ua)]
        v = near_or_any(ua)
        b = int(holder[v])
        if v == ua or b == a:
            return None
        if b < 0:
            return [(a, ua, v)]
        return [(a, ua, v), (b, v, ua)]

    def apply(changes: list[tuple[int, int, int]]) -> None:
        nonlocal used
        for s, old, new in changes:
            if old >= 0:
                faces[s].remove(old)
                used -= 1
            if new >= 0:
                faces[s].append(new)
                used += 1
        for s, old, _ in changes:
            if old >= 0 and holder[old] == s:
                holder[old] = -1
        for s, _, new in changes:
            if new >= 0:
                holder[new] = s
        for s in {c[0] for c in changes}:
            row(s)

    def undo(changes: list[tuple[int, int, int]]) -> None:
        apply([(s, new, old) for s, old, new in reversed(changes)])

    def delta_of(changes: list[tuple[int, int, int]]) -> tuple[int, np.ndarray, np.ndarray]:
        skus = sorted({c[0] for c in changes})
        single = all(len(faces[s]) == 1 for s in skus) and all(
            o >= 0 and w >= 0 for _, o, w in changes)
        apply(changes)
        single = single and all(len(faces[s]) == 1 for s in skus)
        aff = objective.orders_of(np.asarray(skus, dtype=np.int64), changed_only=single)
        new = objective.routes.batch(aff, objective.ptr, objective.items, pos)
        undo(changes)
        return int(new.sum() - cur[aff].sum()), aff, new

    def trial() -> int | None:
        prop = propose()
        return None if prop is None else delta_of(prop)[0]

    t0 = start_temperature(trial, limit)
    done, accepted, improvements = 0, 0, 0
    stopped_by = 'moves'
    step = max(1, limit // 50) if moves is not None else 500
    while done < limit:
        elapsed = time.perf_counter() - t_start
        if time_limit is not None and elapsed > time_limit:
            stopped_by = 'time'
            break
        share, temp = cooling(t0, done, limit, elapsed, moves, time_limit)
        done += 1
        prop = propose()
        if progress is not None and done % step == 0:
            progress('facings', share, best_total / n_orders)
        if prop is None:
            continue
        dd, aff, new = delta_of(prop)
        if dd <= 0 or rng.random() < math.exp(-dd / temp):
            apply(prop)
            cur[aff] = new
            total += dd
            accepted += 1
            if total < best_total:
                best_total, best_pos = total, pos.copy()
                improvements += 1
    final = objective.mean(best_pos)
    if abs(final * n_orders - best_total) > 1e-6:
        raise SlottingError('route objective bookkeeping drifted: '
                            f'{final * n_orders} != {best_total}')
    if progress is not None:
        progress('facings', 1.0, final)
    width = max(1, int((best_pos >= 0).sum(axis=1).max()))
    best_pos = np.ascontiguousarray(best_pos[:, :width])
    return FacingsOutcome(best_pos, primary_slots(data, best_pos), final,
                          start_total / n_orders, int((best_pos >= 0).sum()) - n, done,
                          accepted, improvements, stopped_by, time.perf_counter() - t_start,
                          t0)


# ----------------------------------------------------------------------- chain
WARM_STARTS = ('swap', 'ilp', 'frequency')
"""Starting layouts of :func:`solve_route`: pair-model swap search from the frequency
sort (deterministic), the ILP + swap (HiGHS under a wall-clock limit), or the sort."""


def solve_route(data: SlottingData, objective: RouteObjective, lam: float = 1.0,
                warm_start: str = 'swap', moves: int | None = DEFAULT_MOVES, seed: int = 0,
                time_limit: float | None = None, progress: Progress | None = None,
                ilp_time_limit: float | None = 30.0, warm_data: SlottingData | None = None,
                extra_faces: int = 0, max_faces: int = DEFAULT_MAX_FACES,
                facing_moves: int | None = None, **ilp: object) -> SlottingResult:
    """Warm start on the linear + pair model, then :func:`anneal` on the route objective.

    The warm start is a fast approximation only: the pair model's objective
    and (for ``'ilp'``) HiGHS's bound are those of that surrogate, not of the
    route. The result's ``method`` is ``'route'``; its ``objective`` fields stay
    the pair model's (for comparison with the other methods), ``route_objective``
    is the mean training route the search minimised. ``ilp`` goes to
    :func:`~darkstore_slotting.optimizer.solve_ilp` (with ``ilp_time_limit`` as its
    HiGHS time limit) when ``warm_start='ilp'``. ``warm_data`` (same SKUs and store)
    gives the warm start other pair weights, e.g. the lift-weighted Apriori rules.

    With ``extra_faces > 0`` and slots left empty (fewer SKUs than slots), a
    second phase, :func:`anneal_facings` (``facing_moves`` moves, default
    ``moves``), turns up to ``extra_faces`` empty slots into extra faces of the
    SKUs whose routes they shorten most; the result's ``facings`` lists them
    and ``route_objective`` is the route with them.
    """
    from darkstore_slotting.baselines import frequency_positions
    from darkstore_slotting.optimizer import solve_ilp
    from darkstore_slotting.swap import swap_local_search

    if warm_start not in WARM_STARTS:
        raise SlottingError(f'unknown warm start {warm_start!r}, expected one of '
                            f'{", ".join(WARM_STARTS)}')
    t0 = time.perf_counter()
    warm = data if warm_data is None else warm_data
    if warm.skus != data.skus or warm.store != data.store:
        raise SlottingError('warm_data must hold the same SKUs on the same store')
    extra: dict = {'warm_start': warm_start}
    ilp_res = None
    if progress is not None:
        progress('warm_start', 0.0, float('nan'))
    if warm_start == 'ilp':
        ilp_res = solve_ilp(warm, lam=lam, swap=True, time_limit=ilp_time_limit,
                            swap_time_limit=None, **ilp)
        start = np.array([ilp_res.sku_slot[s] for s in data.skus], dtype=np.int64)
    elif warm_start == 'swap':
        start = swap_local_search(warm, frequency_positions(warm), lam).slot_of
    else:
        start = frequency_positions(warm)
    t_warm = time.perf_counter() - t0
    start_route = objective.mean(start)
    if progress is not None:
        progress('warm_start', 1.0, start_route)
    out = anneal(objective, start, moves=moves, seed=seed, time_limit=time_limit,
                 progress=progress)
    extra.update({'route_start': start_route, 'moves': out.moves, 'accepted': out.accepted,
                  'improvements': out.improvements, 'stopped_by': out.stopped_by,
                  'temperature_start': out.t0, 'route_orders': objective.n_orders,
                  'route_orders_heuristic': objective.n_heuristic,
                  'route_exact_max': objective.routes.exact_max, 'seed': seed,
                  'time_warm_start_s': t_warm, 'time_anneal_s': out.time_s})
    kw: dict = {}
    if ilp_res is not None:
        kw = dict(objective_ilp=ilp_res.objective_ilp, model_objective=ilp_res.model_objective,
                  bound=ilp_res.bound, gap=ilp_res.gap, solver_status=ilp_res.solver_status,
                  n_pairs=ilp_res.n_pairs, n_variables=ilp_res.n_variables,
                  n_constraints=ilp_res.n_constraints, time_solve_s=ilp_res.time_solve_s)
    slot_of, route_value, facings = out.slot_of, out.objective, None
    spare = data.n_slots - data.n_skus
    extra['extra_faces_allowed'] = min(int(extra_faces), max(spare, 0))
    if extra_faces > 0 and spare > 0 and data.capacity == 1:
        fm = moves if facing_moves is None else facing_moves
        fo = anneal_facings(objective, out.slot_of, extra_faces, moves=fm, seed=seed,
                            time_limit=time_limit, max_faces=max_faces, progress=progress)
        slot_of, route_value, facings = fo.slot_of, fo.objective, fo.faces_of(data)
        extra.update({'route_one_face': out.objective, 'extra_faces': fo.extra_faces,
                      'facing_moves': fo.moves, 'facing_accepted': fo.accepted,
                      'time_facings_s': fo.time_s,
                      'skus_with_extra_faces': int(sum(len(v) > 1
                                                       for v in facings.values()))})
    res = make_result(data, 'route', slot_of, lam, route_objective=route_value,
                      extra=extra, **kw)
    res.facings = facings
    res.time_total_s = time.perf_counter() - t0
    return res
