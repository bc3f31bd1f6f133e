# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A small rclpy client of the picker: publish a pick-list, follow its statuses."""

from __future__ import annotations

import time

from darkstore_msgs.msg import PickList, PickListStatus
import rclpy
from rclpy.executors import SingleThreadedExecutor

from darkstore_sim.qos import COMMANDS, readers_ready, STATUS

STATE_NAMES = {v: k[len('STATE_'):] for k, v in vars(PickListStatus).items()
               if k.startswith('STATE_')}
ERROR_NAMES = {v: k[len('ERROR_'):] for k, v in vars(PickListStatus).items()
               if k.startswith('ERROR_')}
FINAL_STATES = (PickListStatus.STATE_REJECTED, PickListStatus.STATE_COMPLETED,
                PickListStatus.STATE_FAILED, PickListStatus.STATE_CANCELLED)


def describe(st: PickListStatus) -> str:
    """Return one line for a status."""
    text = f'{st.pick_list_id}: {STATE_NAMES.get(st.state, st.state)}'
    if st.error_code:
        text += f' [{ERROR_NAMES.get(st.error_code, st.error_code)}] {st.reason}'
    if st.state in (PickListStatus.STATE_COMPLETED, PickListStatus.STATE_FAILED):
        text += (f' steps={st.steps} optimal={st.optimal_steps} collisions={st.collisions} '
                 f'picks={st.picks_done}/{st.picks_total} '
                 f'elapsed={st.elapsed.sec + st.elapsed.nanosec * 1e-9:.2f}s')
    return text


class PickClient:
    """Publishes on ``pick_list`` and listens on ``pick_list_status`` (in ``namespace``)."""

    def __init__(self, namespace: str = '') -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('darkstore_pick', namespace=namespace or None,
                                      context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.pub = self.node.create_publisher(PickList, 'pick_list', COMMANDS)
        self.statuses: list[PickListStatus] = []
        self.node.create_subscription(PickListStatus, 'pick_list_status',
                                      self.statuses.append, STATUS)

    def spin_for(self, seconds: float, until=lambda: False) -> bool:
        """Spin up to ``seconds`` or until ``until()``; return ``until()``."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline and not until():
            self.executor.spin_once(timeout_sec=0.05)
        return until()

    def pick(self, pick_id: str, skus: list[int], priority: int = 1, timeout: float = 60.0,
             echo: bool = False) -> PickListStatus | None:
        """Publish one pick-list once the picker and every other reader listen.

        Returns its final status, or None when none came within ``timeout``.
        """
        if not self.spin_for(min(timeout, 15.0),
                             lambda: readers_ready(self.node, self.pub, 'pick_list')):
            return None
        self.spin_for(0.3)  # let our status subscription match as well
        self.pub.publish(PickList(id=pick_id, skus=skus, priority=priority))
        seen = 0
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
            mine = [s for s in self.statuses if s.pick_list_id == pick_id]
            for st in mine[seen:]:
                if echo:
                    print(describe(st), flush=True)
            seen = len(mine)
            if mine and mine[-1].state in FINAL_STATES:
                return mine[-1]
        return None

    def close(self) -> None:
        """Destroy the node and its context."""
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()
