# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The slotting node's services answer with the layout they took, in every lifecycle state."""


def test_load_layout_reports_the_hash_it_took_and_waits_for_configure(ros_domain, tmp_path):
    # inactive: the answer gave the previous hash (or '') with success; unconfigured: the
    # layout was silently replaced by the next configure
    from darkstore_msgs.srv import LoadLayout
    import rclpy
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.parameter import Parameter

    from darkstore_sim.env import default_layout
    from darkstore_sim.store_families import store_set
    from darkstore_slotting.slotting_node import SlottingNode

    first = default_layout()
    second = store_set('validation')[0].layout
    a = str(first.save(tmp_path / 'a.json'))
    b = str(second.save(tmp_path / 'b.json'))
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    node = SlottingNode(context=context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('layout_file', value=a)])
    try:
        early = node.on_load(LoadLayout.Request(path=b), LoadLayout.Response())
        assert not early.success and 'configure first' in early.message
        assert node.trigger_configure() == R.SUCCESS
        assert node.layout_hash == first.hash
        res = node.on_load(LoadLayout.Request(path=b), LoadLayout.Response())
        assert res.success and res.layout_hash == second.hash != first.hash
        assert 'published when the node is activated' in res.message
        assert node.trigger_activate() == R.SUCCESS
        assert node.layout_hash == second.hash
        res = node.on_load(LoadLayout.Request(path=a), LoadLayout.Response())
        assert res.success and res.layout_hash == first.hash
        assert 'activated' not in res.message
    finally:
        node.destroy_node()
        context.try_shutdown()
