# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Apriori (mlxtend) and sparse pair counts agree; bundles show up as high lift."""

import numpy as np
import pandas as pd
import pytest

from darkstore_slotting.affinity import (
    apriori_pair_supports,
    association_table,
    pair_supports,
    support_matrix,
)
from darkstore_slotting.generator import generate_instacart
from darkstore_slotting.transactions import load_instacart
from darkstore_slotting.velocity import top_skus


@pytest.fixture(scope='module')
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp('aff')
    g = generate_instacart(d, n_orders=1500, n_products=400, n_bundles=5,
                           bundle_ranks=(10, 60), seed=11)
    return g, load_instacart(d)


def test_apriori_and_sparse_pairs_identical(data):
    _, tx = data
    skus = top_skus(tx.lines, 40)
    exact = pair_supports(tx.lines, skus)
    apr = apriori_pair_supports(tx.lines, skus, min_support=1.0 / tx.n_orders)
    assert len(exact) > 100
    assert apr == exact  # same keys, bit-identical float supports


def test_hand_counted_supports():
    lines = pd.DataFrame({'order_id': [1, 1, 1, 2, 2, 3, 4],
                          'sku': [5, 6, 7, 5, 6, 7, 8]})
    sup = pair_supports(lines, [5, 6, 7])
    assert sup == {(5, 6): 0.5, (5, 7): 0.25, (6, 7): 0.25}
    assert apriori_pair_supports(lines, [7, 6, 5], min_support=0.25) == sup
    m = support_matrix(lines, [5, 6, 7])
    assert np.allclose(m, m.T) and m[0, 1] == 0.5 and m[0, 0] == 0


def test_bundles_have_top_lift(data):
    g, tx = data
    skus = top_skus(tx.lines, 88)
    rules = association_table(tx.lines, skus, min_support=0.01)
    top = rules.head(3)
    bundle_sets = [set(b) for b in g.bundles]
    for r in top.itertuples():
        items = set(r.antecedents) | set(r.consequents)
        assert any(items <= b for b in bundle_sets)
        assert r.lift > 2


def test_importing_the_miner_leaves_the_process_warning_filters_alone():
    # mlxtend sets simplefilter('always', DeprecationWarning) at import; a node that slots
    # then printed third-party deprecation noise (lark's sre_parse) in every log.
    import os
    import subprocess
    import sys

    code = ('import warnings; before = list(warnings.filters); '
            'import darkstore_slotting.affinity; '
            'new = [f for f in warnings.filters if f not in before]; '
            "loud = [f for f in new if f[0] in ('always', 'default', 'error') "
            'and issubclass(DeprecationWarning, f[2])]; '
            'assert not loud, loud')
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    subprocess.run([sys.executable, '-c', code], check=True, timeout=120, env=env)
