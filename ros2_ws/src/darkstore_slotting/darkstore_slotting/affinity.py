# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""SKU affinity: Apriori association rules and exact pair co-occurrence supports.

The support of a set of SKUs is the share of *all* orders in the log that
contain every SKU of the set (orders holding none of the slotted SKUs count in
the denominator). Two routes compute it:

* :func:`apriori_itemsets` / :func:`association_table` run
  :func:`mlxtend.frequent_patterns.apriori` and
  :func:`mlxtend.frequent_patterns.association_rules` on the one-hot
  order × SKU table (support, confidence, lift);
* :func:`pair_counts` / :func:`pair_supports` multiply the sparse binary order ×
  SKU matrix by its transpose (:mod:`scipy.sparse`), exact for every pair at
  Instacart scale.

Both divide the same integer count by the same number of orders, so their pair
supports are identical floats.
"""

from __future__ import annotations

from typing import Sequence
import warnings

import numpy as np
import pandas as pd
from scipy import sparse

# mlxtend's fpcommon calls warnings.simplefilter('always', DeprecationWarning) at import,
# for the whole process: every node that slots then printed lark's sre_parse warnings.
# catch_warnings() puts the process's filters back after the import.
with warnings.catch_warnings():
    from mlxtend.frequent_patterns import apriori, association_rules

_DENSE_APRIORI_LIMIT = 50_000_000
"""Orders x candidate pairs above which Apriori runs in mlxtend's low-memory mode."""


class AffinityError(ValueError):
    """Affinity cannot be computed (empty log, bad SKU list)."""


def order_sku_matrix(lines: pd.DataFrame, skus: Sequence[int]) -> tuple[sparse.csr_matrix,
                                                                         int]:
    """Return the binary orders × ``skus`` CSR matrix and the number of orders in the log.

    Row ``i`` is the ``i``-th distinct order of the log (every order, also those
    with none of ``skus``); column ``k`` is ``skus[k]``.
    """
    if len(lines) == 0:
        raise AffinityError('the transaction log is empty: no orders to mine')
    sku_arr = np.asarray(list(skus), dtype=np.int64)
    if len(np.unique(sku_arr)) != len(sku_arr):
        raise AffinityError('the SKU list contains duplicates')
    codes, uniques = pd.factorize(lines['order_id'], sort=False)
    n_orders = len(uniques)
    col = pd.Index(sku_arr).get_indexer(lines['sku'].to_numpy())
    keep = col >= 0
    data = np.ones(int(keep.sum()), dtype=np.int32)
    mat = sparse.csr_matrix((data, (codes[keep], col[keep])), shape=(n_orders, len(sku_arr)))
    mat.sum_duplicates()
    mat.data[:] = 1
    return mat, n_orders


def pair_counts(lines: pd.DataFrame, skus: Sequence[int]) -> tuple[np.ndarray, int]:
    """Return the ``(n, n)`` co-occurrence counts of ``skus`` and the number of orders.

    Entry ``[a, b]`` is the number of orders containing both ``skus[a]`` and
    ``skus[b]``; the diagonal holds each SKU's order count.
    """
    mat, n_orders = order_sku_matrix(lines, skus)
    co = (mat.T @ mat).toarray().astype(np.int64)
    return co, n_orders


def support_matrix(lines: pd.DataFrame, skus: Sequence[int]) -> np.ndarray:
    """Return the symmetric pair-support matrix of ``skus`` with a zero diagonal."""
    co, n_orders = pair_counts(lines, skus)
    sup = co / float(n_orders)
    np.fill_diagonal(sup, 0.0)
    return sup


def pair_supports(lines: pd.DataFrame, skus: Sequence[int],
                  min_support: float = 0.0) -> dict[tuple[int, int], float]:
    """Return ``{(a, b): support}`` for every pair of ``skus`` seen together, ``a < b``.

    Only pairs with a count of at least one and a support of at least
    ``min_support`` are listed.
    """
    sku_list = [int(s) for s in skus]
    co, n_orders = pair_counts(lines, sku_list)
    iu, ju = np.triu_indices(len(sku_list), k=1)
    cnt = co[iu, ju]
    keep = cnt > 0
    out: dict[tuple[int, int], float] = {}
    for i, j, c in zip(iu[keep], ju[keep], cnt[keep]):
        sup = float(c) / float(n_orders)
        if sup >= min_support:
            a, b = sku_list[i], sku_list[j]
            out[(a, b) if a < b else (b, a)] = sup
    return out


def one_hot(lines: pd.DataFrame, skus: Sequence[int]) -> pd.DataFrame:
    """Return the dense boolean one-hot orders × SKU table Apriori reads."""
    mat, _ = order_sku_matrix(lines, skus)
    return pd.DataFrame(mat.astype(bool).toarray(), columns=[int(s) for s in skus])


def apriori_itemsets(lines: pd.DataFrame, skus: Sequence[int], min_support: float,
                     max_len: int = 2) -> pd.DataFrame:
    """Run mlxtend Apriori on ``skus``; return ``support`` and ``itemsets`` (frozensets of ids).

    Raises :class:`AffinityError` for a ``min_support`` outside ``(0, 1]``.
    """
    if not 0.0 < min_support <= 1.0:
        raise AffinityError(f'min_support must be in (0, 1], got {min_support}')
    if max_len < 1:
        raise AffinityError(f'max_len must be at least 1, got {max_len}')
    table = one_hot(lines, skus)
    freq_items = int((table.mean(axis=0) >= min_support).sum())
    low_memory = len(table) * freq_items * (freq_items - 1) / 2 > _DENSE_APRIORI_LIMIT
    return apriori(table, min_support=min_support, use_colnames=True, max_len=max_len,
                   low_memory=low_memory)


def apriori_pair_supports(lines: pd.DataFrame, skus: Sequence[int],
                          min_support: float) -> dict[tuple[int, int], float]:
    """Return the pair supports Apriori finds, as ``{(a, b): support}`` with ``a < b``."""
    sets = apriori_itemsets(lines, skus, min_support, max_len=2)
    out: dict[tuple[int, int], float] = {}
    for sup, items in zip(sets['support'], sets['itemsets']):
        if len(items) == 2:
            a, b = sorted(int(i) for i in items)
            out[(a, b)] = float(sup)
    return out


def association_table(lines: pd.DataFrame, skus: Sequence[int], min_support: float,
                      min_confidence: float = 0.0, max_len: int = 2,
                      limit: int | None = None) -> pd.DataFrame:
    """Return association rules (antecedents, consequents, support, confidence, lift).

    Rules come from Apriori itemsets of up to ``max_len`` SKUs with at least
    ``min_support``, keep a confidence of at least ``min_confidence`` and are
    sorted by lift, then support. An empty frame when no itemset qualifies.
    """
    cols = ['antecedents', 'consequents', 'support', 'confidence', 'lift']
    sets = apriori_itemsets(lines, skus, min_support, max_len=max_len)
    if (sets['itemsets'].map(len) > 1).sum() == 0:
        return pd.DataFrame(columns=cols)
    rules = association_rules(sets, num_itemsets=len(lines['order_id'].unique()),
                              metric='confidence', min_threshold=min_confidence)
    rules = rules[cols].sort_values(['lift', 'support'], ascending=False, kind='stable')
    rules = rules.reset_index(drop=True)
    return rules if limit is None else rules.head(limit)


def top_pairs(supports: dict[tuple[int, int], float], k: int | None) -> list[tuple[int, int,
                                                                                 float]]:
    """Return the ``k`` pairs of highest support as ``(a, b, support)`` (ties by ids)."""
    items = sorted(supports.items(), key=lambda kv: (-kv[1], kv[0]))
    if k is not None:
        items = items[:k]
    return [(a, b, s) for (a, b), s in items]


def lift_weighted_matrix(lines: pd.DataFrame, skus: Sequence[int],
                         min_support: float) -> np.ndarray:
    """Return the pair weights of the Apriori rules: ``support × lift``, rescaled.

    Pairs Apriori finds (support at least ``min_support``) weigh their support
    times their lift (lift = support / (f_a f_b), so pairs bought together
    more often than chance count more); the other pairs weigh 0. The matrix is
    scaled to the same total as :func:`support_matrix` (so the pair weight
    ``lambda`` keeps its scale) and clipped to ``[0, 1]``. The benchmark
    compares it with the exact supports on held-out routes.
    """
    sku_list = [int(s) for s in skus]
    index = {s: i for i, s in enumerate(sku_list)}
    exact = support_matrix(lines, sku_list)
    table = association_table(lines, sku_list, min_support)
    w = np.zeros_like(exact)
    for r in table.itertuples(index=False):
        items = sorted(int(i) for i in (*r.antecedents, *r.consequents))
        if len(items) != 2:
            continue
        a, b = index[items[0]], index[items[1]]
        w[a, b] = w[b, a] = float(r.support) * float(r.lift)
    if w.sum() > 0:
        w *= exact.sum() / w.sum()
    return np.clip(w, 0.0, 1.0)
