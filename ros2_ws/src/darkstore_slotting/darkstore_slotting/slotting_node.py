# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The slotting node: a managed node that computes or loads the layout and publishes it latched.

* publishes ``layout`` (``darkstore_msgs/Layout``; TRANSIENT_LOCAL, RELIABLE,
  depth 1), so a subscriber that joins late still gets it;
* action ``compute_layout`` (``darkstore_msgs/ComputeLayout``: slot again from
  another transaction log, with the stage and progress as feedback); services
  ``recompute_layout`` (``darkstore_msgs/RecomputeLayout``, the same without
  feedback) and ``load_layout`` (``darkstore_msgs/LoadLayout``: publish a ready
  ``layout.json``).

Lifecycle (``rclpy.lifecycle``): *configure* loads ``layout_file`` or runs the
slotting pipeline (:func:`darkstore_slotting.pipeline.run_pipeline`) on
``data_dir`` (generated data when empty); *activate* publishes the layout;
*deactivate* stops publishing new layouts (a recompute meanwhile is kept for
the next activation); *cleanup* forgets the layout. With ``autostart`` (the
default, for ``ros2 run``) the node configures and activates itself; the
bring-up's lifecycle manager starts it with ``autostart:=false`` and drives it.

A recompute (``recompute_layout``, ``compute_layout``) never blocks the node: it
runs on a worker thread of a multi-threaded executor, and every service and the
action are served from their own reentrant callback group, so ``load_layout``,
``get_state`` and parameter requests are answered meanwhile. A *configure* that a
client triggers (the lifecycle manager, ``ros2 lifecycle set``) solves inside the
transition, so lifecycle and parameter requests wait for it; under ``autostart`` the
configure runs from a timer of the reentrant group and they are answered. A failure
(missing file or column, infeasible slotting) is reported with its reason; the node
keeps running and keeps the last good layout.
"""

from __future__ import annotations

from dataclasses import fields
import json
import math
from pathlib import Path
import threading
from typing import Any

from darkstore_msgs.action import ComputeLayout
from darkstore_msgs.msg import Layout as LayoutMsg
from darkstore_msgs.srv import LoadLayout, RecomputeLayout
from rclpy.action import ActionServer
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn

from darkstore_sim.layout import Layout, LayoutError, load_layout
from darkstore_sim.lifetime import declare_autostart, run_node
from darkstore_sim.messages import layout_to_msg
from darkstore_sim.params import read_only
from darkstore_sim.qos import LATCHED
from darkstore_slotting.pipeline import run_pipeline, SlottingParams

_DEFAULTS = SlottingParams()
PARAMS: dict[str, tuple[Any, str]] = {
    'layout_file': ('', "ready layout.json to publish; '' = compute from data_dir"),
    'data_dir': ('', "transaction log folder (Instacart files) or order_id,sku CSV; "
                     "'' = generated data"),
    'format': ('instacart', "'instacart' or 'csv'"),
    'n_skus': (0, 'SKUs to slot, the most frequent first; 0 = one per slot'),
    'rows': (13, 'store rows (standard aisle layout)'),
    'cols': (13, 'store columns'),
    'cross_aisle_every': (0, 'a cross aisle after every N shelf rows; 0 = none'),
    'method': ('route', 'route (pair-model warm start, then annealing on the mean pick route '
                        'station -> items -> station), ilp_swap, ilp, frequency, abc or random'),
    'route_moves': (5000, 'annealing moves of the route method (the deterministic work limit)'),
    'route_sample': (2000, 'training orders in the route objective'),
    'extra_faces': (-1, 'slots for extra faces of fast movers: -1 = every slot left over by '
                        'n_skus, k = at most k (the stock trimmed to slots - k when n_skus is 0)'),
    'lam': (1.0, 'weight of the pair-affinity travel term (lambda)'),
    'top_k': (30, 'affine pairs linearised in the ILP (the swap search uses all)'),
    'time_limit': (_DEFAULTS.time_limit, 'HiGHS seconds, a safety cap (ilp, ilp_swap, warm '
                                         'start ilp); the stop is ilp_gap, unless this '
                                         'cap comes first: then the layout depends on '
                                         'machine speed'),
    'ilp_gap': (_DEFAULTS.ilp_gap, 'HiGHS stops at this proven relative gap of the pair '
                                   'surrogate: the deterministic work limit of the ILP'),
    'seed': (0, 'seed of generated data and of the random/ABC baselines'),
    'generate_orders': (5000, 'orders to generate when data_dir is empty'),
    'output_file': ('', "write the published layout.json here; '' = do not write"),
    'report_file': ('', "write the slotting report JSON here; '' = do not write"),
    'frame_id': ('map', 'frame of the Layout header'),
}
"""Parameter name → (default, description). Names equal SlottingParams fields where shared."""


class SlottingNode(LifecycleNode):
    """Publishes the latched layout; recomputes or reloads it on request."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters and interfaces; ``kwargs`` go to ``LifecycleNode`` (tests)."""
        super().__init__('slotting_node', **kwargs)
        self.configured = False   # a layout asked for before configure would be replaced
        for name, (default, text) in PARAMS.items():
            self.declare_parameter(name, default, read_only(text))
        self.group = ReentrantCallbackGroup()
        self.pub = self.create_lifecycle_publisher(LayoutMsg, 'layout', LATCHED)
        self.create_service(RecomputeLayout, 'recompute_layout', self.on_recompute,
                            callback_group=self.group)
        self.create_service(LoadLayout, 'load_layout', self.on_load, callback_group=self.group)
        self.action = ActionServer(self, ComputeLayout, 'compute_layout',
                                   execute_callback=self.execute_compute,
                                   callback_group=self.group)
        self.solving = threading.Lock()  # one solve at a time
        self.active = False
        self.layout: Layout | None = None
        self.layout_hash = ''
        declare_autostart(self, self.group)

    def param(self, name: str) -> Any:
        """Return a parameter value."""
        return self.get_parameter(name).value

    # --------------------------------------------------------- lifecycle
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Load ``layout_file`` or slot ``data_dir``; FAILURE (reason logged) if neither works."""
        path = self.param('layout_file')
        try:
            if path:
                self.use(load_layout(path), source=path)
            else:
                self.compute(self.param('data_dir'), self.param('format'),
                             self.param('n_skus'))
        except (LayoutError, ValueError) as exc:
            self.get_logger().error(f'configure failed, no layout: {exc}')
            return TransitionCallbackReturn.FAILURE
        self.configured = True
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start publishing: the layout goes out latched."""
        result = super().on_activate(state)
        self.active = True
        if self.layout is not None:
            self.publish(self.layout, 'activation')
        return result

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop publishing new layouts."""
        self.active = False
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Forget the layout (configure computes or loads it again)."""
        self.layout, self.layout_hash = None, ''
        self.configured = False
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop publishing for good (finalized); the rest goes with destroy_node."""
        self.active = False
        return super().on_deactivate(state)   # disables the lifecycle publishers

    # ------------------------------------------------------------- work
    def slotting_params(self, data_dir: str, fmt: str, n_skus: int) -> SlottingParams:
        """Build the pipeline parameters from the node's parameters and a request."""
        shared = {f.name for f in fields(SlottingParams)} & set(PARAMS)
        values = {name: self.param(name) for name in shared}
        values.update(data=data_dir or None, fmt=fmt, n_skus=n_skus or None,
                      generate_orders=int(self.param('generate_orders')))
        return SlottingParams(**values)

    def compute(self, data_dir: str, fmt: str, n_skus: int, progress=None) -> dict[str, Any]:
        """Run the slotting pipeline (one at a time) and use its layout; return its report."""
        params = self.slotting_params(data_dir, fmt, n_skus)
        self.get_logger().info(f'slotting {data_dir or "generated data"} ({fmt}) with '
                               f'{params.method}, lambda={params.lam}, top_k={params.top_k}')
        with self.solving:
            layout, report = run_pipeline(params, progress=progress)
        counts = report.get('validation', {})
        self.get_logger().info(f'validation: {json.dumps(counts, default=str)[:400]}')
        report_file = self.param('report_file')
        if report_file:
            Path(report_file).write_text(json.dumps(report, indent=1, default=str) + '\n')
        self.use(layout, source=data_dir or 'generated data')
        return report

    def use(self, layout: Layout, source: str) -> None:
        """Make ``layout`` the current one; publish it when active (optionally write it)."""
        out = self.param('output_file')
        if out:
            layout.save(out)
        self.layout, self.layout_hash = layout, layout.hash   # what every answer reports
        if self.active:
            self.publish(layout, source)
        else:
            self.get_logger().info(f'layout {layout.hash[:12]} from {source} is kept: it is '
                                   'published when the node is activated')

    def publish(self, layout: Layout, source: str) -> None:
        """Publish a layout on the latched topic."""
        msg = layout_to_msg(layout, self.get_clock().now().to_msg(), self.param('frame_id'))
        self.layout_hash = msg.layout_hash
        self.pub.publish(msg)
        self.get_logger().info(f'published layout {msg.layout_hash[:12]} from {source}: '
                               f'{len(layout.sku_slots)} SKUs in {len(layout.assignment)} slots, '
                               f'method {layout.method}')

    def _recompute(self, data_dir: str, fmt: str, n_skus: int, progress=None
                   ) -> tuple[bool, str, float, float]:
        if not self.configured:
            return False, NOT_CONFIGURED, 0.0, 0.0
        try:
            report = self.compute(data_dir, fmt or self.param('format'),
                                  int(n_skus) or int(self.param('n_skus')), progress)
        except (LayoutError, ValueError) as exc:
            self.get_logger().error(f'recompute failed, the layout stays: {exc}')
            return False, str(exc), 0.0, 0.0
        solver = report.get('solver', {})
        objective = float(report.get('objective', {}).get('total') or 0.0)
        later = '' if self.active else 'published when the node is activated; '
        message = (f'{len(self.layout.sku_slots)} SKUs slotted in {len(self.layout.assignment)} '
                   f'slots; {later}solver {solver}')[:500]
        return True, message, objective, float(solver.get('gap') or 0.0)

    def on_recompute(self, req: RecomputeLayout.Request,
                     res: RecomputeLayout.Response) -> RecomputeLayout.Response:
        """Service: slot again from another log; the old layout stays on failure."""
        res.success, res.message, res.objective, res.gap = self._recompute(
            req.data_dir, req.format, req.n_skus)
        res.layout_hash = self.layout_hash
        return res

    def execute_compute(self, goal_handle) -> ComputeLayout.Result:
        """Run a compute_layout goal, sending the pipeline's stage and progress as feedback."""
        req = goal_handle.request

        def progress(stage: str, share: float, best: float = 0.0) -> None:
            best = float(best) if math.isfinite(float(best)) else 0.0  # 0: not known yet
            goal_handle.publish_feedback(ComputeLayout.Feedback(
                stage=str(stage), progress=float(share), best_objective=best))

        progress('ingest', 0.0)
        ok, message, objective, gap = self._recompute(req.data_dir, req.format, req.n_skus,
                                                      progress)
        if ok:
            progress('publish', 1.0, objective)
            goal_handle.succeed()
        else:
            goal_handle.abort()
        return ComputeLayout.Result(success=ok, message=message, layout_hash=self.layout_hash,
                                    objective=objective, gap=gap)

    def on_load(self, req: LoadLayout.Request, res: LoadLayout.Response) -> LoadLayout.Response:
        """Service: publish a ready layout.json."""
        if not self.configured:
            res.success, res.message, res.layout_hash = False, NOT_CONFIGURED, self.layout_hash
            return res
        try:
            self.use(load_layout(req.path), source=req.path)
        except LayoutError as exc:
            res.success, res.message, res.layout_hash = False, str(exc), self.layout_hash
            return res
        res.success, res.layout_hash = True, self.layout_hash
        res.message = (f'{len(self.layout.sku_slots)} SKUs in {len(self.layout.assignment)} slots'
                       + ('' if self.active else '; published when the node is activated'))
        return res


NOT_CONFIGURED = ('slotting_node is not configured: its configure loads layout_file or slots '
                  'data_dir and would replace this layout; configure first')


def main(args: list[str] | None = None) -> None:
    """Run the slotting node until shutdown (a multi-threaded executor: solves never block it)."""
    run_node(SlottingNode, args, executor=lambda: MultiThreadedExecutor(num_threads=4))


if __name__ == '__main__':
    main()
