# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The lifecycle manager brings a node up although DDS loses some of its replies.

Fast DDS drops a service reply when the server's reply writer has not matched the
client yet ("failed to send response (timeout)"); CI saw a whole bring-up wait out
``transition_timeout`` on one lost ``get_state`` reply. Here a stand-in managed node
(plain ``get_state``/``change_state`` services) loses the replies it is told to lose:
its callback raises, so the executor never sends them.
"""

import time

import pytest
from ros_harness import LostReplyError


@pytest.fixture
def manager_and_node(ros_domain):
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from darkstore_sim.lifecycle_manager import LifecycleManager

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    node = StandIn(context)
    manager = LifecycleManager(context=context, parameter_overrides=[
        Parameter('node_names', value=['stand_in']),
        Parameter('transition_timeout', value=60.0)])
    executor = SingleThreadedExecutor(context=context)
    for n in (node.node, manager):
        executor.add_node(n)

    def spin(seconds, until):
        end = time.monotonic() + seconds
        while time.monotonic() < end and not until():
            try:
                executor.spin_once(timeout_sec=0.02)
            except LostReplyError:
                pass
        return until()

    try:
        yield manager, node, spin
    finally:
        executor.shutdown()
        manager.destroy_node()
        node.node.destroy_node()
        context.try_shutdown()


class StandIn:
    """A managed node's two lifecycle services, losing the replies listed in ``lose``."""

    def __init__(self, context) -> None:
        from lifecycle_msgs.srv import ChangeState, GetState
        import rclpy

        self.node = rclpy.create_node('stand_in', context=context)
        self.state = 'unconfigured'
        self.lose: dict[str, int] = {'get_state': 0, 'change_state': 0}
        self.calls: dict[str, int] = {'get_state': 0, 'change_state': 0}
        self.node.create_service(GetState, 'stand_in/get_state', self.on_get)
        self.node.create_service(ChangeState, 'stand_in/change_state', self.on_change)

    def _maybe_lose(self, kind: str) -> None:
        self.calls[kind] += 1
        if self.lose[kind] > 0:
            self.lose[kind] -= 1
            raise LostReplyError(kind)

    def on_get(self, req, res):
        self._maybe_lose('get_state')
        res.current_state.label = self.state
        return res

    def on_change(self, req, res):
        from lifecycle_msgs.msg import Transition

        target = {Transition.TRANSITION_CONFIGURE: 'inactive',
                  Transition.TRANSITION_ACTIVATE: 'active'}.get(req.transition.id)
        self.state = target or self.state
        self._maybe_lose('change_state')  # the transition happened; its reply is lost
        res.success = target is not None
        return res


def test_a_lost_get_state_reply_is_asked_again_not_waited_out(manager_and_node):
    manager, node, spin = manager_and_node
    node.lose['get_state'] = 2
    t0 = time.monotonic()
    assert spin(30, lambda: manager.status == 'all active'), manager.status
    # Two lost replies cost two re-sends (2 s each), not the 60 s transition timeout.
    assert time.monotonic() - t0 < 20
    assert node.state == 'active' and node.lose['get_state'] == 0
    assert node.calls['change_state'] == 2  # configure and activate, each asked once


def test_a_lost_change_state_reply_is_read_back_from_get_state(manager_and_node):
    manager, node, spin = manager_and_node
    node.lose['change_state'] = 2  # configure and activate both happen, neither answers
    assert spin(60, lambda: manager.status == 'all active'), manager.status
    assert node.state == 'active' and manager.ok
    assert node.calls['change_state'] == 2  # a transition is never asked twice
