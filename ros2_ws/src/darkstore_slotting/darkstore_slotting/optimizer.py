# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Slot assignment as an ILP in PuLP, solved by HiGHS, then improved by the swap search.

The stages are separate functions: :func:`prepare_data` (checks and arrays),
:func:`build_model` (the PuLP model), :func:`solve_model` (HiGHS, with its own
status, bound and gap read back from the ``highspy`` object),
:func:`extract_assignment`, then :func:`~darkstore_slotting.swap.swap_local_search`.
:func:`solve_ilp` chains them. The problem data and the full objective are in
:mod:`darkstore_slotting.problem`; the baselines in :mod:`darkstore_slotting.baselines`.

Objective (the *full* objective, :func:`evaluate`)::

    sum_s f_s * g_slot(s)  +  lambda * sum_{a<b} p_ab * D(slot(a), slot(b))

with ``f_s`` the SKU's order frequency, ``g_j`` the depot → slot walking
distance (``Store.slot_depot_distance``), ``p_ab`` the pair support and ``D``
the slot ↔ slot walking distance (``Store.slot_distance_matrix``).

Model
-----
Binary ``x[s,j]`` (SKU ``s`` in slot ``j``) over candidate slots; constraints
``assign_<s>``: ``sum_j x[s,j] = 1``; ``capacity_<j>``: ``sum_s x[s,j] <= capacity``.
The model keeps the ``top_k`` pairs of highest support. Each has a continuous
``d[a,b] >= 0`` (its walking distance) and, for every candidate slot ``i`` of
``a``, the lifted row ``pair_<a>_<b>_at_<i>``::

    d[a,b] >= sum_j D[i,j] x[b,j] - sum_i' c[i,i'] x[a,i'],
    c[i,i'] = max(0, max_j (D[i,j] - D[i',j]))

With ``a`` in slot ``k`` and ``b`` in slot ``l`` the right side is
``D[i,l] - c[i,k] <= D[k,l]`` for every ``i`` and equal to ``D[k,l]`` at ``i = k``
(``c[k,k] = 0``), so ``d[a,b] = D[k,l]`` at the optimum: exact, with
``O(top_k * slots)`` rows instead of the ``O(top_k * slots^2)`` of
``y >= x[a,i] + x[b,j] - 1``, and a tighter relaxation than a plain big-M row.

Candidate slots: when ``SKUs x slots`` exceeds ``max_variables``, SKU of
frequency rank ``r`` may only use the slots of a window of depot-distance
ranks around ``r``. The window always contains the frequency-sorted
assignment (rank ``r`` → ``r``-th nearest slot), so that assignment stays
feasible; the bound HiGHS reports is then the bound of the *restricted* model
(``SlottingResult.restricted``). The frequency-sorted assignment is handed to
HiGHS as the starting incumbent.

With ``lambda = 0`` the model is an assignment problem whose optimum is the
frequency-sorted assignment (rearrangement inequality); the tests check it.
"""

from __future__ import annotations

from dataclasses import dataclass
import time
from typing import Mapping

import highspy
import numpy as np
import pulp

from darkstore_slotting.baselines import frequency_positions
from darkstore_slotting.problem import (
    check_assignment,
    evaluate,
    make_result,
    SlottingData,
    SlottingError,
    SlottingResult,
)
from darkstore_slotting.swap import swap_local_search

DEFAULT_REL_GAP = 1e-6
"""HiGHS ``mip_rel_gap`` of :func:`solve_ilp` unless given (HiGHS's own default is 1e-4)."""

ILP_GAP = 0.02
"""The slotting pipeline's ``ilp_gap``: HiGHS stops at a proven 2 % gap of the pair
surrogate. With one thread HiGHS's search is deterministic, so this stop is a work
limit that gives the same layout on any machine; a time limit is not (on 88 SKUs of
17,889 generated orders the root node alone outlasts 30 s, so no node limit can stand
in for it). On ``bench/bench_slotting.py``'s 88-SKU ILP HiGHS reaches 1.44 % after 21-26 s
(with the load), with the incumbent that the former 30 s time limit returned."""

_MODEL_STATUS_OPTIMAL = highspy.HighsModelStatus.kOptimal
_MODEL_STATUS_INFEASIBLE = (highspy.HighsModelStatus.kInfeasible,
                            highspy.HighsModelStatus.kUnboundedOrInfeasible)

# ------------------------------------------------------------------------ model
@dataclass
class SlottingModel:
    """A built PuLP model and what extraction needs.

    Attributes:
        problem: the PuLP problem.
        x: ``(sku index, slot)`` → binary variable.
        d: ``(sku index a, sku index b)`` → distance variable of a modelled pair.
        candidates: candidate slots of each SKU.
        pairs: modelled pairs ``(a, b, support)`` by SKU index.
        restricted: whether candidates are a subset of the slots.
        start: SKU → slot of the starting incumbent (frequency-sorted).
        start_values: variable → value of that incumbent (x and d).
        lam: pair weight.
        time_build_s: seconds spent building.
    """

    problem: pulp.LpProblem
    x: dict[tuple[int, int], pulp.LpVariable]
    d: dict[tuple[int, int], pulp.LpVariable]
    candidates: list[np.ndarray]
    pairs: list[tuple[int, int, float]]
    restricted: bool
    start: np.ndarray
    start_values: dict[pulp.LpVariable, float]
    lam: float
    time_build_s: float = 0.0


def candidate_slots(data: SlottingData, max_variables: int | None) -> tuple[list[np.ndarray],
                                                                          bool]:
    """Return each SKU's candidate slots and whether they are restricted (see module doc)."""
    n, n_slots = data.n_skus, data.n_slots
    if max_variables is None or n * n_slots <= max_variables:
        every = np.arange(n_slots)
        return [every] * n, False
    units = data.units()
    width = max(data.capacity, min(len(units), max_variables // n))
    rank = np.empty(n, dtype=np.int64)
    rank[data.freq_order()] = np.arange(n)
    out = []
    for s in range(n):
        lo = int(np.clip(rank[s] - width // 2, 0, len(units) - width))
        out.append(np.unique(units[lo:lo + width]))
    restricted = any(len(c) < n_slots for c in out)
    return out, restricted


def select_pairs(data: SlottingData, top_k: int | None) -> list[tuple[int, int, float]]:
    """Return the ``top_k`` pairs of highest support ``(a, b, support)``, ``a < b`` indices."""
    iu, ju = np.triu_indices(data.n_skus, k=1)
    sup = data.support[iu, ju]
    keep = np.flatnonzero(sup > 0)
    order = keep[np.lexsort((keep, -sup[keep]))]
    if top_k is not None:
        order = order[:max(0, int(top_k))]
    return [(int(iu[k]), int(ju[k]), float(sup[k])) for k in order]


def build_model(data: SlottingData, lam: float = 1.0, top_k: int | None = 30,
                max_variables: int | None = 60_000) -> SlottingModel:
    """Build the PuLP model of the module docstring (no solve)."""
    if lam < 0 or not np.isfinite(lam):
        raise SlottingError(f'lambda must be a finite number >= 0, got {lam}')
    t0 = time.perf_counter()
    cands, restricted = candidate_slots(data, max_variables)
    prob = pulp.LpProblem('slotting', pulp.LpMinimize)
    x: dict[tuple[int, int], pulp.LpVariable] = {}
    for s in range(data.n_skus):
        for j in cands[s]:
            x[s, int(j)] = prob.add_variable(f'x_{s}_{int(j)}', cat=pulp.LpBinary)
    terms = [(x[s, j], float(data.freq[s] * data.depot_dist[j])) for (s, j) in x]
    pairs = select_pairs(data, top_k) if lam > 0 else []
    d: dict[tuple[int, int], pulp.LpVariable] = {}
    for a, b, sup in pairs:
        d[a, b] = prob.add_variable(f'd_{a}_{b}', lowBound=0)
        terms.append((d[a, b], float(lam * sup)))
    prob.setObjective(pulp.LpAffineExpression(terms))
    for s in range(data.n_skus):
        prob.addConstraint(pulp.LpConstraint(
            pulp.LpAffineExpression([(x[s, int(j)], 1.0) for j in cands[s]]),
            sense=pulp.LpConstraintEQ, rhs=1.0), name=f'assign_{s}')
    by_slot: dict[int, list[pulp.LpVariable]] = {}
    for (_, j), var in x.items():
        by_slot.setdefault(j, []).append(var)
    for j in sorted(by_slot):
        if len(by_slot[j]) > data.capacity:
            prob.addConstraint(pulp.LpConstraint(
                pulp.LpAffineExpression([(v, 1.0) for v in by_slot[j]]),
                sense=pulp.LpConstraintLE, rhs=float(data.capacity)), name=f'capacity_{j}')
    dist = data.slot_dist
    for a, b, _ in pairs:
        ca, cb = cands[a], cands[b]
        dab = dist[np.ix_(ca, cb)]
        lift = np.maximum(0.0, (dab[:, None, :] - dab[None, :, :]).max(axis=2))
        xa = [x[a, int(i)] for i in ca]
        xb = [x[b, int(j)] for j in cb]
        for r, i in enumerate(ca):
            row = [(d[a, b], 1.0)]
            row += [(xb[k], -float(v)) for k, v in enumerate(dab[r]) if v]
            row += [(xa[k], float(v)) for k, v in enumerate(lift[r]) if v]
            prob.addConstraint(pulp.LpConstraint(pulp.LpAffineExpression(row),
                                                 sense=pulp.LpConstraintGE, rhs=0.0),
                               name=f'pair_{a}_{b}_at_{int(i)}')
    start = frequency_positions(data)
    values = {var: 0.0 for var in x.values()}
    for sku, j in enumerate(start):
        values[x[sku, int(j)]] = 1.0
    for (a, b), var in d.items():
        values[var] = float(dist[start[a], start[b]])
    return SlottingModel(prob, x, d, cands, pairs, restricted, start, values,
                         float(lam), time.perf_counter() - t0)


# ------------------------------------------------------------------------ solve
@dataclass
class SolveInfo:
    """What HiGHS itself reports after a solve.

    Attributes:
        status: HiGHS model status string (e.g. ``'Optimal'``, ``'Time limit reached'``).
        optimal: the model status is Optimal.
        has_solution: HiGHS holds a feasible primal solution.
        objective: objective of that solution.
        bound: best dual bound (``mip_dual_bound``).
        gap: relative gap (``mip_gap``).
        nodes: branch-and-bound nodes.
        time_s: wall-clock seconds of the solve call.
        pulp_status: what PuLP made of it (reported, not trusted).
        infeasible: HiGHS proved the model infeasible (or unbounded-or-infeasible).
    """

    status: str
    optimal: bool
    has_solution: bool
    objective: float | None
    bound: float | None
    gap: float | None
    nodes: int
    time_s: float
    pulp_status: str
    infeasible: bool = False


class _HiGHSWithStart(pulp.HiGHS):
    """PuLP's highspy-backed HiGHS solver that first hands HiGHS a starting solution."""

    def __init__(self, start: Mapping[pulp.LpVariable, float] | None = None,
                 **kwargs: object) -> None:
        super().__init__(**kwargs)
        self._start = start or {}

    def callSolver(self, lp: pulp.LpProblem) -> None:  # noqa: N802 (PuLP's name)
        """Set the incumbent (by column index), then run HiGHS."""
        if self._start:
            idx = np.array([v.index for v in self._start], dtype=np.int32)
            val = np.array(list(self._start.values()), dtype=np.float64)
            lp.solverModel.setSolution(len(idx), idx, val)
        lp.solverModel.run()


def _finite(v: float) -> float | None:
    return float(v) if np.isfinite(v) and abs(v) < 1e300 else None


def solve_model(model: SlottingModel, time_limit: float | None = 30.0,
                threads: int | None = 1, rel_gap: float | None = None,
                msg: bool = False, warm_start: bool = True) -> SolveInfo:
    """Solve with HiGHS and report HiGHS's own status, objective, bound and gap.

    PuLP maps a HiGHS time-limit stop to "Optimal"; this function reads the
    model status and ``mip_gap`` from the ``highspy`` object instead. With
    ``warm_start`` the frequency-sorted incumbent is handed to HiGHS first.
    """
    if time_limit is not None and time_limit <= 0:
        raise SlottingError(f'time limit must be positive, got {time_limit}')
    solver = _HiGHSWithStart(start=model.start_values if warm_start else None, msg=msg,
                             timeLimit=time_limit, threads=threads, gapRel=rel_gap)
    t0 = time.perf_counter()
    try:
        model.problem.solve(solver)
    except pulp.PulpSolverError as exc:
        raise SlottingError(f'HiGHS failed: {exc}') from None
    elapsed = time.perf_counter() - t0
    h = model.problem.solverModel
    status = h.getModelStatus()
    info = h.getInfo()
    has_solution = int(info.primal_solution_status) == 2
    return SolveInfo(status=h.modelStatusToString(status),
                     optimal=status == _MODEL_STATUS_OPTIMAL,
                     has_solution=has_solution,
                     objective=_finite(info.objective_function_value) if has_solution else None,
                     bound=_finite(info.mip_dual_bound),
                     gap=_finite(info.mip_gap),
                     nodes=int(info.mip_node_count),
                     time_s=elapsed,
                     pulp_status=pulp.LpStatus[model.problem.status],
                     infeasible=status in _MODEL_STATUS_INFEASIBLE)


# ------------------------------------------------------------------- extraction
def extract_assignment(data: SlottingData, model: SlottingModel, info: SolveInfo) -> np.ndarray:
    """Return SKU index → slot from the solved model.

    Raises :class:`SlottingError` when HiGHS proved the model infeasible, found
    no solution in the time limit, or returned values that are not an assignment.
    """
    if info.infeasible:
        raise SlottingError(f'HiGHS reports the model infeasible ({info.status}): the '
                            f'{data.n_skus} SKUs cannot be placed in their candidate slots '
                            f'within capacity {data.capacity}')
    if not info.has_solution:
        raise SlottingError(f'HiGHS found no feasible assignment ({info.status}); raise the '
                            f'time limit')
    pos = np.full(data.n_skus, -1, dtype=np.int64)
    best = np.zeros(data.n_skus)
    for (s, j), var in model.x.items():
        v = var.varValue
        if v is not None and v > 0.5 and v > best[s]:
            pos[s], best[s] = j, v
    if (pos < 0).any():
        s = int(np.flatnonzero(pos < 0)[0])
        raise SlottingError(f'HiGHS solution places no slot for SKU {data.skus[s]}')
    check_assignment(data, pos)
    return pos

# ------------------------------------------------------------------------ chain
def solve_ilp(data: SlottingData, lam: float = 1.0, top_k: int | None = 30,
              time_limit: float | None = 30.0, swap: bool = True,
              swap_time_limit: float | None = 60.0, max_variables: int | None = 60_000,
              threads: int | None = 1, rel_gap: float | None = None,
              warm_start: bool = True) -> SlottingResult:
    """Build, solve, extract and (optionally) improve by swaps; return the result.

    The result's ``method`` is ``'ilp_swap'`` with the swap search, else
    ``'ilp'``; ``objective_ilp`` is the full objective of the ILP assignment.
    """
    t0 = time.perf_counter()
    model = build_model(data, lam=lam, top_k=top_k, max_variables=max_variables)
    info = solve_model(model, time_limit=time_limit, threads=threads,
                       rel_gap=DEFAULT_REL_GAP if rel_gap is None else rel_gap,
                       warm_start=warm_start)
    pos = extract_assignment(data, model, info)
    ilp_obj = evaluate(data, pos, lam)[0]
    iterations, converged, t_swap = 0, None, 0.0
    if swap:
        out = swap_local_search(data, pos, lam, time_limit=swap_time_limit)
        pos, iterations, converged, t_swap = out.slot_of, out.iterations, out.converged, \
            out.time_s
    tolerance = DEFAULT_REL_GAP if rel_gap is None else rel_gap
    # proven optimal means optimal (to HiGHS's 1e-6), not "stopped at a looser rel_gap"
    proven = info.optimal and (info.gap is None or info.gap <= DEFAULT_REL_GAP + 1e-12)
    res = make_result(data, 'ilp_swap' if swap else 'ilp', pos, lam,
                  objective_ilp=ilp_obj, model_objective=info.objective, bound=info.bound,
                  gap=info.gap, solver_status=info.status, proven_optimal=bool(proven),
                  restricted=model.restricted,
                  candidate_slots=max(len(c) for c in model.candidates),
                  n_pairs=len(model.pairs), n_variables=model.problem.numVariables(),
                  n_constraints=model.problem.numConstraints(),
                  swap_iterations=iterations, swap_converged=converged,
                  time_model_s=model.time_build_s, time_solve_s=info.time_s,
                  time_swap_s=t_swap,
                  extra={'pulp_status': info.pulp_status, 'nodes': info.nodes,
                         'warm_start': warm_start, 'mip_rel_gap': tolerance})
    res.time_total_s = time.perf_counter() - t0
    return res
