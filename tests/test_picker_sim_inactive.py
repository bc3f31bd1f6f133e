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


def test_a_pick_list_running_when_the_sim_is_deactivated_waits_then_completes(
        ros_domain, tmp_path):
    # `ros2 lifecycle set /sim_node deactivate` mid-run: the sim answers nothing while
    # inactive, and the picker used to fail the running pick-list with TIMEOUT after
    # move_timeout; it follows the sim's transition_event now and waits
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
        Parameter('autostart', value=False), Parameter('layout_file', value=path),
        Parameter('step_period', value=0.1)])
    picker = PickerNode(context=context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('layout_file', value=path),
        Parameter('policy', value='optimal'), Parameter('journal_file', value='none'),
        Parameter('move_timeout', value=0.5), Parameter('resend_after', value=0.2)])
    probe = rclpy.create_node('probe', context=context)
    seen = []
    probe.create_subscription(S, 'pick_list_status', seen.append, STATUS)
    executor = SingleThreadedExecutor(context=context)
    for n in (sim, picker, probe):
        executor.add_node(n)
    spin = spinner(executor)
    ends = (S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_REJECTED, S.STATE_CANCELLED)
    try:
        for node in (sim, picker):
            assert node.trigger_configure() == R.SUCCESS
            assert node.trigger_activate() == R.SUCCESS
        assert spin(20, lambda: picker.twin_hash == layout.hash
                    and picker.start_client.service_is_ready())
        skus = sorted(layout.sku_slots)
        picker.on_pick_list(PickList(id='mid-run', skus=[skus[0], skus[-1]]))
        assert spin(20, lambda: picker.core.active is not None and picker.core.seq >= 3)
        assert sim.trigger_deactivate() == R.SUCCESS
        assert spin(5, lambda: picker.core.twin_inactive)
        spin(2.0)                          # four move timeouts
        assert [m.reason for m in seen if m.state in ends] == []
        assert picker.core.active is not None and picker.core.active.pick_id == 'mid-run'
        assert sim.trigger_activate() == R.SUCCESS
        assert spin(60, lambda: any(m.state in ends for m in seen))
        (final,) = [m for m in seen if m.state in ends]
        assert final.state == S.STATE_COMPLETED, final.reason
    finally:
        executor.shutdown()
        for n in (probe, picker, sim):
            n.destroy_node()
        context.try_shutdown()
