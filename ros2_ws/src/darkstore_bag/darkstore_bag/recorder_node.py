# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The recorder node: every darkstore topic, raw CDR, into a rosbag2 MCAP bag.

Generic: subscriptions are raw (``raw=True``), no per-type code; a topic's type
comes from the graph (or from :data:`darkstore_sim.qos.TOPICS`). Topics are
discovered every ``discovery_period`` seconds, so nodes that start late, or
robots in namespaces below the recorder's (a fleet's ``robot_k/``), are recorded too;
another store's graph in a sibling namespace of the same domain is not. Chunks are flushed every
``flush_period`` seconds (:class:`darkstore_bag.bag.BagWriter`).

Shutdown: the recorder outlives the nodes it records. On SIGINT/SIGTERM/SIGHUP
(``ros2 launch`` signals every node at once) it keeps recording until no other
node publishes on any recorded topic, or ``shutdown_grace`` seconds pass (a
second signal cuts the wait short), so the final statuses a picker sends on
its way out are in the bag. Then the bag is closed and ``metadata.yaml``
written. Received counts per topic are published on ``diagnostics`` and
logged at the end.
"""

from __future__ import annotations

import importlib
from pathlib import Path
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from darkstore_bag.bag import BagWriter, offered_qos, typestore
from darkstore_sim.lifetime import run_node, spin_until
from darkstore_sim.messages import diagnostics
from darkstore_sim.params import read_only
from darkstore_sim.qos import (
    COMMANDS,
    DIAGNOSTICS,
    DIAGNOSTICS_TOPIC,
    in_namespace,
    profile_of,
    recording_qos,
    TOPICS,
)

RECORDABLE_PACKAGES = ('darkstore_msgs', 'std_msgs', 'geometry_msgs', 'nav_msgs',
                       'visualization_msgs', 'diagnostic_msgs', 'rosgraph_msgs')


def default_bag_path(namespace: str = '/') -> str:
    """Return ``bags/darkstore_[<namespace>_]<date>_<time>``, made unique if it exists.

    Two recorders started in the same second (two stores' launches) get two bags.
    """
    ns = namespace.strip('/').replace('/', '_')
    base = time.strftime(f'bags/darkstore_{ns + "_" if ns else ""}%Y%m%d_%H%M%S')
    path, k = base, 1
    while Path(path).exists():
        k += 1
        path = f'{base}_{k}'
    return path


def open_default_bag(namespace: str = '/', tries: int = 100) -> BagWriter:
    """Return a :class:`BagWriter` on a fresh :func:`default_bag_path`.

    The path is checked, then created; a recorder that another one beats to the same
    path between the two (two stores' launches in the same second) takes the next name
    instead of failing.
    """
    for _ in range(int(tries)):
        try:
            return BagWriter(default_bag_path(namespace))
        except FileExistsError:
            continue
    raise FileExistsError(f'no free bag path after {tries} tries under bags/: give bag_path')


def message_class(msgtype: str) -> Any:
    """Import the Python class of ``pkg/msg/Type``."""
    pkg, kind, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


def bag_qos(profile: QoSProfile):
    """Return the bag's record of an rclpy QoS profile."""
    return offered_qos(profile.reliability == ReliabilityPolicy.RELIABLE,
                       profile.durability == DurabilityPolicy.TRANSIENT_LOCAL,
                       max(1, int(profile.depth)))


class RecorderNode(Node):
    """Subscribes raw to every matching topic and writes the bag."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters, open the bag; ``kwargs`` go to ``Node`` (tests)."""
        super().__init__('recorder_node', **kwargs)
        p = self.declare_parameter
        p('bag_path', '', read_only("bag folder to create; '' = bags/darkstore_<date>_<time>"))
        p('topics', [''], read_only(
            "topic names (relative or absolute) to record; [''] = every topic "
            "whose base name is a darkstore topic, in the recorder's namespace and below "
            '(a fleet: robot_k/...), plus the absolute /clock and /diagnostics'))
        p('discovery_period', 0.5, read_only('seconds between scans'))
        p('flush_period', 1.0, read_only(
            'seconds between chunk flushes (the most a crash can lose)'))
        p('shutdown_grace', 10.0, read_only(
            'on a stop signal, seconds to go on recording while other nodes '
            'still publish on recorded topics (their last messages reach the bag)'))
        path = self.get_parameter('bag_path').value
        wanted = [t for t in self.get_parameter('topics').value if t]
        self.wanted = {self.resolve_topic_name(t) for t in wanted}
        typestore()  # fail now, clearly, if the message definitions are missing
        self.bag = BagWriter(path) if path else open_default_bag(self.get_namespace())
        self.subs: dict[str, Any] = {}
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS)
        self.create_timer(float(self.get_parameter('discovery_period').value), self.discover)
        self.create_timer(float(self.get_parameter('flush_period').value), self.flush)
        # Known topics at once, so nothing published before the first scan is missed.
        for name, (msgtype, _) in TOPICS.items():
            topic = self.resolve_topic_name(name)
            if not self.wanted or topic in self.wanted:
                self.subscribe(topic, msgtype)
        self.discover()
        self.get_logger().info(f'recording to {self.bag.path}')

    def matches(self, topic: str, msgtype: str) -> bool:
        """Return whether a discovered topic is to be recorded."""
        if msgtype.split('/')[0] not in RECORDABLE_PACKAGES:
            return False
        if self.wanted:
            return topic in self.wanted
        if profile_of(topic) is None or topic == '/rosout':
            return False
        # another store's graph in the same domain is not this run's (its ids would merge)
        return in_namespace(topic, self.get_namespace())

    def discover(self) -> None:
        """Subscribe to new matching topics."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subs or not types:
                continue
            if self.matches(topic, types[0]):
                self.subscribe(topic, types[0])

    def subscribe(self, topic: str, msgtype: str) -> None:
        """Record ``topic`` from now on."""
        if topic in self.subs:
            return
        profile = profile_of(topic)
        if profile is None:  # not one of ours: record what its publishers offer
            offered = [i.qos_profile for i in self.get_publishers_info_by_topic(topic)]
            profile = offered[0] if offered else COMMANDS
        try:
            cls = message_class(msgtype)
            self.bag.add_topic(topic, msgtype, bag_qos(profile))
        except (ImportError, AttributeError, KeyError, ValueError) as exc:
            self.get_logger().warning(f'cannot record {topic} ({msgtype}): {exc}')
            self.subs[topic] = None
            return
        qos = recording_qos(profile)
        self.subs[topic] = self.create_subscription(
            cls, topic, lambda data, t=topic: self.on_message(t, data), qos, raw=True)
        self.get_logger().debug(f'recording {topic} [{msgtype}]')

    def on_message(self, topic: str, data: bytes) -> None:
        """Append one raw message, stamped with the receive time."""
        self.bag.write(topic, self.get_clock().now().nanoseconds, data)

    def flush(self) -> None:
        """Flush the pending chunk; publish the counts."""
        self.bag.flush()
        self.diag_pub.publish(diagnostics(
            f'{self.get_fully_qualified_name()}: bag', 'darkstore_recorder', True,
            str(self.bag.path), self.bag.counts, self.get_clock().now().to_msg()))

    def other_publishers(self) -> int:
        """Return how many publishers of other nodes the recorded topics still have."""
        me = (self.get_name(), self.get_namespace())
        return sum(1 for topic in self.subs for info in self.get_publishers_info_by_topic(topic)
                   if (info.node_name, info.node_namespace) != me)

    def close(self) -> None:
        """Drain until the recorded nodes are gone (or the grace ends), then close the bag."""
        grace = float(self.get_parameter('shutdown_grace').value)
        before = sum(self.bag.counts.values())
        gone = spin_until(self, lambda: self.other_publishers() == 0, grace, hurry_after=1)
        self.get_logger().info(
            f'drained {sum(self.bag.counts.values()) - before} messages after the stop signal '
            f'({"every recorded node is gone" if gone else f"grace of {grace:.1f} s ended"})')
        self.bag.close()
        self.get_logger().info(f'bag {self.bag.path} closed: {self.bag.counts}')


def main(args: list[str] | None = None) -> None:
    """Record until SIGINT/SIGTERM, then close the bag cleanly."""
    run_node(RecorderNode, args, on_stop=RecorderNode.close)


if __name__ == '__main__':
    main()
