# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Unit tests of darkstore_bag.bag and darkstore_bag.analysis on a bag built in the test."""

import json
import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from rosbags.highlevel import AnyReader

from darkstore_bag import bag as bagmod
from darkstore_bag.analysis import (
    load_run,
    pick_list_table,
    summary,
    trajectory_of,
    visit_counts,
    write_report,
)
from darkstore_bag.bag import (
    bag_info,
    BagWriter,
    iter_raw,
    offered_qos,
    read_messages,
    read_with_rosbags,
    repair_bag,
    serialize,
    typestore,
)
from darkstore_sim.layout import Layout, SKU_EMPTY, SkuInfo
from darkstore_sim.store import Store

SEC = 10**9
PKG = 'darkstore_msgs/msg/'


@pytest.fixture(autouse=True, scope='module')
def _ament_prefix():
    """Work around the typestore bug below: give ament_index an (empty) prefix path."""
    old = os.environ.get('AMENT_PREFIX_PATH')
    if not old:
        os.environ['AMENT_PREFIX_PATH'] = str(Path(__file__).parent / 'no-such-prefix')
    yield
    if not old:
        os.environ.pop('AMENT_PREFIX_PATH', None)


def test_typestore_without_a_sourced_ros_environment(monkeypatch):
    monkeypatch.delenv('AMENT_PREFIX_PATH', raising=False)
    typestore.cache_clear()
    try:
        assert PKG + 'PickListStatus' in typestore().types
    finally:
        typestore.cache_clear()


# ------------------------------------------------------------ bag builders
def layout():
    store = Store.from_rows(['..D..',
                             '.#.#.',
                             '.....'])
    return Layout(store, {0: SkuInfo(11, 'milk', 'A', 0.5), 1: SkuInfo(22, 'eggs', 'B', 0.2)},
                  method='test')


def mtype(name):
    return typestore().types[name]


def header(ns):
    return mtype('std_msgs/msg/Header')(
        stamp=mtype('builtin_interfaces/msg/Time')(sec=ns // SEC, nanosec=ns % SEC), frame_id='')


def layout_msg(lay, ns):
    store = lay.store
    slots = []
    for s in store.slots:
        info = lay.assignment.get(s.index)
        slots.append(mtype(PKG + 'Slot')(
            row=s.cell[0], col=s.cell[1], sku=SKU_EMPTY if info is None else info.sku,
            name='' if info is None else info.name, abc_class='' if info is None else info.abc,
            frequency=0.0 if info is None else info.frequency))
    return mtype(PKG + 'Layout')(
        header=header(ns), schema_version=1, layout_hash=lay.hash, rows=store.rows,
        cols=store.cols, cells=np.array(store.grid.ravel(), dtype=np.uint8),
        depot_row=store.depot[0], depot_col=store.depot[1], slots=slots, method=lay.method,
        objective=1.5)


def pick_list(pid, skus, ns):
    return mtype(PKG + 'PickList')(
        header=header(ns), id=pid, robot_id='', skus=np.array(skus, dtype=np.int64),
        quantities=np.array([], dtype=np.uint32), priority=1,
        deadline=mtype('builtin_interfaces/msg/Time')(sec=0, nanosec=0))


def status(pid, state, ns, code=0, reason='', steps=0, optimal=0, collisions=0, done=0,
           total=0, elapsed=0.0):
    return mtype(PKG + 'PickListStatus')(
        header=header(ns), pick_list_id=pid, robot_id='r1', state=state, error_code=code,
        reason=reason,
        steps=steps, optimal_steps=optimal, collisions=collisions, picks_done=done,
        picks_total=total, elapsed=mtype('builtin_interfaces/msg/Duration')(
            sec=int(elapsed), nanosec=round((elapsed % 1) * 1e9)))


def move(pid, seq, ns, direction=1):
    return mtype(PKG + 'Move')(header=header(ns), seq=seq, pick_list_id=pid, direction=direction)


def robot_state(pid, cell, ns):
    return mtype(PKG + 'RobotState')(
        header=header(ns), robot_id='r1', row=cell[0], col=cell[1], steps=0, collisions=0,
        active_pick_list=pid, picked_skus=np.array([], dtype=np.int64),
        remaining_skus=np.array([], dtype=np.int64), last_move_seq=0, last_move_result=0,
        e_stop=False, layout_hash='h')


TOPICS = {'/layout': 'Layout', '/r1/pick_list': 'PickList',
          '/r1/pick_list_status': 'PickListStatus', '/r1/move': 'Move',
          '/r1/robot_state': 'RobotState'}


def events():
    """Return the scripted run: (topic, stamp_ns, message)."""
    lay = layout()
    ev = [('/layout', 1 * SEC, layout_msg(lay, 1 * SEC)),
          ('/layout', 1 * SEC + 5, layout_msg(Layout.empty(lay.store), 1 * SEC + 5))]
    # 'done': completed with 6 steps against an optimum of 4, first move 500 ms after sending
    ev += [('/r1/pick_list', 2 * SEC, pick_list('done', [11, 22], 2 * SEC)),
           ('/r1/pick_list_status', 2 * SEC + 1, status('done', 0, 2 * SEC + 1, total=2)),
           ('/r1/pick_list_status', 2 * SEC + 2, status('done', 2, 2 * SEC + 2, total=2,
                                                        optimal=4))]
    cells = [(0, 2), (0, 1), (0, 1), (0, 0), (1, 0), (2, 0), (2, 1)]
    for k, cell in enumerate(cells):
        t = int(2.5 * SEC) + k * 1000
        if k:
            ev.append(('/r1/move', t - 10, move('done', k, t - 10)))
        ev.append(('/r1/robot_state', t, robot_state('done', cell, t)))
    ev.append(('/r1/pick_list_status', 3 * SEC + 500_000_000,
               status('done', 3, 3 * SEC + 500_000_000, steps=6, optimal=4, collisions=1,
                      done=2, total=2, elapsed=1.5)))
    # 'done2': completed optimally, first move 100 ms after sending
    ev += [('/r1/pick_list', 4 * SEC, pick_list('done2', [22], 4 * SEC)),
           ('/r1/move', int(4.1 * SEC), move('done2', 7, int(4.1 * SEC))),
           ('/r1/move', int(4.2 * SEC), move('done2', 8, int(4.2 * SEC))),
           ('/r1/robot_state', int(4.2 * SEC), robot_state('done2', (0, 3), int(4.2 * SEC))),
           ('/r1/robot_state', int(4.3 * SEC), robot_state('', (9, 9), int(4.3 * SEC))),
           ('/r1/pick_list_status', int(4.3 * SEC),
            status('done2', 3, int(4.3 * SEC), steps=2, optimal=2, done=1, total=1,
                   elapsed=0.25))]
    # 'bad': rejected; 'lost': accepted, never ended; 'ghost': a status with no pick_list
    ev += [('/r1/pick_list', 5 * SEC, pick_list('bad', [99], 5 * SEC)),
           ('/r1/pick_list_status', 5 * SEC + 1,
            status('bad', 1, 5 * SEC + 1, code=2, reason='SKUs not stored', total=1)),
           ('/r1/pick_list', 6 * SEC, pick_list('lost', [11], 6 * SEC)),
           ('/r1/pick_list', 6 * SEC + 7, pick_list('lost', [22, 11], 6 * SEC + 7)),
           ('/r1/pick_list_status', 6 * SEC + 1, status('lost', 0, 6 * SEC + 1, total=1)),
           ('/r1/pick_list_status', 7 * SEC,
            status('ghost', 4, 7 * SEC, code=20, reason='timeout', steps=3, collisions=2,
                   done=1, total=3, elapsed=2.0)),
           # 'twice': two finals; the last one counts
           ('/r1/pick_list', 8 * SEC, pick_list('twice', [11], 8 * SEC)),
           ('/r1/pick_list_status', 8 * SEC + 1,
            status('twice', 3, 8 * SEC + 1, steps=1, optimal=1, done=1, total=1)),
           ('/r1/pick_list_status', 9 * SEC,
            status('twice', 5, 9 * SEC, steps=1, optimal=1, done=1, total=1, elapsed=1.0))]
    return ev


def write_events(writer, evs):
    for topic, msgtype in TOPICS.items():
        writer.add_topic(topic, PKG + msgtype)
    for topic, ns, msg in evs:
        writer.write(topic, ns, serialize(msg, PKG + TOPICS[topic]))


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp('bags') / 'run'
    writer = BagWriter(path)
    write_events(writer, events())
    writer.close()
    return path


def expected_counts():
    out = {}
    for topic, _, _ in events():
        out[topic] = out.get(topic, 0) + 1
    return out


# ------------------------------------------------------------------ bag.py
def test_bag_writer_counts_and_refuses_existing(bag):
    assert (bag / 'metadata.yaml').is_file()
    assert (bag / 'run.mcap').is_file()
    with pytest.raises(FileExistsError):
        BagWriter(bag)


def test_bag_info(bag):
    info = bag_info(bag)
    evs = events()
    assert info['has_metadata'] is True
    assert info['messages'] == len(evs)
    stamps = [ns for _, ns, _ in evs]
    assert info['start_ns'] == min(stamps)
    assert info['duration_s'] == pytest.approx((max(stamps) - min(stamps)) / 1e9)
    assert info['topics'] == {t: {'type': PKG + TOPICS[t], 'count': n}
                              for t, n in sorted(expected_counts().items())}


def test_iter_raw_and_read_messages_in_file_order(bag):
    evs = events()
    raw = list(iter_raw(bag))
    assert [(t, ty, ns) for t, ty, ns, _ in raw] == [(t, PKG + TOPICS[t], ns)
                                                      for t, ns, _ in evs]
    assert all(data == serialize(m, PKG + TOPICS[t]) for (t, _, m), (*_, data)
               in zip(evs, raw))
    decoded = list(read_messages(bag, topics={'/r1/move'}))
    assert [m.seq for _, _, _, m in decoded] == [1, 2, 3, 4, 5, 6, 7, 8]
    assert read_with_rosbags(bag)[0][0] == '/layout'
    assert len(read_with_rosbags(bag)) == len(evs)
    assert list(iter_raw(bag / 'run.mcap'))[0][0] == '/layout'


def test_iter_raw_without_mcap(tmp_path):
    with pytest.raises(FileNotFoundError):
        list(iter_raw(tmp_path))


def test_typestore_has_darkstore_types():
    types = typestore().types
    for name in TOPICS.values():
        assert PKG + name in types
    assert PKG + 'Slot' in types
    assert types[PKG + 'PickListStatus'].STATE_COMPLETED == 3


# ------------------------------------------------------------- analysis.py
def test_load_run(bag):
    run = load_run(bag)
    assert run.layout is not None
    assert run.layout.assignment == layout().assignment  # the first layout wins
    assert run.layout.objective == {'objective': 1.5}
    assert set(run.pick_lists) == {'done', 'done2', 'bad', 'lost', 'twice'}
    assert run.pick_lists['lost'] == {'skus': [11], 'sent_ns': 6 * SEC}  # first one kept
    assert run.moves == 8
    assert run.first_move_ns == {'done': int(2.5 * SEC) + 990, 'done2': int(4.1 * SEC)}
    assert len(run.cells) == 9
    assert dict(run.counts) == expected_counts()
    assert [s['state'] for s in run.statuses['done']] == ['ACCEPTED', 'IN_PROGRESS',
                                                          'COMPLETED']
    assert run.statuses['done'][-1]['elapsed_s'] == pytest.approx(1.5)


def test_pick_list_table(bag):
    table = pick_list_table(load_run(bag))
    assert list(table['pick_list_id']) == ['bad', 'done', 'done2', 'ghost', 'lost', 'twice']
    rows = {r['pick_list_id']: r for r in table.to_dict('records')}
    assert rows['done']['outcome'] == 'COMPLETED'
    assert rows['done']['final_statuses'] == 1
    assert rows['done']['items'] == 2
    assert rows['done']['steps'] == 6 and rows['done']['optimal_steps'] == 4
    assert rows['done']['collisions'] == 1
    assert rows['done']['elapsed_s'] == pytest.approx(1.5)
    assert rows['done']['first_move_latency_ms'] == pytest.approx(500.00099)
    assert rows['done']['steps_over_optimal'] == pytest.approx(1.5)
    assert rows['done2']['steps_over_optimal'] == pytest.approx(1.0)
    assert rows['done2']['first_move_latency_ms'] == pytest.approx(100.0)
    assert rows['bad']['outcome'] == 'REJECTED' and rows['bad']['error_code'] == 2
    assert rows['bad']['reason'] == 'SKUs not stored'
    assert math.isnan(rows['bad']['steps_over_optimal'])
    assert rows['lost']['outcome'] == 'LOST'
    assert rows['lost']['final_statuses'] == 0 and rows['lost']['reason'] == ''
    assert pd.isna(rows['lost']['error_code']) and pd.isna(rows['lost']['steps'])
    assert rows['ghost']['outcome'] == 'FAILED' and rows['ghost']['items'] == 3
    assert pd.isna(rows['ghost']['first_move_latency_ms'])
    assert rows['twice']['outcome'] == 'CANCELLED' and rows['twice']['final_statuses'] == 2
    assert math.isnan(rows['twice']['steps_over_optimal'])


def test_summary(bag):
    run = load_run(bag)
    figures = summary(run, pick_list_table(run))
    ratios = np.array([1.5, 1.0])
    lat = np.array([500.00099, 100.0])
    assert {k: figures[k] for k in ('pick_lists', 'sent', 'completed', 'rejected', 'failed',
                                    'cancelled', 'lost', 'more_than_one_final', 'collisions',
                                    'moves')} == {
        'pick_lists': 6, 'sent': 5, 'completed': 2, 'rejected': 1, 'failed': 1,
        'cancelled': 1, 'lost': 1, 'more_than_one_final': 1, 'collisions': 3, 'moves': 8}
    assert figures['steps_over_optimal_mean'] == pytest.approx(ratios.mean())
    assert figures['steps_over_optimal_p95'] == pytest.approx(np.quantile(ratios, 0.95))
    assert figures['first_move_latency_ms_median'] == pytest.approx(np.median(lat))
    assert figures['first_move_latency_ms_p95'] == pytest.approx(np.quantile(lat, 0.95))
    assert figures['messages'] == dict(sorted(expected_counts().items()))
    json.dumps(figures)  # plain JSON values only


def test_visit_counts_and_trajectory(bag):
    run = load_run(bag)
    grid = visit_counts(run)
    want = np.zeros((3, 5), dtype=np.int64)
    for cell in [(0, 2), (0, 1), (0, 1), (0, 0), (1, 0), (2, 0), (2, 1), (0, 3)]:
        want[cell] += 1
    assert np.array_equal(grid, want)  # (9, 9) is off the grid: ignored
    assert trajectory_of(run, 'done') == [(0, 2), (0, 1), (0, 0), (1, 0), (2, 0), (2, 1)]
    assert trajectory_of(run, 'nobody') == []


def test_visit_counts_needs_a_layout(tmp_path):
    writer = BagWriter(tmp_path / 'nolayout')
    write_events(writer, [e for e in events() if e[0] != '/layout'])
    writer.close()
    run = load_run(tmp_path / 'nolayout')
    assert run.layout is None
    with pytest.raises(ValueError, match='no layout'):
        visit_counts(run)


def test_write_report(bag, tmp_path):
    out = tmp_path / 'report'
    figures = write_report(bag, out)
    names = {p.name for p in out.iterdir()}
    assert names == {'pick_lists.csv', 'summary.json', 'heatmap.png', 'trajectory.gif',
                     'report.md', 'report.html'}
    saved = json.loads((out / 'summary.json').read_text())
    assert saved == json.loads(json.dumps(figures))
    assert saved['bag'] == str(bag) and saved['lost'] == 1
    csv = pd.read_csv(out / 'pick_lists.csv')
    assert list(csv['outcome']) == ['REJECTED', 'COMPLETED', 'COMPLETED', 'FAILED', 'LOST',
                                    'CANCELLED']
    md = (out / 'report.md').read_text()
    assert '| lost | 1 |' in md and '| completed | 2 |' in md
    assert '![heatmap.png](heatmap.png)' in md and '![trajectory.gif](trajectory.gif)' in md
    html = (out / 'report.html').read_text()
    assert html.startswith('<!doctype html>') and '<td>lost</td><td>1</td>' in html
    assert (out / 'heatmap.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert (out / 'trajectory.gif').read_bytes()[:4] == b'GIF8'


# ------------------------------------------------------- crash and repair
def cut_copy(writer, dest, size=None):
    src = next(writer.path.glob('*.mcap'))
    dest.mkdir()
    data = src.read_bytes()
    (dest / src.name).write_bytes(data if size is None else data[:size])
    return dest / src.name


def test_cut_bag_reads_up_to_last_flush_and_repairs(tmp_path):
    evs = events()
    first, second = evs[:12], evs[12:]
    writer = BagWriter(tmp_path / 'live')
    try:
        write_events(writer, first)
        writer.flush()
        cut = cut_copy(writer, tmp_path / 'cut')
        write_events(writer, second)  # unflushed: not in the copy
    finally:
        writer.close()
    folder = cut.parent
    assert not (folder / 'metadata.yaml').exists()
    raw = list(iter_raw(folder))
    assert [(t, ns) for t, _, ns, _ in raw] == [(t, ns) for t, ns, _ in first]
    info = bag_info(folder)
    assert info['has_metadata'] is False and info['messages'] == 12
    counts = repair_bag(folder)
    want = {}
    for t, _, _ in first:
        want[t] = want.get(t, 0) + 1
    assert counts == {t: want.get(t, 0) for t in TOPICS}
    assert (folder / 'metadata.yaml').is_file()
    assert (folder / 'cut.mcap').is_file()
    assert (folder / f'{cut.name}.broken').is_file()
    assert not (tmp_path / 'cut.repair').exists()
    back = read_with_rosbags(folder)
    assert [(t, ns) for t, ns, _ in back] == [(t, ns) for t, ns, _ in first]
    assert 'cut.repair' not in (folder / 'metadata.yaml').read_text()
    assert bag_info(folder)['has_metadata'] is True
    run = load_run(folder)
    assert run.layout is not None and set(run.pick_lists) == {'done'}


def test_cut_bag_mid_chunk_keeps_the_flushed_chunk(tmp_path):
    evs = events()
    writer = BagWriter(tmp_path / 'live')
    try:
        write_events(writer, evs[:10])
        writer.flush()
        s1 = next(writer.path.glob('*.mcap')).stat().st_size
        write_events(writer, evs[10:20])
        writer.flush()
        s2 = next(writer.path.glob('*.mcap')).stat().st_size
        cut_copy(writer, tmp_path / 'mid', (s1 + s2) // 2)
    finally:
        writer.close()
    raw = list(iter_raw(tmp_path / 'mid'))
    assert [(t, ns) for t, _, ns, _ in raw] == [(t, ns) for t, ns, _ in evs[:10]]


def test_cut_bag_at_any_byte_never_raises(tmp_path):
    evs = events()
    writer = BagWriter(tmp_path / 'live')
    try:
        write_events(writer, evs[:10])
        writer.flush()
        s1 = next(writer.path.glob('*.mcap')).stat().st_size
        write_events(writer, evs[10:20])
        writer.flush()
        data = next(writer.path.glob('*.mcap')).read_bytes()
    finally:
        writer.close()
    full = [(t, ns) for t, ns, _ in evs[:20]]
    folder = tmp_path / 'cut'
    folder.mkdir()
    target = folder / 'cut.mcap'
    for size in range(s1 - 40, len(data) + 1):
        target.write_bytes(data[:size])
        got = [(t, ns) for t, _, ns, _ in iter_raw(folder)]
        assert got == full[:len(got)]
        if size >= s1:
            assert len(got) >= 10


def test_repair_keeps_each_topics_offered_qos_so_a_latched_topic_replays_latched(tmp_path):
    from rosbags.interfaces import QosDurability, QosReliability
    import yaml

    latched = offered_qos(reliable=True, transient_local=True, depth=1)
    stream = offered_qos(reliable=False, transient_local=False, depth=50)
    evs = events()
    writer = BagWriter(tmp_path / 'live')
    try:
        for topic, msgtype in TOPICS.items():
            writer.add_topic(topic, PKG + msgtype, latched if topic == '/layout' else stream)
        for topic, ns, msg in evs:
            writer.write(topic, ns, serialize(msg, PKG + TOPICS[topic]))
        writer.flush()
        cut = cut_copy(writer, tmp_path / 'cut')
    finally:
        writer.close()
    repair_bag(cut.parent)
    meta = yaml.safe_load((cut.parent / 'metadata.yaml').read_text())
    files = meta['rosbag2_bagfile_information']['topics_with_message_count']
    profiles = {t['topic_metadata']['name']: t['topic_metadata']['offered_qos_profiles']
                for t in files}
    assert set(profiles) == set(TOPICS)
    for topic, text in profiles.items():
        (got,) = yaml.safe_load(text) if isinstance(text, str) else text
        if topic == '/layout':
            assert got['durability'] in (QosDurability.TRANSIENT_LOCAL.value, 'transient_local')
            assert got['depth'] == 1
        else:
            assert got['reliability'] in (QosReliability.BEST_EFFORT.value, 'best_effort')
            assert got['depth'] == 50
    with AnyReader([cut.parent], default_typestore=typestore()) as reader:
        qos = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
    assert qos['/layout'][0].durability == QosDurability.TRANSIENT_LOCAL


def test_repair_bag_missing_mcap(tmp_path):
    (tmp_path / 'empty').mkdir()
    with pytest.raises(FileNotFoundError):
        repair_bag(tmp_path / 'empty')


def test_module_constants():
    assert bagmod.BAG_VERSION == 9
    assert bagmod.MSG_PACKAGE == 'darkstore_msgs'


def test_a_bag_read_parses_each_channels_qos_once_and_survives_a_damaged_record(bag, monkeypatch):
    calls = []
    real = bagmod.parse_qos
    monkeypatch.setattr(bagmod, 'parse_qos', lambda text: calls.append(text) or real(text))
    n = sum(1 for _ in iter_raw(bag))
    assert n > len(TOPICS) and len(calls) == len(TOPICS)      # per channel, not per message
    assert bagmod._channel_qos({'offered_qos_profiles': '- {history: [unclosed'}) == []
    assert bagmod._channel_qos({}) == []
