# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The fleet sim's planner options: read at configure, set while not active, refused with a reason.

The node runs in this process (its own context, nothing spun): transitions and
parameter sets are called directly, so no DDS discovery is waited for.
"""

import json
import shutil
import time

import pytest

from darkstore_sim.env import default_layout


@pytest.fixture
def make_node(ros_domain, tmp_path):
    import rclpy
    from rclpy.parameter import Parameter

    from darkstore_sim.fleet_sim_node import FleetSimNode

    layout = default_layout().save(tmp_path / 'layout.json')
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    made = []

    def make(**params):
        params = {'autostart': False, 'layout_file': str(layout), 'robot_count': 3, **params}
        node = FleetSimNode(context=context, parameter_overrides=[
            Parameter(k, value=v) for k, v in params.items()])
        made.append(node)
        return node

    try:
        yield make
    finally:
        for node in made:
            node.destroy_node()
        context.try_shutdown()


def set_param(node, name, value):
    from rclpy.parameter import Parameter

    return node.set_parameters([Parameter(name, value=value)])[0]


def test_configure_builds_mappo_with_the_options(make_node):
    from rclpy.lifecycle import TransitionCallbackReturn as R

    # the most likely action needs the look-ahead (on by default) off
    node = make_node(planner='mappo', planner_seed=9, planner_deterministic=True,
                     planner_lookahead=0)
    assert node.planner is None                                  # nothing before configure
    assert node.trigger_configure() == R.SUCCESS
    assert node.planner.name == 'mappo' and node.planner.seed == 9
    assert node.planner.deterministic and node.planner.card.pinned
    assert node.trigger_activate() == R.SUCCESS
    for _ in range(3):
        node.tick()
    values = node.diagnostic_values()
    assert values['ticks'] == 3 and values['planner_decisions'] > 0
    assert values['planner_overrides'] <= values['planner_decisions']
    assert 0.0 <= values['planner_override_share'] <= 1.0
    assert values['overrides'] == 0                              # no Move message came


def test_a_planner_without_counters_reports_none(make_node):
    from rclpy.lifecycle import TransitionCallbackReturn as R

    node = make_node(planner='pibt', planner_seed=3, planner_model_path='/ignored.onnx')
    assert node.trigger_configure() == R.SUCCESS                 # pibt ignores the model path
    assert node.planner.seed == 3
    assert not any(k.startswith('planner_') for k in node.diagnostic_values())


def test_options_are_refused_while_active_and_applied_while_inactive(make_node, tmp_path):
    from rclpy.lifecycle import TransitionCallbackReturn as R

    node = make_node(planner='mappo')
    assert node.trigger_configure() == R.SUCCESS
    assert node.trigger_activate() == R.SUCCESS
    res = set_param(node, 'planner_seed', 5)
    assert not res.successful and 'not active' in res.reason and 'deactivate' in res.reason
    assert node.get_parameter('planner_seed').value == 0 and node.planner.seed == 0
    assert set_param(node, 'planner', 'pibt').successful          # planner stays live
    assert set_param(node, 'planner', 'mappo').successful
    assert node.trigger_deactivate() == R.SUCCESS
    assert set_param(node, 'planner_seed', 5).successful
    assert node.planner.seed == 5 and node.planner.env is not None  # reset on the twin


def test_the_pibt_shield_is_an_option_counted_on_diagnostics_and_checked(make_node):
    from rclpy.lifecycle import TransitionCallbackReturn as R

    node = make_node(planner='mappo', planner_shield='pibt', robot_count=4)
    assert node.trigger_configure() == R.SUCCESS
    assert node.planner.shield == 'pibt'
    res = set_param(node, 'planner_shield', 'cbs')               # while inactive: checked now
    assert not res.successful and 'shield must be one of mask, pibt' in res.reason
    assert node.get_parameter('planner_shield').value == 'pibt'
    assert node.trigger_activate() == R.SUCCESS
    for _ in range(40):
        node.tick()
    values = node.diagnostic_values()
    # no task was given, so the shield had no conflict to resolve: the counters are there
    # and consistent (that PIBT does change moves is test_fleet_shield's)
    assert values['planner_shield_overrides'] == 0
    assert values['planner_mask_overrides'] <= values['planner_overrides']
    assert values['planner_decisions'] > 0


def test_a_model_that_cannot_apply_is_refused_and_fails_configure(make_node, tmp_path):
    from rclpy.lifecycle import TransitionCallbackReturn as R

    src = tmp_path / 'mine.onnx'
    shipped = __import__('darkstore_picker.policy', fromlist=['x']).shipped_model_path(
        'mappo_fleet')
    for suffix in ('.onnx', '.json'):
        shutil.copyfile(shipped.with_suffix(suffix), src.with_suffix(suffix))
    card = json.loads(src.with_suffix('.json').read_text())
    card['observation'] = 'ranked'
    src.with_suffix('.json').write_text(json.dumps(card))
    node = make_node(planner='mappo', planner_model_path=str(tmp_path / 'absent.onnx'))
    assert node.trigger_configure() == R.FAILURE                 # the node lives, unconfigured
    assert node.planner is None
    res = set_param(node, 'planner_model_path', str(src))
    assert not res.successful and 'not a fleet policy' in res.reason
    card['observation'] = 'fleet'
    src.with_suffix('.json').write_text(json.dumps(card))
    assert set_param(node, 'planner_model_path', str(src)).successful
    assert node.trigger_configure() == R.SUCCESS
    assert node.planner.card.path == src and not node.planner.card.pinned


def test_darkstore_launch_passes_only_the_options_given(tmp_path):
    from darkstore_cli.graph import Graph, launch_args

    _, none = launch_args(['--robots', '4'])
    assert 'fleet_sim_node' not in none                           # the parameter file stands
    model = tmp_path / 'm.onnx'
    _, over = launch_args(['--robots', '4', '--planner', 'mappo', '--planner-seed', '3',
                           '--planner-deterministic', 'true', '--planner-model-path', str(model)])
    assert over['fleet_sim_node'] == {'planner': 'mappo', 'planner_seed': 3,
                                      'planner_deterministic': True,
                                      'planner_model_path': str(model)}
    cmd = Graph(overrides=over, robots=4).command('darkstore_sim', 'fleet_sim_node')
    assert {'planner_seed:=3', 'planner_deterministic:=true',
            f'planner_model_path:={model}'} <= set(cmd)
    with pytest.raises(SystemExit) as exc:
        launch_args(['--planner-seed', 'three'])
    assert exc.value.code == 2


def test_one_rule_for_launch_arguments_policy_ppo_with_several_robots_is_mappo():
    from darkstore_cli.graph import launch_args
    from darkstore_picker.fleet_policy import launch_overrides

    assert launch_overrides(1) == {} and launch_overrides(4) == {}   # the parameter file stands
    assert launch_overrides(1, 'nearest') == {'picker_node': {'policy': 'nearest'}}
    assert launch_overrides(4, '', 'pibt') == {'fleet_sim_node': {'planner': 'pibt'}}
    for policy in ('ppo', 'ppo_sampled'):
        assert launch_overrides(4, policy) == {'fleet_sim_node': {'planner': 'mappo'}}
    assert launch_overrides(4, 'ppo', 'mappo', {'seed': '3'}) == {
        'fleet_sim_node': {'planner': 'mappo', 'planner_seed': 3}}
    for one_robot in ('optimal', 'dagger', 'dagger_sampled', 'ppo_masked'):
        with pytest.raises(ValueError, match='drives one robot'):
            launch_overrides(4, one_robot)
    assert launch_overrides(1, 'dagger') == {'picker_node': {'policy': 'dagger'}}
    with pytest.raises(ValueError, match='give one of the two'):
        launch_overrides(4, 'ppo', 'pibt')
    with pytest.raises(ValueError, match='robots > 1'):       # the mirror case: one robot
        launch_overrides(1, None, 'mappo')
    with pytest.raises(ValueError, match='planner_seed'):
        launch_overrides(1, None, None, {'seed': '2'})
    with pytest.raises(ValueError, match=r'planner_seed must be in 0\.\.'):
        launch_overrides(4, None, None, {'seed': '-1'})
    _, over = launch_args(['--robots', '4', '--policy', 'ppo'])
    assert over == {'fleet_sim_node': {'planner': 'mappo'}}
    for bad in (['--robots', '4', '--policy', 'nearest'], ['--planner', 'pibt'],
                ['--robots', '4', '--policy', 'ppo', '--planner', 'pibt'],
                ['--robots', '4', '--planner-seed', '-1']):
        with pytest.raises(SystemExit) as exc:
            launch_args(bad)
        assert exc.value.code == 2


def test_sim_time_reaches_every_node_and_only_the_single_robot_sim_owns_the_clock():
    # `ros2 launch ... use_sim_time:=true` used to be ignored (the argument was not declared)
    from darkstore_cli.graph import FLEET_NODES, launch_args, NODES
    from darkstore_picker.fleet_policy import time_overrides

    assert time_overrides(1, ['a', 'b']) == {} == time_overrides(4, ['a'], '', 'false')
    assert time_overrides(1, ['a', 'sim_node'], 'true', 'true') == {
        'a': {'use_sim_time': True}, 'sim_node': {'use_sim_time': True, 'publish_clock': True}}
    with pytest.raises(ValueError, match='only the single-robot sim_node owns /clock'):
        time_overrides(4, ['fleet_sim_node'], True, True)
    with pytest.raises(ValueError, match='use_sim_time must be true or false'):
        time_overrides(1, ['a'], 'sometimes')
    _, over = launch_args(['--use-sim-time', '--publish-clock'])
    assert {n for n, v in over.items() if v.get('use_sim_time')} == {n for _, n in NODES}
    assert over['sim_node']['publish_clock'] is True
    _, over = launch_args(['--robots', '4', '--use-sim-time', '--policy', 'ppo'])
    assert {n for n, v in over.items() if v.get('use_sim_time')} == {n for _, n in FLEET_NODES}
    assert over['fleet_sim_node'] == {'planner': 'mappo', 'use_sim_time': True}
    with pytest.raises(SystemExit) as exc:
        launch_args(['--robots', '4', '--publish-clock'])
    assert exc.value.code == 2


def test_every_option_is_checked_when_set_whichever_planner_runs(make_node, tmp_path):
    # with pibt running, a bad mappo option used to be accepted and fail only when
    # `planner mappo` was set later
    from rclpy.lifecycle import TransitionCallbackReturn as R

    node = make_node(planner='pibt')
    assert node.trigger_configure() == R.SUCCESS
    res = set_param(node, 'planner_shield', 'bogus')
    assert not res.successful and 'shield must be one of mask, pibt' in res.reason
    res = set_param(node, 'planner_model_path', str(tmp_path / 'absent.onnx'))
    assert not res.successful and 'no such file' in res.reason
    assert node.get_parameter('planner_model_path').value == ''
    assert set_param(node, 'planner', 'mappo').successful        # still the good options
    assert node.planner.name == 'mappo' and node.planner.shield == 'pibt'


def test_a_latched_layout_is_used_again_after_cleanup_and_configure(ros_domain, tmp_path):
    # the latched `layout` message is delivered once; a cleanup forgot it for good, so a
    # configure after it waited for a layout forever
    import rclpy
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.parameter import Parameter

    from darkstore_sim.fleet_sim_node import FleetSimNode
    from darkstore_sim.messages import layout_to_msg
    from darkstore_sim.sim_node import SimNode

    layout = default_layout()
    msg = layout_to_msg(layout)
    msg.layout_hash = layout.hash
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    try:
        for cls in (SimNode, FleetSimNode):
            node = cls(context=context, parameter_overrides=[Parameter('autostart', value=False)])
            try:
                assert node.trigger_configure() == R.SUCCESS and node.twin is None
                node.on_layout_msg(msg)
                assert node.twin is not None
                assert node.trigger_cleanup() == R.SUCCESS and node.twin is None
                assert node.trigger_configure() == R.SUCCESS
                assert node.twin is not None and node.layout_hash == layout.hash, cls
            finally:
                node.destroy_node()
    finally:
        context.try_shutdown()


def test_the_look_ahead_is_an_option_checked_counted_and_a_slow_tick_is_logged(make_node, capfd):
    from diagnostic_msgs.msg import DiagnosticStatus
    from rclpy.lifecycle import TransitionCallbackReturn as R

    node = make_node(planner='mappo', planner_lookahead=6, planner_rollouts=4, robot_count=4)
    assert node.trigger_configure() == R.SUCCESS
    assert (node.planner.lookahead, node.planner.rollouts) == (6, 4)
    res = set_param(node, 'planner_lookahead', 65)
    assert not res.successful and 'out of range. Min: 0, Max: 64' in res.reason
    res = set_param(node, 'planner_rollouts', 1)
    assert not res.successful and 'out of range. Min: 2, Max: 64' in res.reason
    assert set_param(node, 'tick_period', 0.001).successful
    assert node.trigger_activate() == R.SUCCESS
    plan = node.planner.plan

    def slow(twin):                     # a planner slower than the tick (a long look-ahead)
        time.sleep(0.005)
        return plan(twin)

    statuses = []
    node.diag_pub.publish = statuses.append
    node.publish_diagnostics()
    node.planner.plan = slow
    for _ in range(3):
        node.tick()
    assert 'longer than tick_period (1 ms)' in capfd.readouterr().err
    node.publish_diagnostics()      # 3 late plans: 3 % of a full window, not yet a warning
    for _ in range(3):
        node.tick()
    node.publish_diagnostics()      # 6 late (> 5 of the last 100): WARN, saying so
    node.planner.plan = plan
    assert node.diagnostic_values()['plan_overruns'] == 6
    assert set_param(node, 'tick_period', 60.0).successful   # the advice taken: window cleared
    node.tick()
    node.publish_diagnostics()
    ok, rare, late, after = (a.status[0] for a in statuses)
    assert ok.level == rare.level == DiagnosticStatus.OK, rare.message
    assert late.level == DiagnosticStatus.WARN and 'on 6 of the last 6 ticks' in late.message
    assert after.level == DiagnosticStatus.OK, after.message
    assert node.diagnostic_values()['plan_overruns'] == 6     # the count itself stays
    assert node.diagnostic_values()['planner_lookahead_overrides'] == 0   # no task: one draw
    assert node.trigger_deactivate() == R.SUCCESS
    assert node.trigger_cleanup() == R.SUCCESS
    res = set_param(node, 'planner_deterministic', True)         # a look-ahead needs draws
    assert not res.successful and 'the look-ahead chooses between sampled draws' in res.reason
    assert node.get_parameter('planner_deterministic').value is False


def test_mappo_is_served_with_the_shipped_look_ahead_unless_told_otherwise(make_node):
    from rclpy.lifecycle import TransitionCallbackReturn as R

    from darkstore_sim.fleet_planners import DEFAULT_LOOKAHEAD

    node = make_node(planner='mappo')
    assert node.trigger_configure() == R.SUCCESS
    assert (node.planner.lookahead, node.planner.rollouts) == DEFAULT_LOOKAHEAD == (16, 16)
    off = make_node(planner='mappo', planner_lookahead=0)
    assert off.trigger_configure() == R.SUCCESS and off.planner.lookahead == 0


def test_fleet_state_carries_each_robots_collisions(make_node):
    # FleetRobotState.collisions: a robot's refused moves into a shelf or off the grid, the
    # same count RobotState carries per pick-list, so fleet tools see who bumped
    from rclpy.lifecycle import TransitionCallbackReturn as R

    from darkstore_sim.store import Direction

    node = make_node(planner='pibt')
    assert node.trigger_configure() == R.SUCCESS
    twin = node.twin
    bump = next(d for d in (Direction.UP, Direction.DOWN, Direction.LEFT, Direction.RIGHT)
                if twin.store.step(twin.cells()[1], d)[1])
    twin.tick([Direction.WAIT, bump, Direction.WAIT])
    assert [r.collisions for r in node.fleet_state().robots] == [0, 1, 0]
    assert node.robot_state(1).collisions == 1


def test_prioritized_orders_takes_its_option_refuses_a_bad_one_and_counts_on_diagnostics(
        make_node):
    import numpy as np
    from rclpy.lifecycle import TransitionCallbackReturn as R

    node = make_node(planner='prioritized_orders', planner_orders=8, robot_count=4)
    assert node.trigger_configure() == R.SUCCESS
    assert node.planner.name == 'prioritized_orders' and node.planner.orders == 8
    res = set_param(node, 'planner_orders', 0)
    assert not res.successful and 'out of range. Min: 1, Max: 1024' in res.reason
    assert node.trigger_activate() == R.SUCCESS
    rng = np.random.default_rng(1)
    for k in range(4):
        node.twin.assign(k, [f't{k}'], rng.choice(len(node.twin.store.slots), 4, replace=False))
    for _ in range(30):
        node.tick()
    values = node.diagnostic_values()
    assert values['planner_planning_ticks'] >= 1, values
    assert {'planner_order_changes', 'planner_order_overrides', 'planner_replans'} <= set(values)
    assert int(node.twin.collisions.sum()) == 0


def test_a_tick_late_for_its_publishing_counts_as_an_overrun_not_only_a_late_plan(make_node):
    from rclpy.lifecycle import TransitionCallbackReturn as R

    node = make_node(planner='pibt', robot_count=3)
    assert node.trigger_configure() == R.SUCCESS
    assert set_param(node, 'tick_period', 0.001).successful
    assert node.trigger_activate() == R.SUCCESS
    build = node.fleet_state

    def slow_message():                 # the plan is quick; building the messages is not
        time.sleep(0.005)
        return build()

    node.fleet_state = slow_message
    for _ in range(3):
        node.tick()
    values = node.diagnostic_values()
    assert values['plan_ms_max'] < 1.0 and values['plan_overruns'] == 3, values
