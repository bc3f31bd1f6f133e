# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The fleet sim node: N robots on one store, ticked together, with the fleet's traffic planner.

It holds a :class:`~darkstore_sim.fleet.FleetTwin` and resolves every
``tick_period`` one synchronous tick of all robots with the one conflict rule
(:func:`~darkstore_sim.fleet.resolve_moves`). Each robot's intent comes from
the fleet planner (``planner``: ``pibt``, ``prioritized`` or ``independent``,
:mod:`darkstore_sim.fleet_planners`, or a plug-in such as ``mappo``, the learned
fleet policy of ``darkstore_picker``, :mod:`darkstore_sim.planner_plugins`), unless a
``Move`` for that robot arrived since the last tick (teleoperation, or a learned
fleet policy driving it): then that move is the robot's intent. Like Open-RMF's
fleet manager, it is told *what* to pick (tasks from the fleet dispatcher) and
decides *how* robots walk.

The planner is built at configure from ``planner`` and its options, the
``planner_*`` parameters (:data:`~darkstore_sim.planner_plugins.PLANNER_OPTIONS`:
``planner_model_path``, ``planner_seed``, ``planner_deterministic``,
``planner_shield``, ``planner_lookahead``, ``planner_rollouts``, ``planner_orders``); each
planner takes the options its constructor names and ignores the others.
``planner`` is live (a new planner takes over at the next tick); the options
apply while the node is not active (set while unconfigured or inactive, or read
at the next configure). A planner or option that cannot apply (unknown name, a
model file that is missing, tampered with, not a fleet policy, or of the wrong
observation size) is refused with the reason, and a configure with it fails: the
node stays up and takes a better value.

Topics (one namespace per robot, ``robot_0`` … ``robot_{N-1}``, relative names):

* subscribes ``layout`` (latched; a layout on it replaces one loaded from
  ``layout_file``) and ``robot_k/move``;
* publishes ``fleet_state`` (``darkstore_msgs/FleetState``: every robot's cell,
  mode, tasks, counters) and ``robot_k/robot_state`` every tick, ``robot_k/pose``,
  ``map`` and ``markers`` (latched), ``/diagnostics`` (1 Hz: ticks, blocked
  waits, collisions, deadlocks, ``plan_ms_max``, ``plan_overruns`` (ticks whose work, the
  plan, the twin's tick and the publishing, outlasted ``tick_period``; the status is WARN
  while more than 5 % of the last 100 did),
  ``overrides`` by ``Move`` messages, and for a
  planner with a safety layer ``planner_decisions``, ``planner_overrides`` and
  ``planner_override_share`` (``mappo``: also ``planner_shield_overrides`` and, with its
  look-ahead, ``planner_lookahead_overrides``), for ``prioritized`` ``planner_replans``,
  ``planner_failures`` and ``planner_full_replans`` (``prioritized_orders`` also
  ``planner_planning_ticks``, ``planner_order_changes`` and ``planner_order_overrides``),
  :func:`~darkstore_sim.planner_plugins.planner_counters`);
* services ``robot_k/start_task`` (``StartTask``: the robot's next tour; refused
  while it has one; each SKU with several facings is targeted at the slot of the
  shortest route from the robot's cell, :meth:`~darkstore_sim.layout.Layout.pick_slots`,
  and the answer's ``slots`` say which), ``robot_k/cancel_task`` (``CancelPickList``: end the
  robot's tour where it stands) and ``set_robot_paused`` (``SetRobotPaused``).

A managed node like the sim node (configure loads the layout, activate starts
the ticks); ``autostart`` for ``ros2 run``.
"""

from __future__ import annotations

from collections import deque
import time
from typing import Any

from darkstore_msgs.msg import FleetRobotState, FleetState, Move, RobotState
from darkstore_msgs.msg import Layout as LayoutMsg
from darkstore_msgs.srv import CancelPickList, SetRobotPaused, StartTask
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid
from rcl_interfaces.msg import SetParametersResult
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from darkstore_sim.fleet import FleetTwin, WAIT
from darkstore_sim.layout import Layout, LayoutError, load_layout
from darkstore_sim.lifetime import declare_autostart, run_node
from darkstore_sim.messages import (
    diagnostics,
    layout_from_msg,
    markers,
    NOT_ACTIVE,
    occupancy_grid,
    pose_msg,
)
from darkstore_sim.params import inactive_only, live, read_only
from darkstore_sim.planner_plugins import (
    ignored_options,
    make_planner,
    planner_counters,
    planner_names,
    PLANNER_OPTIONS,
)
from darkstore_sim.qos import (
    COMMANDS,
    DIAGNOSTICS,
    DIAGNOSTICS_TOPIC,
    FLEET,
    LATCHED,
    VISUAL,
)

OVERRUN_WINDOW = 100
"""Ticks over which the share of ticks that outlasted ``tick_period`` is taken."""
OVERRUN_SHARE = 0.05
"""Above this share of late plans in the window the fleet's status is WARN."""


class FleetSimNode(LifecycleNode):
    """The fleet twin of one store, its traffic planner and one namespace per robot."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters and interfaces; ``kwargs`` go to ``LifecycleNode`` (tests)."""
        super().__init__('fleet_sim_node', **kwargs)
        p = self.declare_parameter
        p('layout_file', '', read_only(
            "layout.json; '' waits for the latched `layout` topic "
            '(a layout on it replaces the file)'))
        p('robot_count', 3, read_only('robots robot_0 ... robot_{N-1}', int_range=(1, 256)))
        p('planner', 'pibt', live(f'fleet planner: {", ".join(planner_names())}'))
        for opt in PLANNER_OPTIONS:
            p(opt.parameter, opt.default, inactive_only(opt.description,
                                                        int_range=opt.int_range))
        p('tick_period', 0.1, live('seconds (node clock) per synchronous tick of all robots',
                                   float_range=(0.001, 60.0)))
        p('pick_ticks', 1, read_only('ticks per item picked at the face', int_range=(0, 100)))
        p('drop_ticks', 1, read_only('ticks of the drop-off at a station cell',
                                     int_range=(0, 100)))
        p('humans', 0, read_only('human pickers sharing the floor', int_range=(0, 64)))
        p('deadlock_ticks', 50, read_only('ticks without progress that make a deadlock',
                                          int_range=(1, 100000)))
        p('frame_id', 'map', read_only('frame of map, poses and markers'))
        self.n = int(self.get_parameter('robot_count').value)
        self.names = [f'robot_{k}' for k in range(self.n)]
        self.planner: Any = None   # built at configure (or by a parameter set)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.layout: Layout | None = None
        self.layout_hash = ''
        self.twin: FleetTwin | None = None
        # the last valid latched `layout` message (a cleanup forgets the twin, not the topic)
        self.topic_layout: tuple[Layout, str] | None = None
        self.active = False
        self.finalized = False   # after the lifecycle shutdown: nothing will start again
        self.override: dict[int, Move] = {}
        self.last_seq = [0] * self.n
        self.counts = {'ticks': 0, 'deadlocks': 0, 'overrides': 0, 'rejected': 0,
                       'plan_ms_max': 0.0, 'plan_overruns': 0}
        # whether each of the last OVERRUN_WINDOW ticks (plan, twin, publishing) outlasted
        # tick_period
        self._late: deque[bool] = deque(maxlen=OVERRUN_WINDOW)
        self.fleet_pub = self.create_lifecycle_publisher(FleetState, 'fleet_state', FLEET)
        self.map_pub = self.create_lifecycle_publisher(OccupancyGrid, 'map', LATCHED)
        self.marker_pub = self.create_lifecycle_publisher(MarkerArray, 'markers', LATCHED)
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS)
        self.state_pubs, self.pose_pubs = [], []
        for k, name in enumerate(self.names):
            self.state_pubs.append(self.create_lifecycle_publisher(
                RobotState, f'{name}/robot_state', COMMANDS))
            self.pose_pubs.append(self.create_lifecycle_publisher(
                PoseStamped, f'{name}/pose', VISUAL))
            self.create_subscription(Move, f'{name}/move',
                                     lambda m, k=k: self.on_move(k, m), COMMANDS)
            self.create_service(StartTask, f'{name}/start_task',
                                lambda req, res, k=k: self.on_start_task(k, req, res))
            self.create_service(CancelPickList, f'{name}/cancel_task',
                                lambda req, res, k=k: self.on_cancel(k, req, res))
        self.create_service(SetRobotPaused, 'set_robot_paused', self.on_pause)
        self.create_subscription(LayoutMsg, 'layout', self.on_layout_msg, LATCHED)
        self.tick_timer = self.create_timer(float(self.get_parameter('tick_period').value),
                                            self.tick)
        self.create_timer(1.0, self.publish_diagnostics)
        declare_autostart(self)

    def planner_settings(self, changes: dict[str, Any] | None = None
                         ) -> tuple[str, dict[str, Any]]:
        """Return the planner name and its options from the parameters, with ``changes``."""
        changes = changes or {}
        value = lambda name: changes.get(name, self.get_parameter(name).value)  # noqa: E731
        return str(value('planner')), {o.name: value(o.parameter) for o in PLANNER_OPTIONS}

    def build_planner(self, name: str, options: dict[str, Any]) -> Any:
        """Return a planner reset on the twin (if any); ``ValueError`` with the reason."""
        planner = make_planner(name, options)
        if self.twin is not None:
            planner.reset(self.twin)   # e.g. a policy that does not fit the store
        ignored = ignored_options(name, options)
        if ignored:
            self.get_logger().info(f'planner {name} ignores '
                                   f'{", ".join("planner_" + k for k in ignored)}')
        return planner

    def on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Apply ``planner`` and ``tick_period`` at once; the options only while not active.

        A planner or option that cannot apply is refused with the reason.
        """
        changes = {prm.name: prm.value for prm in params}
        options = sorted(o.parameter for o in PLANNER_OPTIONS if o.parameter in changes)
        if options and self.active:
            return SetParametersResult(successful=False, reason=(
                f'{", ".join(options)} apply only while the node is not active: '
                f'`ros2 lifecycle set {self.get_fully_qualified_name()} deactivate`, set '
                f'them, then activate (or set them in the parameter file, read at configure)'))
        by_parameter = {o.parameter: o for o in PLANNER_OPTIONS}
        try:   # every option on its own terms, whichever planner runs now
            for name in options:
                by_parameter[name].check(changes[name])
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        if options or 'planner' in changes:
            try:
                self.planner = self.build_planner(*self.planner_settings(changes))
            except ValueError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        if options or 'planner' in changes or 'tick_period' in changes:
            self._late.clear()   # late plans judged against the old planner or period
        if 'tick_period' in changes:
            self.destroy_timer(self.tick_timer)
            self.tick_timer = self.create_timer(float(changes['tick_period']), self.tick)
        return SetParametersResult(successful=True)

    # --------------------------------------------------------- lifecycle
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Build the planner, load ``layout_file`` (FAILURE with the reason if either is bad)."""
        name, options = self.planner_settings()
        try:
            self.planner = self.build_planner(name, options)
        except ValueError as exc:   # e.g. a plug-in whose model is refused
            self.planner = None
            self.get_logger().error(
                f'configure failed: {exc}; set `planner` ({", ".join(planner_names())}) or '
                f'its planner_* options to values that load, then `ros2 lifecycle set '
                f'{self.get_fully_qualified_name()} configure` and `activate`')
            return TransitionCallbackReturn.FAILURE
        path = self.get_parameter('layout_file').value
        if path:
            try:
                layout = load_layout(path)
                self.use_layout(layout, layout.hash, source=path)
            except (LayoutError, ValueError) as exc:
                self.get_logger().error(f'configure failed: {exc}')
                return TransitionCallbackReturn.FAILURE
        elif self.twin is None and self.topic_layout is not None:
            try:   # the latched message arrived once, before a cleanup: still the store's
                self.use_layout(*self.topic_layout, source='topic (latched, kept)')
            except ValueError as exc:
                self.get_logger().error(f'configure failed: {exc}')
                return TransitionCallbackReturn.FAILURE
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start ticking; publish map and markers."""
        result = super().on_activate(state)
        self.active = True
        self._late.clear()   # the late-plan window counts this activation's ticks only
        self.publish_layout_views()
        return result

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop ticking (robots hold where they are)."""
        self.active = False
        return super().on_deactivate(state)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop ticking and serving for good (finalized); the publishers stop.

        rclpy's default only reports success: the node went on ticking, publishing
        ``fleet_state`` and starting tours after ``ros2 lifecycle set ... shutdown``.
        """
        self.active, self.finalized = False, True
        result = super().on_deactivate(state)   # disables the lifecycle publishers
        # no fleet_state publisher left: a dispatcher fails the running pick-lists at once
        # instead of waiting for an activate that cannot come
        self.destroy_lifecycle_publisher(self.fleet_pub)
        return result

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Forget the twin and the planner (configure builds both again)."""
        self.layout, self.layout_hash, self.twin = None, '', None
        self.planner = None
        return TransitionCallbackReturn.SUCCESS

    # ------------------------------------------------------------ layout
    def use_layout(self, layout: Layout, layout_hash: str, source: str) -> None:
        """Build the fleet twin on ``layout`` (an unchanged layout keeps it)."""
        if layout_hash == self.layout_hash:
            return
        g = self.get_parameter
        twin = FleetTwin(layout.store, self.n, pick_ticks=int(g('pick_ticks').value),
                         drop_ticks=int(g('drop_ticks').value), humans=int(g('humans').value),
                         deadlock_ticks=int(g('deadlock_ticks').value))
        if self.planner is not None:
            self.planner.reset(twin)   # first: a planner that refuses the store keeps the old one
        self.layout, self.layout_hash, self.twin = layout, layout_hash, twin
        self.override.clear()
        self.get_logger().info(f'fleet of {self.n} on layout {layout_hash[:12]} from {source}: '
                               f'{len(layout.sku_slots)} SKUs in {len(layout.assignment)} '
                               f'slots, {len(layout.store.stations)} station cells, planner '
                               f'{getattr(self.planner, "name", None)}'
                               + (f' (shield {self.planner.shield})'
                                  if isinstance(getattr(self.planner, 'shield', None), str)
                                  else '')
                               + (f', look-ahead {self.planner.lookahead} ticks x '
                                  f'{self.planner.rollouts} draws'
                                  if getattr(self.planner, 'lookahead', 0) else ''))
        if self.active:
            self.publish_layout_views()

    def on_layout_msg(self, msg: LayoutMsg) -> None:
        """Latched layout from the slotting node."""
        try:
            layout = layout_from_msg(msg)
            self.use_layout(layout, msg.layout_hash, 'topic')
        except (LayoutError, ValueError) as exc:
            self.get_logger().error(f'layout refused: {exc}')
            return
        self.topic_layout = (layout, msg.layout_hash)

    def publish_layout_views(self) -> None:
        """Publish the latched map and markers."""
        if self.layout is None:
            return
        stamp = self.get_clock().now().to_msg()
        frame = self.get_parameter('frame_id').value
        self.map_pub.publish(occupancy_grid(self.layout.store, stamp, frame))
        self.marker_pub.publish(markers(self.layout, (), stamp, frame))

    # ------------------------------------------------------------- tasks
    def on_start_task(self, k: int, req: StartTask.Request,
                      res: StartTask.Response) -> StartTask.Response:
        """Give robot ``k`` its next tour (one pick-list)."""
        if not self.active:
            res.success = False
            res.message = ('fleet_sim_node is shut down (finalized)' if self.finalized
                           else f'fleet_sim_node is {NOT_ACTIVE}')
            return res
        if self.twin is None:
            res.success, res.message = False, 'fleet_sim_node has no layout'
            return res
        if req.layout_hash and req.layout_hash != self.layout_hash:
            res.success, res.message = False, 'layout mismatch'
            return res
        sku_slots = self.layout.sku_slots
        unknown = [s for s in req.skus if s not in sku_slots]
        if unknown or not req.skus or not req.pick_list_id:
            res.success = False
            res.message = f'unknown skus {unknown[:5]}' if unknown else 'empty pick-list or id'
            return res
        if self.twin.tasks[k] is not None:     # refuse before any routing work
            res.success = False
            res.message = f'{self.twin.robot_ids[k]} already runs {self.twin.tasks[k].task_ids}'
            return res
        try:  # the facing of each SKU, chosen once here from where the robot stands
            slots = self.layout.pick_slots(req.skus, self.twin.cell(self.twin.pos[k]))
            self.twin.assign(k, [req.pick_list_id], slots, [len(req.skus)])
        except ValueError as exc:
            res.success, res.message = False, str(exc)
            return res
        res.success, res.message, res.slots = True, 'started', slots
        res.state = self.robot_state(k)
        return res

    def on_cancel(self, k: int, req: CancelPickList.Request,
                  res: CancelPickList.Response) -> CancelPickList.Response:
        """End robot ``k``'s tour where it stands."""
        task = self.twin.tasks[k] if self.twin is not None else None
        if task is None or (req.pick_list_id and req.pick_list_id not in task.task_ids):
            res.success, res.message = False, f'{self.names[k]} does not run that pick-list'
            return res
        self.twin.cancel(k)
        res.success, res.message = True, 'cancelled'
        return res

    def on_pause(self, req: SetRobotPaused.Request,
                 res: SetRobotPaused.Response) -> SetRobotPaused.Response:
        """Pause or resume one robot of the fleet."""
        if req.robot_id not in self.names or self.twin is None:
            res.success = False
            res.message = f'robot {req.robot_id!r} does not exist (fleet: {", ".join(self.names)})'
            return res
        self.twin.pause(self.names.index(req.robot_id), req.paused)
        res.success, res.message = True, 'paused' if req.paused else 'resumed'
        return res

    def on_move(self, k: int, msg: Move) -> None:
        """Take a move for robot ``k`` as its intent for the next tick (instead of the plan)."""
        if msg.direction > Move.WAIT or msg.seq <= self.last_seq[k]:
            self.counts['rejected'] += 1
            return
        self.override[k] = msg

    # -------------------------------------------------------------- tick
    def tick(self) -> None:
        """Plan, resolve one synchronous tick, publish every robot and the fleet."""
        if not self.active or self.twin is None or self.planner is None:
            return
        t0 = time.perf_counter()
        try:
            intents = self.planner.plan(self.twin)
        except Exception as exc:  # noqa: BLE001 - a plug-in's failure holds the fleet, not the node
            self.get_logger().error(f'planner {getattr(self.planner, "name", "?")} failed: '
                                    f'{exc!r}; every robot waits this tick',
                                    throttle_duration_sec=5.0)
            intents = [WAIT] * self.n
        plan_ms = (time.perf_counter() - t0) * 1e3
        for k, msg in self.override.items():
            intents[k] = int(msg.direction)
            self.last_seq[k] = msg.seq
        self.counts['overrides'] += len(self.override)
        self.override.clear()
        result = self.twin.tick(intents)
        self.counts['ticks'] += 1
        self.counts['deadlocks'] += int(result['deadlock'])
        self.counts['plan_ms_max'] = max(self.counts['plan_ms_max'], round(plan_ms, 3))
        stamp = self.get_clock().now().to_msg()
        frame = self.get_parameter('frame_id').value
        for k in range(self.n):
            self.state_pubs[k].publish(self.robot_state(k))
            self.pose_pubs[k].publish(pose_msg(self.twin.cell(self.twin.pos[k]), stamp, frame))
        self.fleet_pub.publish(self.fleet_state())
        # the whole tick (plan, twin, publishing) against its period
        tick_ms = (time.perf_counter() - t0) * 1e3
        period_ms = 1e3 * float(self.get_parameter('tick_period').value)
        self._late.append(tick_ms > period_ms)
        if tick_ms > period_ms:
            self.counts['plan_overruns'] += 1
            self.get_logger().warning(
                f'the tick took {tick_ms:.0f} ms (planner {getattr(self.planner, "name", "?")}: '
                f'{plan_ms:.0f} ms), longer than tick_period ({period_ms:.0f} ms): the fleet '
                'ticks slower than asked (a lighter planner, a shorter planner_lookahead, fewer '
                'planner_rollouts or planner_orders, or a longer tick_period)',
                throttle_duration_sec=10.0)

    def robot_state(self, k: int) -> RobotState:
        """Return robot ``k`` as a ``RobotState`` (the per-robot view single-robot tools read)."""
        twin, slots = self.twin, self.layout.assignment
        task = twin.tasks[k]
        msg = RobotState()
        msg.header = Header(stamp=self.get_clock().now().to_msg(),
                            frame_id=self.get_parameter('frame_id').value)
        msg.robot_id = self.names[k]
        msg.row, msg.col = twin.cell(twin.pos[k])
        msg.steps, msg.collisions = int(twin.steps[k]), int(twin.collisions[k])
        if task is not None:
            msg.active_pick_list = task.task_ids[0]
            left = [s for _, group in task.stops[task.next_stop:] for s in group]
            done = [s for s in task.slots if s not in set(left)]
            msg.picked_skus = [slots[s].sku for s in done]
            msg.remaining_skus = [slots[s].sku for s in left]
        msg.last_move_seq = self.last_seq[k]
        msg.last_move_result = (RobotState.RESULT_COLLISION if twin.last_blocked[k]
                                else RobotState.RESULT_MOVED)
        msg.layout_hash = self.layout_hash
        return msg

    def fleet_state(self) -> FleetState:
        """Return every robot of the fleet as a ``FleetState``."""
        msg = FleetState(name=self.get_namespace().strip('/'), tick=self.twin.tick_count)
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.header.frame_id = self.get_parameter('frame_id').value
        msg.robots = [FleetRobotState(**self.twin.robot_state(k)) for k in range(self.n)]
        for k, r in enumerate(msg.robots):
            r.robot_id = self.names[k]
            r.blocked_waits = int(self.twin.waits[k])  # refused or held back (waits ⊇ refusals)
        return msg

    def diagnostic_values(self) -> dict[str, Any]:
        """Return the key/values of the fleet's diagnostics status."""
        values: dict[str, Any] = dict(self.counts)
        if self.twin is not None:
            values.update(blocked_waits=int(self.twin.blocked_waits.sum()),
                          collisions=int(self.twin.collisions.sum()),
                          completed=len(self.twin.completed))
        values.update({f'planner_{k}': v for k, v in planner_counters(self.planner).items()})
        return values

    def publish_diagnostics(self) -> None:
        """Publish ticks, blocking, collisions, deadlocks, planner time and safety-layer counts.

        The level is WARN while the fleet is not active, and while more than
        :data:`OVERRUN_SHARE` × :data:`OVERRUN_WINDOW` of the last :data:`OVERRUN_WINDOW`
        ticks (plan, twin, publishing) outlasted ``tick_period``, counted since the last
        activation or change
        of planner, option or ``tick_period`` (``plan_overruns`` counts them all; a rare late
        tick, as the look-ahead's tail makes, stays OK).
        ``overrides`` counts ``Move`` messages that replaced a planned intent;
        ``planner_overrides`` counts decisions where the planner's own safety layer
        changed its action (only for a planner that keeps such counters).
        """
        values = self.diagnostic_values()
        message = f'{self.n} robots, planner {getattr(self.planner, "name", None)}'
        late = sum(self._late)
        slow = late > OVERRUN_SHARE * OVERRUN_WINDOW   # of a full window: no flicker at start
        if slow:
            message += (f'; the tick outlasted tick_period on {late} of the last '
                        f'{len(self._late)} ticks: the fleet ticks slower than asked')
        self.diag_pub.publish(diagnostics(
            f'{self.get_fully_qualified_name()}: fleet', 'darkstore_fleet',
            self.twin is not None and self.active and not slow, message, values,
            self.get_clock().now().to_msg()))


def main(args: list[str] | None = None) -> None:
    """Run the fleet sim until shutdown."""
    run_node(FleetSimNode, args)


if __name__ == '__main__':
    main()
