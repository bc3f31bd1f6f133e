# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Unit tests of darkstore_sim.layout: validation, layout.json round trip, rejections."""

import copy
import hashlib
import json
import random
from types import SimpleNamespace

import pytest

from darkstore_sim.env import default_layout
from darkstore_sim.layout import (
    content_hash,
    Layout,
    layout_from_dict,
    layout_from_message_fields,
    LayoutError,
    load_layout,
    SCHEMA_TAG,
    SCHEMA_VERSION,
    SKU_EMPTY,
    SkuInfo,
)
from darkstore_sim.store import CellType, Store


def small_layout():
    store = Store.from_rows(['..D..',
                             '.#.#.',
                             '.....'])
    assignment = {0: SkuInfo(11, 'milk', 'A', 0.5), 1: SkuInfo(22, 'eggs', 'B', 0.25)}
    return Layout(store, assignment, method='test', objective={'travel': 3.5, 'gap': [1, 2]})


def rehash(doc):
    doc['hash'] = content_hash(doc)
    return doc


def reference_hash(doc):
    body = {k: v for k, v in doc.items() if k != 'hash'}
    return hashlib.sha256(json.dumps(body, sort_keys=True,
                                     separators=(',', ':')).encode()).hexdigest()


# -------------------------------------------------------------- round trip
def test_to_dict_shape():
    doc = small_layout().to_dict()
    assert doc['schema'] == SCHEMA_TAG == 'darkstore.layout'
    assert doc['version'] == SCHEMA_VERSION == 3
    assert doc['stations'] == [[0, 2]]
    assert doc['grid'] == {'rows': 3, 'cols': 5, 'cells': ['..D..', '.#.#.', '.....']}
    assert doc['depot'] == [0, 2]
    assert doc['slots'] == [
        {'cell': [1, 1], 'sku': 11, 'name': 'milk', 'abc': 'A', 'frequency': 0.5},
        {'cell': [1, 3], 'sku': 22, 'name': 'eggs', 'abc': 'B', 'frequency': 0.25},
    ]
    assert doc['method'] == 'test'
    assert doc['objective'] == {'travel': 3.5, 'gap': [1, 2]}
    assert doc['hash'] == reference_hash(doc)


def test_empty_slot_written_as_null():
    store = Store.from_rows(['D.', '#.'])
    doc = Layout.empty(store).to_dict()
    assert doc['slots'] == [{'cell': [1, 0], 'sku': None, 'name': '', 'abc': '',
                             'frequency': 0.0}]
    back = layout_from_dict(json.loads(json.dumps(doc)))
    assert back.assignment == {}
    assert back.method == 'empty'


def test_round_trip_through_dict_and_json():
    for layout in (small_layout(), default_layout()):
        doc = json.loads(json.dumps(layout.to_dict()))
        back = layout_from_dict(doc)
        assert back.store == layout.store
        assert back.assignment == layout.assignment
        assert back.method == layout.method
        assert back.objective == json.loads(json.dumps(layout.objective))
        assert back.hash == layout.hash == doc['hash']


def test_save_and_load(tmp_path):
    layout = default_layout()
    path = layout.save(tmp_path / 'sub' / 'layout.json')
    assert path == tmp_path / 'sub' / 'layout.json'
    assert json.loads(path.read_text())['hash'] == layout.hash
    back = load_layout(str(path))
    assert back.store == layout.store
    assert back.assignment == layout.assignment
    assert back.skus == list(range(1, 89))


def test_slots_in_any_order():
    doc = default_layout().to_dict()
    random.Random(1).shuffle(doc['slots'])
    back = layout_from_dict(rehash(doc))
    assert back.assignment == default_layout().assignment


def test_hash_depends_on_content_not_key_order():
    layout = small_layout()
    doc = layout.to_dict()
    reordered = dict(reversed(list(doc.items())))
    assert content_hash(reordered) == doc['hash']
    other = Layout(layout.store, {0: SkuInfo(11, 'milk', 'A', 0.5),
                                  1: SkuInfo(23, 'eggs', 'B', 0.25)}, method='test',
                   objective=layout.objective)
    assert other.hash != layout.hash
    moved = Layout(layout.store, {1: SkuInfo(11, 'milk', 'A', 0.5),
                                  0: SkuInfo(22, 'eggs', 'B', 0.25)}, method='test',
                   objective=layout.objective)
    assert moved.hash != layout.hash
    # the hash field itself is not hashed
    assert content_hash({**doc, 'hash': 'x'}) == doc['hash']


def test_document_without_hash_is_accepted_and_check_hash_off():
    doc = small_layout().to_dict()
    del doc['hash']
    assert layout_from_dict(doc).assignment[0].sku == 11
    edited = small_layout().to_dict()
    edited['slots'][0]['name'] = 'oat milk'
    assert layout_from_dict(edited, check_hash=False).assignment[0].name == 'oat milk'


def test_lookups():
    layout = small_layout()
    assert layout.sku_slot == {11: 0, 22: 1}
    assert layout.skus == [11, 22]
    assert layout.faces_of(22) == ((0, 3), (1, 2), (1, 4), (2, 3))
    with pytest.raises(KeyError):
        layout.faces_of(33)


# --------------------------------------------------------------- rejections
def edit(fn, keep_hash=False):
    doc = copy.deepcopy(small_layout().to_dict())
    fn(doc)
    return doc if keep_hash else rehash(doc)


def set_key(key, value):
    def fn(doc):
        doc[key] = value
    return fn


def set_slot(k, key, value):
    def fn(doc):
        doc['slots'][k][key] = value
    return fn


def drop_key(key):
    def fn(doc):
        del doc[key]
    return fn


REJECTIONS = [
    ('schema', set_key('schema', 'other.layout'), 'not a darkstore layout'),
    ('no schema', drop_key('schema'), 'not a darkstore layout'),
    ('version 4', set_key('version', 4), 'unsupported layout schema version 4'),
    ('version 0', set_key('version', 0), 'unsupported layout schema version 0'),
    ('version str', set_key('version', '1'), "unsupported layout schema version '1'"),
    ('no version', drop_key('version'), 'unsupported layout schema version None'),
    ('no grid', drop_key('grid'), "missing field 'grid'"),
    ('grid list', set_key('grid', []), "field 'grid' has the wrong type"),
    ('rows bool', lambda d: d['grid'].update(rows=True), "field 'rows' has the wrong type"),
    ('rows wrong', lambda d: d['grid'].update(rows=4), 'cells must be 4 strings of 5'),
    ('cols wrong', lambda d: d['grid'].update(cols=4), 'cells must be 3 strings of 4'),
    ('row not str', lambda d: d['grid']['cells'].__setitem__(0, 5), 'cells must be'),
    ('bad char', lambda d: d['grid']['cells'].__setitem__(2, '..x..'),
     "unknown grid character 'x'"),
    ('no depot cell', lambda d: d['grid']['cells'].__setitem__(0, '.....'),
     'exactly one depot'),
    ('depot mismatch', set_key('depot', [0, 1]), "is not the grid's depot cell"),
    ('depot floats', set_key('depot', [0.0, 2.0]), 'a cell must be'),
    ('depot short', set_key('depot', [0]), 'a cell must be'),
    ('no slots', drop_key('slots'), "missing field 'slots'"),
    ('slot not object', lambda d: d['slots'].__setitem__(0, [1, 1]), 'must be an object'),
    ('slot cell missing', lambda d: d['slots'][0].pop('cell'), "missing field 'cell'"),
    ('slot cell bools', set_slot(0, 'cell', [True, True]), 'a cell must be'),
    ('overlap', lambda d: d['slots'].append(dict(d['slots'][0], sku=99)),
     r'slots\[2\]: slot \(1, 1\) is listed twice \(overlapping slots\)'),
    ('off grid', set_slot(1, 'cell', [3, 3]), r'cell \(3, 3\) is off the 3x5 grid'),
    ('off grid neg', set_slot(1, 'cell', [-1, 3]), 'off the 3x5 grid'),
    ('not shelf', set_slot(1, 'cell', [0, 0]), r'cell \(0, 0\) is not a shelf cell'),
    ('missing entry', lambda d: d['slots'].pop(1), r'1 shelf cells have no slot entry, first '
                                                   r'\(1, 3\)'),
    ('sku twice, facings disagree', set_slot(1, 'sku', 11),
     'sku 11 is stored in two slots with different name, class or frequency'),
    ('sku twice in version 2', lambda d: (d['slots'][1].update(d['slots'][0] | {'cell': [1, 3]}),
                                          d.update(version=2)),
     r'sku 11 is stored in two slots: \(1, 1\) and \(1, 3\) \(several facings need layout '
     r'schema version 3, this is version 2\)'),
    ('sku negative', set_slot(1, 'sku', -3), 'sku must be a non-negative integer'),
    ('sku float', set_slot(1, 'sku', 2.0), 'sku must be an integer or null'),
    ('sku str', set_slot(1, 'sku', '22'), 'sku must be an integer or null'),
    ('sku bool', set_slot(1, 'sku', True), 'sku must be an integer or null'),
    ('abc D', set_slot(1, 'abc', 'D'), 'abc class must be one of'),
    ('abc empty', set_slot(1, 'abc', ''), 'abc class must be one of'),
    ('freq > 1', set_slot(1, 'frequency', 1.5), r'frequency must be in \[0, 1\]'),
    ('freq < 0', set_slot(1, 'frequency', -0.1), r'frequency must be in \[0, 1\]'),
    ('freq nan', set_slot(1, 'frequency', float('nan')), r'frequency must be in \[0, 1\]'),
    ('freq str', set_slot(1, 'frequency', '0.3'), 'frequency must be a number'),
    ('freq bool', set_slot(1, 'frequency', True), 'frequency must be a number'),
]


@pytest.mark.parametrize('name, fn, match', REJECTIONS, ids=[r[0] for r in REJECTIONS])
def test_rejections(name, fn, match):
    with pytest.raises(LayoutError, match=match):
        layout_from_dict(edit(fn))


def test_not_an_object():
    for doc in ([], 'x', None, 3):
        with pytest.raises(LayoutError, match='must be a JSON object'):
            layout_from_dict(doc)


def test_hash_mismatch():
    doc = edit(set_slot(0, 'name', 'cream'), keep_hash=True)
    with pytest.raises(LayoutError, match='hash does not match'):
        layout_from_dict(doc)
    doc = small_layout().to_dict()
    doc['hash'] = '0' * 64
    with pytest.raises(LayoutError, match='hash does not match'):
        layout_from_dict(doc)


def test_unreachable_shelf_in_grid():
    doc = small_layout().to_dict()
    doc['grid'] = {'rows': 3, 'cols': 5, 'cells': ['..D#.', '...#.', '...#.']}
    doc['slots'] = [{'cell': [r, c], 'sku': None} for r, c in
                    [(0, 3), (1, 3), (2, 3)]]
    with pytest.raises(LayoutError, match=r'grid: cell \(0, 4\) \(a pick face\) cannot be '
                                          r'reached'):
        layout_from_dict(rehash(doc))


def test_shelf_without_face_in_grid():
    doc = small_layout().to_dict()
    doc['grid'] = {'rows': 3, 'cols': 3, 'cells': ['.D.', '###', '###']}
    doc['depot'] = [0, 1]
    with pytest.raises(LayoutError, match=r'grid: shelf slot \(2, 0\) has no walkable pick'):
        layout_from_dict(rehash(doc))


def test_load_invalid_json_and_missing_file(tmp_path):
    bad = tmp_path / 'bad.json'
    bad.write_text('{"schema": "darkstore.layout", ')
    with pytest.raises(LayoutError, match='not valid JSON'):
        load_layout(bad)
    binary = tmp_path / 'bin.json'
    binary.write_bytes(b'\xff\xfe\x00garbage')
    with pytest.raises(LayoutError, match='not valid JSON'):
        load_layout(binary)
    with pytest.raises(LayoutError, match='layout file not found'):
        load_layout(tmp_path / 'nope.json')
    with pytest.raises(LayoutError, match='layout file cannot be read'):
        load_layout(tmp_path)                 # a folder: an OSError, refused like the rest
    wrong = tmp_path / 'wrong.json'
    wrong.write_text('[1, 2]')
    with pytest.raises(LayoutError, match='JSON object'):
        load_layout(wrong)


def test_load_rejects_edited_file(tmp_path):
    path = small_layout().save(tmp_path / 'layout.json')
    doc = json.loads(path.read_text())
    doc['slots'][0]['sku'] = 12
    path.write_text(json.dumps(doc))
    with pytest.raises(LayoutError, match='hash does not match'):
        load_layout(path)


# ------------------------------------------------------- Layout.validate
def test_layout_validate_direct():
    store = small_layout().store
    with pytest.raises(LayoutError, match='slot index 2 is outside the 2 slots'):
        Layout(store, {2: SkuInfo(1)})
    with pytest.raises(LayoutError, match='slot index -1'):
        Layout(store, {-1: SkuInfo(1)})
    with pytest.raises(LayoutError, match='non-negative integer'):
        Layout(store, {0: SkuInfo(-1)})
    with pytest.raises(LayoutError, match='non-negative integer'):
        Layout(store, {0: SkuInfo('7')})
    with pytest.raises(LayoutError, match='abc class'):
        Layout(store, {0: SkuInfo(1, abc='a')})
    with pytest.raises(LayoutError, match='frequency'):
        Layout(store, {0: SkuInfo(1, frequency=float('inf'))})
    with pytest.raises(LayoutError, match='frequency'):
        Layout(store, {0: SkuInfo(1, frequency='0.5')})
    with pytest.raises(LayoutError, match=r'sku 5 is stored in two slots with different name, '
                                          r'class or frequency: \(1, 1\) and \(1, 3\)'):
        Layout(store, {0: SkuInfo(5), 1: SkuInfo(5, frequency=0.5)})
    ok = Layout(store, {0: SkuInfo(0, frequency=1), 1: SkuInfo(5, frequency=0.0)})
    assert ok.sku_slot == {0: 0, 5: 1}
    assert issubclass(LayoutError, ValueError)


# ------------------------------------------------------- message fields
def message_of(layout, **over):
    store = layout.store
    slots = []
    for slot in store.slots:
        info = layout.assignment.get(slot.index)
        slots.append(SimpleNamespace(
            row=slot.cell[0], col=slot.cell[1],
            sku=SKU_EMPTY if info is None else info.sku,
            name='' if info is None else info.name,
            abc_class='' if info is None else info.abc,
            frequency=0.0 if info is None else info.frequency))
    fields = dict(schema_version=SCHEMA_VERSION, layout_hash=layout.hash, rows=store.rows,
                  cols=store.cols, cells=[int(v) for v in store.grid.ravel()],
                  depot_row=store.depot[0], depot_col=store.depot[1], slots=slots,
                  method=layout.method, objective=2.5)
    fields.update(over)
    return SimpleNamespace(**fields)


def test_layout_from_message_fields_round_trip():
    for layout in (small_layout(), default_layout()):
        back = layout_from_message_fields(message_of(layout))
        assert back.store == layout.store
        assert back.assignment == layout.assignment
        assert back.method == layout.method
        assert back.objective == {'objective': 2.5}


def test_layout_from_message_fields_empty_slot_and_default_abc():
    layout = small_layout()
    msg = message_of(layout)
    msg.slots[0].sku = SKU_EMPTY
    msg.slots[1].abc_class = ''
    back = layout_from_message_fields(msg)
    assert back.assignment == {1: SkuInfo(22, 'eggs', 'C', 0.25)}


def test_layout_from_message_fields_rejections():
    layout = small_layout()
    with pytest.raises(LayoutError, match='schema version 4'):
        layout_from_message_fields(message_of(layout, schema_version=4))
    with pytest.raises(LayoutError, match='14 cells for a 3x5 grid'):
        layout_from_message_fields(message_of(layout, cells=[0] * 14))
    with pytest.raises(LayoutError, match='on a shelf'):
        layout_from_message_fields(message_of(layout, depot_row=1, depot_col=1))
    msg = message_of(layout)
    msg.slots[0].row, msg.slots[0].col = 0, 0
    with pytest.raises(LayoutError, match=r'\(0, 0\) is not a shelf cell'):
        layout_from_message_fields(msg)
    msg = message_of(layout)
    msg.slots.append(copy.copy(msg.slots[0]))
    with pytest.raises(LayoutError, match=r'slot \(1, 1\) is listed twice'):
        layout_from_message_fields(msg)
    msg = message_of(layout)
    msg.slots[1].sku = 11
    with pytest.raises(LayoutError, match='stored in two slots with different name'):
        layout_from_message_fields(msg)
    msg = message_of(layout, schema_version=2)
    vars(msg.slots[1]).update(vars(msg.slots[0]) | {'row': 1, 'col': 3})
    with pytest.raises(LayoutError, match='several facings need layout schema version 3'):
        layout_from_message_fields(msg)
    msg = message_of(layout)
    msg.slots[1].frequency = 3.0
    with pytest.raises(LayoutError, match='frequency'):
        layout_from_message_fields(msg)
    cells = [int(v) for v in layout.store.grid.ravel()]
    cells[0] = 7
    with pytest.raises(LayoutError, match='unknown cell value 7'):
        layout_from_message_fields(message_of(layout, cells=cells))


# ------------------------------------------------------------ packing station
def test_version_1_file_loads_with_the_depot_as_the_one_station(tmp_path):
    doc = small_layout().to_dict()
    doc['version'] = 1
    del doc['stations']
    doc['hash'] = content_hash(doc)
    layout = layout_from_dict(doc)
    assert layout.store.stations == ((0, 2),)
    assert layout.to_dict()['version'] == 3  # saving writes the current version


def test_version_1_file_with_station_cells_is_refused():
    doc = small_layout().to_dict()
    doc['version'] = 1
    del doc['stations']
    doc['grid']['cells'][0] = '.SD..'
    with pytest.raises(LayoutError, match='need layout schema version 2'):
        layout_from_dict(doc, check_hash=False)


def test_station_cells_round_trip_through_json_and_message(tmp_path):
    store = Store.standard(stations=5)
    assert store.stations == ((0, 4), (0, 5), (0, 6), (0, 7), (0, 8))
    layout = Layout(store, {0: SkuInfo(1, 'a', 'A', 0.1)})
    back = load_layout(layout.save(tmp_path / 'layout.json'))
    assert back.store == store and back.store.stations == store.stations
    assert back.to_dict()['stations'] == [[0, c] for c in range(4, 9)]
    msg = message_of(layout)
    assert msg.cells[4] == CellType.STATION
    assert layout_from_message_fields(msg).store.stations == store.stations


@pytest.mark.parametrize('stations, match', [
    ([[1, 1], [0, 2]], r'stations: cell \(1, 1\) is on a shelf'),
    ([[0, 2], [9, 9]], r'stations: cell \(9, 9\) is off the 3x5 grid'),
    ([[0, 2], [0, 0]], "are not the grid's station cells"),
    ([], "are not the grid's station cells"),
])
def test_bad_station_lists_are_refused(stations, match):
    doc = small_layout().to_dict()
    doc['stations'] = stations
    with pytest.raises(LayoutError, match=match):
        layout_from_dict(doc, check_hash=False)


# ---------------------------------------------------------------- facings
def facings_layout():
    store = Store.standard(7, 7)
    milk = SkuInfo(11, 'milk', 'A', 0.5)
    far = max(range(len(store.slots)), key=lambda j: (int(store.slot_depot_distance[j]), j))
    near = min(range(len(store.slots)), key=lambda j: (int(store.slot_depot_distance[j]), j))
    return Layout(store, {far: milk, near: milk, 3: SkuInfo(22, 'eggs', 'B', 0.25)},
                  method='route'), near, far


def test_facings_round_trip_through_json_and_message(tmp_path):
    layout, near, far = facings_layout()
    assert layout.has_facings and layout.facings(11) == 2 and layout.facings(22) == 1
    assert layout.facings(99) == 0
    assert layout.sku_slots[11] == tuple(sorted((near, far)))
    assert layout.sku_slot[11] == near  # the primary facing: nearest the depot
    assert layout.skus == sorted({11, 22}, key=lambda s: layout.sku_slots[s][0])
    faces = layout.faces_of(11)
    store = layout.store
    assert faces[:len(store.slots[near].faces)] == store.slots[near].faces
    assert set(faces) == set(store.slots[near].faces) | set(store.slots[far].faces)
    back = load_layout(layout.save(tmp_path / 'layout.json'))
    assert back.to_dict()['version'] == 3
    assert back.assignment == layout.assignment and back.hash == layout.hash
    assert layout_from_message_fields(message_of(layout)).sku_slots == layout.sku_slots


def test_pick_items_and_slot_of_face():
    layout, near, far = facings_layout()
    store = layout.store
    items = layout.pick_items([22, 11])
    assert items == [store.slots[3].faces, layout.faces_of(11)]
    assert layout.slot_of_face(11, store.slots[far].faces[0]) in (far, near)
    only_far = [f for f in store.slots[far].faces if f not in store.slots[near].faces]
    assert only_far and layout.slot_of_face(11, only_far[0]) == far
    assert layout.slot_of_face(11, store.slots[near].faces[0]) == near
    with pytest.raises(LayoutError, match='sku 99 is not stored'):
        layout.pick_items([11, 99])
    with pytest.raises(LayoutError, match=r'is not a pick face of sku 22'):
        layout.slot_of_face(22, only_far[0] if only_far[0] not in store.slots[3].faces
                            else store.depot)
    with pytest.raises(LayoutError, match='sku 5 is not stored'):
        layout.slot_of_face(5, store.depot)


def test_one_slot_layouts_are_unchanged_by_facings():
    layout = default_layout()
    assert not layout.has_facings
    assert layout.sku_slot == {info.sku: idx for idx, info in layout.assignment.items()}
    for sku, idx in layout.sku_slot.items():
        assert layout.faces_of(sku) == layout.store.slots[idx].faces


# ------------------------------------------------------- facings at intake
def test_pick_slots_takes_the_facing_of_the_shortest_route():
    from facings_fixture import EXTRA, facings_layout, PICK, SKU

    from darkstore_sim.routers import optimal_length, resolve_pick_list

    layout = facings_layout()
    store = layout.store
    primary = layout.sku_slot[SKU]
    assert layout.sku_slots[SKU] == tuple(sorted((primary, EXTRA))) and primary != EXTRA
    slots = layout.pick_slots(PICK, store.depot)
    assert slots == [EXTRA, layout.sku_slot[PICK[1]]]
    assert slots == resolve_pick_list(layout, PICK, store.depot).slots
    at_primary = optimal_length(store, [store.slots[layout.sku_slot[s]].faces for s in PICK],
                                store.depot)
    chosen = optimal_length(store, [store.slots[j].faces for j in slots], store.depot)
    assert chosen == optimal_length(store, layout.pick_items(PICK), store.depot) == 16
    assert at_primary == 32
    # alone and from the depot, the primary facing is the nearer one
    assert layout.pick_slots([SKU], store.depot) == [primary]
    # from a cell beside the extra facing, that one
    assert layout.pick_slots([SKU], store.slots[EXTRA].faces[0]) == [EXTRA]


def test_pick_slots_without_facings_is_the_sku_slot_and_checks_its_input():
    from darkstore_sim.env import default_layout

    layout = default_layout()
    skus = [5, 40, 77, 1]
    assert layout.pick_slots(skus, layout.store.depot) == [layout.sku_slot[s] for s in skus]
    with pytest.raises(LayoutError, match='sku 999 is not stored'):
        layout.pick_slots([5, 999], layout.store.depot)
    with pytest.raises(ValueError, match='twice'):
        layout.pick_slots([5, 5], layout.store.depot)
