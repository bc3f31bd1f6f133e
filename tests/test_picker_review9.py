# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The picker node in-process: action goals, shutdown results, journal fields, robot names."""

import json
import time
import types

import pytest

from darkstore_picker.dispatcher import Dispatcher
from darkstore_picker.journal import Journal
from darkstore_picker.policy import RouterPolicy
from darkstore_picker.validation import ErrorCode, MAX_ID_LENGTH
from darkstore_sim.env import default_layout

LAYOUT = default_layout()
SKUS = sorted(LAYOUT.sku_slots)[:3]


@pytest.fixture
def make_picker(ros_domain, tmp_path, monkeypatch):
    """Build in-process picker nodes on the test's domain (one rclpy init per test)."""
    import rclpy

    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('ROS_HOME', str(tmp_path / 'roshome'))
    made = []

    def make(*params, ns=''):
        from darkstore_picker.picker_node import PickerNode

        if not made:
            args = ['--ros-args', '-p', 'autostart:=false', '-p', 'policy:=optimal']
            for p in params or ('journal_file:=none',):
                args += ['-p', p]
            if ns:
                args += ['-r', f'__ns:={ns}']
            rclpy.init(args=args, domain_id=ros_domain)
        node = PickerNode()
        node.core.set_layout(LAYOUT, LAYOUT.hash, node.now())
        node.active = True
        made.append(node)
        return node

    yield make
    for node in made:
        try:
            node.destroy_node()
        except Exception:  # noqa: BLE001 - destroyed by the test already
            pass
    rclpy.try_shutdown()


def fake_handle(pid, skus, cancel_requested=False, uuid=1):
    """Return a stand-in for rclpy's ServerGoalHandle that records its terminal state."""
    from darkstore_msgs.msg import PickList

    ended = []
    return types.SimpleNamespace(
        request=types.SimpleNamespace(pick_list=PickList(id=pid, skus=skus)),
        goal_id=types.SimpleNamespace(uuid=bytes([uuid] * 16)),
        is_cancel_requested=cancel_requested, is_active=True, ended=ended,
        succeed=lambda: ended.append('succeed'), abort=lambda: ended.append('abort'),
        canceled=lambda: ended.append('canceled'))


def statuses(node):
    """Collect every PickListStatus the node publishes from now on."""
    seen = []
    publish = node.status_pub.publish
    node.status_pub.publish = lambda msg: (seen.append(msg), publish(msg))
    return seen


def step(co):
    """Run the execute_goal coroutine until it waits; return its result once it ended."""
    try:
        co.send(None)
    except StopIteration as stop:
        return stop.value
    return None


# 1 ----------------------------------------------------------------------------------
def test_goal_with_an_over_long_id_ends_rejected_and_can_be_retried(make_picker):
    from darkstore_msgs.msg import PickListStatus as S

    node = make_picker()
    long_id = 'x' * 200
    for _ in range(2):  # the retry gets the same answer, not "already running"
        h = fake_handle(long_id, SKUS)
        res = step(node.execute_goal(h))
        assert res is not None, 'the goal never ended'
        assert res.status.state == S.STATE_REJECTED
        assert res.status.error_code == S.ERROR_BAD_ID
        assert len(res.status.pick_list_id) == MAX_ID_LENGTH + 1
        assert h.ended == ['abort']
        assert long_id not in node.goals and long_id not in node.feedback


# 2 ----------------------------------------------------------------------------------
def test_a_topic_duplicate_id_does_not_end_a_running_goal(make_picker):
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    from darkstore_msgs.srv import CancelPickList

    node = make_picker()
    h = fake_handle('order-1', SKUS)
    co = node.execute_goal(h)
    assert step(co) is None
    seen = statuses(node)
    node.on_pick_list(PickList(id='order-1', skus=SKUS[:1]))
    assert [(m.state, m.error_code) for m in seen] == [(S.STATE_REJECTED, S.ERROR_DUPLICATE_ID)]
    assert step(co) is None, 'the duplicate on the topic ended the goal'
    assert 'order-1' in node.goals and 'order-1' in node.core.open_ids
    # its own job's final state still settles it
    node.on_cancel(CancelPickList.Request(pick_list_id='order-1'), CancelPickList.Response())
    res = step(co)
    assert res is not None and res.status.state == S.STATE_CANCELLED
    assert res.status.pick_list_id == 'order-1' and h.ended == ['abort']
    # a goal whose own submission is REJECTED still ends with that answer
    res = step(node.execute_goal(fake_handle('bad', [SKUS[0], SKUS[0]], uuid=2)))
    assert res is not None and res.status.error_code == S.ERROR_DUPLICATE_SKU
    assert 'bad' not in node.goals


# 3 ----------------------------------------------------------------------------------
def test_shutdown_hands_the_action_clients_their_final_results(make_picker):
    from action_msgs.msg import GoalStatus
    from darkstore_msgs.action import ExecutePickList
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    import rclpy
    from rclpy.action import ActionClient
    from rclpy.executors import SingleThreadedExecutor

    picker = make_picker()
    client = rclpy.create_node('review9_client')
    cli = ActionClient(client, ExecutePickList, 'execute_pick_list')
    # Each its own executor: after run_node's on_stop nothing spins the picker any more.
    ex_picker, ex_client = SingleThreadedExecutor(), SingleThreadedExecutor()
    ex_picker.add_node(picker)
    ex_client.add_node(client)
    executors = [ex_picker, ex_client]

    def spin(seconds, until=lambda: False):
        end = time.monotonic() + seconds
        while time.monotonic() < end and not until():
            for ex in executors:
                ex.spin_once(timeout_sec=0.02)
        return until()

    try:
        assert cli.wait_for_server(timeout_sec=20)
        spin(1.0)  # the picker's reply writers match this client (ros_harness.SETTLE_S)
        gf = cli.send_goal_async(ExecutePickList.Goal(pick_list=PickList(id='order-9',
                                                                         skus=SKUS)))
        assert spin(20, lambda: gf.done() and 'order-9' in picker.goals)
        rf = gf.result().get_result_async()
        spin(0.5)  # the result request reaches the server
        picker.shutdown()  # what run_node's on_stop does on a stop signal
        executors.remove(ex_picker)  # then run_node destroys the node
        ex_picker.remove_node(picker)
        picker.destroy_node()
        ex_picker.shutdown()
        assert spin(5, rf.done), 'the action result never arrived'
        res = rf.result()
        assert res.status == GoalStatus.STATUS_ABORTED
        assert res.result.status.state == S.STATE_FAILED
        assert res.result.status.error_code == S.ERROR_SHUTDOWN
        assert res.result.status.pick_list_id == 'order-9'
    finally:
        cli.destroy()
        client.destroy_node()
        ex_client.shutdown()


# 4 ----------------------------------------------------------------------------------
def test_journal_keeps_deadline_quantities_and_robot_and_reads_old_files(tmp_path):
    path = tmp_path / 'j.jsonl'
    j = Journal(path)
    j.opened('a', [5, 40], 2, quantities=[1, 3], deadline=1234.5, robot_id='robot_0')
    j.opened('b', [7], 1)
    j.close()
    with open(path, 'a', encoding='utf-8') as f:  # a line an older picker wrote
        f.write(json.dumps({'op': 'open', 'id': 'old', 'skus': [9], 'priority': 0}) + '\n')
    got = {e['id']: e for e in Journal(path).recovered}
    assert got['a'] == {'id': 'a', 'skus': [5, 40], 'priority': 2, 'quantities': [1, 3],
                        'deadline': 1234.5, 'robot_id': 'robot_0'}
    assert got['b']['deadline'] is None and got['b']['quantities'] == []
    assert got['old'] == {'id': 'old', 'skus': [9], 'priority': 0, 'quantities': [],
                          'deadline': None, 'robot_id': ''}
    # compaction kept the fields: a third start reads the same
    assert {e['id']: e for e in Journal(path).recovered} == got


def test_a_pick_list_resumed_after_a_crash_keeps_its_deadline(make_picker, tmp_path):
    from builtin_interfaces.msg import Time
    from darkstore_msgs.msg import PickList

    journal = tmp_path / 'picker.journal.jsonl'
    first = make_picker(f'journal_file:={journal}')
    deadline = first.now() + 3600.0
    sec = int(deadline)
    first.on_pick_list(PickList(id='late', skus=SKUS, quantities=[1, 2, 1],
                                deadline=Time(sec=sec, nanosec=500_000_000)))
    first.destroy_node()  # a crash: no shutdown, the journal entry stays open
    second = make_picker(f'journal_file:={journal}')
    second.resume_open()
    job = second.core._queued['late']
    assert job.deadline == pytest.approx(sec + 0.5)


# 5 ----------------------------------------------------------------------------------
def test_dispatcher_accepts_its_own_robot_name_and_rejects_another():
    d = Dispatcher(make_policy=lambda layout: RouterPolicy('optimal'), namespace='/store/robot_0')
    d.set_layout(LAYOUT, LAYOUT.hash, 0.0)
    for k, name in enumerate(('', 'robot_0', 'store/robot_0')):
        assert d.submit(f'p{k}', SKUS, [], 1, None, 0.0, robot_id=name).code == ErrorCode.NONE
    other = d.submit('x', SKUS, [], 1, None, 0.0, robot_id='robot_1')
    assert other.code == ErrorCode.UNKNOWN_ROBOT
    assert "'robot_1'" in other.reason and "'robot_0'" in other.reason
    named = Dispatcher(make_policy=lambda layout: RouterPolicy('optimal'), robot='alpha',
                       namespace='/robot_0')
    named.set_layout(LAYOUT, LAYOUT.hash, 0.0)
    assert named.submit('a', SKUS, [], 1, None, 0.0, robot_id='alpha').code == ErrorCode.NONE
    assert named.submit('b', SKUS, [], 1, None, 0.0,
                        robot_id='robot_0').code == ErrorCode.UNKNOWN_ROBOT
    root = Dispatcher(make_policy=lambda layout: RouterPolicy('optimal'), namespace='/')
    root.set_layout(LAYOUT, LAYOUT.hash, 0.0)
    refused = root.submit('c', SKUS, [], 1, None, 0.0, robot_id='robot_0')
    assert refused.code == ErrorCode.UNKNOWN_ROBOT and 'leave robot_id empty' in refused.reason


def test_picker_in_a_robot_namespace_takes_pick_lists_naming_that_robot(make_picker):
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    from darkstore_msgs.srv import SetRobotPaused

    node = make_picker('journal_file:=none', ns='/robot_0')
    seen = statuses(node)
    node.on_pick_list(PickList(id='mine', robot_id='robot_0', skus=SKUS))
    node.on_pick_list(PickList(id='other', robot_id='robot_1', skus=SKUS))
    mine, other = seen
    assert mine.state == S.STATE_ACCEPTED, mine.reason
    assert other.state == S.STATE_REJECTED and other.error_code == S.ERROR_UNKNOWN_ROBOT
    assert 'robot_0' in other.reason
    res = node.on_set_paused(SetRobotPaused.Request(robot_id='robot_0', paused=True),
                             SetRobotPaused.Response())
    assert res.success, res.message


# 6 ----------------------------------------------------------------------------------
def test_cancel_before_the_goal_started_is_accepted_and_ends_it_at_once(make_picker):
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    from rclpy.action import CancelResponse

    node = make_picker()
    node.on_pick_list(PickList(id='order-5', skus=SKUS))  # a topic pick-list, same id
    h = fake_handle('order-5', SKUS)
    assert node.on_cancel_goal(h) == CancelResponse.ACCEPT
    assert 'order-5' in node.core.open_ids, "the cancel ended the topic's pick-list"
    h.is_cancel_requested = True  # what rclpy sets on an accepted cancel
    res = step(node.execute_goal(h))
    assert res is not None and res.status.state == S.STATE_CANCELLED
    assert h.ended == ['canceled'] and 'order-5' in node.core.open_ids
    # a started goal is still cancelled through its own pick-list
    g = fake_handle('order-6', SKUS, uuid=3)
    co = node.execute_goal(g)
    assert step(co) is None
    assert node.on_cancel_goal(g) == CancelResponse.ACCEPT
    g.is_cancel_requested = True
    res = step(co)
    assert res.status.state == S.STATE_CANCELLED and g.ended == ['canceled']


def test_an_operator_pause_survives_a_deactivate_activate_cycle(make_picker):
    # on_activate used to resume the robot whatever an operator had asked
    from darkstore_msgs.srv import SetRobotPaused
    from rclpy.lifecycle import TransitionCallbackReturn as R

    node = make_picker()
    node.active = False
    assert node.trigger_configure() == R.SUCCESS and node.trigger_activate() == R.SUCCESS
    assert node.on_set_paused(SetRobotPaused.Request(paused=True),
                              SetRobotPaused.Response()).success
    assert node.trigger_deactivate() == R.SUCCESS and node.core.paused
    # a resume asked while inactive is kept for activate, not applied under the lifecycle
    assert node.trigger_activate() == R.SUCCESS and node.core.paused
    assert node.trigger_deactivate() == R.SUCCESS
    assert node.on_set_paused(SetRobotPaused.Request(paused=False),
                              SetRobotPaused.Response()).success
    assert node.core.paused
    assert node.trigger_activate() == R.SUCCESS and not node.core.paused
