# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The console in a real browser (headless Debian Chromium via Playwright) against the graph.

One graph + console for the module; each test opens its own page. In CI (``CI=true``)
a missing browser fails the module, elsewhere it skips it.
"""

import asyncio
from concurrent.futures import ThreadPoolExecutor
import json
from pathlib import Path
import re
import struct
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'ros2_ws' / 'src' / 'darkstore_console'))

dmsg = pytest.importorskip('darkstore_msgs.msg')
dsrv = pytest.importorskip('darkstore_msgs.srv')
sync_api = pytest.importorskip('playwright.sync_api')

from console_harness import ConsoleGraph, launch_chromium  # noqa: E402
from ros_harness import RosClient  # noqa: E402

from darkstore_sim.qos import COMMANDS  # noqa: E402


@pytest.fixture(scope='module')
def browser():
    with sync_api.sync_playwright() as p:
        b = launch_chromium(p)
        try:
            yield b
        finally:
            b.close()


@pytest.fixture(scope='module')
def console(browser, tmp_path_factory):
    cg = ConsoleGraph(tmp_path_factory.mktemp('console'))
    try:
        cg.start()
        yield cg
    finally:
        cg.stop()


@pytest.fixture(scope='module')
def ros(console):
    client = RosClient(console.domain, 'console_test_client')
    try:
        yield client
    finally:
        client.close()


@pytest.fixture
def page(browser):
    context = browser.new_context(viewport={'width': 1400, 'height': 1000})
    pg = context.new_page()
    errors: list[str] = []
    pg.on('pageerror', lambda exc: errors.append(str(exc)))
    try:
        yield pg
    finally:
        context.close()
    assert not errors, f'JavaScript errors on the page: {errors}'


def open_page(page, console, role):
    page.goto(console.page_url(role))
    page.wait_for_function('window.darkstore.layout && window.darkstore.state', timeout=20000)


def pixel_at(page, row, col):
    return page.evaluate(
        """([r, c]) => { const [x, y] = window.darkstore.cellCenter(r, c);
        const d = document.getElementById('store').getContext('2d')
          .getImageData(Math.round(x), Math.round(y), 1, 1).data;
        return '#' + [d[0], d[1], d[2]].map((v) => v.toString(16).padStart(2, '0')).join(''); }""",
        [row, col])


def test_the_page_draws_the_robot_where_robot_state_says(console, ros, page):
    layout = console.get('/api/layout')
    depot = tuple(layout['depot'])
    floor = [(r, c) for r, line in enumerate(layout['cells']) for c, ch in enumerate(line)
             if ch == '.']
    target = max(floor, key=lambda rc: abs(rc[0] - depot[0]) + abs(rc[1] - depot[1]))
    states = ros.collect(dmsg.RobotState, 'robot_state', COMMANDS)
    reset = ros.node.create_client(dsrv.ResetRobot, 'reset_robot')
    assert reset.wait_for_service(timeout_sec=10)
    future = reset.call_async(dsrv.ResetRobot.Request(use_depot=False, row=target[0],
                                                      col=target[1]))
    assert ros.spin_until(future.done, 10) and future.result().success
    assert ros.spin_until(lambda: states and (states[-1].row, states[-1].col) == target, 10)
    said = states[-1]
    open_page(page, console, 'viewer')
    page.wait_for_function(
        """([r, c]) => window.darkstore.state.robots.some((x) => x.row === r && x.col === c)""",
        arg=[said.row, said.col], timeout=10000)
    page.wait_for_timeout(200)
    color = page.evaluate("window.darkstore.robotColor('robot')")
    assert pixel_at(page, said.row, said.col) == color
    assert pixel_at(page, *depot) != color  # and not where it was before
    # The tables are redrawn at most 4 times a second: wait for it.
    page.wait_for_selector(f'#robots tbody tr[data-id="robot"] td.cell:text-is('
                           f'"({said.row}, {said.col})")', timeout=5000)


def test_a_robot_in_another_namespace_is_found_and_drawn(console, ros, page):
    pub = ros.node.create_publisher(dmsg.RobotState, '/aisle_2/robot_9/robot_state', COMMANDS)
    layout = console.get('/api/layout')
    cell = next((r, c) for r, line in enumerate(layout['cells']) for c, ch in enumerate(line)
                if ch == '.' and r > 3)
    open_page(page, console, 'viewer')

    def seen():
        pub.publish(dmsg.RobotState(row=cell[0], col=cell[1]))  # no robot_id: named by topic
        return any(r['id'] == 'aisle_2/robot_9' for r in console.get('/api/state')['robots'])

    assert ros.spin_until(seen, 15), 'the console did not discover the namespaced robot'
    page.wait_for_function(
        "window.darkstore.state.robots.some((r) => r.id === 'aisle_2/robot_9')", timeout=10000)
    page.wait_for_timeout(200)
    assert pixel_at(page, *cell) == page.evaluate("window.darkstore.robotColor('aisle_2/robot_9')")
    ros.node.destroy_publisher(pub)


def test_a_pick_list_submitted_from_the_page_completes(console, page):
    open_page(page, console, 'operator')
    assert page.is_visible('#pick-form') and not page.is_visible('#upload-form')
    page.fill('#pick-skus', ' '.join(str(s) for s in console.skus[3:6]))
    page.fill('#pick-id', 'from-the-page')
    # Every text the row's goal cell shows (the rows are redrawn at each update).
    page.evaluate("""() => { window.goalTexts = [];
        new MutationObserver(() => {
          const td = document.querySelector('#queue tr[data-id="from-the-page"] td.goal');
          const seen = window.goalTexts;
          if (td && seen.at(-1) !== td.textContent) seen.push(td.textContent);
        }).observe(document.querySelector('#queue tbody'), {childList: true, subtree: true}); }""")
    page.click('#pick-form button[type=submit]')
    page.wait_for_function(
        """() => { const td = document.querySelector(
          '#queue tr[data-id="from-the-page"] td.state');
        return td && td.textContent === 'COMPLETED'; }""", timeout=30000)
    page.wait_for_function("document.getElementById('pick-result').textContent !== ''",
                           timeout=10000)
    assert page.text_content('#pick-result') == \
        '202: goal accepted by the /execute_pick_list action'
    # The action's feedback, then its result, in the pick-list's row.
    page.wait_for_selector('#queue tr[data-id="from-the-page"] td.goal:text("result COMPLETED")',
                           timeout=10000)
    texts = page.evaluate('window.goalTexts')
    assert re.fullmatch(r'result COMPLETED.* · last feedback [0-3]/3 picks · \d+ steps · '
                        r'\(\d+, \d+\)', texts[-1]), texts
    # '–': the row drawn from pick_list_status before the goal's answer reached the console
    assert all(t in ('–', 'goal accepted') or t.startswith(('feedback ', 'result '))
               for t in texts), texts
    page.wait_for_function(
        """() => [...document.querySelectorAll('#audit li')]
        .some((li) => li.textContent.includes('test-operator (operator) submit pick-list'))""",
        timeout=5000)


def test_refused_requests_say_why(console, page):
    open_page(page, console, 'viewer')
    assert not page.is_visible('#upload-form') and not page.is_visible('#pick-form')
    status, body = page.evaluate(
        """async () => { const f = new FormData(); f.append('format', 'csv');
        f.append('files', new Blob(['order_id,sku\\n1,2\\n']), 'x.csv');
        const r = await window.darkstore.api('/api/upload', {method: 'POST', body: f});
        return [r.status, r.body]; }""")
    assert status == 403 and body['error'] == \
        'role viewer may not upload transaction logs (needs admin)'
    status, body = page.evaluate(
        """async () => { const r = await window.darkstore.api('/api/pick_lists',
        {method: 'POST', headers: {'Content-Type': 'application/json'},
         body: JSON.stringify({skus: [1]})}); return [r.status, r.body]; }""")
    assert status == 403 and 'needs operator' in body['error']
    other = page.context.new_page()
    other.goto(console.url + '/#token=not-a-token')
    other.wait_for_selector('#login', state='visible', timeout=10000)
    assert other.text_content('#login-error') == 'unknown token'


def test_pause_and_cancel_from_the_page_go_through_the_picker(console, page):
    open_page(page, console, 'operator')
    page.click('#robots tr[data-id="robot"] button.pause')
    page.wait_for_function("document.getElementById('pick-result').textContent === '200: paused'",
                           timeout=10000)
    page.wait_for_selector('#robots tr[data-id="robot"] button.pause:text("resume")')
    page.fill('#pick-skus', ' '.join(str(s) for s in console.skus[6:8]))
    page.fill('#pick-id', 'to-cancel')
    page.click('#pick-form button[type=submit]')
    row = '#queue tr[data-id="to-cancel"]'
    page.wait_for_selector(f'{row} td.state:text("ACCEPTED")', timeout=10000)
    page.wait_for_timeout(500)
    assert page.text_content(f'{row} td.state') == 'ACCEPTED'  # paused: it waits
    page.click(f'{row} button')
    page.wait_for_selector(f'{row} td.state:text("CANCELLED")', timeout=10000)
    assert 'CANCELLED' in page.text_content(f'{row} td.reason')
    # The goal's result: the picker ended it CANCELLED through the service.
    page.wait_for_selector(f'{row} td.goal:text("result CANCELLED")', timeout=10000)
    page.click('#robots tr[data-id="robot"] button.pause')
    page.wait_for_selector('#robots tr[data-id="robot"] button.pause:text("pause")')
    status, body = console.request('/api/pick_lists/nope/cancel', 'operator', {})
    assert status == 409 and body['message'] == "no open pick-list 'nope'"
    actions = [(e['who'], e['action']) for e in console.get('/api/audit', 'viewer')]
    for action in ('pause robot', 'cancel pick-list', 'resume robot'):
        assert ('test-operator', action) in actions


def test_an_upload_reslots_and_the_drawing_changes(console, page, tmp_path):
    open_page(page, console, 'admin')
    before_hash = page.evaluate('window.darkstore.layout.hash')
    before = page.evaluate("document.getElementById('store').toDataURL()")
    bad = tmp_path / 'bad.csv'
    bad.write_text('order,item\n1,2\n')
    page.select_option('#upload-format', 'csv')
    page.set_input_files('#upload-files', str(bad))
    page.click('#upload-form button[type=submit]')
    page.wait_for_function("document.getElementById('upload-result').textContent"
                           ".startsWith('422')", timeout=20000)
    assert 'missing column' in page.text_content('#upload-result')
    assert console.get('/api/layout')['hash'] == before_hash  # a bad file changes nothing
    good = tmp_path / 'orders.csv'
    lines = ['order_id,sku'] + [f'{o},{s}' for o in range(300)
                                for s in {(o * 7) % 97 + 1, (o * 13) % 89 + 1, o % 5 + 1}]
    good.write_text('\n'.join(lines) + '\n')
    page.set_input_files('#upload-files', str(good))
    page.click('#upload-form button[type=submit]')
    page.wait_for_selector('#jobs li[data-stage="switched in"]', timeout=120000)
    page.wait_for_function('(h) => window.darkstore.layout.hash !== h', arg=before_hash,
                           timeout=20000)
    page.wait_for_timeout(300)
    after = page.evaluate("document.getElementById('store').toDataURL()")
    assert after != before
    job = console.get('/api/state')['jobs'][0]
    assert job['result']['success'] and job['report']['lines'] == len(lines) - 1
    # compute_layout's feedback reached the page's job while it ran
    assert job['progress']['stage'] in ('ingest', 'mine', 'solve', 'search', 'publish')
    names = page.evaluate('window.darkstore.layout.slots.map((s) => s.name)')
    assert 'SKU 1' in names  # the plain CSV names its products 'SKU <id>'


def test_foxglove_server_carries_the_latched_layout(console):
    import aiohttp
    from rclpy.serialization import deserialize_message

    async def fetch_layout() -> bytes:
        async with aiohttp.ClientSession() as session:
            async with session.ws_connect(f'ws://127.0.0.1:{console.foxglove_port}',
                                          protocols=['foxglove.sdk.v1']) as ws:
                channels = {}
                while '/layout' not in channels:
                    msg = json.loads((await asyncio.wait_for(ws.receive(), 10)).data)
                    if msg['op'] == 'advertise':
                        channels.update({c['topic']: c for c in msg['channels']})
                ch = channels['/layout']
                assert (ch['encoding'], ch['schemaName'], ch['schemaEncoding']) == (
                    'cdr', 'darkstore_msgs/msg/Layout', 'ros2msg')
                assert 'MSG: darkstore_msgs/Slot' in ch['schema']
                await ws.send_str(json.dumps({'op': 'subscribe', 'subscriptions': [
                    {'id': 7, 'channelId': ch['id']}]}))
                while True:
                    msg = await asyncio.wait_for(ws.receive(), 10)
                    if msg.type == aiohttp.WSMsgType.BINARY:
                        op, sub = struct.unpack_from('<BI', msg.data)
                        assert (op, sub) == (1, 7)
                        return bytes(msg.data[13:])

    # Playwright's sync API holds this thread's event loop: run the client in another thread.
    with ThreadPoolExecutor(1) as pool:
        data = pool.submit(asyncio.run, fetch_layout()).result(timeout=60)
    layout = deserialize_message(data, dmsg.Layout)
    assert layout.layout_hash == console.get('/api/layout')['hash']


def test_replay_of_the_bag_reaches_its_last_frame(console, page):
    status, _ = console.request('/api/pick_lists', 'operator',
                                {'id': 'for-the-bag', 'skus': console.skus[:2]})
    assert status == 202
    open_page(page, console, 'viewer')
    page.wait_for_function(
        """() => window.darkstore.state.lists.some((l) => l.id === 'for-the-bag'
        && ['COMPLETED', 'REJECTED'].includes(l.state))""", timeout=30000)
    page.wait_for_timeout(500)  # the recorder flushes every 0.2 s
    page.click('#tab-replay')
    page.wait_for_function("document.querySelectorAll('#bag-select option').length > 0",
                           timeout=10000)
    page.select_option('#bag-select', 'live')
    page.click('#bag-open')
    page.wait_for_function('window.darkstore.replay && window.darkstore.replay.data',
                           timeout=60000)
    count = page.evaluate('window.darkstore.replay.data.frames.length')
    assert count > 10
    page.fill('#speed', '200')
    page.click('#play')
    page.wait_for_function('window.darkstore.replay.ended', timeout=60000)
    assert page.evaluate('window.darkstore.replay.index') == count - 1
    assert page.text_content('#frame-label').endswith(f'frame {count}/{count}')
    last = page.evaluate('window.darkstore.replay.data.frames.at(-1).state')
    drawn = json.loads(page.get_attribute('#store', 'data-robots'))
    assert drawn == [[r['id'], r['row'], r['col']] for r in last['robots']]
    ids = page.eval_on_selector_all('#queue tbody tr', 'rows => rows.map((r) => r.dataset.id)')
    assert 'for-the-bag' in ids  # the last pick-list is in the bag's last frame
    page.evaluate("""() => { const t = document.getElementById('timeline'); t.value = '0';
        t.dispatchEvent(new Event('input')); }""")
    assert page.evaluate('window.darkstore.replay.index') == 0


def test_a_goal_whose_answer_never_comes_does_not_hang_the_request(console, ros):
    """The picker's action server is discovered but frozen (SIGSTOP): 202 after 5 s, no hang.

    DDS can deliver a goal and lose its answer; the pick-list then runs all the same and
    its row follows ``pick_list_status``. A process frozen for 5 s can miss samples whose
    re-delivery waits for the writer's next heartbeat (seconds): CI saw the first moves
    after the thaw go unanswered past the picker's 2 s ``move_timeout`` (FAILED, code 20).
    That is the picker's rule for a silent twin, not the console's, so this test gives
    the picker a ``move_timeout`` of 15 s (a live parameter) while it runs.
    """
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import GetParameters, SetParameters

    def set_move_timeout(seconds):
        res = ros.call(SetParameters, '/picker_node/set_parameters', SetParameters.Request(
            parameters=[Parameter(name='move_timeout', value=ParameterValue(
                type=ParameterType.PARAMETER_DOUBLE, double_value=seconds))]),
            idempotent=True)
        assert res.results[0].successful, res.results[0].reason

    before = ros.call(GetParameters, '/picker_node/get_parameters', GetParameters.Request(
        names=['move_timeout'])).values[0].double_value
    set_move_timeout(15.0)
    try:
        _frozen_goal_completes(console)
    finally:
        set_move_timeout(before)


def _frozen_goal_completes(console):
    import os
    import signal
    import time

    picker = console.graph.procs['picker_node']
    os.kill(picker.pid, signal.SIGSTOP)
    try:
        t0 = time.monotonic()
        status, body = console.request('/api/pick_lists', 'operator',
                                       {'id': 'frozen-picker', 'skus': console.skus[3:5]})
        waited = time.monotonic() - t0
    finally:
        os.kill(picker.pid, signal.SIGCONT)
    assert status == 202 and body['via'] == 'execute_pick_list', body
    assert 'no answer in 5 s' in body['message'], body
    assert 4.5 < waited < 20
    deadline = time.monotonic() + 60   # the picker, running again, has the goal it received

    def state_of():
        rows = [r for r in console.get('/api/state')['lists'] if r['id'] == 'frozen-picker']
        return rows[0]['state'] if rows else None

    while time.monotonic() < deadline and state_of() != 'COMPLETED':
        time.sleep(0.3)
    rows = [r for r in console.get('/api/state')['lists'] if r['id'] == 'frozen-picker']
    assert state_of() == 'COMPLETED', ([(r['state'], r.get('reason')) for r in rows],
                                       (console.work / 'logs' / 'picker_node.log'
                                        ).read_text()[-1500:])
