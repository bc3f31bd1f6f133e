# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A deactivated sim holds the picker's queue: pick-lists wait, then run after activation.

Sim and picker run in this process on one executor (their own context and domain).
"""

from ros_harness import spinner


def test_pick_lists_queued_while_the_sim_is_deactivated_wait_and_then_complete(
        ros_domain, tmp_path):
    # `ros2 lifecycle set /sim_node deactivate`, then pick-lists: the sim's refusal
    # ("not active") used to fail each one at once with ERROR_POLICY, draining the queue
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.parameter import Parameter

    from darkstore_picker.picker_node import PickerNode
    from darkstore_sim.env import default_layout
    from darkstore_sim.qos import STATUS
    from darkstore_sim.sim_node import SimNode

    layout = default_layout()
    path = str(layout.save(tmp_path / 'layout.json'))
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros_domain)
    sim = SimNode(context=context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('layout_file', value=path)])
    picker = PickerNode(context=context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('layout_file', value=path),
        Parameter('policy', value='optimal'), Parameter('journal_file', value='none')])
    probe = rclpy.create_node('probe', context=context)
    seen = []
    probe.create_subscription(S, 'pick_list_status', seen.append, STATUS)
    executor = SingleThreadedExecutor(context=context)
    for n in (sim, picker, probe):
        executor.add_node(n)

    spin = spinner(executor)

    def finals():
        return {m.pick_list_id: m for m in seen
                if m.state in (S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_REJECTED,
                               S.STATE_CANCELLED)}
    try:
        for node in (sim, picker):
            assert node.trigger_configure() == R.SUCCESS
            assert node.trigger_activate() == R.SUCCESS
        assert spin(20, lambda: picker.twin_hash == layout.hash
                    and picker.start_client.service_is_ready())
        assert sim.trigger_deactivate() == R.SUCCESS
        skus = sorted(layout.sku_slots)
        for k in range(3):
            picker.on_pick_list(PickList(id=f'wait-{k}', skus=skus[3 * k:3 * k + 2]))
        spin(2.0)
        assert finals() == {}, {k: (v.state, v.reason) for k, v in finals().items()}
        assert picker.core.open_ids == {'wait-0', 'wait-1', 'wait-2'}
        assert sim.trigger_activate() == R.SUCCESS
        assert spin(60, lambda: len(finals()) == 3)
        assert {k: v.state for k, v in finals().items()} == {
            f'wait-{k}': S.STATE_COMPLETED for k in range(3)}
    finally:
        executor.shutdown()
        for n in (probe, picker, sim):
            n.destroy_node()
        context.try_shutdown()
