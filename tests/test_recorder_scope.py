# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The recorder records its own graph: its namespace and below, plus /clock and /diagnostics."""

import time


def test_a_namespaced_recorder_leaves_out_a_sibling_stores_topics(ros_domain, tmp_path,
                                                                  monkeypatch):
    # two stores in one domain (namespace:=store1, namespace:=store2): each bag got the
    # other's statuses, and analysis merged pick-lists of equal ids
    from darkstore_msgs.msg import PickListStatus
    import rclpy
    from rclpy.parameter import Parameter
    from rosgraph_msgs.msg import Clock

    from darkstore_bag.recorder_node import default_bag_path, RecorderNode
    from darkstore_sim.qos import CLOCK, STATUS

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    rec = RecorderNode(context=context, namespace='/store1', parameter_overrides=[
        Parameter('bag_path', value=str(tmp_path / 'bag'))])
    other = rclpy.create_node('other', context=context)
    pubs = [other.create_publisher(PickListStatus, t, STATUS) for t in (
        '/store2/pick_list_status', '/store1/robot_0/pick_list_status',
        '/store1x/pick_list_status')]
    pubs.append(other.create_publisher(Clock, '/clock', CLOCK))
    try:
        # the recorder has seen every topic of the graph before the checks (a topic not
        # discovered yet would pass the "not recorded" checks for nothing)
        want = {'/store2/pick_list_status', '/store1/robot_0/pick_list_status',
                '/store1x/pick_list_status', '/clock'}
        end = time.monotonic() + 10
        while time.monotonic() < end and not want <= {
                t for t, _ in rec.get_topic_names_and_types()}:
            time.sleep(0.1)
        rec.discover()
        assert '/store1/robot_0/pick_list_status' in rec.subs
        assert '/store1/pick_list_status' in rec.subs and '/clock' in rec.subs
        assert '/store2/pick_list_status' not in rec.subs
        assert '/store1x/pick_list_status' not in rec.subs
    finally:
        rec.bag.close()
        for n in (other, rec):
            n.destroy_node()
        context.try_shutdown()
    monkeypatch.chdir(tmp_path)   # two recorders started in one second get two bags
    first = default_bag_path('/store1')
    assert first.startswith('bags/darkstore_store1_')
    (tmp_path / first).mkdir(parents=True)
    second = default_bag_path('/store1')
    assert second != first and not (tmp_path / second).exists()


def test_a_recorder_beaten_to_its_default_bag_path_takes_the_next(tmp_path, monkeypatch):
    # two recorders started in the same second both found bags/darkstore_<time> free; the
    # one that created it second failed (rosbags: "exists already") and the node died
    import pytest

    from darkstore_bag import bag, recorder_node

    monkeypatch.chdir(tmp_path)
    taken = tmp_path / 'bags' / 'darkstore_x'
    names = iter([str(taken), str(tmp_path / 'bags' / 'darkstore_x_2')])
    monkeypatch.setattr(recorder_node, 'default_bag_path', lambda ns='/': next(names))
    real_open = bag.Writer.open

    def raced(self):        # another recorder creates the folder between check and create
        if self.path == taken:
            taken.mkdir(parents=True)
        return real_open(self)

    monkeypatch.setattr(bag.Writer, 'open', raced)
    writer = recorder_node.open_default_bag('/')
    assert writer.path == tmp_path / 'bags' / 'darkstore_x_2'
    writer.close()
    monkeypatch.setattr(recorder_node, 'default_bag_path', lambda ns='/': str(taken))
    with pytest.raises(FileExistsError, match='no free bag path after 3 tries'):
        recorder_node.open_default_bag('/', tries=3)
