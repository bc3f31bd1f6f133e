# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""What a dark store stocks, and the weekly re-slot with a budget of SKU moves.

:func:`choose_stock`: when the catalogue is larger than the shelves, stock the
``n`` SKUs that fill the most order lines. A line is fillable exactly when its
SKU is stocked, so the share of fillable lines is the sum of the stocked SKUs'
line counts over all lines, and the ``n`` SKUs with the most lines maximise it
(exchange argument: swapping a stocked SKU for one with more lines never
lowers the sum). The share of whole orders fillable (every line of the order
stocked) is reported beside it.

:func:`reslot`: from the current layout, the best layout reachable with at
most ``budget`` SKU moves (a SKU whose slot differs from its current one is
one move). A target layout is found first (:func:`~darkstore_slotting.route_search.anneal`
on the route objective, started from the current layout); then, greedily,
the step that saves the most route per SKU move it adds: a SKU goes to its
target slot, swapping with whoever holds it. Every step is recorded, so the
caller sees the route saved per move and may stop earlier.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from darkstore_slotting.problem import check_assignment, SlottingError
from darkstore_slotting.route_search import anneal, RouteObjective
from darkstore_slotting.velocity import top_skus


# ------------------------------------------------------------------ stock choice
@dataclass
class StockChoice:
    """The SKUs to stock and what share of the demand they fill.

    Attributes:
        skus: the stocked SKUs, most lines first.
        places: places on the shelves (slots × capacity).
        catalogue: distinct SKUs in the log.
        line_share: share of order lines whose SKU is stocked (maximised).
        order_share: share of orders whose every line is stocked.
    """

    skus: list[int]
    places: int
    catalogue: int
    line_share: float
    order_share: float


def stock_shares(lines: pd.DataFrame, skus: list[int]) -> tuple[float, float]:
    """Return ``(line share, whole-order share)`` that stocking ``skus`` fills."""
    if len(lines) == 0:
        raise SlottingError('the transaction log is empty: no order lines to fill')
    stocked = lines['sku'].isin(list(skus)).to_numpy()
    whole = pd.Series(stocked).groupby(lines['order_id'].to_numpy()).all()
    return float(stocked.mean()), float(whole.mean())


def choose_stock(lines: pd.DataFrame, places: int) -> StockChoice:
    """Return the ``places`` SKUs that fill the most order lines, with both shares."""
    if places < 1:
        raise SlottingError(f'the shelves need at least one place, got {places}')
    skus = top_skus(lines, places)
    line_share, order_share = stock_shares(lines, skus)
    return StockChoice(skus, int(places), int(lines['sku'].nunique()), line_share,
                       order_share)


# ---------------------------------------------------------------------- re-slot
@dataclass
class ReslotStep:
    """One greedy step: the SKUs moved so far and the route then."""

    moves: int
    route: float
    moved: list[int] = field(default_factory=list)


@dataclass
class ReslotOutcome:
    """Result of :func:`reslot`.

    Attributes:
        slot_of: SKU index → slot of the re-slotted layout (within the budget).
        moves: SKUs whose slot differs from the current layout.
        route_current: mean route of the current layout.
        route: mean route of the re-slotted layout.
        route_target: mean route of the unconstrained target layout.
        moves_target: SKU moves the target would need.
        steps: every greedy step.
    """

    slot_of: np.ndarray
    moves: int
    route_current: float
    route: float
    route_target: float
    moves_target: int
    steps: list[ReslotStep]

    @property
    def saved_per_move(self) -> float | None:
        """Mean route saved per SKU move (``None`` without a move)."""
        return (self.route_current - self.route) / self.moves if self.moves else None


def reslot(objective: RouteObjective, current: np.ndarray, budget: int,
           target: np.ndarray | None = None, moves: int = 20_000, seed: int = 0
           ) -> ReslotOutcome:
    """Return the best layout found within ``budget`` SKU moves of ``current``.

    ``target`` (default: annealing from ``current`` with ``moves`` moves) is
    where the greedy steps lead; capacity must be 1 (a slot holds one SKU).
    """
    data = objective.data
    if data.capacity != 1:
        raise SlottingError('re-slotting with a move budget needs slot capacity 1')
    if budget < 0:
        raise SlottingError(f'move budget must be >= 0, got {budget}')
    base = np.asarray(current, dtype=np.int64).copy()
    check_assignment(data, base)
    if target is None:
        target = anneal(objective, base, moves=moves, seed=seed).slot_of
    target = np.asarray(target, dtype=np.int64)
    check_assignment(data, target)
    pos = base.copy()
    holder = np.full(data.n_slots, -1, dtype=np.int64)
    holder[pos] = np.arange(data.n_skus)
    cur = objective.lengths(pos)
    route_current = float(cur.mean())
    steps = [ReslotStep(0, route_current)]
    n_moved = 0
    while True:
        best = None
        for s in np.flatnonzero(pos != target):
            j = int(target[s])
            t = int(holder[j])
            skus = [int(s)] if t < 0 else [int(s), t]
            new_slots = [j] if t < 0 else [j, int(pos[s])]
            after = n_moved + sum(int(ns != base[k]) - int(pos[k] != base[k])
                                  for k, ns in zip(skus, new_slots))
            added = after - n_moved
            if after > budget:
                continue
            old = [int(pos[k]) for k in skus]
            pos[skus] = new_slots
            aff = objective.orders_of(np.asarray(skus, dtype=np.int64), changed_only=True)
            new = objective.routes.batch(aff, objective.ptr, objective.items, pos)
            pos[skus] = old
            saved = int(cur[aff].sum() - new.sum())
            if saved <= 0:
                continue
            key = (saved / max(added, 0.5), -int(s))
            if best is None or key > best[0]:
                best = (key, skus, new_slots, aff, new, after)
        if best is None:
            break
        _, skus, new_slots, aff, new, after = best
        for k in skus:
            holder[pos[k]] = -1
        for k, j in zip(skus, new_slots):
            pos[k] = j
            holder[j] = k
        cur[aff] = new
        n_moved = after
        steps.append(ReslotStep(n_moved, float(cur.mean()), [data.skus[k] for k in skus]))
    return ReslotOutcome(pos, n_moved, route_current, float(cur.mean()),
                         objective.mean(target), int((target != base).sum()), steps)
