# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A new layout gives the sim node a new twin: a move still in flight never lands on it."""

import time


def _sim(ros_domain, tmp_path, step_period):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.parameter import Parameter

    from darkstore_sim.env import default_layout
    from darkstore_sim.sim_node import SimNode

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    node = SimNode(context=context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('step_period', value=step_period),
        Parameter('allow_idle_moves', value=True),
        Parameter('layout_file', value=str(default_layout().save(tmp_path / 'layout.json')))])
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    assert node.trigger_configure() == R.SUCCESS and node.trigger_activate() == R.SUCCESS
    return context, node, executor


def _free_move(node):
    from darkstore_sim.store import DELTAS, MOVE_DIRECTIONS

    start = node.twin.robots[''].cell
    return next(d for d in MOVE_DIRECTIONS if node.twin.store.is_walkable(
        (start[0] + DELTAS[d][0], start[1] + DELTAS[d][1])))


def _spin(executor, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.02)


def test_the_first_move_on_a_new_twin_takes_its_whole_step_period(ros_domain, tmp_path):
    """The old twin's armed timer must not land the new twin's first move early."""
    from darkstore_msgs.msg import Move

    from darkstore_sim.store_families import store_set

    context, node, executor = _sim(ros_domain, tmp_path, 6.0)
    try:
        t_old = time.monotonic()
        node.on_move('', Move(seq=1, direction=int(_free_move(node))))   # due at t_old + 6
        other = store_set('validation')[0].layout
        node.use_layout(other, other.hash, 'test')
        _spin(executor, 1.5)
        t_new = time.monotonic()
        assert t_new - t_old < 5.0, 'the layout change took too long for this test'
        node.on_move('', Move(seq=1, direction=int(_free_move(node))))   # due at t_new + 6
        _spin(executor, t_old + 6.5 - time.monotonic())   # the old timer (t_old + 6) fired,
        assert node.counts['moves'] == 0                  # the new one (>= t_old + 7.5) not
        _spin(executor, t_new + 6.6 - time.monotonic())
        assert node.counts['moves'] == 1 and node.io[''].last_seq == 1
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


def test_a_move_in_flight_is_dropped_when_the_layout_changes(ros_domain, tmp_path):
    from darkstore_msgs.msg import Move
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.parameter import Parameter

    from darkstore_sim.env import default_layout
    from darkstore_sim.sim_node import SimNode
    from darkstore_sim.store import DELTAS, MOVE_DIRECTIONS
    from darkstore_sim.store_families import store_set

    layout = default_layout()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    node = SimNode(context=context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('step_period', value=0.3),
        Parameter('allow_idle_moves', value=True),
        Parameter('layout_file', value=str(layout.save(tmp_path / 'layout.json')))])
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        assert node.trigger_configure() == R.SUCCESS and node.trigger_activate() == R.SUCCESS
        start = node.twin.robots[''].cell
        move = next(d for d in MOVE_DIRECTIONS if node.twin.store.is_walkable(
            (start[0] + DELTAS[d][0], start[1] + DELTAS[d][1])))
        node.on_move('', Move(seq=1, direction=int(move)))       # lands in 0.3 s
        other = store_set('validation')[0].layout
        node.use_layout(other, other.hash, 'test')               # a new twin meanwhile
        placed = node.twin.robots[''].cell
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.05)
        assert node.twin.robots[''].cell == placed and node.io[''].last_seq == 0
        assert node.counts['moves'] == 0
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()


def test_robot_state_names_the_robot_of_a_namespaced_sim(ros_domain, tmp_path):
    # RobotState.robot_id: the robot's namespace without slashes; empty only at the root
    import rclpy
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.parameter import Parameter

    from darkstore_sim.env import default_layout
    from darkstore_sim.sim_node import SimNode

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    path = str(default_layout().save(tmp_path / 'layout.json'))
    nodes = [SimNode(context=context, namespace=ns, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('layout_file', value=path)])
        for ns in ('/store/robot1', '/')]
    try:
        for node in nodes:
            assert node.trigger_configure() == R.SUCCESS and node.trigger_activate() == R.SUCCESS
        assert [node.publish_state('').robot_id for node in nodes] == ['robot1', '']
    finally:
        for node in nodes:
            node.destroy_node()
        context.try_shutdown()
