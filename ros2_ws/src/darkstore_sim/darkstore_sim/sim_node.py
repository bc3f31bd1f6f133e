# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The sim node: holds the digital twin and is the authority on robot cells and picks.

Topics (relative, so a namespace per robot or per store works; ``R/`` is the
robot prefix, empty for the single default robot):

* subscribes ``layout`` (``darkstore_msgs/Layout``, latched; a layout on it
  replaces one loaded from ``layout_file``) and ``R/move`` (``darkstore_msgs/Move``);
* publishes ``R/robot_state`` (``darkstore_msgs/RobotState``) after every
  move, task start and at ``state_rate`` Hz, ``R/pose``
  (``geometry_msgs/PoseStamped``), ``R/path`` (``nav_msgs/Path``, the trail of
  the active pick-list), ``map`` (``nav_msgs/OccupancyGrid``, latched),
  ``markers`` (``visualization_msgs/MarkerArray``, latched) and
  ``diagnostics`` (``diagnostic_msgs/DiagnosticArray``, 1 Hz);
* services ``R/start_task`` (``StartTask``), ``R/reset_robot``
  (``ResetRobot``) and ``~/load_layout`` (``LoadLayout``: use a file in this twin
  only; private, ``/sim_node/load_layout``, because the slotting node's ``load_layout``
  is the graph's: it publishes the layout that every node, this one too, follows).

``start_task`` resolves the pick-list once, from the robot's cell: each SKU
with several facings is targeted at the slot of the shortest route
(:meth:`~darkstore_sim.layout.Layout.pick_slots`); the answer's ``slots`` say
which, so the picker steers to the same ones.

A malformed or out-of-range move is rejected (logged, counted, echoed as
``RESULT_REJECTED``); the node keeps running.

Lifecycle (``rclpy.lifecycle``): *configure* loads ``layout_file`` (or waits for
the latched topic), *activate* starts applying moves and tasks and publishes
map, markers and states, *deactivate* refuses moves and tasks again (the twin
keeps its state), *cleanup* forgets the twin. With ``autostart`` (the default,
for ``ros2 run``) the node configures and activates itself; the bring-up's
lifecycle manager drives it with ``autostart:=false``.

Time: with ``publish_clock`` the node owns ``/clock``: sim time runs at
``real_time_factor`` times the wall clock, and every node started with
``use_sim_time:=true`` (this one included) follows it, so ``step_period`` is in
sim seconds and a factor of 10 runs a store ten times faster than real time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from darkstore_msgs.msg import Layout as LayoutMsg
from darkstore_msgs.msg import Move, RobotState
from darkstore_msgs.srv import LoadLayout, ResetRobot, StartTask
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from visualization_msgs.msg import MarkerArray

from darkstore_sim.layout import Layout, LayoutError, load_layout
from darkstore_sim.lifetime import declare_autostart, run_node
from darkstore_sim.messages import (
    diagnostics,
    layout_from_msg,
    markers,
    NOT_ACTIVE,
    occupancy_grid,
    pose_msg,
    robot_state_msg,
    trail_poses,
)
from darkstore_sim.params import live, read_only
from darkstore_sim.qos import (
    CLOCK,
    COMMANDS,
    DIAGNOSTICS,
    DIAGNOSTICS_TOPIC,
    LATCHED,
    PATH_LENGTH,
    VISUAL,
)
from darkstore_sim.store import Direction
from darkstore_sim.twin import Twin


@dataclass
class _RobotIO:
    """Per-robot publishers and the last applied command."""

    state_pub: object
    pose_pub: object
    path_pub: object
    last_seq: int = 0
    last_result: int = RobotState.RESULT_NONE


class SimNode(LifecycleNode):
    """Digital twin of one store with one or more robots."""

    def __init__(self, node_name: str = 'sim_node', **kwargs: Any) -> None:
        """Declare the parameters and interfaces; ``kwargs`` go to ``LifecycleNode`` (tests)."""
        super().__init__(node_name, **kwargs)
        self.e_stop = False  # a robot driver's emergency stop (fake_hardware_node sets it)
        p = self.declare_parameter
        p('layout_file', '', read_only(
            "layout.json to load on configure; '' waits for the latched `layout` topic "
            '(a layout on it replaces the file)'))
        p('robots', [''], read_only(
            "robot names; each gets topics under its name ('' = the node's "
            'namespace itself, the single-robot default)'))
        p('frame_id', 'map', read_only('frame of map, poses and markers'))
        p('resolution', 1.0, read_only('metres per grid cell', float_range=(1e-3, 100.0)))
        p('state_rate', 2.0, read_only(
            'Hz of periodic robot_state publication (0 disables; states are '
            'always published after each move)', float_range=(0.0, 1000.0)))
        p('allow_idle_moves', False, live(
            'accept moves for a robot with no active pick-list (teleoperation)'))
        p('step_period', 0.0, live(
            'seconds (node clock: sim seconds with use_sim_time) the robot takes per move '
            '(0 = instantly): a move is applied this long after it arrives',
            float_range=(0.0, 60.0)))
        p('publish_clock', False, read_only(
            'own /clock: sim time at real_time_factor x the wall clock (start every node '
            'with use_sim_time:=true)'))
        p('real_time_factor', 1.0, live('sim seconds per wall second when publish_clock',
                                        float_range=(0.01, 1000.0)))
        self.frame_id = self.get_parameter('frame_id').value
        self.resolution = float(self.get_parameter('resolution').value)
        self.allow_idle = bool(self.get_parameter('allow_idle_moves').value)
        self.step_period = float(self.get_parameter('step_period').value)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.pending: dict[str, list[Move]] = {}
        names = [str(n).strip('/') for n in self.get_parameter('robots').value] or ['']
        if len(set(names)) != len(names):
            raise ValueError(f'robot names must be unique, got {names}')
        self.robot_names = names

        self.active = False
        self.finalized = False   # after the lifecycle shutdown: nothing will start again
        self.layout: Layout | None = None
        self.layout_hash = ''
        self.twin: Twin | None = None
        # the last valid latched `layout` message (a cleanup forgets the twin, not the topic)
        self.topic_layout: tuple[Layout, str] | None = None
        self.counts = {'moves': 0, 'collisions': 0, 'rejected': 0, 'layouts': 0,
                       'layouts_rejected': 0}
        self.map_pub = self.create_lifecycle_publisher(OccupancyGrid, 'map', LATCHED)
        self.marker_pub = self.create_lifecycle_publisher(MarkerArray, 'markers', LATCHED)
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS)
        self.io: dict[str, _RobotIO] = {}
        for name in names:
            pre = f'{name}/' if name else ''
            self.io[name] = _RobotIO(
                self.create_lifecycle_publisher(RobotState, pre + 'robot_state', COMMANDS),
                self.create_lifecycle_publisher(PoseStamped, pre + 'pose', VISUAL),
                self.create_lifecycle_publisher(Path, pre + 'path', VISUAL))
            self.create_subscription(Move, pre + 'move',
                                     lambda m, n=name: self.on_move(n, m), COMMANDS)
            self.create_service(StartTask, pre + 'start_task',
                                lambda req, res, n=name: self.on_start_task(n, req, res))
            self.create_service(ResetRobot, pre + 'reset_robot',
                                lambda req, res, n=name: self.on_reset(n, req, res))
        # private: two servers of one name would both answer a call (the client shows one)
        self.create_service(LoadLayout, '~/load_layout', self.on_load_layout)
        self.create_subscription(LayoutMsg, 'layout', self.on_layout_msg, LATCHED)
        rate = float(self.get_parameter('state_rate').value)
        if rate > 0:
            self.create_timer(1.0 / rate, self.publish_all_states)
        self.create_timer(1.0, self.publish_diagnostics)
        if self.get_parameter('publish_clock').value:
            self.start_clock()
        declare_autostart(self)

    def on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Apply the live parameters (ranges are checked by rcl from the descriptors)."""
        for prm in params:
            if prm.name == 'step_period':
                self.step_period = float(prm.value)
            elif prm.name == 'allow_idle_moves':
                self.allow_idle = bool(prm.value)
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------ clock
    def start_clock(self) -> None:
        """Own ``/clock``: sim time advances ``real_time_factor`` x the wall time (steady)."""
        self.clock_pub = self.create_publisher(ClockMsg, '/clock', CLOCK)
        self.sim_ns = 0
        self.wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.wall_last = self.wall.now().nanoseconds
        self.create_timer(0.005, self.tick_clock, clock=self.wall)

    def tick_clock(self) -> None:
        """Advance and publish sim time."""
        now = self.wall.now().nanoseconds
        factor = float(self.get_parameter('real_time_factor').value)
        self.sim_ns += int((now - self.wall_last) * factor)
        self.wall_last = now
        msg = ClockMsg()
        msg.clock.sec, msg.clock.nanosec = divmod(self.sim_ns, 10**9)
        self.clock_pub.publish(msg)

    # --------------------------------------------------------- lifecycle
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Load ``layout_file`` (FAILURE if it is bad), or use or wait for the latched topic."""
        path = self.get_parameter('layout_file').value
        if path:
            try:
                layout = load_layout(path)
            except LayoutError as exc:
                self.get_logger().error(f'layout_file rejected: {exc}')
                self.counts['layouts_rejected'] += 1
                return TransitionCallbackReturn.FAILURE
            self.use_layout(layout, layout.hash, source=path)
        elif self.twin is None and self.topic_layout is not None:
            # the latched message arrived once, before a cleanup: it is still the store's
            self.use_layout(*self.topic_layout, source='topic (latched, kept)')
        elif self.twin is None:
            self.get_logger().info('waiting for a layout on the latched `layout` topic')
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Serve moves and tasks; publish map, markers and every robot's state."""
        result = super().on_activate(state)
        self.active = True
        if self.twin is not None:
            self.publish_layout_views()
            self.publish_all_states()
        return result

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Refuse moves and tasks; moves in flight are dropped."""
        self.active = False
        self.pending.clear()
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Forget the twin and its layout."""
        self.layout, self.layout_hash, self.twin = None, '', None
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop serving for good (finalized): moves in flight are dropped, publishers stop."""
        self.active, self.finalized = False, True
        self.pending.clear()
        return super().on_deactivate(state)   # disables the lifecycle publishers

    # ----------------------------------------------------------- layout
    def use_layout(self, layout: Layout, layout_hash: str, source: str) -> None:
        """Make ``layout`` the twin's store; an unchanged layout keeps the robots as they are."""
        if layout_hash == self.layout_hash:
            self.get_logger().info(f'layout {layout_hash[:12]} from {source} is unchanged; '
                                   'robots keep their state')
            return
        self.layout, self.layout_hash = layout, layout_hash
        self.twin = Twin(layout.store)
        self.pending.clear()  # a move in flight was for the old twin: it never lands on this one
        free = [c for c in layout.store.walkable_cells if c != layout.store.depot]
        for k, name in enumerate(self.robot_names):
            # The first robot starts at the depot, the others on the next free cells.
            self.twin.add_robot(name, layout.store.depot if k == 0 else free[k - 1])
            self.io[name].last_seq = 0
            self.io[name].last_result = RobotState.RESULT_NONE
        self.counts['layouts'] += 1
        if self.active:
            self.publish_layout_views()
        self.get_logger().info(
            f'layout {layout_hash[:12]} from {source}: {layout.store.rows}x{layout.store.cols}, '
            f'{len(layout.store.slots)} slots, {len(layout.sku_slots)} SKUs ({layout.method})')
        self.publish_all_states()

    def publish_layout_views(self) -> None:
        """Publish the latched map and markers of the current layout."""
        stamp = self.get_clock().now().to_msg()
        self.map_pub.publish(occupancy_grid(self.layout.store, stamp, self.frame_id,
                                            self.resolution))
        self.publish_markers()

    def on_layout_msg(self, msg: LayoutMsg) -> None:
        """Latched layout from the slotting node."""
        try:
            layout = layout_from_msg(msg)
        except LayoutError as exc:
            self.counts['layouts_rejected'] += 1
            self.get_logger().error(f'layout message rejected: {exc}')
            return
        self.topic_layout = (layout, msg.layout_hash)
        self.use_layout(layout, msg.layout_hash, source='topic')

    def on_load_layout(self, req: LoadLayout.Request,
                       res: LoadLayout.Response) -> LoadLayout.Response:
        """Service: load a layout.json file."""
        try:
            layout = load_layout(req.path)
        except LayoutError as exc:
            self.counts['layouts_rejected'] += 1
            res.success, res.message = False, str(exc)
            res.layout_hash = self.layout_hash
            return res
        self.use_layout(layout, layout.hash, source=req.path)
        res.success, res.layout_hash = True, self.layout_hash
        res.message = (f'{len(layout.sku_slots)} SKUs in {len(layout.assignment)} of '
                       f'{len(layout.store.slots)} slots')
        return res

    # ------------------------------------------------------------ tasks
    def on_start_task(self, name: str, req: StartTask.Request,
                      res: StartTask.Response) -> StartTask.Response:
        """Service: begin a pick-list on one robot."""
        if not self.active:
            res.success = False
            res.message = ('sim_node is shut down (finalized)' if self.finalized
                           else f'sim_node is {NOT_ACTIVE}')
            return res
        if self.twin is None or self.layout is None:
            res.success, res.message = False, 'no layout loaded'
            return res
        if req.layout_hash and req.layout_hash != self.layout_hash:
            res.success = False
            res.message = (f'layout mismatch: caller has {req.layout_hash[:12]}, '
                           f'twin has {self.layout_hash[:12]}')
            return res
        sku_slots = self.layout.sku_slots
        unknown = [s for s in req.skus if s not in sku_slots]
        if unknown or not req.skus or not req.pick_list_id:
            res.success = False
            res.message = (f'unknown skus {unknown[:5]}' if unknown
                           else 'empty pick-list or id')
            return res
        try:  # the facing of each SKU, chosen once here from where the robot stands
            slots = self.layout.pick_slots(req.skus, self.twin.robots[name].cell)
        except ValueError as exc:
            res.success, res.message = False, str(exc)
            return res
        self.pending.pop(name, None)  # moves of a previous task must not land on this one
        self.twin.start_task(name, req.pick_list_id, slots)
        res.success, res.message, res.slots = True, 'started', slots
        res.state = self.publish_state(name)
        self.publish_markers()
        return res

    def on_reset(self, name: str, req: ResetRobot.Request,
                 res: ResetRobot.Response) -> ResetRobot.Response:
        """Service: put a robot on a cell and clear its task."""
        if self.twin is None:
            res.success, res.message = False, 'no layout loaded'
            return res
        cell = self.twin.store.depot if req.use_depot else (req.row, req.col)
        if not self.twin.store.is_walkable(cell) or cell in self.twin.occupied(exclude=name):
            res.success, res.message = False, f'cell {cell} is not free floor'
            return res
        self.twin.add_robot(name, cell)
        res.success, res.message = True, f'robot at {cell}'
        self.publish_state(name)
        return res

    # ------------------------------------------------------------ moves
    def _reject(self, name: str, msg: Move, why: str) -> None:
        self.counts['rejected'] += 1
        self.io[name].last_result = RobotState.RESULT_REJECTED
        self.get_logger().warning(f'move {msg.seq} for robot {name!r} rejected: {why}')
        self.publish_state(name)

    def on_move(self, name: str, msg: Move) -> None:
        """Apply one move with the twin's collision rule."""
        io = self.io[name]
        if not self.active:
            self.counts['rejected'] += 1
            self.get_logger().warning(f'move {msg.seq} for robot {name!r} rejected: '
                                      'sim_node is not active')
            return
        if self.twin is None:
            self._reject(name, msg, 'no layout loaded')
            return
        robot = self.twin.robots[name]
        if msg.direction > Move.WAIT:
            self._reject(name, msg, f'direction {msg.direction} is not one of 0..4')
            return
        if msg.seq <= io.last_seq:
            self._reject(name, msg, f'stale seq {msg.seq} (last applied {io.last_seq})')
            return
        if not robot.task_id and not self.allow_idle:
            self._reject(name, msg, 'robot has no active pick-list (allow_idle_moves is false)')
            return
        if robot.task_id and msg.pick_list_id != robot.task_id:
            self._reject(name, msg, f'move is for pick-list {msg.pick_list_id!r}, robot works '
                                    f'on {robot.task_id!r}')
            return
        if self.step_period > 0:
            # The robot is busy for step_period; the move lands when the timer fires.
            if any(m.seq == msg.seq for m in self.pending.get(name, [])):
                return  # the picker re-sent a move that is already on its way
            self.pending.setdefault(name, []).append(msg)
            if len(self.pending[name]) == 1:
                self._arm(name)
            return
        self.apply(name, msg)

    def _arm(self, name: str) -> None:
        armed = self.pending.get(name)

        def fire() -> None:
            timer.cancel()
            self.destroy_timer(timer)
            queue = self.pending.get(name)
            if queue is not armed:  # cleared since (a new layout or task, a deactivation):
                return              # a move sent after that arms its own full step_period
            if queue:
                self.apply(name, queue.pop(0))
            if queue:
                self._arm(name)

        timer = self.create_timer(self.step_period, fire)

    def apply(self, name: str, msg: Move) -> None:
        """Apply a validated move to the twin and publish the new state."""
        io = self.io[name]
        if not self.active or self.twin is None or name not in self.twin.robots:
            return  # the layout changed while the move was in flight
        if msg.seq <= io.last_seq:
            return  # a duplicate of a move already applied (a re-send): never twice
        result = self.twin.move(name, Direction(msg.direction))
        io.last_seq = msg.seq
        io.last_result = (RobotState.RESULT_COLLISION if result.collided
                          else RobotState.RESULT_MOVED)
        self.counts['moves'] += 1
        self.counts['collisions'] += int(result.collided)
        self.publish_state(name)
        if result.newly_picked:
            self.publish_markers()

    # --------------------------------------------------------- publishing
    def publish_state(self, name: str) -> RobotState:
        """Publish robot_state, pose and path of one robot; return the state message."""
        io, robot = self.io[name], self.twin.robots[name]
        stamp = self.get_clock().now().to_msg()
        state = robot_state_msg(robot, self.layout, io.last_seq, io.last_result,
                                self.layout_hash, stamp, self.frame_id)
        state.e_stop = self.e_stop
        if not state.robot_id:   # the robot of the node's namespace is named after it
            state.robot_id = self.get_namespace().strip('/').rsplit('/', 1)[-1]
        io.state_pub.publish(state)
        io.pose_pub.publish(pose_msg(robot.cell, stamp, self.frame_id, self.resolution))
        path = Path()
        path.header = state.header
        path.poses = trail_poses(robot.trail[-PATH_LENGTH:], stamp, self.frame_id,
                                 self.resolution)
        io.path_pub.publish(path)
        return state

    def publish_all_states(self) -> None:
        """Periodic state of every robot (once a layout is loaded)."""
        if self.twin is not None and self.active:
            for name in self.robot_names:
                self.publish_state(name)

    def publish_markers(self) -> None:
        """Shelves, SKUs and every robot's remaining targets."""
        if self.twin is None or not self.active:
            return
        targets = [t for r in self.twin.robots.values() for t in r.remaining]
        self.marker_pub.publish(markers(self.layout, targets, self.get_clock().now().to_msg(),
                                        self.frame_id, self.resolution))

    def publish_diagnostics(self) -> None:
        """Counters of applied, refused and rejected commands."""
        self.diag_pub.publish(diagnostics(
            f'{self.get_fully_qualified_name()}: twin', 'darkstore_sim', self.twin is not None,
            f'layout {self.layout_hash[:12]}' if self.twin else 'waiting for a layout',
            self.counts, self.get_clock().now().to_msg()))


def main(args: list[str] | None = None) -> None:
    """Run the sim node until shutdown."""
    run_node(SimNode, args)


if __name__ == '__main__':
    main()
