# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The fake robot driver with several robots: each robot numbers its own moves."""


def test_two_robots_moves_with_the_same_seq_are_both_under_way(ros_domain, tmp_path):
    # docs/HIL.md runs one driver for a fleet (robots:=[robot_0, robot_1]); every robot's
    # picker counts its moves from 1, so robot_1's move 1 must not pass for a re-send of
    # robot_0's move 1 while that one is still travelling
    from darkstore_msgs.msg import Move
    import rclpy
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.parameter import Parameter

    from darkstore_sim.env import default_layout
    from darkstore_sim.fake_hardware_node import FakeHardwareNode
    from darkstore_sim.store import DELTAS, MOVE_DIRECTIONS

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    node = FakeHardwareNode(context=context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('robots', value=['robot_0', 'robot_1']),
        Parameter('allow_idle_moves', value=True), Parameter('move_time', value=30.0),
        Parameter('move_jitter', value=0.0),
        Parameter('layout_file', value=str(default_layout().save(tmp_path / 'layout.json')))])
    try:
        assert node.trigger_configure() == R.SUCCESS and node.trigger_activate() == R.SUCCESS

        def free_move(name):
            r, c = node.twin.robots[name].cell
            return next(d for d in MOVE_DIRECTIONS
                        if node.twin.store.is_walkable((r + DELTAS[d][0], c + DELTAS[d][1])))
        for name in ('robot_0', 'robot_1'):
            node.on_move(name, Move(seq=1, direction=int(free_move(name))))
        assert sorted(node.in_motion) == [('robot_0', 1), ('robot_1', 1)]
        node.on_move('robot_1', Move(seq=1, direction=int(free_move('robot_1'))))   # a re-send
        assert len(node.in_motion) == 2
    finally:
        node.destroy_node()
        context.try_shutdown()


def test_a_move_under_way_does_not_land_on_the_next_pick_list(ros_domain, tmp_path):
    # a pick-list that ends while its move travels (deadline, timeout, cancel): the picker
    # starts the next one, and the old move must not count as its first step
    from darkstore_msgs.msg import Move
    from darkstore_msgs.srv import StartTask
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.parameter import Parameter
    from ros_harness import spinner

    from darkstore_sim.env import default_layout
    from darkstore_sim.fake_hardware_node import FakeHardwareNode
    from darkstore_sim.store import DELTAS, MOVE_DIRECTIONS

    layout = default_layout()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    node = FakeHardwareNode(context=context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('move_time', value=0.3),
        Parameter('move_jitter', value=0.0),
        Parameter('layout_file', value=str(layout.save(tmp_path / 'layout.json')))])
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spin = spinner(executor)
    try:
        assert node.trigger_configure() == R.SUCCESS and node.trigger_activate() == R.SUCCESS
        skus = sorted(layout.sku_slots)

        def start(pid, sku):
            return node.on_start_task('', StartTask.Request(pick_list_id=pid, skus=[sku]),
                                      StartTask.Response())
        assert start('first', skus[-1]).success
        r, c = node.twin.robots[''].cell
        d = next(d for d in MOVE_DIRECTIONS
                 if node.twin.store.is_walkable((r + DELTAS[d][0], c + DELTAS[d][1])))
        node.on_move('', Move(seq=1, direction=int(d), pick_list_id='first'))
        assert len(node.in_motion) == 1
        assert start('second', skus[0]).success        # 'first' ended meanwhile
        spin(0.8)
        assert node.twin.robots[''].task_id == 'second'
        assert node.twin.robots[''].steps == 0 and node.counts['moves'] == 0
    finally:
        executor.shutdown()
        node.destroy_node()
        context.try_shutdown()
