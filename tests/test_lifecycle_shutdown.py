# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""`ros2 lifecycle set NODE shutdown` ends the work of a managed node, not only its state."""

import time

import pytest


@pytest.fixture
def context(ros_domain):
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=ros_domain)
    yield ctx
    ctx.try_shutdown()


def test_a_shut_down_fleet_sim_stops_ticking_and_refuses_tours(context, tmp_path):
    from darkstore_msgs.srv import StartTask
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.parameter import Parameter

    from darkstore_sim.env import default_layout
    from darkstore_sim.fleet_sim_node import FleetSimNode
    from darkstore_sim.messages import refused_as_inactive

    layout = default_layout()
    node = FleetSimNode(context=context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('robot_count', value=2),
        Parameter('tick_period', value=0.02),
        Parameter('layout_file', value=str(layout.save(tmp_path / 'layout.json')))])
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)

    def spin(seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
    try:
        assert node.trigger_configure() == R.SUCCESS and node.trigger_activate() == R.SUCCESS
        spin(0.3)
        assert node.twin.tick_count > 0
        assert node.trigger_shutdown() == R.SUCCESS
        ticks = node.twin.tick_count
        spin(0.5)
        assert node.twin.tick_count == ticks, 'the finalized fleet sim kept ticking'
        # no fleet_state publisher is left, so a dispatcher stops waiting for an activate
        assert node.count_publishers('fleet_state') == 0
        res = node.on_start_task(0, StartTask.Request(
            pick_list_id='late', skus=sorted(layout.sku_slots)[:2]), StartTask.Response())
        assert not res.success and 'shut down' in res.message
        assert not refused_as_inactive(res.message)     # not worth a retry
    finally:
        executor.shutdown()
        node.destroy_node()


def test_a_shut_down_picker_ends_every_open_pick_list_with_shutdown(context, tmp_path):
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.parameter import Parameter

    from darkstore_picker.picker_node import PickerNode
    from darkstore_sim.env import default_layout

    layout = default_layout()
    node = PickerNode(context=context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('policy', value='optimal'),
        Parameter('journal_file', value='none'),
        Parameter('layout_file', value=str(layout.save(tmp_path / 'layout.json')))])
    seen = []
    publish = node.status_pub.publish
    node.status_pub.publish = lambda msg: (seen.append(msg), publish(msg))
    try:
        assert node.trigger_configure() == R.SUCCESS and node.trigger_activate() == R.SUCCESS
        skus = sorted(layout.sku_slots)
        for k in range(3):   # no sim: all three wait in the queue
            node.on_pick_list(PickList(id=f'q-{k}', skus=skus[2 * k:2 * k + 2]))
        assert node.core.open_ids == {'q-0', 'q-1', 'q-2'}
        assert node.trigger_shutdown() == R.SUCCESS
        finals = {m.pick_list_id: (m.state, m.error_code) for m in seen
                  if m.state == S.STATE_FAILED}
        assert finals == {f'q-{k}': (S.STATE_FAILED, S.ERROR_SHUTDOWN) for k in range(3)}
        assert node.core.open_ids == set()
        node.on_pick_list(PickList(id='after', skus=skus[:1]))
        assert seen[-1].pick_list_id == 'after' and seen[-1].state == S.STATE_REJECTED
    finally:
        node.destroy_node()
