# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The lifecycle manager: brings the managed darkstore nodes up in order (nav2's pattern).

Parameters: ``node_names`` (in bring-up order; default slotting, sim, picker),
``transition_timeout`` (seconds per transition: configuring the slotting node
may solve for a while). For each node it waits for ``<node>/change_state``,
configures it, then activates every node in the same order. It publishes its
progress on ``/diagnostics`` (``<name>: lifecycle``: OK once all are active).
On a stop signal it deactivates the nodes in reverse order (best effort: a
node that is already gone is skipped). A node that fails a transition is
reported (ERROR, with the node and transition) and the bring-up stops there.

Names are relative, so the manager of a namespaced graph manages that graph.
"""

from __future__ import annotations

import time

from diagnostic_msgs.msg import DiagnosticArray
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.node import Node
from rclpy.task import Future

from darkstore_sim.lifetime import run_node, spin_until
from darkstore_sim.messages import diagnostics
from darkstore_sim.params import read_only
from darkstore_sim.qos import DIAGNOSTICS, DIAGNOSTICS_TOPIC

SETTLE_S = 0.5
"""Seconds between a service's discovery and the first request to it."""
GET_STATE_ATTEMPT_S = 2.0
"""A ``get_state`` query without an answer is sent again after this many seconds: one
lost reply once held a bring-up for the whole ``transition_timeout`` (120 s)."""

UP = (('configure', Transition.TRANSITION_CONFIGURE, 'inactive'),
      ('activate', Transition.TRANSITION_ACTIVATE, 'active'))


class LifecycleManager(Node):
    """Drives configure/activate of the managed nodes; deactivates them on the way out."""

    def __init__(self, **kwargs) -> None:
        super().__init__('lifecycle_manager', **kwargs)
        self.declare_parameter('node_names', ['slotting_node', 'sim_node', 'picker_node'],
                               read_only('managed nodes in bring-up order'))
        self.declare_parameter('transition_timeout', 120.0, read_only(
            'seconds to wait for one transition', float_range=(0.1, 3600.0)))
        self.names = [str(n) for n in self.get_parameter('node_names').value if n]
        self.timeout = float(self.get_parameter('transition_timeout').value)
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS)
        self.change = {n: self.create_client(ChangeState, f'{n}/change_state')
                       for n in self.names}
        self.get = {n: self.create_client(GetState, f'{n}/get_state') for n in self.names}
        self.status, self.ok = 'starting', True
        self.create_timer(1.0, self.publish_diagnostics)
        self._once = self.create_timer(0.0, self.start_bring_up)

    def start_bring_up(self) -> None:
        """Run :meth:`bring_up` as an executor task (it awaits service answers)."""
        self.destroy_timer(self._once)
        self.executor.create_task(self.bring_up)

    def publish_diagnostics(self) -> None:
        """Publish the bring-up's progress."""
        self.diag_pub.publish(diagnostics(
            f'{self.get_fully_qualified_name()}: lifecycle', 'darkstore_lifecycle', self.ok,
            self.status, {'nodes': ','.join(self.names)}, self.get_clock().now().to_msg()))

    async def _call(self, client, request, timeout: float, attempt: float | None = None):
        """Await a service answer; None when the service is missing or silent.

        ``service_is_ready`` turns true once this client's request writer matched the
        server; the server's reply writer may match this client a moment later, and a
        request answered in that gap is lost ("failed to send response"). So the first
        request waits :data:`SETTLE_S` after discovery. An idempotent query passes
        ``attempt``: it is re-sent every ``attempt`` seconds until ``timeout``.
        """
        deadline = time.monotonic() + timeout
        if not client.service_is_ready():
            while not client.service_is_ready():
                if time.monotonic() > deadline:
                    return None
                await self._sleep(0.1)
            await self._sleep(SETTLE_S)
        while True:
            fut = client.call_async(request)
            resend = time.monotonic() + (attempt if attempt is not None else timeout)
            while not fut.done():
                if time.monotonic() > deadline:
                    client.remove_pending_request(fut)
                    return None
                if time.monotonic() > resend:
                    client.remove_pending_request(fut)
                    break
                await self._sleep(0.05)
            else:
                return fut.result()

    async def _sleep(self, seconds: float) -> None:
        done = Future()

        def fire() -> None:
            timer.cancel()
            self.destroy_timer(timer)
            done.set_result(True)

        timer = self.create_timer(seconds, fire)
        await done

    async def state_of(self, name: str) -> str:
        """Return a node's lifecycle state label ('' if it does not answer)."""
        res = await self._call(self.get[name], GetState.Request(), self.timeout,
                               attempt=GET_STATE_ATTEMPT_S)
        return res.current_state.label if res is not None else ''

    async def _transition(self, name: str, transition: int, target: str):
        """Request a transition; if its answer is lost, the node's state tells the outcome.

        DDS can drop a service response when the reply reader was not matched yet
        ("failed to send response"); a transition is not idempotent, so instead of
        asking twice the manager asks the node where it is now, and asks for the
        transition again only if the node is still where it was.
        """
        deadline = time.monotonic() + self.timeout
        before = await self.state_of(name)
        while time.monotonic() < deadline:
            req = ChangeState.Request()
            req.transition.id = transition
            res = await self._call(self.change[name], req,
                                   min(10.0, max(0.1, deadline - time.monotonic())))
            if res is not None:
                return res
            while time.monotonic() < deadline:
                state = await self.state_of(name)
                if state == target:
                    return ChangeState.Response(success=True)
                if state in ('configuring', 'activating', ''):
                    await self._sleep(0.5)  # still at it, or not answering yet
                    continue
                if state == before:
                    break  # the request never arrived: ask again
                return ChangeState.Response(success=False)
        return None

    async def bring_up(self) -> None:
        """Configure every node, then activate every node, in order."""
        for verb, transition, target in UP:
            for name in self.names:
                state = await self.state_of(name)
                if state == target or (verb == 'configure' and state == 'active'):
                    continue
                self.status = f'{verb} {name}'
                res = await self._transition(name, transition, target)
                if res is None or not res.success:
                    self.ok = False
                    self.status = (f'{verb} {name} failed '
                                   f'({"no answer" if res is None else "refused"})')
                    self.get_logger().error(self.status)
                    self.publish_diagnostics()
                    return
                self.get_logger().info(f'{name}: {target}')
        self.status = 'all active'
        self.get_logger().info(f'managed nodes active: {", ".join(self.names)}')
        self.publish_diagnostics()

    def shutdown(self) -> None:
        """Deactivate the nodes in reverse order (skip those already gone)."""
        for name in reversed(self.names):
            client = self.change[name]
            if not client.service_is_ready():
                continue
            req = ChangeState.Request()
            req.transition.id = Transition.TRANSITION_DEACTIVATE
            fut = client.call_async(req)
            spin_until(self, fut.done, 2.0)


def main(args: list[str] | None = None) -> None:
    """Run the manager until shutdown."""
    run_node(LifecycleManager, args, on_stop=LifecycleManager.shutdown)


if __name__ == '__main__':
    main()
