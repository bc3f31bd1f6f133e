# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The order-stream driver: it feeds a fleet as well as a single picker; bad data ends it."""

import time

import pytest


@pytest.fixture
def graph(ros_domain):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    executor = SingleThreadedExecutor(context=context)
    made = []

    def node(factory, *args, **kwargs):
        n = factory(*args, context=context, **kwargs)
        executor.add_node(n)
        made.append(n)
        return n

    def spin(seconds, until):
        end = time.monotonic() + seconds
        while time.monotonic() < end and not until():
            executor.spin_once(timeout_sec=0.02)
        return until()

    try:
        yield node, spin
    finally:
        executor.shutdown()
        for n in made:
            n.destroy_node()
        context.try_shutdown()


def _stream(node, **params):
    from rclpy.parameter import Parameter

    from darkstore_slotting.order_stream_node import OrderStreamNode

    return node(OrderStreamNode, parameter_overrides=[
        Parameter(k, value=v) for k, v in dict(
            {'count': 3, 'rate': 50.0, 'exit_when_done': False, 'generate_orders': 400},
            **params).items()])


def _layout_publisher(node):
    from darkstore_msgs.msg import Layout as LayoutMsg
    import rclpy

    from darkstore_sim.env import default_layout
    from darkstore_sim.messages import layout_to_msg
    from darkstore_sim.qos import LATCHED

    pub_node = node(rclpy.create_node, 'layout_source')
    pub_node.create_publisher(LayoutMsg, 'layout', LATCHED).publish(
        layout_to_msg(default_layout()))
    return pub_node


def test_the_stream_feeds_a_fleet_dispatcher(graph):
    # it waited for a reader named picker_node, which a fleet graph does not have:
    # `ros2 run darkstore_slotting order_stream_node` sent nothing to robots:=N, silently
    from darkstore_msgs.msg import PickList
    import rclpy

    from darkstore_sim.qos import COMMANDS

    node, spin = graph
    got = []
    fleet = node(rclpy.create_node, 'fleet_dispatcher_node')
    fleet.create_subscription(PickList, 'pick_list', got.append, COMMANDS)
    _layout_publisher(node)
    stream = _stream(node)
    assert spin(60, lambda: len(got) == 3), (len(got), stream.layout_hash)
    assert [m.id for m in got] == ['order-00001', 'order-00002', 'order-00003']


def test_a_transaction_log_it_cannot_read_ends_the_node_with_the_reason(graph, tmp_path):
    from darkstore_sim import lifetime

    node, spin = graph
    _layout_publisher(node)
    stream = _stream(node, data_dir=str(tmp_path / 'missing'))
    try:
        assert spin(30, lambda: lifetime._stop.is_set())
        assert lifetime._exit_reason and 'missing' in lifetime._exit_reason[-1]
        assert not stream.queue and not stream.sent
    finally:
        lifetime._stop.clear()
        lifetime._exit_reason.clear()
