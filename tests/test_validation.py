# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Unit tests of darkstore_picker.validation: every error code, properties, msg constants."""

from pathlib import Path
import re
from types import SimpleNamespace

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from darkstore_bag.analysis import STATES
from darkstore_picker.dispatcher import State
from darkstore_picker.validation import ErrorCode, MAX_ID_LENGTH, validate_pick_list, Verdict
from darkstore_sim.env import default_layout
from darkstore_sim.layout import Layout, SkuInfo
from darkstore_sim.store import Store

ROOT = Path(__file__).resolve().parents[1]
STATUS_MSG = ROOT / 'ros2_ws' / 'src' / 'darkstore_msgs' / 'msg' / 'PickListStatus.msg'
LAYOUT = default_layout()
STORED = set(LAYOUT.skus)  # 1..88


def constants(prefix):
    out = {}
    for line in STATUS_MSG.read_text().splitlines():
        m = re.match(rf'^\s*uint\d+\s+{prefix}_([A-Z_]+)\s*=\s*(\d+)', line)
        if m:
            out[m.group(1)] = int(m.group(2))
    return out


def check(pick_id='p1', skus=(1, 2), quantities=None, layout=LAYOUT, max_items=10,
          open_ids=()):
    v = validate_pick_list(pick_id, list(skus) if isinstance(skus, tuple) else skus,
                           quantities, layout, max_items, open_ids)
    assert isinstance(v, Verdict)
    return v


# ------------------------------------------------------- msg constants
def test_error_codes_equal_msg_constants():
    msg = constants('ERROR')
    assert len(msg) == 22
    assert msg == {c.name: int(c) for c in ErrorCode}


def test_states_equal_msg_constants():
    msg = constants('STATE')
    assert msg == {'ACCEPTED': 0, 'REJECTED': 1, 'IN_PROGRESS': 2, 'COMPLETED': 3,
                   'FAILED': 4, 'CANCELLED': 5}
    assert msg == {s.name: int(s) for s in State}
    assert STATES == {v: k for k, v in msg.items()}


# ------------------------------------------------------------ each path
def test_ok():
    v = check(skus=(88, 1, 40), quantities=[1, 2, 3])
    assert v.ok and v.code == ErrorCode.NONE and v.reason == ''
    assert check(quantities=[]).ok
    assert check(skus=tuple(range(1, 11)), max_items=10).ok


@pytest.mark.parametrize('pick_id', ['', '   ', '\t\n', None, 5, b'abc', ['p']])
def test_bad_id(pick_id):
    v = check(pick_id=pick_id)
    assert v.code == ErrorCode.BAD_ID and not v.ok
    assert v.reason


def test_id_length_limit():
    assert MAX_ID_LENGTH == 128
    assert check(pick_id='x' * 128).ok
    v = check(pick_id='x' * 129)
    assert v.code == ErrorCode.BAD_ID and '129 characters' in v.reason


def test_no_layout():
    v = check(layout=None)
    assert v.code == ErrorCode.NO_LAYOUT
    # the id is checked first
    assert check(pick_id='', layout=None).code == ErrorCode.BAD_ID


@pytest.mark.parametrize('skus', [[], (), None, 5, 2.5, iter([])])
def test_empty(skus):
    assert validate_pick_list('p', skus, None, LAYOUT, 10).code == ErrorCode.EMPTY


@pytest.mark.parametrize('skus', [[1, 'a'], [1.0], [None], [True], [1, False], ['1'],
                                  [np.int64(3)], [[1]], 'ab', [float('nan')]])
def test_non_integer_skus(skus):
    v = validate_pick_list('p', skus, None, LAYOUT, 10)
    assert v.code == ErrorCode.UNKNOWN_SKU
    assert 'must be integers' in v.reason


def test_too_many_items_before_duplicates():
    v = check(skus=tuple(range(1, 12)), max_items=10)
    assert v.code == ErrorCode.TOO_MANY_ITEMS
    assert '11 SKUs, at most 10' in v.reason
    assert check(skus=(1, 1, 1), max_items=2).code == ErrorCode.TOO_MANY_ITEMS


def test_absurd_sizes_are_too_many_items():
    for n in (1000, 5000, 100_000):
        v = validate_pick_list('p', list(range(n)), None, LAYOUT, 10)
        assert v.code == ErrorCode.TOO_MANY_ITEMS
        assert f'{n} SKUs' in v.reason
    v = validate_pick_list('p', [1] * 10_000, [1] * 10_000, LAYOUT, 10)
    assert v.code == ErrorCode.TOO_MANY_ITEMS


def test_duplicate_sku():
    v = check(skus=(3, 4, 3, 4, 3))
    assert v.code == ErrorCode.DUPLICATE_SKU
    assert 'SKUs listed twice: 3, 4, 3' in v.reason


@pytest.mark.parametrize('quantities', [[1], [1, 1, 1], [1, 0], [1, -1], [1, 1.0],
                                        [1, True], [1, '2'], [1, None], 'ab', [2, 10**30, 1]])
def test_bad_quantities(quantities):
    v = check(quantities=quantities)
    assert v.code == ErrorCode.BAD_QUANTITIES


def test_huge_quantity_is_a_quantity():
    assert check(quantities=[10**30, 1]).ok


@pytest.mark.parametrize('quantities', [5, 2.5, True, object()])
def test_non_iterable_quantities_are_rejected_not_raised(quantities):
    v = check(quantities=quantities)
    assert v.code == ErrorCode.BAD_QUANTITIES


def test_unknown_sku():
    v = check(skus=(1, 0, 89, 10**40, -1))
    assert v.code == ErrorCode.UNKNOWN_SKU
    assert 'not stored in layout: 0, 89, 10000000000000000000000000000000000000000, -1' in v.reason
    many = check(skus=tuple(range(100, 108)))
    assert many.reason.endswith('… (8 in all)')


def test_duplicate_id_is_the_last_check():
    assert check(open_ids={'p1'}).code == ErrorCode.DUPLICATE_ID
    assert check(open_ids=['q', 'p1']).code == ErrorCode.DUPLICATE_ID
    assert check(open_ids={'p2'}).ok
    # an invalid list with an open id reports the list's problem
    assert check(skus=(999,), open_ids={'p1'}).code == ErrorCode.UNKNOWN_SKU


class _StubStore:
    """A store whose only slot's face is cut off from the depot (a Store never is)."""

    depot = (0, 0)
    slots = (SimpleNamespace(faces=((0, 2),)), SimpleNamespace(faces=((0, 0),)))

    def distances_from(self, cell):
        assert cell == (0, 0)
        return np.array([0, -1], dtype=np.int32)

    def cell_index(self, cell):
        return {(0, 0): 0, (0, 2): 1}[cell]


def test_unreachable_with_a_stub_store():
    layout = SimpleNamespace(sku_slots={7: (0,), 8: (1,)}, store=_StubStore())
    v = validate_pick_list('p', [8, 7], None, layout, 10)
    assert v.code == ErrorCode.UNREACHABLE
    assert v.reason == 'SKUs with no reachable pick face: 7'
    assert validate_pick_list('p', [8], None, layout, 10).ok


def test_real_store_never_unreachable():
    # Store refuses unreachable faces, so every SKU of a real layout is reachable.
    store = Store.from_rows(['D..', '.#.', '.#.', '...'])
    layout = Layout(store, {0: SkuInfo(1), 1: SkuInfo(2)})
    assert validate_pick_list('p', [1, 2], None, layout, 10).ok


# --------------------------------------------------------------- property
sku_value = st.one_of(
    st.integers(min_value=-3, max_value=95),
    st.integers(min_value=2**63, max_value=2**200),
    st.integers(max_value=-2**63),
    st.booleans(), st.none(), st.floats(allow_nan=True), st.text(max_size=3),
    st.just(1.0), st.just('1'),
)
sku_lists = st.one_of(
    st.lists(st.integers(min_value=0, max_value=92), max_size=14),
    st.lists(st.integers(min_value=1, max_value=88), min_size=1, max_size=12, unique=True),
    st.lists(sku_value, max_size=14),
    st.none(), st.integers(), st.text(max_size=4), st.floats(),
)
quantity_lists = st.one_of(
    st.none(),
    st.lists(st.integers(min_value=-1, max_value=4), max_size=14),
    st.lists(st.one_of(st.integers(min_value=1, max_value=3), st.booleans(), st.floats(),
                       st.none(), st.text(max_size=2)), max_size=14),
)
ids = st.one_of(st.text(max_size=140), st.just('x' * 128), st.just('x' * 129), st.none(),
                st.integers(), st.just('p'))


def expected_ok(pick_id, skus, quantities, max_items, open_ids):
    if not isinstance(pick_id, str) or not pick_id.strip() or len(pick_id) > 128:
        return False
    if pick_id in open_ids:
        return False
    if not isinstance(skus, list) or not skus or len(skus) > max_items:
        return False
    if not all(type(s) is int for s in skus):
        return False
    if len(set(skus)) != len(skus) or not set(skus) <= STORED:
        return False
    q = quantities or []
    if q and len(q) != len(skus):
        return False
    return all(type(x) is int and x >= 1 for x in q)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(pick_id=ids, skus=sku_lists, quantities=quantity_lists,
       max_items=st.integers(min_value=0, max_value=12),
       open_ids=st.sets(st.sampled_from(['p', 'q', 'x' * 128]), max_size=2))
def test_property_never_raises_and_ok_iff_valid(pick_id, skus, quantities, max_items,
                                                open_ids):
    v = validate_pick_list(pick_id, skus, quantities, LAYOUT, max_items, open_ids)
    assert isinstance(v.code, ErrorCode)
    assert v.ok == expected_ok(pick_id, skus, quantities, max_items, open_ids)
    if v.ok:
        assert v.reason == ''
    else:
        assert v.code != ErrorCode.NONE and v.reason
        assert v.code in (ErrorCode.BAD_ID, ErrorCode.EMPTY, ErrorCode.UNKNOWN_SKU,
                          ErrorCode.TOO_MANY_ITEMS, ErrorCode.DUPLICATE_SKU,
                          ErrorCode.BAD_QUANTITIES, ErrorCode.DUPLICATE_ID)


@settings(max_examples=150, deadline=None)
@given(skus=st.lists(sku_value, min_size=1, max_size=10))
def test_property_non_int_anywhere_is_rejected(skus):
    mixed = [1] + skus if any(type(s) is not int for s in skus) else skus + ['x']
    v = validate_pick_list('p', mixed, None, LAYOUT, 20)
    assert v.code == ErrorCode.UNKNOWN_SKU


@settings(max_examples=60, deadline=None)
@given(n=st.integers(min_value=11, max_value=5000))
def test_property_oversize_int_lists_are_too_many(n):
    v = validate_pick_list('p', [k % 88 + 1 for k in range(n)], None, LAYOUT, 10)
    assert v.code == ErrorCode.TOO_MANY_ITEMS


@settings(max_examples=100, deadline=None)
@given(skus=st.lists(st.integers(min_value=1, max_value=88), min_size=1, max_size=10,
                     unique=True),
       data=st.data())
def test_property_valid_lists_accepted_with_matching_quantities(skus, data):
    q = data.draw(st.lists(st.integers(min_value=1, max_value=10**6), min_size=len(skus),
                           max_size=len(skus)))
    assert validate_pick_list('p', skus, q, LAYOUT, 10).ok
    assert validate_pick_list('p', tuple(skus), tuple(q), LAYOUT, 10).ok
