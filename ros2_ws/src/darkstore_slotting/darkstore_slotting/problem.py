# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The slotting problem: its data, the full objective, assignments and results.

Objective (the *full* objective, :func:`evaluate`)::

    sum_s f_s * g_slot(s)  +  lambda * sum_{a<b} p_ab * D(slot(a), slot(b))

with ``f_s`` the SKU's order frequency, ``g_j`` the depot → slot walking
distance (``Store.slot_depot_distance``), ``p_ab`` the pair support and ``D``
the slot ↔ slot walking distance (``Store.slot_distance_matrix``). Every
method (:mod:`~darkstore_slotting.baselines`, :mod:`~darkstore_slotting.swap`,
:mod:`~darkstore_slotting.optimizer`) is scored by this one function.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Mapping, Sequence

import numpy as np

from darkstore_sim.store import Store, UNREACHABLE


class SlottingError(ValueError):
    """A slotting problem that cannot be solved; the message says why."""


# ------------------------------------------------------------------------ data
@dataclass
class SlottingData:
    """The arrays of one slotting problem (build with :func:`prepare_data`).

    Attributes:
        store: the geometry.
        skus: the SKU ids to slot, index ``s`` is ``skus[s]``.
        freq: order frequency of each SKU, shape ``(n,)``.
        support: symmetric pair-support matrix, zero diagonal, shape ``(n, n)``.
        capacity: SKUs a slot may hold.
        depot_dist: depot → slot distance, shape ``(n_slots,)``.
        slot_dist: slot ↔ slot distance, shape ``(n_slots, n_slots)``.
    """

    store: Store
    skus: list[int]
    freq: np.ndarray
    support: np.ndarray
    capacity: int
    depot_dist: np.ndarray
    slot_dist: np.ndarray

    @property
    def n_skus(self) -> int:
        """Number of SKUs."""
        return len(self.skus)

    @property
    def n_slots(self) -> int:
        """Number of slots."""
        return len(self.depot_dist)

    @property
    def n_pairs(self) -> int:
        """Number of SKU pairs with a positive support."""
        return int(np.count_nonzero(np.triu(self.support, 1) > 0))

    def freq_order(self) -> np.ndarray:
        """SKU indices by frequency, highest first (ties by index)."""
        return np.lexsort((np.arange(self.n_skus), -self.freq))

    def slot_order(self) -> np.ndarray:
        """Slot indices by depot distance, nearest first (ties by index)."""
        return np.lexsort((np.arange(self.n_slots), self.depot_dist))

    def units(self) -> np.ndarray:
        """Slot of each storage unit (``capacity`` units per slot), nearest first."""
        return np.repeat(self.slot_order(), self.capacity)


def prepare_data(store: Store, skus: Sequence[int], freq: Sequence[float] | np.ndarray,
                 support: np.ndarray | Mapping[tuple[int, int], float] | None = None,
                 capacity: int = 1) -> SlottingData:
    """Check a slotting problem and return its arrays.

    Args:
        store: the geometry (its distances are the only ones used).
        skus: the SKU ids to slot (distinct).
        freq: order frequency of each SKU (same order as ``skus``), in ``[0, 1]``.
        support: pair supports as an ``(n, n)`` matrix or ``{(a, b): support}``
            keyed by SKU ids; ``None`` for no pairs.
        capacity: SKUs per slot (at least 1).

    Raises :class:`SlottingError` for an empty SKU list (empty log), more SKUs
    than the store holds, an unreachable slot, or bad frequencies / supports.
    """
    sku_list = [int(s) for s in skus]
    n = len(sku_list)
    if n == 0:
        raise SlottingError('no SKUs to slot: the transaction log is empty')
    if len(set(sku_list)) != n:
        raise SlottingError('the SKU list contains duplicates')
    if not isinstance(capacity, (int, np.integer)) or capacity < 1:
        raise SlottingError(f'slot capacity must be an integer >= 1, got {capacity!r}')
    f = np.asarray(freq, dtype=np.float64)
    if f.shape != (n,):
        raise SlottingError(f'{n} SKUs but {f.size} frequencies')
    if not np.all(np.isfinite(f)) or (f < 0).any() or (f > 1).any():
        raise SlottingError('SKU frequencies must be finite and in [0, 1]')
    n_slots = len(store.slots)
    if n_slots == 0:
        raise SlottingError(f'{store!r} has no slots')
    if n > n_slots * capacity:
        raise SlottingError(f'{n} SKUs do not fit: the store has {n_slots} slots x capacity '
                            f'{capacity} = {n_slots * capacity} places')
    g = np.asarray(store.slot_depot_distance, dtype=np.float64)
    bad = np.flatnonzero(g < 0)
    if len(bad):
        raise SlottingError(f'slot {store.slots[int(bad[0])].cell} cannot be reached from the '
                            f'depot {store.depot}')
    dist = np.asarray(store.slot_distance_matrix, dtype=np.float64)
    if (dist == UNREACHABLE).any():
        i, j = (int(v) for v in np.argwhere(dist == UNREACHABLE)[0])
        raise SlottingError(f'slots {store.slots[i].cell} and {store.slots[j].cell} are not '
                            f'connected by a walkable path')
    p = np.zeros((n, n), dtype=np.float64)
    if isinstance(support, Mapping):
        index = {s: i for i, s in enumerate(sku_list)}
        for (a, b), v in support.items():
            if a not in index or b not in index:
                continue
            if a == b:
                raise SlottingError(f'pair support of SKU {a} with itself')
            p[index[a], index[b]] = p[index[b], index[a]] = float(v)
    elif support is not None:
        p = np.array(support, dtype=np.float64)
        if p.shape != (n, n):
            raise SlottingError(f'support matrix has shape {p.shape}, expected {(n, n)}')
        if not np.allclose(p, p.T):
            raise SlottingError('support matrix must be symmetric')
        np.fill_diagonal(p, 0.0)
    if not np.all(np.isfinite(p)) or (p < 0).any() or (p > 1).any():
        raise SlottingError('pair supports must be finite and in [0, 1]')
    return SlottingData(store, sku_list, f, p, int(capacity), g, dist)


def evaluate(data: SlottingData, slot_of: np.ndarray | Sequence[int],
             lam: float) -> tuple[float, float, float]:
    """Return ``(total, linear, pair)`` of the full objective for SKU → slot ``slot_of``."""
    pos = np.asarray(slot_of, dtype=np.int64)
    lin = float(np.dot(data.freq, data.depot_dist[pos]))
    iu, ju = np.triu_indices(data.n_skus, k=1)
    pair = float(np.dot(data.support[iu, ju], data.slot_dist[pos[iu], pos[ju]]))
    return lin + lam * pair, lin, pair


def check_assignment(data: SlottingData, slot_of: np.ndarray) -> None:
    """Raise :class:`SlottingError` unless every SKU has a slot within capacity."""
    pos = np.asarray(slot_of)
    if pos.shape != (data.n_skus,) or (pos < 0).any() or (pos >= data.n_slots).any():
        raise SlottingError('assignment does not give every SKU a slot of the store')
    load = np.bincount(pos, minlength=data.n_slots)
    if load.max() > data.capacity:
        j = int(np.argmax(load))
        raise SlottingError(f'slot {data.store.slots[j].cell} holds {int(load[j])} SKUs, '
                            f'capacity {data.capacity}')


# --------------------------------------------------------------------- results
@dataclass
class SlottingResult:
    """The outcome of one slotting method.

    Attributes:
        method: ``'route'``, ``'ilp'``, ``'ilp_swap'``, ``'frequency'``, ``'abc'`` or
            ``'random'``.
        sku_slot: SKU id → slot index.
        lam: the pair weight the objectives use.
        objective: full objective of this assignment (:func:`evaluate`).
        objective_linear: its frequency × depot-distance part.
        objective_pair: its pair-support × distance part (before ``lam``).
        objective_ilp: full objective of the ILP solution before the swap search.
        model_objective: HiGHS's objective of the model (top-K pairs only).
        bound: HiGHS's best bound (``mip_dual_bound``) of the model.
        gap: HiGHS's relative gap (``mip_gap``).
        solver_status: HiGHS's own model status string.
        proven_optimal: HiGHS status Optimal with ``gap`` within the ``mip_rel_gap``
            tolerance (``extra['mip_rel_gap']``, default :data:`DEFAULT_REL_GAP`).
        restricted: candidate slots were restricted (bound is the restricted model's).
        candidate_slots: candidate slots per SKU (most of any SKU).
        n_pairs: pairs in the model (top-K).
        n_pairs_full: pairs with positive support (all in the swap search).
        n_variables: model columns.
        n_constraints: model rows.
        swap_iterations: improving swaps applied.
        swap_converged: the swap search stopped at a local optimum (not a limit).
        time_model_s: seconds to build the model.
        time_solve_s: seconds in HiGHS (wall clock, includes PuLP's hand-over).
        time_swap_s: seconds in the swap search.
        time_total_s: seconds for the whole method.
        route_objective: mean training route (steps) the ``'route'`` search reached.
        facings: SKU id → every slot it takes (ascending) when some SKU has
            several facings; ``None`` for one slot per SKU (``sku_slot``). With
            facings, ``sku_slot`` holds each SKU's primary facing (nearest the depot).
        extra: method-specific figures (solver details, the route search's work).
    """

    method: str
    sku_slot: dict[int, int]
    lam: float
    objective: float
    objective_linear: float
    objective_pair: float
    objective_ilp: float | None = None
    model_objective: float | None = None
    bound: float | None = None
    gap: float | None = None
    solver_status: str = 'n/a'
    proven_optimal: bool = False
    restricted: bool = False
    candidate_slots: int | None = None
    n_pairs: int = 0
    n_pairs_full: int = 0
    n_variables: int = 0
    n_constraints: int = 0
    swap_iterations: int = 0
    swap_converged: bool | None = None
    time_model_s: float = 0.0
    time_solve_s: float = 0.0
    time_swap_s: float = 0.0
    time_total_s: float = 0.0
    route_objective: float | None = None
    facings: dict[int, list[int]] | None = None
    extra: dict = field(default_factory=dict)

    @property
    def assignment(self) -> dict[int, int]:
        """Slot index → SKU id (every facing); :class:`SlottingError` if a slot holds two SKUs."""
        out: dict[int, int] = {}
        pairs = ([(sku, j) for sku, slots in self.facings.items() for j in slots]
                 if self.facings else list(self.sku_slot.items()))
        for sku, slot in pairs:
            if slot in out:
                raise SlottingError(f'slot {slot} holds more than one SKU '
                                    f'({out[slot]}, {sku}); capacity > 1 has no slot → SKU map')
            out[slot] = sku
        return dict(sorted(out.items()))

    def to_dict(self) -> dict:
        """Return the figures as JSON-serialisable data (no assignment)."""
        out = asdict(self)
        out.pop('sku_slot')
        out.pop('facings')
        return out


def make_result(data: SlottingData, method: str, pos: np.ndarray, lam: float,
                **kw: object) -> SlottingResult:
    """Check an assignment (SKU i in slot pos[i]) and score it as a :class:`SlottingResult`."""
    check_assignment(data, pos)
    total, lin, pair = evaluate(data, pos, lam)
    return SlottingResult(method=method, lam=float(lam),
                          sku_slot={data.skus[s]: int(pos[s]) for s in range(data.n_skus)},
                          objective=total, objective_linear=lin, objective_pair=pair,
                          n_pairs_full=data.n_pairs, **kw)
