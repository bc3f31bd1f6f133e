# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The sim node and the picker node over DDS, as separate processes."""

import darkstore_msgs.msg as dmsg  # a broken build fails here, never skips
import pytest
from ros_harness import latched_qos  # noqa: E402

from darkstore_sim.env import default_layout  # noqa: E402

S = dmsg.PickListStatus
FINAL = (S.STATE_REJECTED, S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_CANCELLED)


@pytest.fixture
def layout_file(tmp_path):
    return default_layout().save(tmp_path / 'layout.json')


def start_graph(nodes, layout_file, policy='optimal'):
    nodes.start_node('darkstore_sim', 'sim_node', '-p', f'layout_file:={layout_file}')
    nodes.start_node('darkstore_picker', 'picker_node', '-p', f'policy:={policy}',
                     '-p', f'layout_file:={layout_file}')


def pick_list(pid, skus):
    msg = dmsg.PickList(id=pid, skus=list(skus))
    msg.priority = msg.PRIORITY_NORMAL
    return msg


def send_until_final(client, statuses, msgs, timeout=60.0):
    """Publish each pick-list until the picker acknowledged it; wait for all final statuses."""
    from darkstore_sim.qos import COMMANDS

    pub = client.node.create_publisher(dmsg.PickList, 'pick_list', COMMANDS)
    ids = {m.id for m in msgs}
    assert client.spin_until(lambda: pub.get_subscription_count() > 0, timeout=timeout)
    client.spin_until(lambda: False, timeout=0.5)  # let the status subscription match too
    for m in msgs:
        pub.publish(m)

    def finals():
        return {s.pick_list_id for s in statuses if s.state in FINAL} >= ids

    assert client.spin_until(finals, timeout=timeout)
    return {s.pick_list_id: [x for x in statuses if x.pick_list_id == s.pick_list_id]
            for s in statuses}


def test_picker_completes_a_pick_list_at_optimal_length(nodes, ros_client, layout_file):
    from darkstore_sim.qos import COMMANDS, STATUS

    start_graph(nodes, layout_file)
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    states = ros_client.collect(dmsg.RobotState, 'robot_state', COMMANDS)
    by_id = send_until_final(ros_client, statuses, [pick_list('a', [5, 40, 77])])
    final = by_id['a'][-1]
    assert [s.state for s in by_id['a']] == [S.STATE_ACCEPTED, S.STATE_IN_PROGRESS,
                                            S.STATE_COMPLETED], nodes.log('picker_node')
    assert final.picks_done == final.picks_total == 3
    assert final.steps == final.optimal_steps > 0
    assert final.collisions == 0

    def done():
        return [s for s in states if s.active_pick_list == 'a' and not s.remaining_skus]

    assert ros_client.spin_until(lambda: bool(done()), timeout=10)
    assert sorted(done()[-1].picked_skus) == [5, 40, 77]
    assert (done()[-1].row, done()[-1].col) != (0, 6)


def test_bad_pick_lists_are_rejected_with_codes_and_the_node_keeps_running(
        nodes, ros_client, layout_file):
    from darkstore_sim.qos import STATUS

    start_graph(nodes, layout_file)
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    bad = {
        'empty': ([], S.ERROR_EMPTY),
        'unknown': ([1, 999999], S.ERROR_UNKNOWN_SKU),
        'dup': ([3, 3], S.ERROR_DUPLICATE_SKU),
        'many': (list(range(1, 12)), S.ERROR_TOO_MANY_ITEMS),
        'negative': ([-4], S.ERROR_UNKNOWN_SKU),
    }
    msgs = [pick_list(k, v[0]) for k, v in bad.items()] + [pick_list('good', [10, 20])]
    by_id = send_until_final(ros_client, statuses, msgs)
    for key, (_, code) in bad.items():
        assert [(s.state, s.error_code) for s in by_id[key]] == [(S.STATE_REJECTED, code)]
        assert by_id[key][0].reason
    assert by_id['good'][-1].state == S.STATE_COMPLETED
    assert all(p.poll() is None for p in nodes.procs.values())


def test_sim_latches_map_and_rejects_idle_moves(nodes, ros_client, layout_file):
    from nav_msgs.msg import OccupancyGrid

    from darkstore_sim.qos import COMMANDS

    nodes.start_node('darkstore_sim', 'sim_node', '-p', f'layout_file:={layout_file}',
                     '-p', 'state_rate:=0.0')
    states = ros_client.collect(dmsg.RobotState, 'robot_state', COMMANDS)
    move_pub = ros_client.node.create_publisher(dmsg.Move, 'move', COMMANDS)

    def rejected():
        if not any(s.last_move_result == s.RESULT_REJECTED for s in states):
            move_pub.publish(dmsg.Move(seq=1, direction=dmsg.Move.LEFT))
            move_pub.publish(dmsg.Move(seq=2, direction=9))
        return any(s.last_move_result == s.RESULT_REJECTED for s in states)

    assert ros_client.spin_until(rejected, timeout=30), nodes.log('sim_node')
    assert all((s.row, s.col) == (0, 6) for s in states)
    # A subscriber that joins late still gets the latched map.
    maps = ros_client.collect(OccupancyGrid, 'map', latched_qos())
    assert ros_client.spin_until(lambda: bool(maps), timeout=20)
    assert maps[0].info.width == 13 and sum(v == 100 for v in maps[0].data) == 88
    assert nodes.procs['sim_node'].poll() is None


def test_the_running_graph_picks_a_sku_at_its_nearer_extra_facing(nodes, ros_client, tmp_path):
    """sim_node resolves the facings at intake; the picker steers to the slots it answers."""
    from facings_fixture import facings_layout, PICK

    from darkstore_sim.qos import COMMANDS, STATUS
    from darkstore_sim.routers import optimal_length

    layout = facings_layout()
    store = layout.store
    path = layout.save(tmp_path / 'facings.json')
    start_graph(nodes, path)
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    states = ros_client.collect(dmsg.RobotState, 'robot_state', COMMANDS)
    by_id = send_until_final(ros_client, statuses, [pick_list('f', PICK)])
    final = by_id['f'][-1]
    assert final.state == S.STATE_COMPLETED, nodes.log('picker_node')
    at_primary = optimal_length(store, [store.slots[layout.sku_slot[s]].faces for s in PICK],
                                store.depot)
    best = optimal_length(store, layout.pick_items(PICK), store.depot)
    assert final.steps == final.optimal_steps == best < at_primary
    assert ros_client.spin_until(
        lambda: any(s.active_pick_list == 'f' and not s.remaining_skus for s in states),
        timeout=10)
    done = [s for s in states if s.active_pick_list == 'f' and not s.remaining_skus][-1]
    assert sorted(done.picked_skus) == sorted(PICK)
