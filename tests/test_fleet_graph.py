# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A fleet of three robots through the whole graph over DDS, recorded to a bag."""

import darkstore_msgs.msg as dmsg
import pytest
from ros_harness import isolated_env

from darkstore_bag.analysis import load_run, pick_list_table, write_report
from darkstore_bag.bag import read_with_rosbags
from darkstore_cli.graph import Graph
from darkstore_sim.env import default_layout
from darkstore_sim.qos import COMMANDS, FLEET, readers_ready, STATUS

S = dmsg.PickListStatus
FINAL = (S.STATE_REJECTED, S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_CANCELLED)


@pytest.mark.parametrize('planner', ['pibt', 'mappo'])
def test_three_robots_every_pick_list_one_final_status_no_collision(ros_domain, ros_client,
                                                                   tmp_path, planner):
    """Both a search planner and the learned fleet policy (the ONNX plug-in) serve the graph.

    ``mappo`` runs with a planner option (``planner_seed``) and reports its safety
    layer's counters on /diagnostics; ``pibt`` has none to report.
    """
    from diagnostic_msgs.msg import DiagnosticArray

    from darkstore_sim.qos import DIAGNOSTICS, DIAGNOSTICS_TOPIC

    layout = default_layout().save(tmp_path / 'layout.json')
    sim = {'tick_period': 0.02, 'planner': planner, 'planner_seed': 7}
    graph = Graph(overrides={'slotting_node': {'layout_file': str(layout)},
                             'recorder_node': {'bag_path': str(tmp_path / 'bag'),
                                               'flush_period': 0.2},
                             'fleet_sim_node': sim},
                  log_dir=tmp_path / 'logs', env=isolated_env(ros_domain, tmp_path / 'home'),
                  robots=3)
    graph.start()
    try:
        assert graph.wait_ready(timeout=120), [
            (p.name, p.read_text()[-1500:]) for p in (tmp_path / 'logs').glob('*.log')]
        statuses = ros_client.collect(S, 'pick_list_status', STATUS)
        fleet = ros_client.collect(dmsg.FleetState, 'fleet_state', FLEET)
        diags = ros_client.collect(DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS)
        pub = ros_client.node.create_publisher(dmsg.PickList, 'pick_list', COMMANDS)
        assert ros_client.spin_until(lambda: readers_ready(ros_client.node, pub, 'pick_list',
                                                           'fleet_dispatcher_node'), 30)
        ros_client.spin_until(lambda: False, timeout=0.3)
        lists = {f'f-{k}': [1 + (13 * k + 29 * j) % 88 for j in range(3)] for k in range(9)}
        for pid, skus in lists.items():
            pub.publish(dmsg.PickList(id=pid, skus=skus))
        pub.publish(dmsg.PickList(id='nobody', robot_id='robot_9', skus=[5]))

        def done():
            return {s.pick_list_id for s in statuses if s.state in FINAL} >= set(lists) | {
                'nobody'}

        assert ros_client.spin_until(done, timeout=120), [
            (s.pick_list_id, s.state, s.reason) for s in statuses]
        ros_client.spin_until(lambda: False, timeout=0.5)
        ros_client.spin_until(lambda: any(st.name.endswith('fleet_sim_node: fleet')
                                          for d in diags for st in d.status), timeout=3)
    finally:
        graph.stop()
    fleet_diag = [{kv.key: kv.value for kv in st.values} for d in diags for st in d.status
                  if st.name.endswith('fleet_sim_node: fleet')]
    assert fleet_diag, 'no fleet diagnostics heard'
    last = fleet_diag[-1]
    if planner == 'mappo':
        assert int(last['planner_decisions']) > 0
        assert 0 <= int(last['planner_overrides']) <= int(last['planner_decisions'])
        assert 0.0 <= float(last['planner_override_share']) <= 1.0
        # served with the look-ahead by default (runs/s14f/rule.txt); it had choices to make
        assert int(last['planner_lookahead_ticks']) > 0, last
    else:
        assert not any(k.startswith('planner_') for k in last), last
    finals = {s.pick_list_id: s for s in statuses if s.state in FINAL}
    assert finals['nobody'].error_code == S.ERROR_UNKNOWN_ROBOT
    done = [finals[p] for p in lists]
    assert all(s.state == S.STATE_COMPLETED and s.steps > 0 for s in done), [
        (s.pick_list_id, s.state, s.error_code, s.reason, s.steps) for s in done]
    assert len({s.robot_id for s in done}) >= 2  # the work was shared
    # No robot walks less than the exact tour to the nearest station (it may walk more).
    assert all(0 < s.optimal_steps <= s.steps for s in done), [
        (s.pick_list_id, s.robot_id, s.optimal_steps, s.steps) for s in done]
    assert fleet and len(fleet[-1].robots) == 3
    # The bag: every pick-list exactly one final status, and no robot ever collided.
    table = pick_list_table(load_run(tmp_path / 'bag'))
    assert set(lists) <= set(table['pick_list_id'])
    assert (table['final_statuses'] == 1).all()
    states = [m for topic, _, m in read_with_rosbags(tmp_path / 'bag')
              if topic.endswith('/robot_state')]
    assert {m.robot_id for m in states} == {'robot_0', 'robot_1', 'robot_2'}
    assert max(m.collisions for m in states) == 0
    # The report gives per-robot and fleet figures from the bag alone.
    figures = write_report(tmp_path / 'bag', tmp_path / 'report')
    fleet = figures['fleet']
    assert set(fleet['robots']) == {'robot_0', 'robot_1', 'robot_2'}
    assert sum(r['pick_lists_completed'] for r in fleet['robots'].values()) == len(lists)
    assert fleet['pick_lists_per_hour'] > 0 and 0 <= fleet['blocked_share'] < 1
    assert (tmp_path / 'report' / 'blocking.png').stat().st_size > 0


def test_a_planner_that_cannot_load_fails_configure_with_the_reason_and_the_node_lives(
        nodes, ros_client, tmp_path):
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState, GetState
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    layout = default_layout().save(tmp_path / 'layout.json')
    nodes.start_node('darkstore_sim', 'fleet_sim_node', '-p', f'layout_file:={layout}',
                     '-p', 'planner:=nope', '-p', 'robot_count:=2')
    state = ros_client.call(GetState, '/fleet_sim_node/get_state', GetState.Request())
    assert ros_client.spin_until(lambda: 'configure failed' in nodes.log('fleet_sim_node'), 20)
    log = nodes.log('fleet_sim_node')
    assert "unknown fleet planner 'nope'" in log and 'mappo' in log, log
    state = ros_client.call(GetState, '/fleet_sim_node/get_state', GetState.Request())
    assert state.current_state.label == 'unconfigured'
    bad = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value='still-nope')
    res = ros_client.call(SetParameters, '/fleet_sim_node/set_parameters', SetParameters.Request(
        parameters=[Parameter(name='planner', value=bad)]))
    assert not res.results[0].successful and 'still-nope' in res.results[0].reason
    good = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value='mappo')
    res = ros_client.call(SetParameters, '/fleet_sim_node/set_parameters', SetParameters.Request(
        parameters=[Parameter(name='planner', value=good)]))
    assert res.results[0].successful, res.results[0].reason
    req = ChangeState.Request()
    req.transition.id = Transition.TRANSITION_CONFIGURE
    assert ros_client.call(ChangeState, '/fleet_sim_node/change_state', req,
                           idempotent=False).success
    assert 'planner mappo' in nodes.log('fleet_sim_node')
    assert nodes.procs['fleet_sim_node'].poll() is None


def test_the_fleet_dispatcher_runs_execute_pick_list_goals_with_feedback_and_cancel(
        ros_domain, ros_client, tmp_path):
    """`ros2 action send_goal execute_pick_list ...` works with robots:=N as with one robot."""
    from action_msgs.msg import GoalStatus
    import darkstore_msgs.action as dact
    from rclpy.action import ActionClient

    layout = default_layout().save(tmp_path / 'layout.json')
    graph = Graph(overrides={'slotting_node': {'layout_file': str(layout)},
                             'recorder_node': {'bag_path': str(tmp_path / 'bag')},
                             'fleet_sim_node': {'tick_period': 0.05}},
                  log_dir=tmp_path / 'logs', env=isolated_env(ros_domain, tmp_path / 'home'),
                  robots=2)
    graph.start()
    try:
        assert graph.wait_ready(timeout=120)
        client = ActionClient(ros_client.node, dact.ExecutePickList, 'execute_pick_list')
        assert ros_client.wait_action_server(client, timeout=30)
        feedback = []
        sent = client.send_goal_async(dact.ExecutePickList.Goal(
            pick_list=dmsg.PickList(id='goal-1', skus=[5, 40, 77])),
            feedback_callback=lambda m: feedback.append(m.feedback))
        assert ros_client.spin_until(sent.done, timeout=20) and sent.result().accepted
        result = sent.result().get_result_async()
        assert ros_client.spin_until(result.done, timeout=90)
        assert result.result().status == GoalStatus.STATUS_SUCCEEDED
        st = result.result().result.status
        assert st.pick_list_id == 'goal-1' and st.state == S.STATE_COMPLETED
        assert st.robot_id in ('robot_0', 'robot_1') and st.steps > 0
        assert feedback and feedback[-1].robot_id == st.robot_id
        assert feedback[-1].picks_total == 3 and max(f.steps for f in feedback) > 0
        # A long list, cancelled while it runs: the goal ends CANCELLED.
        sent = client.send_goal_async(dact.ExecutePickList.Goal(
            pick_list=dmsg.PickList(id='goal-2', skus=[1, 30, 60, 88])),
            feedback_callback=lambda m: feedback.append(m.feedback))
        assert ros_client.spin_until(sent.done, timeout=20) and sent.result().accepted
        handle = sent.result()
        result = handle.get_result_async()
        cancel = handle.cancel_goal_async()
        assert ros_client.spin_until(cancel.done, timeout=20)
        assert ros_client.spin_until(result.done, timeout=30)
        assert result.result().status == GoalStatus.STATUS_CANCELED
        assert result.result().result.status.state == S.STATE_CANCELLED
        # A goal the dispatcher refuses ends ABORTED with the reason.
        sent = client.send_goal_async(dact.ExecutePickList.Goal(
            pick_list=dmsg.PickList(id='goal-3', skus=[99999])))
        assert ros_client.spin_until(sent.done, timeout=20)
        result = sent.result().get_result_async()
        assert ros_client.spin_until(result.done, timeout=20)
        assert result.result().status == GoalStatus.STATUS_ABORTED
        assert result.result().result.status.state == S.STATE_REJECTED
        assert result.result().result.status.reason
    finally:
        graph.stop()


def test_the_fleet_sim_answers_start_task_with_the_nearer_extra_facing(nodes, ros_client,
                                                                       tmp_path):
    """Over DDS: ``robot_0/start_task`` targets SKU 41 at its extra face and says so."""
    from darkstore_msgs.srv import StartTask
    from facings_fixture import EXTRA, facings_layout, PICK

    layout = facings_layout()
    path = layout.save(tmp_path / 'facings.json')
    nodes.start_node('darkstore_sim', 'fleet_sim_node', '-p', f'layout_file:={path}',
                     '-p', 'robot_count:=1', '-p', 'autostart:=true', '-p', 'planner:=pibt')
    req = StartTask.Request(pick_list_id='f', skus=PICK, layout_hash=layout.hash)
    res = ros_client.call(StartTask, '/robot_0/start_task', req, idempotent=False)
    assert res.success, res.message
    assert list(res.slots) == [EXTRA, layout.sku_slot[PICK[1]]]
    busy = ros_client.call(StartTask, '/robot_0/start_task',
                           StartTask.Request(pick_list_id='g', skus=PICK), idempotent=False)
    assert not busy.success and not busy.slots                 # refused before routing
    assert nodes.procs['fleet_sim_node'].poll() is None
