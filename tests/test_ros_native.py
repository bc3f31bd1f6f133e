# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""What a ROS user does from a terminal: param set, services, an action, topic pub."""

import darkstore_msgs.action as dact
import darkstore_msgs.msg as dmsg
import darkstore_msgs.srv as dsrv
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.duration import Duration

from darkstore_bag.analysis import load_run, pick_list_table
from darkstore_picker.validation import MAX_ID_LENGTH
from darkstore_sim.env import default_layout
from darkstore_sim.qos import COMMANDS, readers_ready, STATUS

S = dmsg.PickListStatus
FINAL = (S.STATE_REJECTED, S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_CANCELLED)


@pytest.fixture
def graph(nodes, tmp_path):
    layout = default_layout().save(tmp_path / 'layout.json')
    nodes.start_node('darkstore_sim', 'sim_node', '-p', f'layout_file:={layout}',
                     '-p', 'step_period:=0.05')
    nodes.start_node('darkstore_picker', 'picker_node', '-p', 'policy:=optimal',
                     '-p', f'layout_file:={layout}')
    return nodes


def call(client, srv_type, name, request, timeout=30.0, idempotent=True):
    return client.call(srv_type, name, request, timeout=timeout, idempotent=idempotent)


def set_param(client, name, value):
    """Send what `ros2 param set /picker_node NAME VALUE` sends."""
    if isinstance(value, str):
        pv = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
    else:
        pv = ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=value)
    res = call(client, SetParameters, '/picker_node/set_parameters',
               SetParameters.Request(parameters=[Parameter(name=name, value=pv)]))
    return res.results[0]


def publish_ready(client, pick_lists):
    pub = client.node.create_publisher(dmsg.PickList, 'pick_list', COMMANDS)
    assert client.spin_until(lambda: readers_ready(client.node, pub, 'pick_list'), timeout=30)
    client.spin_until(lambda: False, timeout=0.3)
    for msg in pick_lists:
        pub.publish(msg)
    return pub


def finals(statuses):
    return {s.pick_list_id: s for s in statuses if s.state in FINAL}


def test_param_set_refuses_read_only_and_bad_values_and_applies_live_ones(graph, ros_client):
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    refused = set_param(ros_client, 'journal_file', '/tmp/elsewhere')
    assert not refused.successful and 'read' in refused.reason.lower()
    bad = set_param(ros_client, 'policy', 'teleport')
    assert not bad.successful and 'teleport' in bad.reason
    out_of_range = set_param(ros_client, 'max_items', 0)
    assert not out_of_range.successful
    ok = set_param(ros_client, 'policy', 'sshape')
    assert ok.successful, ok.reason
    # The new policy runs the next pick-list: s-shape walks longer than optimal here.
    publish_ready(ros_client, [dmsg.PickList(id='after', skus=[2, 45, 80])])
    assert ros_client.spin_until(lambda: 'after' in finals(statuses), timeout=60)
    done = finals(statuses)['after']
    assert done.state == S.STATE_COMPLETED and done.steps > done.optimal_steps


def test_cancel_service_pause_and_resume(graph, ros_client):
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    long_list = [1 + 9 * j for j in range(10)]
    publish_ready(ros_client, [dmsg.PickList(id='run', skus=long_list),
                               dmsg.PickList(id='queued', skus=[3, 4])])
    assert ros_client.spin_until(
        lambda: any(s.pick_list_id == 'run' and s.state == S.STATE_IN_PROGRESS
                    for s in statuses), timeout=30)
    paused = call(ros_client, dsrv.SetRobotPaused, 'set_robot_paused',
                  dsrv.SetRobotPaused.Request(paused=True))
    assert paused.success
    no_robot = call(ros_client, dsrv.SetRobotPaused, 'set_robot_paused',
                    dsrv.SetRobotPaused.Request(robot_id='robot_9', paused=True))
    assert not no_robot.success and 'robot_9' in no_robot.message
    res = call(ros_client, dsrv.CancelPickList, 'cancel_pick_list',
               dsrv.CancelPickList.Request(pick_list_id='queued'), idempotent=False)
    assert res.success
    missing = call(ros_client, dsrv.CancelPickList, 'cancel_pick_list',
                   dsrv.CancelPickList.Request(pick_list_id='never-sent'))
    assert not missing.success and 'never-sent' in missing.message
    ros_client.spin_until(lambda: False, timeout=1.0)
    assert 'run' not in finals(statuses)  # paused, not failed by the move timeout
    assert call(ros_client, dsrv.SetRobotPaused, 'set_robot_paused',
                dsrv.SetRobotPaused.Request(paused=False)).success
    assert ros_client.spin_until(lambda: 'run' in finals(statuses), timeout=60)
    assert finals(statuses)['run'].state == S.STATE_COMPLETED
    cancelled = finals(statuses)['queued']
    assert cancelled.state == S.STATE_CANCELLED and cancelled.error_code == S.ERROR_CANCELLED


def test_execute_pick_list_action_feedback_result_and_cancel(graph, ros_client):
    from rclpy.action import ActionClient

    client = ActionClient(ros_client.node, dact.ExecutePickList, 'execute_pick_list')
    assert ros_client.wait_action_server(client, timeout=30)
    feedback = []

    def send(pid, skus):
        goal = dact.ExecutePickList.Goal(pick_list=dmsg.PickList(id=pid, skus=skus))
        fut = client.send_goal_async(goal, feedback_callback=feedback.append)
        assert ros_client.spin_until(fut.done, timeout=30)
        handle = fut.result()
        assert handle.accepted
        return handle

    done = send('goal-ok', [5, 40, 77])
    res = done.get_result_async()
    assert ros_client.spin_until(res.done, timeout=60)
    assert res.result().result.status.state == S.STATE_COMPLETED
    assert feedback and feedback[-1].feedback.picks_total == 3
    bad = send('goal-bad', [5, 5])
    res = bad.get_result_async()
    assert ros_client.spin_until(res.done, timeout=30)
    assert res.result().result.status.error_code == S.ERROR_DUPLICATE_SKU
    long_goal = send('goal-cancel', [1 + 9 * j for j in range(10)])
    ros_client.spin_until(lambda: False, timeout=0.5)
    cancel = long_goal.cancel_goal_async()
    assert ros_client.spin_until(cancel.done, timeout=30)
    res = long_goal.get_result_async()
    assert ros_client.spin_until(res.done, timeout=30)
    assert res.result().result.status.state == S.STATE_CANCELLED


def test_unknown_robot_long_id_and_default_priority(graph, ros_client):
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    assert dmsg.PickList().priority == dmsg.PickList.PRIORITY_NORMAL
    huge = 'x' * 100_000
    publish_ready(ros_client, [dmsg.PickList(id='elsewhere', robot_id='robot_7', skus=[5]),
                               dmsg.PickList(id=huge, skus=[5])])
    assert ros_client.spin_until(lambda: len(finals(statuses)) >= 2, timeout=30)
    got = finals(statuses)
    assert got['elsewhere'].error_code == S.ERROR_UNKNOWN_ROBOT
    long = next(s for pid, s in got.items() if pid.startswith('xxx'))
    assert long.error_code == S.ERROR_BAD_ID and '100000' in long.reason
    assert len(long.pick_list_id) <= MAX_ID_LENGTH + 1
    assert huge not in graph.log('picker_node')


def test_publishing_after_readers_ready_reaches_picker_and_recorder(graph, ros_client,
                                                                    tmp_path):
    """The README's one-shot publish, ten times, each from a fresh publisher, recording."""
    bag = tmp_path / 'bag'
    graph.start_node('darkstore_bag', 'recorder_node', '-p', f'bag_path:={bag}')
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    assert ros_client.spin_until(lambda: ros_client.node.count_subscribers('/pick_list') >= 2,
                                 timeout=30)  # the graph is up: picker and recorder
    for k in range(10):
        pub = publish_ready(ros_client, [dmsg.PickList(id=f'once-{k}', skus=[5 + k])])
        assert pub.wait_for_all_acked(Duration(seconds=5))
        ros_client.node.destroy_publisher(pub)
    assert ros_client.spin_until(lambda: len(finals(statuses)) >= 10, timeout=60)
    ros_client.spin_until(lambda: False, timeout=0.5)
    graph.stop_all()
    table = pick_list_table(load_run(bag))
    assert sorted(table['pick_list_id']) == sorted(f'once-{k}' for k in range(10))
    assert (table['final_statuses'] == 1).all()


class _Info:
    def __init__(self, node_name):
        self.node_name = node_name


class _FakeNode:
    def __init__(self, readers):
        self.readers = readers

    def resolve_topic_name(self, topic):
        return '/' + topic

    def get_subscriptions_info_by_topic(self, topic):
        return [_Info(n) for n in self.readers]


class _FakePub:
    def __init__(self, matched):
        self.matched = matched

    def get_subscription_count(self):
        return self.matched


@pytest.mark.parametrize('readers, matched, ready', [
    (['recorder_node', 'picker_node'], 1, False),  # `--once` would publish here and lose it
    (['recorder_node'], 1, False),                 # no picker yet
    (['recorder_node', 'picker_node'], 2, True),
    (['picker_node'], 1, True),
])
def test_readers_ready_waits_for_the_picker_and_every_discovered_reader(readers, matched,
                                                                        ready):
    assert readers_ready(_FakeNode(readers), _FakePub(matched), 'pick_list') is ready


def test_managed_sim_and_picker_refuse_a_wrong_transition_and_go_on(graph, ros_client):
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState, GetState

    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    for node in ('sim_node', 'picker_node'):
        cli = ros_client.node.create_client(ChangeState, f'/{node}/change_state')
        assert ros_client.spin_until(cli.service_is_ready, timeout=30)
        req = ChangeState.Request()
        req.transition.id = Transition.TRANSITION_CLEANUP  # not allowed from active
        cli.call_async(req)
        ros_client.spin_until(lambda: False, timeout=1.0)
        state = call(ros_client, GetState, f'/{node}/get_state', GetState.Request())
        assert state.current_state.label == 'active'
        assert graph.procs[node].poll() is None, graph.log(node)
    # Deactivated, the picker refuses new work with a reason; activated again, it serves.
    req = ChangeState.Request()
    req.transition.id = Transition.TRANSITION_DEACTIVATE
    assert call(ros_client, ChangeState, '/picker_node/change_state', req,
                idempotent=False).success
    publish_ready(ros_client, [dmsg.PickList(id='while-inactive', skus=[5])])
    assert ros_client.spin_until(lambda: 'while-inactive' in finals(statuses), timeout=30)
    assert finals(statuses)['while-inactive'].error_code == S.ERROR_NOT_ACTIVE
    req.transition.id = Transition.TRANSITION_ACTIVATE
    assert call(ros_client, ChangeState, '/picker_node/change_state', req,
                idempotent=False).success
    publish_ready(ros_client, [dmsg.PickList(id='active-again', skus=[5, 40])])
    assert ros_client.spin_until(lambda: 'active-again' in finals(statuses), timeout=60)
    assert finals(statuses)['active-again'].state == S.STATE_COMPLETED


def test_sim_time_from_the_sim_runs_faster_than_real_time(nodes, ros_client, tmp_path):
    """The sim owns /clock at 10x; step_period and the picker's clock are in sim seconds."""
    import time

    layout = default_layout().save(tmp_path / 'layout.json')
    nodes.start_node('darkstore_sim', 'sim_node', '-p', f'layout_file:={layout}',
                     '-p', 'publish_clock:=true', '-p', 'real_time_factor:=10.0',
                     '-p', 'step_period:=0.5', '-p', 'use_sim_time:=true')
    nodes.start_node('darkstore_picker', 'picker_node', '-p', 'policy:=optimal',
                     '-p', f'layout_file:={layout}', '-p', 'use_sim_time:=true')
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    publish_ready(ros_client, [dmsg.PickList(id='fast', skus=[5, 40, 77])])
    t0 = time.monotonic()
    assert ros_client.spin_until(lambda: 'fast' in finals(statuses), timeout=60)
    wall = time.monotonic() - t0
    done = finals(statuses)['fast']
    assert done.state == S.STATE_COMPLETED
    sim_elapsed = done.elapsed.sec + done.elapsed.nanosec * 1e-9
    # Each move takes 0.5 sim seconds, so the run lasts at least steps * 0.5 sim s,
    # and the sim clock ran ahead of the wall clock that measured it.
    assert sim_elapsed >= 0.5 * done.steps * 0.9
    assert sim_elapsed > 2 * wall
