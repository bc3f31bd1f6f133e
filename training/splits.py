# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Pick-list splits that are disjoint by construction.

A pick-list is the *set* of its SKUs: :func:`list_key` writes the sorted
distinct SKUs as one canonical string and :func:`list_split` hashes it
(SHA-256) into 100 buckets: 0–79 ``'train'``, 80–89 ``'validation'``, 90–99
``'test'``. The split is a property of the list itself, so a list has one split
whatever store, seed or sampler produced it: the training sampler
(:func:`sample_pick_list` with ``split='train'``) rejects every other key and can
never emit a validation or test list, and evaluation draws its lists from the
validation or test buckets only. Stores are split the same way
(:func:`darkstore_sim.store_families.store_split`).

The fleet benchmark's order histories (the baskets a store is slotted from and its
pick-lists drawn from) are seeded: :data:`ORDER_SEED_SPLITS` gives each evaluation
split its own seed range, and :func:`check_order_seeds` refuses a seed of the other
split, so a validation run can never reuse a test history (nor the reverse) by a
forgotten ``--split``.
"""

from __future__ import annotations

import hashlib
from typing import Sequence

import numpy as np

LIST_SPLITS = ('train', 'validation', 'test')
"""Names of the pick-list splits."""

_BOUNDS = {'train': (0, 80), 'validation': (80, 90), 'test': (90, 100)}

ORDER_SEED_SPLITS = {'validation': range(0, 1000), 'test': range(1000, 2**31)}
"""Order-history seeds of each evaluation split (validation: 0-999; test: 1000 on)."""


def check_order_seeds(split: str, seeds: Sequence[int]) -> None:
    """Refuse order-history seeds outside ``split``'s range (``ValueError`` with the reason)."""
    if split not in ORDER_SEED_SPLITS:
        raise ValueError(f'order-history seeds belong to validation or test, not {split!r}')
    allowed = ORDER_SEED_SPLITS[split]
    wrong = sorted({int(s) for s in seeds if int(s) not in allowed})
    if wrong:
        raise ValueError(f'order-history seeds {wrong} are not {split} seeds '
                         f'({allowed.start}..{allowed.stop - 1}); validation uses 0..999, '
                         'test 1000 and above')


def list_key(skus: Sequence[int]) -> str:
    """Return the canonical key of a pick-list: its distinct SKUs sorted, comma-separated."""
    try:
        values = sorted({int(s) for s in skus})
    except (TypeError, ValueError):
        raise ValueError(f'a pick-list holds integer SKUs, got {skus!r}') from None
    if not values:
        raise ValueError('an empty pick-list has no split')
    return ','.join(str(v) for v in values)


def list_bucket(skus: Sequence[int]) -> int:
    """Return the bucket ``0..99`` of a pick-list (SHA-256 of its key)."""
    digest = hashlib.sha256(list_key(skus).encode()).digest()
    return int.from_bytes(digest[:8], 'big') % 100


def list_split(skus: Sequence[int]) -> str:
    """Return ``'train'``, ``'validation'`` or ``'test'`` for a pick-list."""
    b = list_bucket(skus)
    return next(name for name, (lo, hi) in _BOUNDS.items() if lo <= b < hi)


def _check_split(split: str) -> None:
    if split not in LIST_SPLITS:
        raise ValueError(f'unknown split {split!r}; choose from {LIST_SPLITS}')


def sample_pick_list(rng: np.random.Generator, skus: Sequence[int], n_items: int,
                     split: str, max_draws: int = 10_000) -> list[int]:
    """Draw ``n_items`` distinct SKUs of ``skus`` whose list is in ``split`` (rejection).

    Raises ``ValueError`` for a bad split or size, or when ``max_draws`` draws
    found no list of the split (a tiny SKU pool).
    """
    _check_split(split)
    pool = np.asarray(list(skus), dtype=np.int64)
    if not 1 <= int(n_items) <= len(pool):
        raise ValueError(f'n_items must be in 1..{len(pool)} (the SKU pool), got {n_items}')
    for _ in range(int(max_draws)):
        pick = [int(pool[int(k)]) for k in rng.choice(len(pool), int(n_items), replace=False)]
        if list_split(pick) == split:
            return pick
    raise ValueError(f'no {split} pick-list of {n_items} items among {len(pool)} SKUs '
                     f'in {max_draws} draws')


def split_baskets(baskets: Sequence[Sequence[int]], split: str) -> list[list[int]]:
    """Return the baskets (distinct SKUs, first-seen order) whose list is in ``split``."""
    _check_split(split)
    out = []
    for basket in baskets:
        items = list(dict.fromkeys(int(s) for s in basket))
        if items and list_split(items) == split:
            out.append(items)
    return out
