# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The picker against a fake robot driver: slow, jittery, lossy, failing moves and an e-stop."""

import darkstore_msgs.msg as dmsg
import pytest
from ros_harness import latched_qos
from std_msgs.msg import Bool

from darkstore_sim.env import default_layout
from darkstore_sim.qos import COMMANDS, readers_ready, STATUS

S = dmsg.PickListStatus
FINAL = (S.STATE_REJECTED, S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_CANCELLED)


def finals(statuses):
    return {s.pick_list_id: s for s in statuses if s.state in FINAL}


@pytest.fixture
def rig(nodes, tmp_path):
    layout = default_layout().save(tmp_path / 'layout.json')

    def start(**hw):
        args = [f'layout_file:={layout}', 'move_time:=0.02', 'move_jitter:=0.01', 'seed:=3']
        args += [f'{k}:={v}' for k, v in hw.items()]
        nodes.start_node('darkstore_sim', 'fake_hardware_node',
                         *[x for a in args for x in ('-p', a)],
                         '-r', '__node:=fake_hardware_node')
        nodes.start_node('darkstore_picker', 'picker_node', '-p', 'policy:=optimal',
                         '-p', f'layout_file:={layout}', '-p', 'move_retries:=6',
                         '-p', 'resend_after:=0.3', '-p', 'move_timeout:=3.0')
        return nodes

    return start


def send(client, msgs):
    pub = client.node.create_publisher(dmsg.PickList, 'pick_list', COMMANDS)
    assert client.spin_until(lambda: readers_ready(client.node, pub, 'pick_list'), timeout=30)
    client.spin_until(lambda: False, timeout=0.3)
    for m in msgs:
        pub.publish(m)


def test_lost_and_failed_moves_are_retried_and_never_applied_twice(rig, ros_client):
    nodes = rig(drop_rate=0.1, fail_rate=0.1)
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    states = ros_client.collect(dmsg.RobotState, 'robot_state', COMMANDS)
    lists = {f'hw-{k}': [1 + (7 * k + 11 * j) % 88 for j in range(4)] for k in range(6)}
    send(ros_client, [dmsg.PickList(id=pid, skus=skus) for pid, skus in lists.items()])
    assert ros_client.spin_until(lambda: set(finals(statuses)) >= set(lists), timeout=120), \
        nodes.log('picker_node')[-3000:]
    got = finals(statuses)
    done = [s for s in got.values() if s.state == S.STATE_COMPLETED]
    # With 20 % of moves lost or failed and 6 retries, every list still completes,
    # and at the optimal length: no move was applied twice, none skipped.
    assert len(done) == len(lists), {k: (v.state, v.reason) for k, v in got.items()}
    assert all(s.steps == s.optimal_steps for s in done)
    assert any(st.last_move_result == dmsg.RobotState.RESULT_FAILED for st in states)
    log = nodes.log('picker_node')
    assert 'Traceback' not in log and 'Traceback' not in nodes.log('fake_hardware_node')


def test_a_drive_that_keeps_failing_ends_the_pick_list_with_hardware(rig, ros_client):
    rig(fail_rate=1.0)
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    send(ros_client, [dmsg.PickList(id='broken', skus=[5, 40])])
    assert ros_client.spin_until(lambda: 'broken' in finals(statuses), timeout=60)
    final = finals(statuses)['broken']
    assert final.state == S.STATE_FAILED and final.error_code == S.ERROR_HARDWARE
    assert 'failed 7 moves' in final.reason


def test_e_stop_pauses_the_run_without_failing_it(rig, ros_client):
    rig(move_time=0.1)
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    states = ros_client.collect(dmsg.RobotState, 'robot_state', COMMANDS)
    estop = ros_client.node.create_publisher(Bool, 'e_stop', latched_qos())
    send(ros_client, [dmsg.PickList(id='long', skus=[1 + 9 * j for j in range(8)])])
    assert ros_client.spin_until(lambda: any(s.steps > 3 for s in states), timeout=30)
    estop.publish(Bool(data=True))
    assert ros_client.spin_until(lambda: states and states[-1].e_stop, timeout=10)
    frozen = states[-1].steps
    ros_client.spin_until(lambda: False, timeout=4.0)  # longer than move_timeout
    assert 'long' not in finals(statuses)
    assert max(s.steps for s in states if s.e_stop) == frozen
    estop.publish(Bool(data=False))
    assert ros_client.spin_until(lambda: 'long' in finals(statuses), timeout=60)
    final = finals(statuses)['long']
    assert final.state == S.STATE_COMPLETED and final.steps == final.optimal_steps
