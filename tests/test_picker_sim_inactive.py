# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A deactivated sim holds the picker: queued pick-lists wait, a running one waits too.

Sim and picker run in this process on one executor (their own context and domain).
"""

import pytest
from ros_harness import spinner


@pytest.fixture
def graph(ros_domain, tmp_path):
    """Return ``make(sim_params, picker_params) -> (layout, sim, picker, seen, spin)``.

    Both nodes are configured and active, and the picker has the sim's layout and its
    ``start_task`` service; ``seen`` collects every ``pick_list_status``.
    """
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
    made = []
    executor = SingleThreadedExecutor(context=context)

    def make(sim_params=None, picker_params=None):
        def params(extra):
            base = {'autostart': False, 'layout_file': path, **(extra or {})}
            return [Parameter(k, value=v) for k, v in base.items()]

        sim = SimNode(context=context, parameter_overrides=params(sim_params))
        picker = PickerNode(context=context, parameter_overrides=params(
            {'policy': 'optimal', 'journal_file': 'none', **(picker_params or {})}))
        probe = rclpy.create_node('probe', context=context)
        seen = []
        probe.create_subscription(S, 'pick_list_status', seen.append, STATUS)
        made.extend([probe, picker, sim])
        for n in (sim, picker, probe):
            executor.add_node(n)
        spin = spinner(executor)
        for node in (sim, picker):
            assert node.trigger_configure() == R.SUCCESS
            assert node.trigger_activate() == R.SUCCESS
        assert spin(20, lambda: picker.twin_hash == layout.hash
                    and picker.start_client.service_is_ready())
        return layout, sim, picker, seen, spin

    try:
        yield make
    finally:
        executor.shutdown()
        for n in made:
            n.destroy_node()
        context.try_shutdown()


def finals(seen):
    """Return the final status of each pick-list by id."""
    from darkstore_msgs.msg import PickListStatus as S

    ends = (S.STATE_COMPLETED, S.STATE_FAILED, S.STATE_REJECTED, S.STATE_CANCELLED)
    return {m.pick_list_id: m for m in seen if m.state in ends}


def test_pick_lists_queued_while_the_sim_is_deactivated_wait_and_then_complete(graph):
    # `ros2 lifecycle set /sim_node deactivate`, then pick-lists: the sim's refusal
    # ("not active") used to fail each one at once with ERROR_POLICY, draining the queue
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    from rclpy.lifecycle import TransitionCallbackReturn as R

    layout, sim, picker, seen, spin = graph()
    assert sim.trigger_deactivate() == R.SUCCESS
    skus = sorted(layout.sku_slots)
    for k in range(3):
        picker.on_pick_list(PickList(id=f'wait-{k}', skus=skus[3 * k:3 * k + 2]))
    spin(2.0)
    assert finals(seen) == {}, {k: (v.state, v.reason) for k, v in finals(seen).items()}
    assert picker.core.open_ids == {'wait-0', 'wait-1', 'wait-2'}
    assert sim.trigger_activate() == R.SUCCESS
    assert spin(60, lambda: len(finals(seen)) == 3)
    assert {k: v.state for k, v in finals(seen).items()} == {
        f'wait-{k}': S.STATE_COMPLETED for k in range(3)}


def test_a_pick_list_running_when_the_sim_is_deactivated_waits_then_completes(graph):
    # `ros2 lifecycle set /sim_node deactivate` mid-run: the sim answers nothing while
    # inactive, and the picker used to fail the running pick-list with TIMEOUT after
    # move_timeout; it follows the sim's transition_event now and waits
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    from rclpy.lifecycle import TransitionCallbackReturn as R

    layout, sim, picker, seen, spin = graph({'step_period': 0.1},
                                            {'move_timeout': 0.5, 'resend_after': 0.2})
    skus = sorted(layout.sku_slots)
    picker.on_pick_list(PickList(id='mid-run', skus=[skus[0], skus[-1]]))
    assert spin(20, lambda: picker.core.active is not None and picker.core.seq >= 3)
    assert sim.trigger_deactivate() == R.SUCCESS
    assert spin(5, lambda: picker.core.twin_inactive)
    spin(2.0)                          # four move timeouts
    assert finals(seen) == {}
    assert picker.core.active is not None and picker.core.active.pick_id == 'mid-run'
    assert sim.trigger_activate() == R.SUCCESS
    assert spin(60, lambda: finals(seen))
    assert finals(seen)['mid-run'].state == S.STATE_COMPLETED, finals(seen)['mid-run'].reason


def test_a_refusal_overtaken_by_the_sims_activation_burst_does_not_strand_the_queue(graph):
    # state_rate:=0: the sim publishes robot_state only on events (activation is one). A
    # start_task refused while it was inactive can be answered after its activation burst
    # has arrived; the picker used to wait for one more state then, and none came
    from darkstore_msgs.msg import PickList
    from darkstore_msgs.msg import PickListStatus as S
    from darkstore_msgs.srv import StartTask
    from rclpy.lifecycle import TransitionCallbackReturn as R
    from rclpy.task import Future

    from darkstore_sim.messages import NOT_ACTIVE

    layout, sim, picker, seen, spin = graph({'state_rate': 0.0})
    assert sim.trigger_deactivate() == R.SUCCESS
    real, held = picker.start_client.call_async, []

    def hold(req):                      # the request reaches the inactive sim; its answer waits
        held.append(Future())
        return held[-1]

    picker.start_client.call_async = hold
    skus = sorted(layout.sku_slots)
    picker.on_pick_list(PickList(id='overtaken', skus=skus[:2]))
    assert held and picker.starting is not None
    assert sim.trigger_activate() == R.SUCCESS          # the burst
    # it reaches the picker before the answer does
    assert spin(10, lambda: picker.states_seen > picker.states_at_start)
    picker.start_client.call_async = real
    held[0].set_result(StartTask.Response(success=False, message=f'sim_node is {NOT_ACTIVE}'))
    assert spin(30, lambda: finals(seen))
    assert finals(seen)['overtaken'].state == S.STATE_COMPLETED
