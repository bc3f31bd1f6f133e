# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The console against the real fleet graph (fleet_sim_node with robot_count:=3), in Chromium.

The graph is ``darkstore launch --robots 3``: slotting, fleet_sim_node (PIBT),
fleet_dispatcher_node, recorder. The page must show every robot of the fleet
where ``fleet_state`` says it is, with the fleet's modes, and a pick-list sent
from the page goes to the fleet dispatcher's ``execute_pick_list`` action (its
feedback and result in the row) and completes on one of the robots.
"""

from pathlib import Path
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'ros2_ws' / 'src' / 'darkstore_console'))

dmsg = pytest.importorskip('darkstore_msgs.msg')
sync_api = pytest.importorskip('playwright.sync_api')

from console_harness import ConsoleGraph, launch_chromium  # noqa: E402
from ros_harness import RosClient  # noqa: E402

from darkstore_sim.qos import FLEET  # noqa: E402

ROBOTS = ('robot_0', 'robot_1', 'robot_2')


@pytest.fixture(scope='module')
def fleet_console(tmp_path_factory):
    from darkstore_cli.graph import Graph

    work = tmp_path_factory.mktemp('console_fleet')
    cg = ConsoleGraph(work)
    cg.graph = Graph(overrides={'slotting_node': {'layout_file': str(work / 'layout.json')},
                                'fleet_sim_node': {'tick_period': 0.05},
                                'recorder_node': {'bag_path': str(cg.bag)}},
                     log_dir=work / 'logs', env=cg.env, robots=3)
    try:
        cg.start()
        yield cg
    finally:
        cg.stop()


@pytest.fixture
def page(fleet_console):
    with sync_api.sync_playwright() as p:
        browser = launch_chromium(p)
        try:
            pg = browser.new_context(viewport={'width': 1400, 'height': 1000}).new_page()
            errors: list[str] = []
            pg.on('pageerror', lambda exc: errors.append(str(exc)))
            yield pg
            assert not errors, f'JavaScript errors on the page: {errors}'
        finally:
            browser.close()


def pixel(page, row, col):
    return page.evaluate(
        """([r, c]) => { const [x, y] = window.darkstore.cellCenter(r, c);
        const d = document.getElementById('store').getContext('2d')
          .getImageData(Math.round(x), Math.round(y), 1, 1).data;
        return '#' + [d[0], d[1], d[2]].map((v) => v.toString(16).padStart(2, '0')).join(''); }""",
        [row, col])


def test_every_robot_of_the_fleet_is_shown_where_fleet_state_says(fleet_console, page):
    client = RosClient(fleet_console.domain, 'console_fleet_client')
    try:
        fleet = client.collect(dmsg.FleetState, 'fleet_state', FLEET)
        assert client.spin_until(lambda: len(fleet) >= 3, 20), 'no fleet_state'
    finally:
        client.close()
    said = {r.robot_id: (r.row, r.col) for r in fleet[-1].robots}
    assert set(said) == set(ROBOTS)
    assert len(set(said.values())) == 3  # three robots, three cells
    page.goto(fleet_console.page_url('operator'))
    page.wait_for_function(
        """(ids) => window.darkstore.state && window.darkstore.layout
        && ids.every((id) => window.darkstore.state.robots.some((r) => r.id === id))""",
        arg=list(ROBOTS), timeout=20000)
    state = page.evaluate('window.darkstore.state')
    assert state['fleet']['tick'] > 0 and {r['id'] for r in state['fleet']['robots']} == \
        set(ROBOTS)
    page.wait_for_timeout(300)
    for rid in ROBOTS:  # idle robots stand still: the page shows fleet_state's cell
        row = f'#robots tr[data-id="{rid}"]'
        page.wait_for_selector(f'{row} td.cell:text-is("({said[rid][0]}, {said[rid][1]})")',
                               timeout=5000)
        assert page.text_content(f'{row} td.mode') == 'IDLE'  # the fleet's mode, by name
        assert pixel(page, *said[rid]) == page.evaluate(
            '(id) => window.darkstore.robotColor(id)', rid)
    # A pick-list from the page: a goal of the fleet dispatcher's execute_pick_list.
    page.fill('#pick-skus', ' '.join(str(s) for s in fleet_console.skus[10:14]))
    page.fill('#pick-id', 'fleet-from-the-page')
    page.click('#pick-form button[type=submit]')
    page.wait_for_function(
        """() => { const td = document.querySelector(
          '#queue tr[data-id="fleet-from-the-page"] td.state');
        return td && td.textContent === 'COMPLETED'; }""", timeout=60000)
    result = page.text_content('#pick-result')
    assert result == '202: goal accepted by the /execute_pick_list action', result
    row = '#queue tr[data-id="fleet-from-the-page"]'
    assert page.text_content(f'{row} td:nth-child(3)') in ROBOTS
    page.wait_for_selector(f'{row} td.goal:text("result COMPLETED")', timeout=10000)
    # Moving robots were drawn on the way: the trail of the robot that walked it.
    walked = page.text_content(f'{row} td:nth-child(3)')
    trail = page.evaluate('(id) => window.darkstore.state.robots.find((r) => r.id === id).trail',
                          walked)
    assert len(trail) > 1
