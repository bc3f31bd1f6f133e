# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Faults: the sim, the picker and the slotting node killed and restarted mid-run."""

import time

import darkstore_msgs.msg as dmsg  # a broken build fails here, never skips
import pytest

from darkstore_sim.env import default_layout  # noqa: E402
from darkstore_sim.qos import COMMANDS, STATUS  # noqa: E402

S = dmsg.PickListStatus
FINAL = (S.STATE_REJECTED, S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_CANCELLED)
FAR = [11, 22, 33, 44, 55, 66, 77, 88, 9, 70]  # a long walk around the store


@pytest.fixture
def layout_file(tmp_path):
    return default_layout().save(tmp_path / 'layout.json')


def start(nodes, layout_file, what, label=None, **params):
    args = {'slotting': ('darkstore_slotting', 'slotting_node', {'layout_file': layout_file}),
            'sim': ('darkstore_sim', 'sim_node', {'step_period': 0.03}),
            'picker': ('darkstore_picker', 'picker_node', {'policy': 'optimal',
                                                           'move_timeout': 1.0})}[what]
    values = {**args[2], **params}
    ros_args = [x for k, v in values.items() for x in ('-p', f'{k}:={v}')]
    nodes.start_node(args[0], args[1], *ros_args, label=label or what)


class Client:
    def __init__(self, ros_client):
        self.c = ros_client
        self.statuses = ros_client.collect(S, 'pick_list_status', STATUS)
        self.states = ros_client.collect(dmsg.RobotState, 'robot_state', COMMANDS)
        self.pub = ros_client.node.create_publisher(dmsg.PickList, 'pick_list', COMMANDS)

    def ready(self, nodes, picker='picker'):
        """Wait until the picker holds the layout and the sim reports the robot."""
        ok = self.c.spin_until(lambda: 'layout ' in nodes.log(picker) and bool(self.states),
                               timeout=60)
        assert ok, nodes.log(picker)

    def of(self, pid):
        return [s for s in self.statuses if s.pick_list_id == pid]

    def send(self, pid, skus):
        assert self.c.spin_until(lambda: self.pub.get_subscription_count() > 0, timeout=30)
        self.c.spin_until(lambda: False, timeout=0.3)
        self.pub.publish(dmsg.PickList(id=pid, skus=skus))

    def wait(self, pred, timeout=60.0):
        return self.c.spin_until(pred, timeout=timeout)

    def state_of(self, pid, state):
        return any(s.state == state for s in self.of(pid))

    def finals(self, pid):
        return [s for s in self.of(pid) if s.state in FINAL]


def test_sim_killed_mid_pick_list_fails_it_keeps_the_queue_and_resumes_on_a_new_sim(
        nodes, ros_client, layout_file):
    for what in ('slotting', 'sim', 'picker'):
        start(nodes, layout_file, what)
    cl = Client(ros_client)
    cl.ready(nodes)
    cl.send('a', FAR)
    assert cl.wait(lambda: cl.state_of('a', S.STATE_IN_PROGRESS)), nodes.log('picker')
    cl.send('b', [1, 2, 3])
    assert cl.wait(lambda: cl.state_of('b', S.STATE_ACCEPTED))
    time.sleep(0.3)
    nodes.kill('sim')
    assert cl.wait(lambda: cl.finals('a'), timeout=15), nodes.log('picker')
    assert [(s.state, s.error_code) for s in cl.finals('a')] == [(S.STATE_FAILED,
                                                                   S.ERROR_TIMEOUT)]
    time.sleep(2.0)
    assert not cl.finals('b'), 'a queued pick-list must wait for a sim, not fail'
    start(nodes, layout_file, 'sim', label='sim2')  # gets the latched layout
    assert cl.wait(lambda: cl.finals('b'), timeout=30), nodes.log('picker')
    assert cl.finals('b')[0].state == S.STATE_COMPLETED
    assert len(cl.finals('a')) == 1


def test_picker_killed_and_restarted_resumes_its_open_pick_lists(nodes, ros_client,
                                                                layout_file):
    for what in ('slotting', 'sim', 'picker'):
        start(nodes, layout_file, what)
    cl = Client(ros_client)
    cl.ready(nodes)
    cl.send('a', FAR)
    assert cl.wait(lambda: cl.state_of('a', S.STATE_IN_PROGRESS))
    cl.send('b', [4, 5])
    cl.send('c', [6, 7])
    assert cl.wait(lambda: cl.state_of('c', S.STATE_ACCEPTED))
    nodes.kill('picker')
    before = len(cl.statuses)
    start(nodes, layout_file, 'picker', label='picker2')
    assert cl.wait(lambda: all(cl.finals(p) for p in 'abc'), timeout=60), nodes.log('picker2')
    resumed = {s.pick_list_id for s in cl.statuses[before:] if 'resumed' in s.reason}
    assert resumed == {'a', 'b', 'c'}
    for pid in 'abc':
        assert [s.state for s in cl.finals(pid)] == [S.STATE_COMPLETED], pid


def test_slotting_restart_relatches_and_an_unchanged_layout_keeps_the_robot(
        nodes, ros_client, layout_file):
    for what in ('slotting', 'sim', 'picker'):
        start(nodes, layout_file, what)
    cl = Client(ros_client)
    cl.ready(nodes)
    cl.send('a', [80])
    assert cl.wait(lambda: cl.finals('a'))
    assert cl.finals('a')[0].state == S.STATE_COMPLETED
    cl.wait(lambda: False, timeout=0.5)
    cell = (cl.states[-1].row, cl.states[-1].col)
    assert cell != default_layout().store.depot
    nodes.kill('slotting')
    start(nodes, layout_file, 'slotting', label='slotting2')
    assert cl.wait(lambda: 'unchanged' in nodes.log('sim'), timeout=30), nodes.log('sim')
    cl.wait(lambda: False, timeout=1.0)
    assert (cl.states[-1].row, cl.states[-1].col) == cell
    cl.send('b', [3])
    assert cl.wait(lambda: cl.finals('b'))
    assert cl.finals('b')[0].state == S.STATE_COMPLETED
