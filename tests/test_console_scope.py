# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The console shows its own store: its namespace and below, plus /diagnostics."""

import time


def test_a_namespaced_console_leaves_out_a_sibling_stores_robots(ros_domain, tmp_path):
    # two stores in one domain (namespace:=s1, namespace:=s2): the console keyed robots by
    # robot_id, so /s2/robot1 merged into /s1/robot1's row
    from darkstore_console.console_node import ConsoleNode
    from darkstore_msgs.msg import RobotState
    from diagnostic_msgs.msg import DiagnosticArray
    import rclpy
    from rclpy.parameter import Parameter

    from darkstore_sim.qos import COMMANDS, DIAGNOSTICS, in_namespace

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    console = ConsoleNode(context=context, namespace='/s1', parameter_overrides=[
        Parameter('foxglove_port', value=-1), Parameter('state_dir', value=str(tmp_path))])
    other = rclpy.create_node('other', context=context)
    topics = ('/s2/robot1/robot_state', '/s1/robot1/robot_state', '/s1x/robot_state')
    pubs = [other.create_publisher(RobotState, t, COMMANDS) for t in topics]
    pubs.append(other.create_publisher(DiagnosticArray, '/diagnostics', DIAGNOSTICS))
    try:
        want = set(topics) | {'/diagnostics'}
        end = time.monotonic() + 10
        while time.monotonic() < end and not want <= {
                t for t, _ in console.get_topic_names_and_types()}:
            time.sleep(0.1)
        console.discover()
        assert '/s1/robot1/robot_state' in console.subs and '/diagnostics' in console.subs
        assert '/s2/robot1/robot_state' not in console.subs
        assert '/s1x/robot_state' not in console.subs
    finally:
        for n in (other, console):
            n.destroy_node()
        context.try_shutdown()
    assert in_namespace('/s2/robot_state', '/') and in_namespace('/clock', '/s1')
