# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The picker's configure: policy and layout_file are checked there, with the reason.

In-process (one rclpy init per test, on the test's domain): the transition's return
value and the layout the dispatcher holds are read directly.
"""

import pytest

from darkstore_sim.env import default_layout
from darkstore_sim.layout import Layout


@pytest.fixture
def picker_with(ros_domain, tmp_path, monkeypatch):
    """Build one in-process picker with ``autostart:=false`` and the given parameters."""
    import rclpy

    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('ROS_HOME', str(tmp_path / 'roshome'))
    made = []

    def make(*params):
        from darkstore_picker.picker_node import PickerNode

        args = ['--ros-args', '-p', 'autostart:=false', '-p', 'journal_file:=none']
        for p in params:
            args += ['-p', p]
        rclpy.init(args=args, domain_id=ros_domain)
        node = PickerNode()
        made.append(node)
        return node

    yield make
    for node in made:
        node.destroy_node()
    rclpy.try_shutdown()


def test_a_missing_model_fails_configure_with_the_reason_and_a_good_one_then_passes(
        picker_with, tmp_path):
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.parameter import Parameter

    node = picker_with('policy:=ppo', f'model_path:={tmp_path / "missing.onnx"}')
    assert node.trigger_configure() == R.FAILURE
    assert 'not found' in node.configure_error and not node.configured
    assert node.set_parameters_atomically([Parameter('model_path', value='')]).successful
    assert node.trigger_configure() == R.SUCCESS
    assert node.configured and node.configure_error == ''


def test_a_bad_layout_file_fails_configure(picker_with, tmp_path):
    from rclpy.lifecycle import TransitionCallbackReturn as R

    bad = tmp_path / 'layout.json'
    bad.write_text('{"not": "a layout"')
    node = picker_with('policy:=optimal', f'layout_file:={bad}')
    assert node.trigger_configure() == R.FAILURE
    assert node.configure_error.startswith('layout_file rejected')
    assert node.core.layout is None


def test_a_topic_layout_before_configure_waits_for_it_and_replaces_the_file(picker_with,
                                                                           tmp_path):
    from rclpy.lifecycle import TransitionCallbackReturn as R

    from darkstore_sim.layout import SkuInfo
    from darkstore_sim.messages import layout_to_msg

    file_layout = default_layout()
    path = file_layout.save(tmp_path / 'layout.json')
    store = file_layout.store
    n = len(store.slots)
    reversed_layout = Layout(store, {s.index: SkuInfo(sku=n - s.index, name=f'sku-{n - s.index}')
                                     for s in store.slots}, method='sequential')
    assert reversed_layout.hash != file_layout.hash
    node = picker_with('policy:=optimal', f'layout_file:={path}')
    node.on_layout(layout_to_msg(reversed_layout))
    assert node.core.layout is None  # not configured: the policy is not checked yet
    assert node.trigger_configure() == R.SUCCESS
    assert node.core.layout_hash == reversed_layout.hash


def test_a_configure_after_cleanup_keeps_the_layout_the_topic_gave(picker_with, tmp_path):
    """The latched topic is delivered once: going back to the file would strand the picker.

    The sim takes the last topic layout again on its configure, so a picker that
    reloaded ``layout_file`` would hold another layout than the twin and start nothing.
    """
    from rclpy.lifecycle import TransitionCallbackReturn as R

    from darkstore_sim.layout import SkuInfo
    from darkstore_sim.messages import layout_to_msg

    file_layout = default_layout()
    path = file_layout.save(tmp_path / 'layout.json')
    n = len(file_layout.store.slots)
    topic = Layout(file_layout.store, {s.index: SkuInfo(sku=n - s.index, name=f'sku-{n - s.index}')
                                       for s in file_layout.store.slots}, method='sequential')
    node = picker_with('policy:=optimal', f'layout_file:={path}')
    assert node.trigger_configure() == R.SUCCESS
    assert node.core.layout_hash == file_layout.hash
    node.on_layout(layout_to_msg(topic))
    assert node.core.layout_hash == topic.hash  # configured: the topic replaces the file
    assert node.trigger_cleanup() == R.SUCCESS
    assert node.trigger_configure() == R.SUCCESS
    assert node.core.layout_hash == topic.hash
