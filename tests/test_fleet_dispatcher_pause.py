# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A deactivated fleet sim holds its robots: their pick-lists wait; a gone one fails them.

Fleet sim and dispatcher run in this process on one executor (their own context and
domain), so the pause can be timed without a graph of processes.
"""


import pytest
from ros_harness import LostReplyError, spinner


@pytest.fixture
def fleet_and_dispatcher(ros_domain, tmp_path):
    from darkstore_msgs.msg import PickListStatus
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from darkstore_picker.fleet_dispatcher_node import FleetDispatcherNode
    from darkstore_sim.env import default_layout
    from darkstore_sim.fleet_sim_node import FleetSimNode
    from darkstore_sim.qos import STATUS

    layout = default_layout()
    path = layout.save(tmp_path / 'layout.json')
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    common = [Parameter('layout_file', value=str(path)), Parameter('robot_count', value=2)]
    fleet = FleetSimNode(context=context, parameter_overrides=common + [
        Parameter('autostart', value=False), Parameter('tick_period', value=0.05)])
    disp = FleetDispatcherNode(context=context, parameter_overrides=common + [
        Parameter('answer_timeout', value=1.0)])
    probe = rclpy.create_node('probe', context=context)
    seen = []
    probe.create_subscription(PickListStatus, 'pick_list_status', seen.append, STATUS)
    executor = SingleThreadedExecutor(context=context)
    for n in (fleet, disp, probe):
        executor.add_node(n)

    spin = spinner(executor, tolerate=(LostReplyError,))   # a reply the test made lose

    try:
        yield layout, fleet, disp, probe, seen, spin, executor
    finally:
        executor.shutdown()
        for n in (probe, disp, fleet):
            if n.handle is not None:       # the test may have destroyed the fleet sim
                n.destroy_node()
        context.try_shutdown()


def bring_up(fleet, disp, probe, spin):
    """Configure and activate the fleet sim; return a pick_list publisher the dispatcher hears."""
    from darkstore_msgs.msg import PickList
    from rclpy.lifecycle import TransitionCallbackReturn as R

    from darkstore_sim.qos import COMMANDS

    assert fleet.trigger_configure() == R.SUCCESS and fleet.trigger_activate() == R.SUCCESS
    pub = probe.create_publisher(PickList, 'pick_list', COMMANDS)
    assert spin(30, lambda: disp.fleet is not None and disp.alloc is not None
                and pub.get_subscription_count() > 0)
    return pub


def far_first(layout):
    """Return the layout's SKUs, those of the rear rows (the longest tours) first."""
    return sorted(layout.sku_slots, key=lambda s: -layout.sku_slots[s][0])


def test_pick_lists_wait_through_a_deactivation_and_fail_once_the_fleet_sim_is_gone(
        fleet_and_dispatcher):
    # The README's way to change planner_* options is deactivate, set, activate; running
    # pick-lists used to fail with ERROR_TIMEOUT after answer_timeout while the robots
    # then finished them anyway.
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    from rclpy.lifecycle import TransitionCallbackReturn as R

    from darkstore_picker.validation import ErrorCode

    layout, fleet, disp, probe, seen, spin, executor = fleet_and_dispatcher
    pub = bring_up(fleet, disp, probe, spin)
    far = far_first(layout)[:6]
    pub.publish(PickList(id='order-1', skus=far))
    assert spin(20, lambda: 'order-1' in disp.running)
    assert fleet.trigger_deactivate() == R.SUCCESS
    spin(3.0)                                          # three answer_timeouts
    finals = [m for m in seen if m.state in (S.STATE_FAILED, S.STATE_COMPLETED)]
    assert finals == [] and 'order-1' in disp.running
    assert fleet.trigger_activate() == R.SUCCESS
    assert spin(60, lambda: any(m.pick_list_id == 'order-1' and m.state == S.STATE_COMPLETED
                                for m in seen)), [(m.pick_list_id, m.state, m.reason)
                                                  for m in seen]
    # a fleet sim that is gone: the running pick-list fails with the reason
    pub.publish(PickList(id='order-2', skus=far))
    assert spin(20, lambda: 'order-2' in disp.running)
    executor.remove_node(fleet)
    fleet.destroy_node()
    assert spin(30, lambda: any(m.pick_list_id == 'order-2' and m.state == S.STATE_FAILED
                                for m in seen))
    failed = next(m for m in seen if m.pick_list_id == 'order-2' and m.state == S.STATE_FAILED)
    assert failed.error_code == ErrorCode.TIMEOUT and 'no fleet sim' in failed.reason


def test_a_pick_list_arriving_while_the_fleet_sim_is_deactivated_waits_for_it(
        fleet_and_dispatcher):
    # a race: the last fleet_state before the deactivation shows idle robots, so the
    # dispatcher hands a pick-list out that the fleet sim then refuses as not active,
    # which used to end it FAILED (assign() by hand is that fleet_state's call)
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    from rclpy.lifecycle import TransitionCallbackReturn as R

    layout, fleet, disp, probe, seen, spin, executor = fleet_and_dispatcher
    pub = bring_up(fleet, disp, probe, spin)
    assert fleet.trigger_deactivate() == R.SUCCESS
    refused = []
    original = fleet.on_start_task

    def counting(k, req, res):
        out = original(k, req, res)
        refused.append(out.message)
        return out
    fleet.on_start_task = counting
    pub.publish(PickList(id='order-1', skus=sorted(layout.sku_slots)[:3]))
    assert spin(10, lambda: 'order-1' in disp.skus or bool(refused))
    turn = disp.alloc.queue['order-1'].arrived
    disp.assign()
    assert spin(10, lambda: bool(refused)), 'the dispatcher never tried the deactivated sim'
    spin(0.5)
    assert disp.alloc.queue['order-1'].arrived == turn     # back in its turn, not last
    spin(1.0)
    finals = [m for m in seen if m.state in (S.STATE_FAILED, S.STATE_COMPLETED)]
    assert finals == [] and 'order-1' in disp.skus, [(m.state, m.reason) for m in finals]
    assert fleet.trigger_activate() == R.SUCCESS
    assert spin(60, lambda: any(m.pick_list_id == 'order-1' and m.state == S.STATE_COMPLETED
                                for m in seen)), [(m.pick_list_id, m.state, m.reason)
                                                  for m in seen]


def test_a_shut_down_fleet_sim_fails_the_running_pick_list_instead_of_holding_it(
        fleet_and_dispatcher):
    # `ros2 lifecycle set /fleet_sim_node shutdown` cannot be undone: the dispatcher must not
    # wait for an activate as it does for a deactivation
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    from rclpy.lifecycle import TransitionCallbackReturn as R

    from darkstore_picker.validation import ErrorCode

    layout, fleet, disp, probe, seen, spin, executor = fleet_and_dispatcher
    pub = bring_up(fleet, disp, probe, spin)
    pub.publish(PickList(id='order-1', skus=far_first(layout)[:6]))
    assert spin(20, lambda: 'order-1' in disp.running)
    assert fleet.trigger_shutdown() == R.SUCCESS
    assert spin(30, lambda: any(m.pick_list_id == 'order-1' and m.state == S.STATE_FAILED
                                for m in seen)), [(m.state, m.reason) for m in seen]
    failed = next(m for m in seen if m.pick_list_id == 'order-1' and m.state == S.STATE_FAILED)
    assert failed.error_code == ErrorCode.TIMEOUT


@pytest.mark.parametrize('lost', ['reply', 'request'])
def test_a_lost_start_task_answer_still_gives_the_pick_list_one_final_status(
        fleet_and_dispatcher, lost):
    """Fast DDS can drop a service reply; the robot then walked a tour nobody followed.

    ``reply``: the fleet sim starts the tour and its answer is lost; the dispatcher
    takes the tour as started from ``fleet_state``. ``request``: nothing started; after
    ``answer_timeout`` with the robot idle the dispatcher asks again. Either way the
    pick-list ends COMPLETED, once.
    """
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S


    layout, fleet, disp, probe, seen, spin, executor = fleet_and_dispatcher
    original = fleet.on_start_task
    calls = []

    def losing(k, req, res):
        calls.append(req.pick_list_id)
        if len(calls) > 1:
            return original(k, req, res)
        if lost == 'reply':
            original(k, req, res)
        raise LostReplyError(lost)

    fleet.on_start_task = losing
    pub = bring_up(fleet, disp, probe, spin)
    pub.publish(PickList(id='order-1', skus=sorted(layout.sku_slots)[:3]))

    def finals():
        return [m for m in seen if m.pick_list_id == 'order-1' and m.state in (
            S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_CANCELLED)]

    assert spin(60, lambda: bool(finals())), [(m.state, m.reason) for m in seen]
    spin(1.0)
    got = finals()
    assert [m.state for m in got] == [S.STATE_COMPLETED], [(m.state, m.reason) for m in got]
    assert calls == (['order-1'] if lost == 'reply' else ['order-1', 'order-1'])
    assert [m.state for m in seen if m.pick_list_id == 'order-1'].count(
        S.STATE_IN_PROGRESS) == 1
    assert not disp.starting and not disp.running


def test_a_lost_cancel_task_is_sent_again_until_the_robot_drops_the_tour(fleet_and_dispatcher):
    """A cancel_task used to be sent once: lost, the robot walked a tour reported CANCELLED."""
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S


    layout, fleet, disp, probe, seen, spin, executor = fleet_and_dispatcher
    original = fleet.on_cancel
    calls = []

    def losing(k, req, res):
        calls.append(req.pick_list_id)
        if len(calls) == 1:
            raise LostReplyError('request')   # the first cancel never reaches the twin
        return original(k, req, res)

    fleet.on_cancel = losing
    pub = bring_up(fleet, disp, probe, spin)
    far = far_first(layout)[:8]
    pub.publish(PickList(id='order-1', skus=far))
    assert spin(20, lambda: 'order-1' in disp.running)
    k = disp.running['order-1'].robot
    done_before = int(disp.fleet.robots[k].completed)
    assert disp.cancel('order-1', 'test') == (True, f'cancelled on robot_{k}')
    # until the robot confirms it dropped the tour, the id is refused, with the reason
    assert spin(5, lambda: calls == ['order-1'])
    pub.publish(PickList(id='order-1', skus=far[:2]))
    assert spin(5, lambda: any(m.pick_list_id == 'order-1' and m.state == S.STATE_REJECTED
                               for m in seen)), [(m.state, m.reason) for m in seen]
    refused = next(m for m in seen if m.state == S.STATE_REJECTED)
    assert 'has not confirmed it dropped the tour' in refused.reason, refused.reason
    assert spin(10, lambda: fleet.twin.tasks[k] is None), calls
    assert calls == ['order-1', 'order-1']
    spin(0.5)
    assert int(disp.fleet.robots[k].completed) == done_before   # dropped, not walked to the end
    assert [m.state for m in seen if m.pick_list_id == 'order-1' and m.state in (
        S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_CANCELLED)] == [S.STATE_CANCELLED]
    # once the robot has dropped it, the id may be used again
    pub.publish(PickList(id='order-1', skus=far[:2]))
    assert spin(30, lambda: any(m.pick_list_id == 'order-1' and m.state == S.STATE_COMPLETED
                                for m in seen)), ([(m.state, m.reason, m.robot_id) for m in seen],
                                                 calls, disp.cancelling, k,
                                                 [list(r.task_ids) for r in disp.fleet.robots])


def test_deadline_priority_and_robot_id_are_served_by_the_fleet_dispatcher(fleet_and_dispatcher):
    """The fleet ignored PickList.deadline and .priority, and lost robot_id on a new layout."""
    from builtin_interfaces.msg import Time
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S

    from darkstore_picker.validation import ErrorCode

    layout, fleet, disp, probe, seen, spin, executor = fleet_and_dispatcher
    pub = bring_up(fleet, disp, probe, spin)
    far = far_first(layout)

    def at(seconds):
        t = disp.now() + seconds
        return Time(sec=int(t), nanosec=int((t % 1) * 1e9))

    def final(pid):
        return next((m for m in seen if m.pick_list_id == pid and m.state in (
            S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_CANCELLED)), None)

    # both robots busy with long tours, the first with a deadline it cannot meet
    pub.publish(PickList(id='late', skus=far[:8], deadline=at(1.5)))
    pub.publish(PickList(id='busy', skus=far[8:16]))
    assert spin(20, lambda: 'late' in disp.running and 'busy' in disp.running)
    k = disp.running['late'].robot
    # queued behind them: a normal one, a high-priority one, and one for robot_1 only
    pub.publish(PickList(id='normal', skus=far[16:18]))
    pub.publish(PickList(id='urgent', skus=far[18:20], priority=PickList.PRIORITY_HIGH))
    pub.publish(PickList(id='mine', skus=far[20:22], robot_id='robot_1'))
    assert spin(10, lambda: {'normal', 'urgent', 'mine'} <= set(disp.skus))
    # the ACCEPTED reason gives the place in the serving order (priority, then arrival)
    def accepted():
        return {m.pick_list_id: m.reason.split(' (')[0] for m in seen
                if m.state == S.STATE_ACCEPTED}

    assert spin(10, lambda: {'normal', 'urgent', 'mine'} <= set(accepted()))
    accepted = accepted()
    assert [accepted[p] for p in ('normal', 'urgent', 'mine')] == [
        'queued at position 1 of 1', 'queued at position 1 of 2', 'queued at position 3 of 3']
    # a new layout re-queues them as they were: robot and priority kept
    disp.set_layout(layout, disp.layout_hash)      # as on_layout does with a new one
    queued = {q.pick_id: q for q in disp.alloc.ordered()}
    assert [q.pick_id for q in disp.alloc.ordered()][0] == 'urgent'
    assert queued['mine'].robot == 1 and queued['urgent'].priority == PickList.PRIORITY_HIGH
    assert spin(20, lambda: final('late') is not None)
    late = final('late')
    assert late.state == S.STATE_FAILED and late.error_code == ErrorCode.DEADLINE
    assert late.reason == 'deadline passed' and 0 <= late.picks_done < late.picks_total
    assert spin(10, lambda: fleet.twin.tasks[k] is None or 'late' not in
                fleet.twin.tasks[k].task_ids)              # the robot dropped the tour
    # the freed robot takes the high-priority list first
    assert spin(20, lambda: any(m.pick_list_id == 'urgent' and m.state == S.STATE_IN_PROGRESS
                                for m in seen)), [(m.pick_list_id, m.state) for m in seen]
    started = [m.pick_list_id for m in seen if m.state == S.STATE_IN_PROGRESS
               and m.pick_list_id in ('normal', 'urgent', 'mine')]
    assert started[0] == 'urgent', started
    assert spin(90, lambda: all(final(p) is not None for p in ('busy', 'normal', 'urgent',
                                                               'mine')))
    assert final('mine').robot_id == 'robot_1' and final('mine').state == S.STATE_COMPLETED
    # a queued pick-list whose deadline passes fails too, without a robot
    pub.publish(PickList(id='q1', skus=far[:8]))
    pub.publish(PickList(id='q2', skus=far[8:16]))
    pub.publish(PickList(id='q3', skus=far[16:18], deadline=at(0.5)))
    assert spin(20, lambda: final('q3') is not None)
    assert final('q3').error_code == ErrorCode.DEADLINE and final('q3').robot_id == ''


def test_a_start_whose_answer_never_comes_fails_once_the_fleet_sim_is_gone(fleet_and_dispatcher):
    """A pick-list handed out just before the fleet sim died had no final status, ever."""
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S

    from darkstore_picker.validation import ErrorCode

    layout, fleet, disp, probe, seen, spin, executor = fleet_and_dispatcher

    def lost(k, req, res):
        raise LostReplyError('request')   # the sim never starts it, and never answers

    fleet.on_start_task = lost
    pub = bring_up(fleet, disp, probe, spin)
    pub.publish(PickList(id='orphan', skus=far_first(layout)[:3]))
    assert spin(20, lambda: any(st.pick_id == 'orphan' for st in disp.starting.values()))
    executor.remove_node(fleet)
    fleet.destroy_node()
    assert spin(30, lambda: any(m.pick_list_id == 'orphan' and m.state == S.STATE_FAILED
                                for m in seen)), [(m.pick_list_id, m.state) for m in seen]
    failed = next(m for m in seen if m.pick_list_id == 'orphan' and m.state == S.STATE_FAILED)
    assert failed.error_code == ErrorCode.TIMEOUT and not disp.starting


class _EarlyGoal:
    """A goal handle whose execution has not begun (what rclpy hands the cancel callback)."""

    def __init__(self, pick_list):
        from types import SimpleNamespace
        import uuid

        self.goal_id = SimpleNamespace(uuid=list(uuid.uuid4().bytes))
        self.request = SimpleNamespace(pick_list=pick_list)
        self.is_cancel_requested = False
        self.is_active = True
        self.ended = None
        self.feedback = []

    def publish_feedback(self, feedback):
        self.feedback.append(feedback)

    def canceled(self):
        self.ended = 'canceled'

    def succeed(self):
        self.ended = 'succeeded'

    def abort(self):
        self.ended = 'aborted'


def test_an_action_cancel_before_the_goal_runs_is_accepted_and_never_queued(
        fleet_and_dispatcher):
    """The fleet dispatcher rejected a cancel that came before execute_goal had queued it."""
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    from rclpy.action import CancelResponse

    layout, fleet, disp, probe, seen, spin, executor = fleet_and_dispatcher
    bring_up(fleet, disp, probe, spin)
    goal = _EarlyGoal(PickList(id='early', skus=far_first(layout)[:2]))
    assert disp.on_cancel_goal(goal) == CancelResponse.ACCEPT
    goal.is_cancel_requested = True           # rclpy marks it once the callback accepted
    run = disp.execute_goal(goal)
    with pytest.raises(StopIteration) as done:  # it ends at once, before any await
        run.send(None)
    status = done.value.value.status
    assert goal.ended == 'canceled' and status.state == S.STATE_CANCELLED
    assert status.reason == 'goal cancelled by the action client before it started'
    spin(1.0)
    assert 'early' not in disp.skus and 'early' not in disp.running
    assert not [m for m in seen if m.pick_list_id == 'early']
    # a goal that runs is cancelled the usual way; one whose pick-list ended is refused
    late = _EarlyGoal(PickList(id='gone', skus=far_first(layout)[:2]))
    disp.executing.add(bytes(late.goal_id.uuid))
    assert disp.on_cancel_goal(late) == CancelResponse.REJECT


def test_a_topic_pick_list_reusing_an_open_goals_id_leaves_the_goal_running(
        fleet_and_dispatcher):
    """Its REJECTED status ended the action goal while the goal's pick-list ran on."""
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S

    from darkstore_picker.validation import ErrorCode

    layout, fleet, disp, probe, seen, spin, executor = fleet_and_dispatcher
    pub = bring_up(fleet, disp, probe, spin)
    goal = _EarlyGoal(PickList(id='shared', skus=far_first(layout)[:6]))
    disp.executing.clear()
    run = disp.execute_goal(goal)
    run.send(None)                                # submitted; now awaits its final status
    assert 'shared' in disp.goals and not disp.goals['shared'].done()
    pub.publish(PickList(id='shared', skus=far_first(layout)[6:8]))
    assert spin(10, lambda: any(m.pick_list_id == 'shared' and m.state == S.STATE_REJECTED
                                for m in seen))
    dup = next(m for m in seen if m.state == S.STATE_REJECTED)
    assert dup.error_code == ErrorCode.DUPLICATE_ID
    assert not disp.goals['shared'].done() and goal.ended is None   # the goal runs on
    assert spin(60, lambda: disp.goals.get('shared') is None)       # until its own end
    with pytest.raises(StopIteration) as done:
        run.send(None)
    assert done.value.value.status.state == S.STATE_COMPLETED and goal.ended == 'succeeded'


def test_a_goal_whose_submission_raises_is_forgotten(fleet_and_dispatcher):
    """The goal's id stayed taken (a duplicate for ever) when submitting it raised."""
    from darkstore_msgs.msg import PickList

    layout, fleet, disp, probe, seen, spin, executor = fleet_and_dispatcher
    bring_up(fleet, disp, probe, spin)
    goal = _EarlyGoal(PickList(id='boom', skus=far_first(layout)[:2]))

    def broken(msg, goal=None):
        raise RuntimeError('submission failed')
    disp.on_pick_list = broken
    with pytest.raises(RuntimeError, match='submission failed'):
        disp.execute_goal(goal).send(None)
    assert 'boom' not in disp.goals and 'boom' not in disp.handles and not disp.executing
