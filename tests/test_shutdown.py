# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Stopping the graph loses nothing: signals at any moment, the recorder drains, no orphans."""

import os
from pathlib import Path
import signal
import subprocess
import time
import uuid

import darkstore_msgs.msg as dmsg
import pytest
from ros_harness import isolated_env
import yaml

from darkstore_bag.analysis import load_run, pick_list_table
from darkstore_cli.graph import Graph
from darkstore_sim.env import default_layout
from darkstore_sim.qos import COMMANDS, STATUS

S = dmsg.PickListStatus
FINAL = (S.STATE_REJECTED, S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_CANCELLED)
ROOT = Path(__file__).resolve().parents[1]


def logs(log_dir: Path) -> str:
    return '\n'.join(f'--- {p.name}\n{p.read_text()[-3000:]}'
                     for p in sorted(log_dir.glob('*.log')))


def tagged_pids(tag: str) -> list[int]:
    """PIDs of live processes whose environment carries ``DARKSTORE_TEST_TAG=tag``."""
    out = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            env = (entry / 'environ').read_bytes()
            state = (entry / 'stat').read_text().split()[2]
        except OSError:
            continue
        if f'DARKSTORE_TEST_TAG={tag}'.encode() in env.split(b'\0') and state != 'Z':
            out.append(int(entry.name))
    return out


def test_sigint_to_every_node_at_once_keeps_every_final_status_in_the_bag(
        ros_domain, ros_client, tmp_path):
    """As `ros2 launch` does on Ctrl-C: all nodes get SIGINT together, moves in flight."""
    layout = default_layout().save(tmp_path / 'layout.json')
    graph = Graph(overrides={'slotting_node': {'layout_file': str(layout)},
                             'recorder_node': {'bag_path': str(tmp_path / 'bag'),
                                               'flush_period': 0.2},
                             'sim_node': {'step_period': 0.01},
                             'picker_node': {'policy': 'optimal'}},
                  log_dir=tmp_path / 'logs', env=isolated_env(ros_domain, tmp_path / 'home'))
    graph.start()
    try:
        assert graph.wait_ready(timeout=120), logs(tmp_path / 'logs')
        statuses = ros_client.collect(S, 'pick_list_status', STATUS)
        pub = ros_client.node.create_publisher(dmsg.PickList, 'pick_list', COMMANDS)
        assert ros_client.spin_until(lambda: pub.get_subscription_count() >= 2, timeout=30)
        ids = [f'long-{k}' for k in range(40)]
        for k, pid in enumerate(ids):
            pub.publish(dmsg.PickList(id=pid, skus=[1 + (k + 9 * j) % 88 for j in range(10)]))
        assert ros_client.spin_until(
            lambda: any(s.state == S.STATE_IN_PROGRESS for s in statuses), timeout=30)
        ros_client.spin_until(lambda: False, timeout=0.5)  # moves in flight now
        for proc in graph.procs.values():
            os.killpg(proc.pid, signal.SIGINT)
        codes = {name: proc.wait(timeout=40) for name, proc in graph.procs.items()}
    finally:
        graph.stop()
    text = logs(tmp_path / 'logs')
    assert all(code == 0 for code in codes.values()), (codes, text)
    assert 'Traceback' not in text, text
    run = load_run(tmp_path / 'bag')
    table = pick_list_table(run)
    assert set(run.pick_lists) == set(ids)
    assert (table['final_statuses'] == 1).all(), table[table['final_statuses'] != 1]
    meta = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    topics = {t['topic_metadata']['name']: t['topic_metadata']
              for t in meta['rosbag2_bagfile_information']['topics_with_message_count']}

    def qos(topic):
        value = topics[topic]['offered_qos_profiles']
        return yaml.safe_load(value) if isinstance(value, str) else value

    layout_qos, status_qos, move_qos = qos('/layout'), qos('/pick_list_status'), qos('/move')
    assert (layout_qos[0]['durability'], layout_qos[0]['depth']) == ('transient_local', 1)
    assert status_qos[0]['durability'] == 'transient_local'
    assert move_qos[0]['durability'] == 'volatile'


def _launch(tmp_path: Path, domain: int, tag: str) -> subprocess.Popen:
    """Start `darkstore launch` as a background job of a non-interactive shell would."""
    layout = default_layout().save(tmp_path / 'layout.json')
    env = isolated_env(domain, tmp_path / 'home', DARKSTORE_TEST_TAG=tag)
    env.pop('DARKSTORE_ROS_ENV', None)

    def background_job() -> None:  # what bash does to `cmd &` without job control
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGQUIT, signal.SIG_IGN)

    proc = subprocess.Popen(
        [str(ROOT / '.venv' / 'bin' / 'darkstore'), 'launch', '--policy', 'optimal',
         '--layout-file', str(layout), '--bag-path', str(tmp_path / 'bag')],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        preexec_fn=background_job, cwd=tmp_path)
    deadline = time.monotonic() + 90
    seen = []
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        seen.append(line)
        if 'darkstore launch: started' in line:
            return proc
        if proc.poll() is not None:
            break
    proc.kill()
    pytest.fail('darkstore launch did not come up:\n' + ''.join(seen))


def _wait_gone(tag: str, timeout: float) -> list[int]:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and tagged_pids(tag):
        time.sleep(0.2)
    return tagged_pids(tag)


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGKILL])
def test_darkstore_launch_never_leaves_nodes_behind(ros_domain, tmp_path, sig):
    tag = uuid.uuid4().hex
    proc = _launch(tmp_path, ros_domain, tag)
    try:
        assert len(tagged_pids(tag)) >= 5  # the launcher and its four nodes
        proc.send_signal(sig)
        proc.wait(timeout=60)
        left = _wait_gone(tag, timeout=30)
        assert not left, f'processes left after {sig.name}: {left}'
        if sig != signal.SIGKILL:
            assert proc.returncode == 0, proc.stdout.read()
        # The recorder closed its bag cleanly either way.
        assert (tmp_path / 'bag' / 'metadata.yaml').is_file()
    finally:
        for pid in tagged_pids(tag):
            os.kill(pid, signal.SIGKILL)
