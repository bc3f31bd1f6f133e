# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The order-stream driver: feeds pick-lists from held-out orders at a given rate.

Waits for the latched ``layout``, reads the transaction log (generated data
when ``data_dir`` is empty, same generator and seed as the slotting node),
and publishes ``count`` pick-lists on ``pick_list`` at ``rate`` per second,
each the stored SKUs of one user's last order (see
:func:`darkstore_slotting.stream.held_out_pick_lists`). It follows
``pick_list_status`` and, with ``exit_when_done``, exits once every pick-list
has its final status (or ``final_timeout`` passed), logging the tally. It sends
to a single robot's picker or a fleet's dispatcher, whichever the graph has
(``picker_node_name`` names one to wait for). ``rate`` is on the node clock (sim
time with ``use_sim_time``); ``final_timeout`` is on the wall clock, so that a stream
ends even if the sim clock stops. A transaction log it cannot
read ends the process with the reason (exit status 1).
"""

from __future__ import annotations

from collections import Counter
import tempfile
import time

from darkstore_msgs.msg import Layout as LayoutMsg
from darkstore_msgs.msg import PickList, PickListStatus
from rclpy.node import Node

from darkstore_sim.lifetime import end_node, run_node
from darkstore_sim.params import read_only
from darkstore_sim.qos import COMMANDS, LATCHED, PICK_LIST_READERS, readers_ready, STATUS
from darkstore_slotting.generator import generate_instacart, GeneratorConfig
from darkstore_slotting.stream import held_out_pick_lists
from darkstore_slotting.transactions import load_transactions

FINAL = (PickListStatus.STATE_REJECTED, PickListStatus.STATE_COMPLETED,
         PickListStatus.STATE_FAILED, PickListStatus.STATE_CANCELLED)


class OrderStreamNode(Node):
    """Publishes pick-lists from orders and tallies their final statuses."""

    def __init__(self, **kwargs) -> None:
        """Declare the parameters and interfaces; ``kwargs`` go to ``Node`` (tests)."""
        super().__init__('order_stream_node', **kwargs)
        p = self.declare_parameter
        p('data_dir', '', read_only("transaction log; '' = generated"))
        p('format', 'instacart', read_only("'instacart' or 'csv'"))
        p('generate_orders', 5000, read_only(
            'orders of the generated data (match the slotting node)'))
        p('generate_seed', 0, read_only('seed of the generated data (match the slotting node)'))
        p('count', 20, read_only('pick-lists to send; 0 = all orders'))
        p('rate', 2.0, read_only('pick-lists per second'))
        p('max_items', 10, read_only('SKUs per pick-list at most'))
        p('seed', 1, read_only('seed of the order sampling'))
        p('id_prefix', 'order', read_only('pick-list id prefix'))
        p('picker_node_name', '', read_only(
            'send only once this node and every other discovered reader of pick_list (the '
            "recorder) are matched; '' = a picker_node or a fleet_dispatcher_node"))
        p('min_subscribers', 1, read_only(
            'and at least this many readers matched (2 with a recorder that '
            'must see every pick-list)'))
        p('exit_when_done', True, read_only('exit once every sent pick-list has a final status'))
        p('final_timeout', 120.0, read_only(
            'seconds after the last send to wait for final statuses'))
        self.pub = self.create_publisher(PickList, 'pick_list', COMMANDS)
        self.create_subscription(PickListStatus, 'pick_list_status', self.on_status, STATUS)
        self.create_subscription(LayoutMsg, 'layout', self.on_layout, LATCHED)
        self.queue: list[list[int]] = []
        self.sent: dict[str, list[int]] = {}
        self.final: dict[str, PickListStatus] = {}
        self.layout_hash = ''
        self.last_send = 0.0
        self.last_send_wall = 0.0   # time.monotonic() of the last send (final_timeout)
        self.done = False
        rate = float(self.get_parameter('rate').value)
        self.period = 1.0 / rate if rate > 0 else 0.0
        self.create_timer(max(0.01, min(self.period or 0.01, 0.05)), self.tick)

    def value(self, name: str):
        """Return a parameter value."""
        return self.get_parameter(name).value

    def now(self) -> float:
        """Seconds on the node clock (sim time with ``use_sim_time``)."""
        return self.get_clock().now().nanoseconds * 1e-9

    def on_layout(self, msg: LayoutMsg) -> None:
        """Build the stream from the orders once a layout is known."""
        if self.layout_hash:
            return
        self.layout_hash = msg.layout_hash
        stored = {s.sku for s in msg.slots if s.sku >= 0}
        data = self.value('data_dir')
        if data:
            try:
                tx = load_transactions(data, self.value('format'))
            except (OSError, ValueError) as exc:  # TransactionError is a ValueError
                self.get_logger().error(f'cannot read data_dir {data!r}: {exc}')
                end_node(f'order_stream_node: data_dir {data!r}: {exc}')
                return
        else:
            with tempfile.TemporaryDirectory(prefix='darkstore_stream_') as tmp:
                generate_instacart(tmp, GeneratorConfig(
                    n_orders=int(self.value('generate_orders')),
                    seed=int(self.value('generate_seed'))))
                tx = load_transactions(tmp, 'instacart')
        self.queue = held_out_pick_lists(tx, stored, int(self.value('max_items')),
                                         int(self.value('count')), int(self.value('seed')))
        self.get_logger().info(f'streaming {len(self.queue)} pick-lists from held-out orders '
                               f'of {data or "generated data"}')

    def on_status(self, msg: PickListStatus) -> None:
        """Record final statuses of our pick-lists."""
        if msg.pick_list_id in self.sent and msg.state in FINAL:
            self.final.setdefault(msg.pick_list_id, msg)

    def tick(self) -> None:
        """Send the next pick-list when due; finish when all are final."""
        now = self.now()
        need = str(self.value('picker_node_name')) or PICK_LIST_READERS
        ready = (readers_ready(self, self.pub, 'pick_list', need)
                 and self.pub.get_subscription_count() >= int(self.value('min_subscribers')))
        if self.queue and ready and (
                now - self.last_send >= self.period):
            pid = f'{self.value("id_prefix")}-{len(self.sent) + 1:05d}'
            skus = self.queue.pop(0)
            self.pub.publish(PickList(id=pid, skus=skus, priority=PickList.PRIORITY_NORMAL))
            self.sent[pid] = skus
            self.last_send = now
            self.last_send_wall = time.monotonic()
        if self.layout_hash and not self.queue and self.sent and not self.done:
            all_final = len(self.final) == len(self.sent)
            waited = time.monotonic() - self.last_send_wall
            if all_final or waited > float(self.value('final_timeout')):
                self.done = True
                tally = Counter(st.state for st in self.final.values())
                names = {v: k[6:] for k, v in vars(PickListStatus).items()
                         if k.startswith('STATE_')}
                self.get_logger().info(
                    f'stream done: sent {len(self.sent)}, final '
                    f'{ {names[k]: v for k, v in tally.items()} }, '
                    f'without final status {len(self.sent) - len(self.final)}')
                if self.value('exit_when_done'):
                    end_node()


def main(args: list[str] | None = None) -> None:
    """Run the stream; exit when done (``exit_when_done``) or on a stop signal."""
    run_node(OrderStreamNode, args)


if __name__ == '__main__':
    main()
