# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The whole graph with the recorder: the bag holds every message; crash, repair and replay."""

import subprocess
import sys
import time

import darkstore_msgs.msg as dmsg  # a broken build fails here, never skips
import pytest
from ros_harness import isolated_env  # noqa: E402

from darkstore_bag.analysis import load_run, pick_list_table, summary, write_report  # noqa: E402
from darkstore_bag.bag import (  # noqa: E402
    bag_info,
    BagWriter,
    iter_raw,
    read_with_rosbags,
    repair_bag,  # noqa: E402
)
from darkstore_cli.graph import Graph  # noqa: E402
from darkstore_sim.env import default_layout  # noqa: E402
from darkstore_sim.qos import COMMANDS, STATUS  # noqa: E402

S = dmsg.PickListStatus
FINAL = (S.STATE_REJECTED, S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_CANCELLED)


@pytest.fixture
def graph(ros_domain, tmp_path):
    layout = default_layout().save(tmp_path / 'layout.json')
    g = Graph(overrides={'slotting_node': {'layout_file': str(layout)},
                         'recorder_node': {'bag_path': str(tmp_path / 'bag'),
                                           'flush_period': 0.2},
                         'picker_node': {'policy': 'optimal'}},
              log_dir=tmp_path / 'logs', env=isolated_env(ros_domain, tmp_path / 'ros_home'))
    g.start()
    try:
        yield g
    finally:
        g.stop()


def logs(tmp_path) -> str:
    return '\n'.join(f'--- {p.name}\n{p.read_text()[-2000:]}'
                     for p in sorted((tmp_path / 'logs').glob('*.log')))


def test_whole_graph_streams_pick_lists_and_the_bag_holds_everything(graph, ros_client,
                                                                     tmp_path):
    assert graph.wait_ready(timeout=120), logs(tmp_path)
    # one server per service name: two (slotting's and the sim's load_layout once) would
    # both take a call, and the caller sees one answer
    def services() -> dict[str, list[str]]:
        served: dict[str, list[str]] = {}
        for name, ns in ros_client.node.get_node_names_and_namespaces():
            if name in graph.procs:
                for srv, _ in ros_client.node.get_service_names_and_types_by_node(name, ns):
                    served.setdefault(srv, []).append(name)
        return served

    # this client's discovery of every node's services can trail the graph's readiness (a
    # fresh-clone CI run once listed the picker's and the recorder's but not yet the others')
    want = {'/load_layout', '/sim_node/load_layout'}
    assert ros_client.spin_until(lambda: want <= set(services()), timeout=30), sorted(services())
    served = services()
    assert {srv: who for srv, who in served.items() if len(who) > 1} == {}
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    pub = ros_client.node.create_publisher(dmsg.PickList, 'pick_list', COMMANDS)
    assert ros_client.spin_until(lambda: pub.get_subscription_count() >= 2, timeout=30)
    ros_client.spin_until(lambda: False, timeout=0.5)
    lists = {f'pl-{k}': [1 + k, 30 + 2 * k, 60 + 3 * k] for k in range(8)}
    lists['bad'] = [5, 5]
    for pid, skus in lists.items():
        pub.publish(dmsg.PickList(id=pid, skus=skus))

    def all_final():
        return {s.pick_list_id for s in statuses if s.state in FINAL} >= set(lists)

    assert ros_client.spin_until(all_final, timeout=90), logs(tmp_path)
    ros_client.spin_until(lambda: False, timeout=1.0)
    graph.stop()
    bag = tmp_path / 'bag'
    assert (bag / 'metadata.yaml').is_file()

    run = load_run(bag)
    table = pick_list_table(run)
    figures = summary(run, table)
    # Every pick-list we sent is in the bag, with exactly one final status.
    assert set(run.pick_lists) == set(lists)
    assert (table['final_statuses'] == 1).all() and figures['lost'] == 0
    # Every status the client saw is in the bag, and every move the picker sent.
    topics = bag_info(bag)['topics']
    assert topics['/pick_list_status']['count'] == len(statuses)
    finals = {s.pick_list_id: s for s in statuses if s.state in FINAL}
    assert topics['/move']['count'] == sum(s.steps for s in finals.values())
    assert topics['/layout']['count'] >= 1 and topics['/map']['count'] >= 1
    # The report's numbers equal those recomputed from what the client received.
    done = [s for s in finals.values() if s.state == S.STATE_COMPLETED]
    assert figures['completed'] == len(done) == 8
    assert figures['rejected'] == 1
    mean = sum(s.steps / s.optimal_steps for s in done) / len(done)
    assert figures['steps_over_optimal_mean'] == pytest.approx(mean) == 1.0
    written = write_report(bag, tmp_path / 'report')
    assert written['completed'] == figures['completed']
    for name in ('report.html', 'report.md', 'pick_lists.csv', 'heatmap.png', 'trajectory.gif'):
        assert (tmp_path / 'report' / name).stat().st_size > 0
    # Other tools read the closed bag too.
    assert len(read_with_rosbags(bag)) == sum(t['count'] for t in topics.values())


def test_recorder_killed_leaves_a_readable_bag_that_repair_restores(nodes, ros_client,
                                                                    tmp_path):
    bag = tmp_path / 'crash'
    nodes.start_node('darkstore_bag', 'recorder_node', '-p', f'bag_path:={bag}',
                     '-p', 'flush_period:=0.2')
    pub = ros_client.node.create_publisher(dmsg.PickList, 'pick_list', COMMANDS)
    assert ros_client.spin_until(lambda: pub.get_subscription_count() >= 1, timeout=30)
    ros_client.spin_until(lambda: False, timeout=0.5)
    for k in range(200):
        pub.publish(dmsg.PickList(id=f'c{k}', skus=[k]))
    ros_client.spin_until(lambda: False, timeout=1.5)  # several flush periods
    nodes.kill('recorder_node')
    assert not (bag / 'metadata.yaml').exists()
    ids = [raw for topic, _, _, raw in iter_raw(bag) if topic == '/pick_list']
    assert len(ids) == 200
    counts = repair_bag(bag)
    assert counts['/pick_list'] == 200
    assert (bag / 'metadata.yaml').is_file()
    got = [m for topic, _, m in read_with_rosbags(bag) if topic == '/pick_list']
    assert [m.id for m in got] == [f'c{k}' for k in range(200)]


def test_bag_play_republishes_the_recording(ros_domain, ros_client, tmp_path):
    from rclpy.serialization import serialize_message

    bag = tmp_path / 'play'
    from rosgraph_msgs.msg import Clock

    writer = BagWriter(bag)
    writer.add_topic('/pick_list_status', 'darkstore_msgs/msg/PickListStatus')
    writer.add_topic('/clock', 'rosgraph_msgs/msg/Clock')
    sent = []
    for k in range(50):
        msg = S(pick_list_id=f'p{k}', state=S.STATE_COMPLETED, steps=k, optimal_steps=k)
        sent.append(msg)
        writer.write('/pick_list_status', 10**9 + k * 10**6, serialize_message(msg))
        writer.write('/clock', 10**9 + k * 10**6, serialize_message(Clock()))
    writer.close()
    got = ros_client.collect(S, 'pick_list_status', STATUS)
    # a recorded /clock is not played back unasked: it would fight the live sim's clock
    clocks = ros_client.collect(Clock, '/clock', 10)
    proc = subprocess.Popen([sys.executable, '-m', 'darkstore_cli', 'bag', 'play', str(bag),
                             '--rate', '0', '--wait', '3'], env=isolated_env(ros_domain),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert ros_client.spin_until(lambda: len(got) >= 50, timeout=40), proc.stdout.read()
    finally:
        proc.wait(timeout=30)
    time.sleep(0.1)
    assert got == sent
    assert clocks == []


def test_the_recorder_records_e_stop_and_the_sim_clock(nodes, ros_client, tmp_path):
    # both are rows of the README's topic table, and neither was recorded: a HIL bag had no
    # record of an operator's e-stop, a sim-time bag no /clock
    from std_msgs.msg import Bool

    from darkstore_sim.qos import LATCHED

    bag = tmp_path / 'hil'
    layout = default_layout().save(tmp_path / 'layout.json')
    nodes.start_node('darkstore_bag', 'recorder_node', '-p', f'bag_path:={bag}',
                     '-p', 'flush_period:=0.2')
    nodes.start_node('darkstore_sim', 'sim_node', '-p', f'layout_file:={layout}',
                     '-p', 'publish_clock:=true', '-p', 'use_sim_time:=true')
    pub = ros_client.node.create_publisher(Bool, 'e_stop', LATCHED)
    assert ros_client.spin_until(lambda: pub.get_subscription_count() >= 1, timeout=30)
    pub.publish(Bool(data=True))
    ros_client.spin_until(lambda: False, timeout=2.0)       # several flush periods
    nodes.kill('recorder_node')
    topics = [topic for topic, _, _, _ in iter_raw(bag)]
    assert '/e_stop' in topics and topics.count('/clock') > 1, sorted(set(topics))
