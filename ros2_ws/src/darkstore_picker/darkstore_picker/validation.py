# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Pick-list validation: the one check every entry point (node, CLI, eval) uses.

ROS-free. :class:`ErrorCode` values equal the ``ERROR_*`` constants of
``darkstore_msgs/PickListStatus`` (a test keeps them equal).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import Any, Collection, Sequence

from darkstore_sim.layout import Layout
from darkstore_sim.store import UNREACHABLE

MAX_ID_LENGTH = 128
"""Longest accepted pick-list id (characters)."""


class ErrorCode(IntEnum):
    """Why a pick-list is rejected or failed (``PickListStatus.error_code``)."""

    NONE = 0
    EMPTY = 1
    UNKNOWN_SKU = 2
    DUPLICATE_SKU = 3
    TOO_MANY_ITEMS = 4
    UNREACHABLE = 5
    DUPLICATE_ID = 6
    QUEUE_FULL = 7
    NO_LAYOUT = 8
    BAD_QUANTITIES = 9
    BAD_ID = 10
    MALFORMED = 11
    UNKNOWN_ROBOT = 12
    NOT_ACTIVE = 13
    TIMEOUT = 20
    STEP_CAP = 21
    DEADLINE = 22
    LAYOUT_CHANGED = 23
    POLICY = 24
    SHUTDOWN = 25
    CANCELLED = 26
    HARDWARE = 27


def shown_id(pick_id: Any) -> str:
    """Return ``pick_id`` as statuses and logs may echo it: at most MAX_ID_LENGTH + 1 characters.

    A 100,000-character id is rejected (BAD_ID); echoing it whole would put it
    in every log line and status that mentions it.
    """
    text = pick_id if isinstance(pick_id, str) else repr(pick_id)
    return text if len(text) <= MAX_ID_LENGTH else text[:MAX_ID_LENGTH] + '…'


@dataclass(frozen=True)
class Verdict:
    """The outcome of validation: ``ok``, or an error code with a reason."""

    code: ErrorCode = ErrorCode.NONE
    reason: str = ''

    @property
    def ok(self) -> bool:
        """Whether the pick-list is valid."""
        return self.code == ErrorCode.NONE


def _shown(values: Sequence[Any], limit: int = 5) -> str:
    head = ', '.join(str(v) for v in values[:limit])
    return head + (f', … ({len(values)} in all)' if len(values) > limit else '')


def validate_pick_list(pick_id: Any, skus: Any, quantities: Any, layout: Layout | None,
                       max_items: int, open_ids: Collection[str] = ()) -> Verdict:
    """Check one pick-list against the layout; the first problem found is reported.

    Order of checks: id, layout present, SKUs present and integers, count,
    duplicates, quantities, unknown SKUs, reachable pick faces, id not open.
    """
    if not isinstance(pick_id, str) or not pick_id.strip():
        return Verdict(ErrorCode.BAD_ID, 'pick-list id is empty')
    if len(pick_id) > MAX_ID_LENGTH:
        return Verdict(ErrorCode.BAD_ID, f'pick-list id is {len(pick_id)} characters long '
                                         f'(at most {MAX_ID_LENGTH})')
    if layout is None:
        return Verdict(ErrorCode.NO_LAYOUT, 'no layout received yet')
    try:
        items = list(skus)
    except TypeError:
        return Verdict(ErrorCode.EMPTY, f'skus must be a list of integers, got {skus!r:.60}')
    if not items:
        return Verdict(ErrorCode.EMPTY, 'pick-list has no SKUs')
    bad = [s for s in items if isinstance(s, bool) or not isinstance(s, int)]
    if bad:
        return Verdict(ErrorCode.UNKNOWN_SKU, f'SKUs must be integers, got {_shown(bad)}')
    if len(items) > max_items:
        return Verdict(ErrorCode.TOO_MANY_ITEMS,
                       f'pick-list has {len(items)} SKUs, at most {max_items} allowed')
    seen, dups = set(), []
    for s in items:
        if s in seen:
            dups.append(s)
        seen.add(s)
    if dups:
        return Verdict(ErrorCode.DUPLICATE_SKU, f'SKUs listed twice: {_shown(dups)}')
    try:
        qty = list(quantities) if quantities is not None else []
    except TypeError:
        return Verdict(ErrorCode.BAD_QUANTITIES,
                       f'quantities must be a list of integers, got {quantities!r:.60}')
    if qty and len(qty) != len(items):
        return Verdict(ErrorCode.BAD_QUANTITIES,
                       f'{len(qty)} quantities for {len(items)} SKUs')
    if any(isinstance(q, bool) or not isinstance(q, int) or q < 1 for q in qty):
        return Verdict(ErrorCode.BAD_QUANTITIES, 'every quantity must be an integer >= 1')
    sku_slots = layout.sku_slots
    unknown = [s for s in items if s not in sku_slots]
    if unknown:
        return Verdict(ErrorCode.UNKNOWN_SKU,
                       f'SKUs not stored in layout: {_shown(unknown)}')
    store = layout.store
    from_depot = store.distances_from(store.depot)
    unreachable = [s for s in items  # reachable at any of its facings is enough
                   if all(from_depot[store.cell_index(f)] == UNREACHABLE
                          for j in sku_slots[s] for f in store.slots[j].faces)]
    if unreachable:
        return Verdict(ErrorCode.UNREACHABLE,
                       f'SKUs with no reachable pick face: {_shown(unreachable)}')
    if pick_id in open_ids:
        return Verdict(ErrorCode.DUPLICATE_ID,
                       f'pick-list id {pick_id!r} is already queued or running')
    return Verdict()
