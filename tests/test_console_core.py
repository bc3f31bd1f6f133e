# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The console's ROS-free core: state model, tokens and audit, uploads, replay, web server."""

import asyncio
import json
import os
from pathlib import Path
import sys
from types import SimpleNamespace

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'ros2_ws' / 'src' / 'darkstore_console'))

from darkstore_console.actions import BackendError, parse_pick_list, Submission  # noqa: E402
from darkstore_console.auth import AuditLog, AuthError, Principal, TokenStore  # noqa: E402
from darkstore_console.live import LiveFeed  # noqa: E402
from darkstore_console.replay import list_bags, replay_frames, resolve_bag  # noqa: E402
from darkstore_console.server import ConsoleServer, ServerConfig  # noqa: E402
from darkstore_console.state import ConsoleState, layout_view  # noqa: E402
from darkstore_console.uploads import safe_file_name, validate_upload  # noqa: E402

from darkstore_sim.env import default_layout  # noqa: E402

WEB = ROOT / 'ros2_ws' / 'src' / 'darkstore_console' / 'web'


def stamp(t: float) -> SimpleNamespace:
    return SimpleNamespace(stamp=SimpleNamespace(sec=int(t), nanosec=int(round((t % 1) * 1e9))))


def layout_msg(layout, layout_hash='h1'):
    """Return a duck-typed darkstore_msgs/Layout of ``layout`` (the fields the console reads)."""
    doc = layout.to_dict()
    codes = {'.': 0, '#': 1, 'D': 2, 'S': 3}
    cells = [codes[ch] for row in doc['grid']['cells'] for ch in row]
    slots = [SimpleNamespace(row=s['cell'][0], col=s['cell'][1],
                             sku=-1 if s['sku'] is None else s['sku'], name=s['name'],
                             abc_class=s['abc'], frequency=s['frequency']) for s in doc['slots']]
    return SimpleNamespace(header=stamp(0), schema_version=1, layout_hash=layout_hash,
                           rows=doc['grid']['rows'], cols=doc['grid']['cols'], cells=cells,
                           depot_row=doc['depot'][0], depot_col=doc['depot'][1], slots=slots,
                           method=doc['method'], objective=0.0)


def robot_state(t, row, col, seq, active='', result=1, steps=0, robot_id='', coll=0):
    return SimpleNamespace(header=stamp(t), robot_id=robot_id, row=row, col=col, steps=steps,
                           collisions=coll, active_pick_list=active, picked_skus=[],
                           remaining_skus=[], last_move_seq=seq, last_move_result=result,
                           layout_hash='h1')


def status(t, pid, state, robot='', error=0, reason=''):
    return SimpleNamespace(header=stamp(t), pick_list_id=pid, robot_id=robot, state=state,
                           error_code=error, reason=reason, steps=3, optimal_steps=3,
                           collisions=0, picks_done=0, picks_total=2)


# ---------------------------------------------------------------- state
def test_state_follows_robot_lists_and_figures():
    st = ConsoleState(window_s=10, history_s=20)
    st.on_layout(layout_msg(default_layout()), 1.0)
    assert st.layout['rows'] == 13 and len(st.layout['slots']) > 0
    st.on_status(status(100.0, 'a', 0), 0)  # ACCEPTED
    st.on_robot_state('/robot_state', robot_state(100.0, 0, 6, 0), 0)
    # The first move lands 200 ms after ACCEPTED; the second is blocked; the console
    # missed the sample of the third, the fourth counts both.
    st.on_robot_state('/robot_state', robot_state(100.2, 1, 6, 1, 'a', steps=1), 0)
    st.on_robot_state('/robot_state', robot_state(100.3, 1, 6, 2, 'a', 2, steps=1, coll=1), 0)
    st.on_robot_state('/robot_state', robot_state(100.5, 3, 6, 4, 'a', steps=3, coll=1), 0)
    st.on_status(status(101.0, 'a', 3), 0)  # COMPLETED
    st.on_status(status(101.1, 'a', 2), 0)  # a late IN_PROGRESS never reopens it
    snap = st.snapshot()
    robot = snap['robots'][0]
    assert (robot['id'], robot['row'], robot['col']) == ('robot', 3, 6)
    assert robot['trail'] == [[0, 6], [1, 6], [3, 6]]
    assert snap['lists'][0]['state'] == 'COMPLETED'
    assert snap['counts']['COMPLETED'] == 1 and snap['counts']['ACCEPTED'] == 0
    charts = snap['charts']
    assert charts['latency'][-1][1] == pytest.approx(200.0, abs=1)
    assert charts['blocked'][-1][1] == pytest.approx(1 / 4, abs=1e-3)
    assert charts['throughput'][-1][1] == pytest.approx(6.0)  # 1 in a 10 s window


def test_first_move_latency_does_not_count_queueing():
    st = ConsoleState(window_s=5, history_s=10)
    st.on_status(status(100.0, 'a', 0), 0)
    st.on_status(status(100.1, 'b', 0), 0)  # queued behind 'a'
    st.on_robot_state('/robot_state', robot_state(100.0, 0, 6, 0), 0)
    st.on_robot_state('/robot_state', robot_state(100.03, 1, 6, 1, 'a', steps=1), 0)
    st.on_status(status(102.0, 'a', 3), 0)
    st.on_robot_state('/robot_state', robot_state(102.04, 0, 5, 2, 'b', steps=1), 0)
    lat = [b.latencies for b in st._buckets.values() if b.latencies]
    assert [round(x) for xs in lat for x in xs] == [30, 40]
    assert st.charts()['throughput'][0][0] == 100  # the series start with the data


def test_fleet_modes_win_and_namespaced_robots_are_named():
    st = ConsoleState()
    st.on_robot_state('/robot_state', robot_state(5, 3, 3, 1), 0)
    st.on_robot_state('/robot_state', robot_state(5, 4, 4, 1, robot_id='r1'), 0)
    st.on_robot_state('/store2/robot_7/robot_state', robot_state(5, 7, 7, 1), 0)
    st.on_fleet_state(SimpleNamespace(header=stamp(6), name='', tick=9, robots=[
        SimpleNamespace(robot_id='r1', row=4, col=4, mode=5, task_ids=[], steps=1,
                        blocked_waits=0, picks=0, completed=0)]), 0)
    modes = {r['id']: r['mode'] for r in st.snapshot()['robots']}
    assert modes == {'r1': 'PAUSED', 'robot': 'IDLE', 'store2/robot_7': 'IDLE'}
    stopped = robot_state(7, 3, 3, 2)
    stopped.e_stop = True
    st.on_robot_state('/robot_state', stopped, 0)
    assert {r['id']: r['mode'] for r in st.snapshot()['robots']}['robot'] == 'E_STOP'


def test_a_fleet_robots_lifelong_counters_count_each_move_once():
    st = ConsoleState(window_s=10, history_s=20)
    fleet = SimpleNamespace(header=stamp(100), name='', tick=1, robots=[
        SimpleNamespace(robot_id='robot_0', row=0, col=0, mode=1, task_ids=['a'], steps=40,
                        blocked_waits=0, picks=0, completed=3)])
    # 40 moves before the console listened: not counted.
    st.on_robot_state('/robot_0/robot_state',
                      robot_state(100.0, 0, 0, 0, 'a', steps=40, robot_id='robot_0'), 0)
    st.on_fleet_state(fleet, 0)
    st.on_robot_state('/robot_0/robot_state',
                      robot_state(100.1, 0, 1, 0, 'a', steps=41, robot_id='robot_0'), 0)
    # The next pick-list: the counters go on from 41, they do not restart.
    st.on_robot_state('/robot_0/robot_state',
                      robot_state(100.2, 0, 1, 0, 'b', steps=41, coll=1, robot_id='robot_0'), 0)
    st.on_robot_state('/robot_0/robot_state',
                      robot_state(100.3, 0, 2, 0, 'b', steps=42, coll=1, robot_id='robot_0'), 0)
    moves = sum(b.moves for b in st._buckets.values())
    blocked = sum(b.blocked for b in st._buckets.values())
    assert (moves, blocked) == (3, 1)
    assert st.charts()['blocked'][-1][1] == pytest.approx(1 / 3, abs=1e-3)


def test_live_feed_renders_at_the_cap_and_sends_each_page_the_newest():
    from aiohttp import web
    from aiohttp.test_utils import TestClient, TestServer

    counter = {'n': 0}
    feed = LiveFeed(lambda: json.dumps({'type': 'state', 'n': counter['n']}),
                    lambda: None, rate=10.0, ack_timeout=5.0)

    async def handler(request):
        ws = web.WebSocketResponse()
        await ws.prepare(request)
        await feed.serve(ws, {'type': 'hello'})
        return ws

    app = web.Application()
    app.add_routes([web.get('/ws', handler)])

    async def run():
        async with TestClient(TestServer(app)) as client:
            pages = [await client.ws_connect('/ws') for _ in range(10)]
            silent = await client.ws_connect('/ws')  # never acks
            got: list[list[int]] = [[] for _ in pages]
            silent_got: list[int] = []

            async def read(ws, out, ack):
                async for msg in ws:
                    doc = json.loads(msg.data)
                    if doc['type'] == 'state':
                        out.append(doc['n'])
                        if ack:
                            await ws.send_str('ack')

            readers = [asyncio.ensure_future(read(ws, out, True)) for ws, out in zip(pages, got)]
            readers.append(asyncio.ensure_future(read(silent, silent_got, False)))
            renders0 = feed.renders
            t0 = asyncio.get_running_loop().time()
            while asyncio.get_running_loop().time() - t0 < 1.0:  # ~1,000 changes a second
                counter['n'] += 1
                feed.changed()
                await asyncio.sleep(0.001)
            final = counter['n']
            await asyncio.sleep(0.4)
            renders = feed.renders - renders0
            for ws in (*pages, silent):
                await ws.close()
            for task in readers:
                task.cancel()
            await feed.stop()
            return renders, final, got, silent_got

    renders, final, got, silent_got = asyncio.run(run())
    assert final > 200
    assert renders <= 13, renders  # 10/s for ~1.1 s, however many pages: never per change
    for out in got:
        assert 5 <= len(out) <= 14 and out[-1] == final  # capped, and the newest at the end
        assert out == sorted(out)
    assert len(silent_got) == 1  # no ack: nothing more until ack_timeout


def test_a_bad_layout_keeps_the_last_good_one():
    st = ConsoleState()
    st.on_layout(layout_msg(default_layout()), 1.0)
    bad = layout_msg(default_layout(), 'h2')
    bad.cells = bad.cells[:-1]
    st.on_layout(bad, 2.0)
    assert st.layout['hash'] == 'h1' and 'cells' in st.layout_error


def test_bad_state_settings_are_refused():
    with pytest.raises(ValueError, match='positive'):
        ConsoleState(trail=0)


def test_constants_match_the_messages():
    dmsg = pytest.importorskip('darkstore_msgs.msg')
    from darkstore_console.state import MODE_NAMES, RESULT_COLLISION, STATE_NAMES

    for k, name in enumerate(STATE_NAMES):
        assert getattr(dmsg.PickListStatus, f'STATE_{name}') == k
    for k, name in enumerate(MODE_NAMES):
        assert getattr(dmsg.FleetRobotState, f'MODE_{name}') == k
    assert dmsg.RobotState.RESULT_COLLISION == RESULT_COLLISION


# ----------------------------------------------------------- tokens, audit
def test_tokens_are_stored_hashed_and_roles_are_ordered(tmp_path):
    store = TokenStore(tmp_path / 'tokens.json')
    viewer = store.create('viewer', 'vera')
    admin = store.create('admin')
    text = (tmp_path / 'tokens.json').read_text()
    assert viewer not in text and admin not in text
    again = TokenStore(tmp_path / 'tokens.json')
    assert again.authenticate(viewer) == Principal('vera', 'viewer')
    assert again.authenticate(admin).may('operator')
    with pytest.raises(AuthError) as err:
        TokenStore.require(again.authenticate(viewer), 'admin', 'upload')
    assert err.value.status == 403 and 'viewer may not upload' in err.value.reason
    for bad in (None, '', 'nope'):
        with pytest.raises(AuthError) as err:
            again.authenticate(bad)
        assert err.value.status == 401
    with pytest.raises(ValueError, match='unknown role'):
        store.create('root')
    with pytest.raises(ValueError, match='exists already'):
        store.create('viewer', 'vera')


def test_a_corrupt_token_file_is_a_clear_error(tmp_path):
    (tmp_path / 'tokens.json').write_text('{"tokens": 3}')
    with pytest.raises(ValueError, match='not valid'):
        TokenStore(tmp_path / 'tokens.json')


def test_audit_log_appends_and_reloads(tmp_path):
    log = AuditLog(tmp_path / 'audit.jsonl')
    log.write(Principal('op', 'operator'), 'cancel pick-list', {'id': 'a'}, 'ok')
    with open(tmp_path / 'audit.jsonl', 'a') as f:
        f.write('{"torn')
    again = AuditLog(tmp_path / 'audit.jsonl')
    assert [e['action'] for e in again.recent] == ['cancel pick-list']
    assert again.recent[0]['who'] == 'op' and again.recent[0]['when'].endswith('Z')


# ---------------------------------------------------------------- uploads
def test_upload_names_and_validation(tmp_path):
    assert safe_file_name('orders.csv') == 'orders.csv'
    for bad in ('../x.csv', '.hidden.csv', 'a/b.csv', 'x.txt', ''):
        with pytest.raises(ValueError):
            safe_file_name(bad)
    good = tmp_path / 'good'
    good.mkdir()
    (good / 'lines.csv').write_text('order_id,sku\n1,10\n1,11\n2,10\nx,3\n')
    report = validate_upload(good, 'csv')
    assert report['ok'] and report['lines'] == 3 and report['orders'] == 2
    assert report['validation']['counts']['non_numeric_id'] == 1
    bad = tmp_path / 'bad'
    bad.mkdir()
    (bad / 'lines.csv').write_text('order,item\n1,2\n')
    report = validate_upload(bad, 'csv')
    assert not report['ok'] and 'missing column' in report['error']
    with pytest.raises(ValueError, match='unknown format'):
        validate_upload(good, 'xlsx')


def test_pick_list_shape_is_checked():
    assert parse_pick_list({'skus': [1, 2], 'id': 'x'})['id'] == 'x'
    for bad, why in (([], 'object'), ({'skus': ['1']}, 'skus'), ({'skus': [True]}, 'skus'),
                     ({'skus': [1], 'priority': 7}, 'priority'),
                     ({'skus': [1], 'id': 'x' * 200}, 'id'),
                     ({'skus': [1], 'quantities': [-1]}, 'quantities')):
        with pytest.raises(ValueError, match=why):
            parse_pick_list(bad)


# ----------------------------------------------------------------- replay
def _write_bag(path: Path) -> None:
    from darkstore_bag.bag import BagWriter, serialize, typestore

    store = typestore()
    types = store.types
    time_cls = types['builtin_interfaces/msg/Time']
    header_cls = types['std_msgs/msg/Header']
    writer = BagWriter(path)
    writer.add_topic('/robot_state', 'darkstore_msgs/msg/RobotState')
    writer.add_topic('/pick_list_status', 'darkstore_msgs/msg/PickListStatus')
    duration_cls = types['builtin_interfaces/msg/Duration']
    for k in range(20):
        t = 1000 + k * 0.05
        hdr = header_cls(stamp=time_cls(sec=int(t), nanosec=int((t % 1) * 1e9)), frame_id='map')
        msg = types['darkstore_msgs/msg/RobotState'](
            header=hdr, robot_id='', row=0, col=k % 13, steps=k, collisions=0,
            active_pick_list='p', picked_skus=np.array([], dtype=np.int64),
            remaining_skus=np.array([], dtype=np.int64), last_move_seq=k,
            last_move_result=1, layout_hash='h', e_stop=False)
        writer.write('/robot_state', int(t * 1e9), serialize(msg, 'darkstore_msgs/msg/RobotState'))
    st = types['darkstore_msgs/msg/PickListStatus'](
        header=hdr, pick_list_id='p', robot_id='', state=3, error_code=0, reason='',
        steps=19, optimal_steps=19, collisions=0, picks_done=1, picks_total=1,
        elapsed=duration_cls(sec=1, nanosec=0))
    writer.write('/pick_list_status', int(1001.0 * 1e9),
                 serialize(st, 'darkstore_msgs/msg/PickListStatus'))
    writer.close()


def test_replay_frames_end_where_the_bag_ends(tmp_path):
    _write_bag(tmp_path / 'bags' / 'run1')
    assert [b['name'] for b in list_bags(tmp_path / 'bags')] == ['run1']
    path = resolve_bag(tmp_path / 'bags', 'run1')
    data = replay_frames(path, step_s=0.1)
    frames = data['frames']
    assert data['duration'] == pytest.approx(1.0, abs=1e-6)
    assert frames[0]['state']['robots'][0]['col'] == 0
    last = frames[-1]['state']
    assert last['robots'][0]['col'] == 19 % 13 and last['lists'][0]['state'] == 'COMPLETED'
    assert [f['t'] for f in frames] == sorted(f['t'] for f in frames)
    assert len(frames) == 11  # at 0.0, 0.1, ... 0.9 s of a 1 s bag, and its end
    with pytest.raises(ValueError, match='not inside'):
        resolve_bag(tmp_path / 'bags', '../bags/run1/..')
    with pytest.raises(FileNotFoundError):
        resolve_bag(tmp_path / 'bags', 'nope')


# ------------------------------------------------------- the web server
class FakeBackend:
    """Records calls; answers as the graph would."""

    def __init__(self) -> None:
        self.calls: list[tuple] = []

    async def submit(self, pick_list, feedback):
        self.calls.append(('submit', pick_list['id']))
        if pick_list['robot_id'] == 'fleet':  # a graph without execute_pick_list
            return Submission('published', 'pick_list')
        self.release = asyncio.Event()

        async def result():
            feedback({'robot_id': 'r', 'picks_done': 1, 'picks_total': 2, 'steps': 4,
                      'row': 2, 'col': 3})
            await self.release.wait()
            return {'id': pick_list['id'], 'state': 'COMPLETED', 'error': '', 'reason': 'done'}

        return Submission('goal accepted', 'execute_pick_list', result())

    async def cancel(self, pick_list_id):
        raise BackendError(503, 'the picker offers no cancel_pick_list service')

    async def pause(self, robot_id, paused):
        self.calls.append(('pause', robot_id, paused))
        return {'success': robot_id == '', 'message': 'ok' if robot_id == '' else 'no robot'}

    async def recompute(self, data_dir, fmt, n_skus, progress=None):
        self.calls.append(('recompute', Path(data_dir).name, fmt, n_skus))
        progress('solve', 0.5, 12.0)
        progress('mine', 0.1, float('nan'))  # no objective known yet
        progress('solve', 0.5, 12.0)
        return {'success': True, 'message': 'done', 'layout_hash': 'new', 'objective': 1.0,
                'gap': float('nan')}


def test_web_server_roles_limits_and_audit(tmp_path):
    from aiohttp import FormData
    from aiohttp.test_utils import TestClient, TestServer

    config = ServerConfig(state_dir=tmp_path / 'state', bag_dir=tmp_path / 'bags', web_dir=WEB,
                          max_upload_bytes=2000)
    backend = FakeBackend()
    server = ConsoleServer(config, backend)
    tokens = {r: server.tokens.create(r, r) for r in ('viewer', 'operator', 'admin')}
    server.state.on_layout(layout_msg(default_layout()), 1.0)

    def auth(role):
        return {'Authorization': f'Bearer {tokens[role]}'}

    def upload(body: str, name='lines.csv'):
        form = FormData()
        form.add_field('format', 'csv')
        form.add_field('files', body.encode(), filename=name, content_type='text/csv')
        return form

    async def run():
        async with TestClient(TestServer(server.app())) as client:
            assert (await client.get('/')).status == 200
            assert (await client.get('/static/console.js')).status == 200
            r = await client.get('/api/state')
            assert r.status == 401 and 'no token' in (await r.json())['error']
            r = await client.get('/api/state', headers={'Authorization': 'Bearer nope'})
            assert r.status == 401
            r = await client.get('/api/layout', headers=auth('viewer'))
            assert (await r.json())['hash'] == 'h1'
            r = await client.post('/api/pick_lists', json={'skus': [1]}, headers=auth('viewer'))
            assert r.status == 403 and 'viewer may not submit' in (await r.json())['error']
            r = await client.post('/api/pick_lists', json={'skus': 'x'}, headers=auth('operator'))
            assert r.status == 400
            r = await client.post('/api/pick_lists', json={'skus': [1], 'id': 'a'},
                                  headers=auth('operator'))
            assert r.status == 202 and backend.calls[-1] == ('submit', 'a')
            assert (await r.json())['via'] == 'execute_pick_list'
            server.ingest('/pick_list_status', status(5.0, 'a', 0), 5.0)  # ACCEPTED
            await asyncio.sleep(0.05)
            row = json.loads(server.state_text())['lists'][0]
            assert row['id'] == 'a' and row['state'] == 'ACCEPTED'
            assert row['goal']['feedback']['steps'] == 4 and row['goal']['result'] is None
            backend.release.set()
            for _ in range(100):
                if server.ops.goals['a']['result']:
                    break
                await asyncio.sleep(0.01)
            row = json.loads(server.state_text())['lists'][0]
            assert row['goal']['result']['state'] == 'COMPLETED'
            r = await client.post('/api/pick_lists', json={'skus': [1], 'id': 'b',
                                                           'robot_id': 'fleet'},
                                  headers=auth('operator'))
            assert r.status == 202 and (await r.json())['via'] == 'pick_list'
            server.ingest('/pick_list_status', status(6.0, 'b', 0), 6.0)
            rows = {x['id']: x for x in json.loads(server.state_text())['lists']}
            assert 'goal' not in rows['b'] and 'b' not in server.ops.goals
            r = await client.post('/api/pick_lists/a/cancel', headers=auth('operator'))
            assert r.status == 503 and 'cancel_pick_list' in (await r.json())['error']
            r = await client.post('/api/robots/pause', json={'robot_id': 'zz', 'paused': True},
                                  headers=auth('operator'))
            assert r.status == 409
            r = await client.post('/api/upload', data=upload('order_id,sku\n1,2\n'),
                                  headers=auth('operator'))
            assert r.status == 403
            r = await client.post('/api/upload', data=upload('x' * 3000),
                                  headers=auth('admin'))
            assert r.status == 413
            r = await client.post('/api/upload', data=upload('order,item\n1,2\n'),
                                  headers=auth('admin'))
            assert r.status == 422 and 'missing column' in (await r.json())['error']
            assert not any(c[0] == 'recompute' for c in backend.calls)  # a bad file: nothing
            r = await client.post('/api/upload', data=upload('a,b\n1,2\n', name='../x.csv'),
                                  headers=auth('admin'))
            assert r.status == 400
            r = await client.post('/api/upload', data=upload('order_id,sku\n1,2\n1,3\n'),
                                  headers=auth('admin'))
            assert r.status == 202
            for _ in range(100):
                if server.ops.jobs[-1]['stage'] != 'slotting':
                    break
                await asyncio.sleep(0.02)
            assert server.ops.jobs[-1]['stage'] == 'switched in'
            assert server.ops.jobs[-1]['progress'] == {'stage': 'solve', 'share': 0.5,
                                                       'best': 12.0}
            assert server.ops.jobs[-1]['result']['gap'] is None
            json.loads(server.state_text())  # strict JSON, as a browser parses it
            assert backend.calls[-1][0] == 'recompute' and backend.calls[-1][2] == 'csv'
            r = await client.get('/api/audit', headers=auth('viewer'))
            actions = [(e['who'], e['action']) for e in await r.json()]
            assert ('admin', 're-slot') in actions and ('operator', 'submit pick-list') in actions
            ws = await client.ws_connect('/ws?token=' + tokens['viewer'])
            kinds = []
            for _ in range(3):
                kinds.append(json.loads((await ws.receive()).data)['type'])
            assert kinds == ['hello', 'layout', 'state']
            await ws.close()
            r = await client.get('/ws')
            assert r.status == 401

    asyncio.run(run())


def test_layout_view_marks_every_slot():
    layout = default_layout()
    view = layout_view(layout, 'x')
    assert len(view['slots']) == len(layout.store.slots)
    assert {s['abc'] for s in view['slots'] if s['sku'] is not None} <= {'A', 'B', 'C'}


def test_server_config_is_checked(tmp_path):
    with pytest.raises(ValueError, match='rate'):
        ServerConfig(state_dir=tmp_path, bag_dir=tmp_path, web_dir=WEB, rate=0)


# ------------------------------------------------------- package, layout file
PKG = ROOT / 'ros2_ws' / 'src' / 'darkstore_console'


def _layout_topics(doc) -> set[str]:
    """Every topic a Foxglove layout file names."""
    found: set[str] = set()
    for config in doc['configById'].values():
        found.update(config.get('topics', {}))
        for key in ('topicPath', 'topicToRender'):
            if key in config:
                found.add(config[key])
        for path in config.get('paths', []):
            found.add(path['value'].split('.')[0])
    return found


def test_the_foxglove_layout_names_only_our_topics():
    pytest.importorskip('darkstore_msgs.msg')
    from darkstore_console.console_node import WATCHED

    doc = json.loads((PKG / 'foxglove' / 'darkstore_layout.json').read_text())
    topics = _layout_topics(doc)
    assert {'/layout', '/robot_state', '/pick_list_status'} - topics == {'/layout'}
    assert all(t.lstrip('/') in WATCHED for t in topics), topics


def test_the_console_package_is_installed_for_ros2_run():
    install = ROOT / 'ros2_ws' / 'install' / 'darkstore_console'
    if not install.is_dir():
        pytest.fail('workspace not built: run `make setup`')
    exe = install / 'lib' / 'darkstore_console' / 'console_node'
    assert exe.is_file() and os.access(exe, os.X_OK)
    share = install / 'share' / 'darkstore_console'
    for name in ('web/index.html', 'web/console.js', 'web/console.css',
                 'foxglove/darkstore_layout.json', 'package.xml'):
        assert (share / name).is_file(), name
    marker = install / 'share' / 'ament_index' / 'resource_index' / 'packages'
    assert (marker / 'darkstore_console').is_file()



def test_the_page_loads_nothing_from_another_host():
    import re

    html = (PKG / 'web' / 'index.html').read_text()
    refs = re.findall(r'(?:src|href)="([^"]+)"', html)
    assert refs and all(r.startswith('/static/') for r in refs), refs
    for name in ('console.js', 'console.css'):
        text = (PKG / 'web' / name).read_text()
        assert not re.search(r'https?://|url\(', text), name


def test_darkstore_console_create_token_prints_it_once(tmp_path, capsys):
    from darkstore_cli.console import console_main
    from darkstore_cli.main import COMMANDS

    assert COMMANDS['console'][:2] == ('darkstore_cli.console', 'console_main')
    assert console_main(['--state-dir', str(tmp_path), '--create-token', 'operator',
                         '--label', 'olga']) == 0
    token = capsys.readouterr().out.strip()
    assert TokenStore(tmp_path / 'tokens.json').authenticate(token) == \
        Principal('olga', 'operator')
    assert console_main(['--state-dir', str(tmp_path), '--create-token', 'operator',
                         '--label', 'olga']) == 2  # a label is one person
    with pytest.raises(SystemExit):
        console_main(['--create-token', 'root'])
