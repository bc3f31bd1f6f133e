# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Pairwise-swap local search on the full slotting objective (never worsens it)."""

from __future__ import annotations

from dataclasses import dataclass
import time

import numpy as np

from darkstore_slotting.problem import check_assignment, evaluate, SlottingData


@dataclass
class SwapOutcome:
    """Result of :func:`swap_local_search`."""

    slot_of: np.ndarray
    iterations: int
    converged: bool
    start_objective: float
    objective: float
    time_s: float


def swap_local_search(data: SlottingData, slot_of: np.ndarray, lam: float,
                      time_limit: float | None = None,
                      max_iterations: int = 1_000_000) -> SwapOutcome:
    """Best-improvement pairwise swaps on the full objective; never worsens it.

    Storage units (``capacity`` per slot) hold the SKUs; empty units hold
    dummies, so moving a SKU to an empty slot is a swap too. Each step applies
    the swap of largest decrease; it stops at a local optimum (no swap improves
    by more than ``1e-12`` of the current objective), at ``time_limit`` seconds or after
    ``max_iterations`` swaps. The returned objective is recomputed from
    scratch and is never above the starting one.
    """
    t0 = time.perf_counter()
    check_assignment(data, slot_of)
    n = data.n_skus
    unit_slot = np.repeat(np.arange(data.n_slots), data.capacity)
    n_units = len(unit_slot)
    # give each SKU a unit of its slot, dummies the remaining units
    unit_of = np.empty(n_units, dtype=np.int64)
    free: dict[int, list[int]] = {}
    for u, j in enumerate(unit_slot):
        free.setdefault(int(j), []).append(u)
    for s in range(n):
        unit_of[s] = free[int(slot_of[s])].pop()
    rest = [u for units in free.values() for u in units]
    unit_of[n:] = rest
    dist_u = data.slot_dist[np.ix_(unit_slot, unit_slot)]
    g_u = data.depot_dist[unit_slot]
    f = np.concatenate([data.freq, np.zeros(n_units - n)])
    p = data.support
    start_obj = evaluate(data, slot_of, lam)[0]
    obj = start_obj

    def rebuild() -> np.ndarray:
        return p @ dist_u[unit_of[:n], :]

    a_mat = rebuild()
    it = 0
    converged = False
    while it < max_iterations:
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            break
        pos = unit_of
        g_pos = g_u[pos]
        lin = (f[:n, None] - f[None, :]) * (g_pos[None, :] - g_pos[:n, None])
        if lam > 0:
            b = a_mat[:, pos]
            own = b[np.arange(n), np.arange(n)]
            pair = b - own[:, None]
            pair[:, :n] += b[:, :n].T - own[None, :] + 2.0 * p * dist_u[np.ix_(pos[:n],
                                                                              pos[:n])]
            delta = lin + lam * pair
        else:
            delta = lin
        delta[np.arange(n), np.arange(n)] = 0.0
        k = int(np.argmin(delta))
        u, v = divmod(k, n_units)
        # relative to the objective now, not at the start: a search restarted from
        # this layout must see the same local optimum
        tol = 1e-12 * max(1.0, abs(obj))
        if not delta[u, v] < -tol:
            converged = True
            break
        pu, pv = pos[u], pos[v]
        if lam > 0:
            diff = dist_u[pv, :] - dist_u[pu, :]
            a_mat += np.outer(p[:, u], diff)
            if v < n:
                a_mat -= np.outer(p[:, v], diff)
        unit_of[u], unit_of[v] = pv, pu
        obj += float(delta[u, v])
        it += 1
        if lam > 0 and it % 256 == 0:
            a_mat = rebuild()
    new_slot = unit_slot[unit_of[:n]].astype(np.int64)
    final = evaluate(data, new_slot, lam)[0]
    if final > start_obj:
        new_slot, final = np.asarray(slot_of, dtype=np.int64).copy(), start_obj
    return SwapOutcome(new_slot, it, converged, start_obj, final, time.perf_counter() - t0)
