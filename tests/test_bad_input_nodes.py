# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Bad input through DDS: every bad pick-list is REJECTED with its code; no node stops."""

import json
import time

import darkstore_msgs.msg as dmsg  # a broken build fails here, never skips
import darkstore_msgs.srv as dsrv  # a broken build fails here, never skips
import pytest

from darkstore_sim.env import default_layout  # noqa: E402
from darkstore_sim.qos import COMMANDS, STATUS  # noqa: E402

S = dmsg.PickListStatus
FINAL = (S.STATE_REJECTED, S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_CANCELLED)


@pytest.fixture
def graph(nodes, ros_client, tmp_path):
    layout = default_layout().save(tmp_path / 'layout.json')
    nodes.start_node('darkstore_sim', 'sim_node', '-p', f'layout_file:={layout}')
    nodes.start_node('darkstore_picker', 'picker_node', '-p', 'policy:=optimal',
                     '-p', f'layout_file:={layout}', '-p', 'queue_size:=50')
    statuses = ros_client.collect(S, 'pick_list_status', STATUS)
    pub = ros_client.node.create_publisher(dmsg.PickList, 'pick_list', COMMANDS)
    assert ros_client.spin_until(lambda: pub.get_subscription_count() > 0, timeout=30)
    ros_client.spin_until(lambda: False, timeout=0.5)
    return pub, statuses


def finals_of(statuses, pid):
    return [s for s in statuses if s.pick_list_id == pid and s.state in FINAL]


def test_undecodable_bytes_are_rejected_as_malformed(graph, ros_client, nodes):
    pub, statuses = graph
    pub.publish(b'\x00\x01\x00\x00' + b'\xff' * 7)  # a string length far past the end
    pub.publish(b'not cdr at all')
    assert ros_client.spin_until(
        lambda: sum(s.error_code == S.ERROR_MALFORMED for s in statuses) == 2, timeout=20)
    assert all(s.state == S.STATE_REJECTED and 'decode' in s.reason
               for s in statuses if s.error_code == S.ERROR_MALFORMED)
    pub.publish(dmsg.PickList(id='ok', skus=[2]))
    assert ros_client.spin_until(lambda: bool(finals_of(statuses, 'ok')), timeout=30)
    assert finals_of(statuses, 'ok')[0].state == S.STATE_COMPLETED
    assert all(p.poll() is None for p in nodes.procs.values())


def test_absurd_sizes_reused_ids_and_a_flood(graph, ros_client, nodes):
    pub, statuses = graph
    pub.publish(dmsg.PickList(id='huge', skus=list(range(1, 5001))))
    pub.publish(dmsg.PickList(id='long', skus=[80, 1, 88, 9, 70, 60]))
    pub.publish(dmsg.PickList(id='long', skus=[3]))  # reused while the first is open
    for k in range(1500):  # a flood of bad pick-lists
        pub.publish(dmsg.PickList(id=f'flood-{k}', skus=[10**12 + k]))
    ids = {'huge', 'long'} | {f'flood-{k}' for k in range(1500)}
    assert ros_client.spin_until(
        lambda: {s.pick_list_id for s in statuses if s.state in FINAL} >= ids, timeout=60)
    assert [s.error_code for s in finals_of(statuses, 'huge')] == [S.ERROR_TOO_MANY_ITEMS]
    codes = [s.error_code for s in statuses if s.pick_list_id == 'long'
             and s.state == S.STATE_REJECTED]
    assert codes == [S.ERROR_DUPLICATE_ID]
    assert [s.state for s in finals_of(statuses, 'long')] == [S.STATE_REJECTED,
                                                              S.STATE_COMPLETED]
    flood = [s for s in statuses if s.pick_list_id.startswith('flood-')]
    assert len(flood) == 1500 and {s.error_code for s in flood} == {S.ERROR_UNKNOWN_SKU}
    assert all(p.poll() is None for p in nodes.procs.values())


def test_bad_layouts_are_rejected_with_a_reason(nodes, ros_client, tmp_path):
    doc = default_layout().to_dict()
    overlap = json.loads(json.dumps(doc))
    overlap['slots'][1]['cell'] = overlap['slots'][0]['cell']
    version = dict(doc, version=99)
    cases = {'overlap.json': (overlap, 'listed twice'),
             'version.json': (version, 'version'),
             'garbage.json': (None, 'not valid JSON')}
    for name, (content, _) in cases.items():
        path = tmp_path / name
        path.write_text('{oops' if content is None else json.dumps(content))
    nodes.start_node('darkstore_sim', 'sim_node', '-p',
                     f'layout_file:={tmp_path / "overlap.json"}')
    deadline = time.monotonic() + 20
    while 'rejected' not in nodes.log('sim_node') and time.monotonic() < deadline:
        time.sleep(0.2)
    assert 'listed twice' in nodes.log('sim_node')
    # a refused load changes nothing, so a request lost in discovery may be sent again
    # (ros_harness.RosClient.call; a lone call_async once timed out in CI)
    for name, (_, needle) in cases.items():
        res = ros_client.call(dsrv.LoadLayout, '/sim_node/load_layout',
                              dsrv.LoadLayout.Request(path=str(tmp_path / name)), timeout=40)
        assert not res.success and needle in res.message, (name, res.message)
    # a folder (an OSError, not a JSON error) used to kill the node with no response
    res = ros_client.call(dsrv.LoadLayout, '/sim_node/load_layout',
                          dsrv.LoadLayout.Request(path=str(tmp_path)), timeout=40)
    assert not res.success and 'cannot be read' in res.message, nodes.log('sim_node')
    assert nodes.procs['sim_node'].poll() is None


NODE_WITH_A_FAILING_CALLBACK = """
import sys
from pathlib import Path
from rclpy.node import Node
from darkstore_sim.lifetime import run_node

class Flaky(Node):
    def __init__(self):
        super().__init__('flaky')
        self.calls = 0
        self.create_timer(0.05, self.tick)

    def tick(self):
        self.calls += 1
        if self.calls == 1:
            raise RuntimeError('first tick fails')
        if self.calls == 3:
            Path(sys.argv[1]).write_text('alive')

run_node(Flaky)
"""


def test_a_failing_callback_is_logged_and_the_node_spins_on(nodes, tmp_path):
    import signal
    import sys

    script = tmp_path / 'flaky.py'
    script.write_text(NODE_WITH_A_FAILING_CALLBACK)
    marker = tmp_path / 'alive'
    proc = nodes.start([sys.executable, str(script), str(marker)], 'flaky')
    deadline = time.monotonic() + 30
    while not marker.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    assert marker.exists(), nodes.log('flaky')
    log = nodes.log('flaky')
    assert 'a callback failed; the node goes on' in log and 'first tick fails' in log
    nodes.kill('flaky', signal.SIGTERM)
    assert proc.returncode == 0, nodes.log('flaky')


def test_a_tampered_checkpoint_is_refused_with_the_reason(nodes, tmp_path):
    from darkstore_picker.policy import shipped_model_path

    shipped = shipped_model_path()
    if not shipped.is_file():
        pytest.fail(f'no shipped checkpoint at {shipped}')
    bad = tmp_path / 'tampered.zip'
    data = bytearray(shipped.read_bytes())
    data[len(data) // 2] ^= 0xFF
    bad.write_bytes(bytes(data))
    bad.with_suffix('.json').write_text(shipped.with_suffix('.json').read_text())
    proc = nodes.start_node('darkstore_picker', 'picker_node', '-p', 'policy:=ppo',
                            '-p', f'model_path:={bad}')
    assert proc.wait(timeout=60) != 0
    assert 'integrity' in nodes.log('picker_node')
    proc = nodes.start_node('darkstore_picker', 'picker_node', '-p', 'policy:=ppo',
                            '-p', f'model_path:={tmp_path / "missing.zip"}', label='p2')
    assert proc.wait(timeout=60) != 0
    assert 'not found' in nodes.log('p2')


def test_a_managed_picker_refuses_configure_with_the_reason_and_stays_up(nodes, ros_client,
                                                                         tmp_path):
    """Under a lifecycle manager a bad model fails *configure* at once, not a 120 s wait.

    The node stays unconfigured and alive; with a good ``model_path`` set (a live
    parameter) the next configure succeeds. (Under ``autostart`` it exits with the
    reason: ``test_a_tampered_checkpoint_is_refused_with_the_reason``.)
    """
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState, GetState
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    proc = nodes.start_node('darkstore_picker', 'picker_node', '-p', 'autostart:=false',
                            '-p', 'policy:=ppo', '-p', 'journal_file:=none',
                            '-p', f'model_path:={tmp_path / "missing.onnx"}')
    configure = ChangeState.Request(transition=Transition(id=Transition.TRANSITION_CONFIGURE))
    state = ros_client.call(GetState, '/picker_node/get_state', GetState.Request())
    assert state.current_state.label == 'unconfigured'  # up and discovered
    t0 = time.monotonic()
    res = ros_client.call(ChangeState, '/picker_node/change_state', configure,
                          idempotent=False)
    assert not res.success and time.monotonic() - t0 < 30  # the answer, not a timeout
    assert 'configure refused' in nodes.log('picker_node')
    assert 'not found' in nodes.log('picker_node')
    state = ros_client.call(GetState, '/picker_node/get_state', GetState.Request())
    assert state.current_state.label == 'unconfigured' and proc.poll() is None
    res = ros_client.call(SetParameters, '/picker_node/set_parameters', SetParameters.Request(
        parameters=[Parameter(name='model_path', value=ParameterValue(
            type=ParameterType.PARAMETER_STRING, string_value=''))]))
    assert res.results[0].successful, res.results[0].reason
    res = ros_client.call(ChangeState, '/picker_node/change_state', configure,
                          idempotent=False)
    assert res.success, nodes.log('picker_node')
    state = ros_client.call(GetState, '/picker_node/get_state', GetState.Request())
    assert state.current_state.label == 'inactive'
