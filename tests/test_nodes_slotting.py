# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The slotting node over DDS: a latched layout for a late subscriber, services, errors."""

import time

import darkstore_msgs.msg as dmsg  # a broken build fails here, never skips
import darkstore_msgs.srv as dsrv  # a broken build fails here, never skips
from ros_harness import latched_qos  # noqa: E402

from darkstore_sim.messages import layout_from_msg  # noqa: E402


def call(client, srv_type, name, request, timeout=60.0, idempotent=True):
    return client.call(srv_type, name, request, timeout=timeout, idempotent=idempotent)


def test_late_subscriber_gets_the_latched_layout(nodes, ros_client, tmp_path):
    out = tmp_path / 'layout.json'
    nodes.start_node('darkstore_slotting', 'slotting_node', '-p', 'generate_orders:=600',
                     '-p', 'time_limit:=5.0', '-p', f'output_file:={out}')
    deadline = time.monotonic() + 90
    while not out.exists() and time.monotonic() < deadline:
        assert nodes.procs['slotting_node'].poll() is None, nodes.log('slotting_node')
        time.sleep(0.2)
    assert out.exists(), nodes.log('slotting_node')
    time.sleep(1.0)  # the layout was published before this subscriber existed
    got = ros_client.collect(dmsg.Layout, 'layout', latched_qos())
    assert ros_client.spin_until(lambda: bool(got), timeout=20), nodes.log('slotting_node')
    layout = layout_from_msg(got[0])
    assert len(layout.store.slots) == 88 and len(layout.assignment) == 88
    assert layout.method == 'route'
    from darkstore_sim.layout import load_layout

    assert got[0].layout_hash == load_layout(out).hash


def test_failures_are_reported_and_the_node_keeps_its_layout(nodes, ros_client, tmp_path):
    from darkstore_sim.env import default_layout

    good = default_layout().save(tmp_path / 'good.json')
    nodes.start_node('darkstore_slotting', 'slotting_node', '-p', f'layout_file:={good}')
    res = call(ros_client, dsrv.RecomputeLayout, 'recompute_layout',
               dsrv.RecomputeLayout.Request(data_dir=str(tmp_path / 'nowhere')))
    assert not res.success and 'nowhere' in res.message
    bad = tmp_path / 'bad.json'
    bad.write_text('{"schema": "darkstore.layout", "version": 99}')
    res = call(ros_client, dsrv.LoadLayout, 'load_layout', dsrv.LoadLayout.Request(path=str(bad)))
    assert not res.success and 'version' in res.message
    got = ros_client.collect(dmsg.Layout, 'layout', latched_qos())
    assert ros_client.spin_until(lambda: bool(got), timeout=20)
    from darkstore_sim.layout import load_layout

    assert got[-1].layout_hash == load_layout(good).hash == res.layout_hash
    assert nodes.procs['slotting_node'].poll() is None


def change_state(client, node, transition_id):
    from lifecycle_msgs.srv import ChangeState

    req = ChangeState.Request()
    req.transition.id = transition_id
    return call(client, ChangeState, f'/{node}/change_state', req, idempotent=False).success


def get_state(client, node):
    from lifecycle_msgs.srv import GetState

    return call(client, GetState, f'/{node}/get_state', GetState.Request()).current_state.label


def test_managed_slotting_node_transitions_and_stays_responsive_while_solving(
        nodes, ros_client, tmp_path):
    import darkstore_msgs.action as dact
    from lifecycle_msgs.msg import Transition
    from rclpy.action import ActionClient

    from darkstore_sim.env import default_layout

    good = default_layout().save(tmp_path / 'good.json')
    nodes.start_node('darkstore_slotting', 'slotting_node', '-p', f'layout_file:={good}',
                     '-p', 'autostart:=false', '-p', 'generate_orders:=3000',
                     '-p', 'time_limit:=6.0')
    got = ros_client.collect(dmsg.Layout, 'layout', latched_qos())
    assert get_state(ros_client, 'slotting_node') == 'unconfigured'
    assert change_state(ros_client, 'slotting_node', Transition.TRANSITION_CONFIGURE)
    assert get_state(ros_client, 'slotting_node') == 'inactive'
    ros_client.spin_until(lambda: False, timeout=1.0)
    assert not got  # inactive: nothing published yet
    assert change_state(ros_client, 'slotting_node', Transition.TRANSITION_ACTIVATE)
    assert ros_client.spin_until(lambda: bool(got), timeout=20)
    # A compute_layout goal solves for seconds; meanwhile the node answers at once.
    client = ActionClient(ros_client.node, dact.ComputeLayout, 'compute_layout')
    assert ros_client.wait_action_server(client, timeout=20)
    feedback = []
    fut = client.send_goal_async(dact.ComputeLayout.Goal(), feedback_callback=feedback.append)
    assert ros_client.spin_until(fut.done, timeout=20)
    result = fut.result().get_result_async()
    assert ros_client.spin_until(lambda: bool(feedback), timeout=20)
    assert get_state(ros_client, 'slotting_node') == 'active'
    res = call(ros_client, dsrv.LoadLayout, 'load_layout',
               dsrv.LoadLayout.Request(path=str(tmp_path / 'missing.json')))
    assert not res.success and not result.done()  # answered while the solve still runs
    assert ros_client.spin_until(result.done, timeout=120), nodes.log('slotting_node')
    assert result.result().result.success, result.result().result.message
    assert ros_client.spin_until(lambda: got[-1].method == 'route', timeout=20)
    assert change_state(ros_client, 'slotting_node', Transition.TRANSITION_DEACTIVATE)
    assert change_state(ros_client, 'slotting_node', Transition.TRANSITION_CLEANUP)
    assert get_state(ros_client, 'slotting_node') == 'unconfigured'
