# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Every darkstore message and service imports, round-trips CDR and crosses processes."""

import sys

import darkstore_msgs.msg as dmsg  # a broken build fails here, never skips
import darkstore_msgs.srv as dsrv  # a broken build fails here, never skips
from echo_node import TYPES
import pytest


def sample(name: str):
    """Return a message of type ``name`` with every field away from its default."""
    m = getattr(dmsg, name)()
    if name == 'PickList':
        m.id, m.skus, m.quantities, m.priority = 'pl-1', [24852, 13176], [1, 2], m.PRIORITY_HIGH
        m.deadline.sec = 17
    elif name == 'PickListStatus':
        m.pick_list_id, m.state, m.error_code = 'pl-1', m.STATE_REJECTED, m.ERROR_UNKNOWN_SKU
        m.reason, m.steps, m.optimal_steps, m.collisions = 'sku 7 is not stored', 9, 8, 1
        m.picks_done, m.picks_total = 2, 3
        m.elapsed.sec, m.elapsed.nanosec = 1, 500
    elif name == 'Move':
        m.seq, m.pick_list_id, m.direction = 2**40, 'pl-1', m.LEFT
    elif name == 'RobotState':
        m.robot_id, m.row, m.col, m.steps, m.collisions = 'r1', 3, 4, 10, 2
        m.active_pick_list, m.picked_skus, m.remaining_skus = 'pl-1', [1], [2, 3]
        m.last_move_seq, m.last_move_result, m.layout_hash = 5, m.RESULT_COLLISION, 'ab' * 32
    elif name == 'Slot':
        m.row, m.col, m.sku, m.name, m.abc_class, m.frequency = 1, 2, 42, 'Banana', 'A', 0.25
    elif name == 'Layout':
        m.schema_version, m.layout_hash, m.rows, m.cols = 1, 'cd' * 32, 2, 3
        m.cells = [m.CELL_DEPOT, 0, 0, 1, 1, 0]
        m.depot_row, m.depot_col = 0, 0
        m.slots = [sample('Slot')]
        m.method, m.objective = 'ilp_swap', 123.5
    if hasattr(m, 'header'):
        m.header.frame_id = 'map'
    return m


@pytest.mark.parametrize('name', TYPES)
def test_message_round_trips_cdr(name):
    from rclpy.serialization import deserialize_message, serialize_message

    msg = sample(name)
    cls = getattr(dmsg, name)
    back = deserialize_message(serialize_message(msg), cls)
    assert back == msg
    assert back != cls()


@pytest.mark.parametrize('name', ['LoadLayout', 'RecomputeLayout', 'ResetRobot', 'StartTask'])
def test_services_import_with_request_and_response(name):
    from rclpy.serialization import deserialize_message, serialize_message

    srv = getattr(dsrv, name)
    for part in (srv.Request, srv.Response):
        assert deserialize_message(serialize_message(part()), part) == part()


def test_constants_match_the_core():
    from darkstore_sim.store import CellType, Direction

    for d in Direction:
        assert getattr(dmsg.Move, d.name) == int(d)
    for c in CellType:
        assert getattr(dmsg.Layout, f'CELL_{c.name}') == int(c)


def test_every_message_crosses_two_processes(nodes, ros_client):
    nodes.start([sys.executable, 'tests/echo_node.py'], 'echo')
    got = {name: ros_client.collect(getattr(dmsg, name), f'out_{name}') for name in TYPES}
    pubs = {name: ros_client.node.create_publisher(getattr(dmsg, name), f'in_{name}', 10)
            for name in TYPES}

    def all_back() -> bool:
        for name in TYPES:
            if not got[name]:
                pubs[name].publish(sample(name))
        return all(got.values())

    assert ros_client.spin_until(all_back, timeout=30), (
        f'not echoed: {[n for n in TYPES if not got[n]]}\n{nodes.log("echo")}')
    for name in TYPES:
        assert got[name][0] == sample(name)
