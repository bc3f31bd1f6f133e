# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""QoS profiles of the darkstore graph, one home for both ends of every topic."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

LATCHED = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Layout, map and markers: a late subscriber still gets the last message."""

QUEUE_DEPTH = 10000
"""Writer and reader history of the command topics. A reliable KEEP_LAST writer drops
its oldest unacknowledged sample when the history is full, so the depth bounds the
burst a slow reader (the recorder) can absorb without loss."""

COMMANDS = QoSProfile(depth=QUEUE_DEPTH, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)
"""Pick-lists, statuses, moves and robot states: reliable, deep enough for bursts."""

STATUS = QoSProfile(depth=QUEUE_DEPTH, history=HistoryPolicy.KEEP_LAST,
                    reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Pick-list statuses: the last QUEUE_DEPTH stay available, so a client (or a recorder)
that connects late, or while a restarted picker resumes its work, still gets them."""

VISUAL = QoSProfile(depth=5, history=HistoryPolicy.KEEP_LAST,
                    reliability=ReliabilityPolicy.BEST_EFFORT,
                    durability=DurabilityPolicy.VOLATILE)
"""Poses and paths for RViz/Foxglove: sensor-like (REP 2003), best effort and shallow; a
late or lost sample is replaced by the next one. A reliable reader does not match it."""

FLEET = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                   reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""``fleet_state``: every tick; the dispatcher reads idle robots from it, so reliable, but
shallow: only the latest tick matters."""

DIAGNOSTICS = QoSProfile(depth=100, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
"""``/diagnostics``: the diagnostic_aggregator convention (absolute name, reliable)."""

CLOCK = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                   reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
"""``/clock`` from the sim node (``publish_clock``): what rclpy's time source reads."""

DIAGNOSTICS_TOPIC = '/diagnostics'
"""Absolute on purpose: one aggregator reads every node's status whatever its namespace."""

PATH_LENGTH = 200
"""Poses in a ``path`` message at most: the recent trail, not the whole history."""

RECORDER_DEPTH = 20000
"""Reader queue of the recorder's subscriptions: a burst waits here, it is not dropped."""


def recording_qos(profile: QoSProfile) -> QoSProfile:
    """Return ``profile`` with the recorder's deep reader queue (same durability)."""
    return QoSProfile(depth=RECORDER_DEPTH, history=HistoryPolicy.KEEP_LAST,
                      reliability=profile.reliability, durability=profile.durability)

TOPICS = {
    'layout': ('darkstore_msgs/msg/Layout', LATCHED),
    'map': ('nav_msgs/msg/OccupancyGrid', LATCHED),
    'markers': ('visualization_msgs/msg/MarkerArray', LATCHED),
    'pick_list': ('darkstore_msgs/msg/PickList', COMMANDS),
    'pick_list_status': ('darkstore_msgs/msg/PickListStatus', STATUS),
    'move': ('darkstore_msgs/msg/Move', COMMANDS),
    'robot_state': ('darkstore_msgs/msg/RobotState', COMMANDS),
    'pose': ('geometry_msgs/msg/PoseStamped', VISUAL),
    'path': ('nav_msgs/msg/Path', VISUAL),
    'fleet_state': ('darkstore_msgs/msg/FleetState', FLEET),
    'e_stop': ('std_msgs/msg/Bool', LATCHED),
    '/clock': ('rosgraph_msgs/msg/Clock', CLOCK),
    DIAGNOSTICS_TOPIC: ('diagnostic_msgs/msg/DiagnosticArray', DIAGNOSTICS),
}
"""Every darkstore topic (relative name, or absolute where the convention says so) with
its type and QoS: the README table's source."""


ABSOLUTE_TOPICS = frozenset(t for t in TOPICS if t.startswith('/'))
"""The absolute topics of the table (clock, diagnostics): one per domain, any namespace's."""


def in_namespace(topic: str, namespace: str) -> bool:
    """Return whether a node in ``namespace`` takes ``topic`` as its own store's.

    Its namespace and below (a fleet's ``robot_k/``), and the absolute topics; at the root,
    every topic. Another store's graph in a sibling namespace of the same domain is not
    (its ids would merge with this one's): the recorder's and the console's rule.
    """
    scope = namespace.rstrip('/')
    return not scope or topic.startswith(scope + '/') or topic in ABSOLUTE_TOPICS


def profile_of(topic: str) -> QoSProfile | None:
    """Return the QoS of a darkstore topic given its full name in any namespace, or None."""
    if topic in TOPICS:
        return TOPICS[topic][1]
    base = topic.rsplit('/', 1)[-1]
    entry = TOPICS.get(base)
    return entry[1] if entry is not None else None


PICK_LIST_READERS = ('picker_node', 'fleet_dispatcher_node')
"""The nodes that take pick-lists: a single robot's picker, or a fleet's dispatcher."""


def readers_ready(node, publisher, topic: str, need: str | tuple[str, ...] = PICK_LIST_READERS
                  ) -> bool:
    """Return whether every discovered reader of ``topic`` is matched, ``need`` among them.

    ``ros2 topic pub --once`` publishes as soon as *one* reader matched; on a
    volatile topic with two readers (the picker and the recorder) that one can
    be the recorder, and the other never gets the message. Publishing only
    once this holds loses nothing: every reader the graph has discovered is
    matched, and a node named ``need`` (or one of the names) is one of them.
    """
    names = (need,) if isinstance(need, str) else tuple(need)
    infos = node.get_subscriptions_info_by_topic(node.resolve_topic_name(topic))
    if not any(info.node_name in names for info in infos):
        return False
    return publisher.get_subscription_count() >= len(infos)
