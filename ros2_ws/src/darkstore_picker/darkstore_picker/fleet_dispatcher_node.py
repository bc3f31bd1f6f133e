# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The fleet dispatcher: the picker side of a fleet. Pick-lists in, robots assigned, statuses out.

It takes pick-lists on the one ``pick_list`` topic (validated by
:mod:`darkstore_picker.validation`), queues them (by ``priority``, then arrival; a
queued pick-list keeps its ``robot_id`` and priority through a layout change) and
hands them to idle robots
with :class:`~darkstore_picker.allocation.Allocator` (``allocation``:
``nearest``, the first-come nearest-idle-robot baseline; ``batch`` is not
served over the graph yet: one pick-list per tour). A robot gets its tour
through ``robot_k/start_task`` of the fleet sim node, which walks it with the
fleet planner; the dispatcher follows ``fleet_state`` and reports every
pick-list ACCEPTED or REJECTED, then IN_PROGRESS (with the robot in
``robot_id``) and exactly one final status (``execute_pick_list``, the
``ExecutePickList`` action, runs one pick-list to that status with the robot's
picks, steps and cell as feedback; cancelling the goal cancels it): COMPLETED (steps walked by the
robot, and the exact tour over its items to the nearest station as
``optimal_steps``), CANCELLED (``cancel_pick_list``) or FAILED (``ERROR_DEADLINE`` once
its ``deadline`` on the node clock has passed, queued or on a robot, which then drops it;
``ERROR_TIMEOUT`` when the fleet sim is gone, ``ERROR_SHUTDOWN`` on the way out; a
deactivated fleet sim holds its robots and their pick-lists wait). A pick-list
naming a robot the fleet does not have is REJECTED with ``ERROR_UNKNOWN_ROBOT``.

Diagnostics: ``<node>: picker`` on ``/diagnostics`` reads ``ready`` once the
layout and a ``fleet_state`` of the right size are known (what
``darkstore launch`` waits for).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from builtin_interfaces.msg import Duration
from darkstore_msgs.action import ExecutePickList
from darkstore_msgs.msg import FleetRobotState, FleetState, PickList, PickListStatus
from darkstore_msgs.msg import Layout as LayoutMsg
from darkstore_msgs.srv import CancelPickList, StartTask
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.duration import Duration as RclDuration
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rclpy.task import Future

from darkstore_picker.allocation import Allocator, queue_slots
from darkstore_picker.validation import ErrorCode, shown_id
from darkstore_sim.layout import LayoutError, load_layout
from darkstore_sim.lifetime import run_node, spin_for
from darkstore_sim.messages import diagnostics, layout_from_msg, refused_as_inactive
from darkstore_sim.params import read_only
from darkstore_sim.qos import COMMANDS, DIAGNOSTICS, DIAGNOSTICS_TOPIC, FLEET, LATCHED, STATUS
from darkstore_sim.routers import optimal_length

S = PickListStatus


@dataclass
class Queued:
    """A pick-list waiting for a robot (the allocator holds its slots)."""

    skus: list[int]
    accepted: float
    robot_id: str = ''
    priority: int = 1
    deadline: float | None = None


@dataclass
class Running:
    """A pick-list a robot is walking."""

    pick_id: str
    robot: int
    skus: list[int]
    accepted: float
    steps_at_start: int = 0
    completed_before: int = -1
    optimal: int = 0
    picks_at_start: int = 0
    deadline: float | None = None


@dataclass
class Starting:
    """A pick-list handed to a robot whose ``start_task`` answer has not come yet."""

    pick_id: str
    skus: list[int]
    accepted: float
    completed_before: int
    sent_at: float
    future: Any = None
    deadline: float | None = None
    queued: Queued | None = None   # as it waited (robot_id, priority): a refusal requeues it
                                   # (assign() always sets it)
    arrived: int | None = None     # its place in the allocator's arrival order


ADOPT_AFTER_S = 0.5
"""Seconds after which a ``start_task`` without an answer is settled from ``fleet_state``.

Fast DDS can drop a service reply ("failed to send response"): the robot then walks a
tour the dispatcher never heard had started, and the pick-list never got a final status.
A reply normally comes within milliseconds; once this long has passed, a robot whose
``fleet_state`` carries the pick-list is taken as started, and after ``answer_timeout``
a robot that shows no trace of it gets the ``start_task`` again (the fleet sim refuses
a second tour on a busy robot, so the request cannot start twice)."""

CANCEL_RESEND_S = 1.0
"""Seconds after which a ``cancel_task`` is sent again while ``fleet_state`` still shows the
cancelled pick-list on its robot (a lost request, or a tour that started after the cancel)."""


class FleetDispatcherNode(Node):
    """Allocation and the life of every pick-list of a fleet."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters and interfaces; ``kwargs`` go to ``Node`` (tests)."""
        super().__init__('fleet_dispatcher_node', **kwargs)
        p = self.declare_parameter
        p('robot_count', 3, read_only('robots robot_0 ... robot_{N-1} (as the fleet sim)',
                                      int_range=(1, 256)))
        p('allocation', 'nearest', read_only("'nearest' (first come, nearest idle robot)"))
        p('max_items', 10, read_only('most SKUs per pick-list', int_range=(1, 16)))
        p('queue_size', 1000, read_only('most pick-lists waiting', int_range=(1, 100000)))
        p('layout_file', '', read_only("layout.json; '' = the latched `layout` topic"))
        p('answer_timeout', 5.0, read_only(
            'seconds (node clock) without a fleet_state before running pick-lists fail, if '
            'no fleet sim is left (a deactivated one holds them)',
            float_range=(0.1, 3600.0)))
        g = self.get_parameter
        self.n = int(g('robot_count').value)
        self.names = [f'robot_{k}' for k in range(self.n)]
        if g('allocation').value != 'nearest':
            raise SystemExit('fleet_dispatcher_node: only allocation=nearest is served over '
                             'the graph (batching is measured in bench/bench_fleet.py)')
        self.max_items = int(g('max_items').value)
        self.queue_size = int(g('queue_size').value)
        self.timeout = float(g('answer_timeout').value)
        self.layout = None
        self.layout_hash = ''
        self.alloc: Allocator | None = None
        self.skus: dict[str, Queued] = {}       # queued id -> what it is
        self.running: dict[str, Running] = {}
        self.starting: dict[int, Starting] = {}  # robot -> its start_task in flight
        self.cancelling: dict[str, tuple[int, float, Any]] = {}  # id -> (robot, sent, future)
        self.fleet: FleetState | None = None
        self.fleet_seen = 0.0
        self.paused_logged = False   # 'the fleet sim is silent but there' was logged
        self.counts = {'received': 0, 'rejected': 0, 'completed': 0, 'failed': 0,
                       'cancelled': 0}
        self.status_pub = self.create_publisher(PickListStatus, 'pick_list_status', STATUS)
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS)
        self.create_subscription(PickList, 'pick_list', self.on_pick_list_raw, COMMANDS,
                                 raw=True)
        self.create_subscription(LayoutMsg, 'layout', self.on_layout, LATCHED)
        self.create_subscription(FleetState, 'fleet_state', self.on_fleet, FLEET)
        self.start = [self.create_client(StartTask, f'{name}/start_task')
                      for name in self.names]
        self.cancel_clients = [self.create_client(CancelPickList, f'{name}/cancel_task')
                               for name in self.names]
        self.create_service(CancelPickList, 'cancel_pick_list', self.on_cancel)
        self.goals: dict[str, Future] = {}      # pick-list id -> its final status (action goals)
        self.handles: dict[str, object] = {}    # pick-list id -> its goal handle (feedback)
        self.executing: set[bytes] = set()      # uuids of the goals whose execute_goal began
        self.action_server = ActionServer(
            self, ExecutePickList, 'execute_pick_list', execute_callback=self.execute_goal,
            goal_callback=lambda _goal: GoalResponse.ACCEPT,
            cancel_callback=self.on_cancel_goal)
        self.create_timer(0.05, self.on_tick)
        self.create_timer(1.0, self.publish_diagnostics)
        path = str(g('layout_file').value)
        if path:
            try:
                self.set_layout(load_layout(path), None)
            except LayoutError as exc:
                raise SystemExit(f'fleet_dispatcher_node: layout_file rejected: {exc}') from None

    def now(self) -> float:
        """Seconds on the node clock."""
        return self.get_clock().now().nanoseconds * 1e-9

    # ------------------------------------------------------------- inputs
    def set_layout(self, layout, layout_hash: str | None) -> None:
        """Use a layout; queued pick-lists whose SKUs it lacks fail."""
        self.layout, self.layout_hash = layout, layout_hash or layout.hash
        self.alloc = Allocator(layout.store, self.names)
        for pid, q in list(self.skus.items()):   # re-queued as they were: robot and priority
            if all(s in layout.sku_slots for s in q.skus):
                self.alloc.submit(pid, queue_slots(layout, q.skus), q.robot_id, q.priority)
            else:
                self.skus.pop(pid)
                self.final(pid, S.STATE_FAILED, ErrorCode.LAYOUT_CHANGED,
                           'SKUs not in the new layout', len(q.skus), q.accepted)

    def on_layout(self, msg: LayoutMsg) -> None:
        """Latched layout from the slotting node."""
        if msg.layout_hash == self.layout_hash:
            return
        try:
            self.set_layout(layout_from_msg(msg), msg.layout_hash)
        except LayoutError as exc:
            self.get_logger().error(f'layout rejected: {exc}')

    def on_pick_list_raw(self, data: bytes) -> None:
        """Decode a pick-list (undecodable bytes get REJECTED/MALFORMED)."""
        try:
            msg = deserialize_message(data, PickList)
        except Exception as exc:  # noqa: BLE001 - any decoding failure is the sender's
            self.counts['received'] += 1
            self.publish(S(state=S.STATE_REJECTED, error_code=ErrorCode.MALFORMED,
                           reason=f'{len(data)} bytes do not decode ({type(exc).__name__})'))
            return
        self.on_pick_list(msg)

    def on_pick_list(self, msg: PickList, goal: Any = None) -> None:
        """Validate and queue: ACCEPTED or REJECTED with the reason.

        ``goal``: the action goal that submits it, if any. A REJECTED status ends only that
        goal: a topic pick-list that reuses the id of an open goal is refused without
        touching the goal.
        """
        self.counts['received'] += 1
        skus = list(msg.skus)
        if self.alloc is None:
            self.reject(msg.id, ErrorCode.NO_LAYOUT, 'no layout received yet', len(skus), goal)
            return
        if len(self.skus) >= self.queue_size:
            self.reject(msg.id, ErrorCode.QUEUE_FULL, f'queue is full ({self.queue_size})',
                        len(skus), goal)
            return
        if msg.id in self.cancelling:
            k, sent, _ = self.cancelling[msg.id]
            self.reject(msg.id, ErrorCode.DUPLICATE_ID,
                        f'pick-list id {shown_id(msg.id)!r} was cancelled {self.now() - sent:.1f} '
                        f's ago and {self.names[k]} has not confirmed it dropped the tour; '
                        'use another id or send it again later', len(skus), goal)
            return
        verdict = self.alloc.submit_skus(self.layout, msg.id, skus, msg.robot_id,
                                         list(msg.quantities), self.max_items,
                                         open_ids=list(self.running) + [
                                             st.pick_id for st in self.starting.values()],
                                         priority=int(msg.priority))
        if not verdict.ok:
            self.reject(msg.id, verdict.code, verdict.reason, len(skus), goal)
            return
        deadline = None
        if msg.deadline.sec or msg.deadline.nanosec:  # a time on this node's clock
            deadline = msg.deadline.sec + msg.deadline.nanosec * 1e-9
        self.skus[msg.id] = Queued(skus, self.now(), msg.robot_id, int(msg.priority), deadline)
        place = [q.pick_id for q in self.alloc.ordered()].index(msg.id) + 1
        self.publish(S(pick_list_id=msg.id, state=S.STATE_ACCEPTED, picks_total=len(skus),
                       reason=f'queued at position {place} of {len(self.skus)} (served by '
                              'priority, then arrival)'))

    def on_fleet(self, msg: FleetState) -> None:
        """Follow every robot: detect completed tours, then assign idle robots."""
        if len(msg.robots) != self.n:
            self.get_logger().warning(f'fleet_state with {len(msg.robots)} robots, expected '
                                      f'{self.n}', throttle_duration_sec=5.0)
            return
        self.fleet, self.fleet_seen = msg, self.now()
        self.paused_logged = False
        self.settle_lost_starts(msg)
        self.follow_cancels(msg)
        for run in list(self.running.values()):
            r = msg.robots[run.robot]
            self.send_feedback(run, r)
            # Completed: the robot no longer carries it and its completed count went up
            # since the tour was handed over (a fleet_state may come before the task shows).
            if run.pick_id not in r.task_ids and int(r.completed) > run.completed_before:
                del self.running[run.pick_id]
                self.final(run.pick_id, S.STATE_COMPLETED, ErrorCode.NONE, '',
                           len(run.skus), run.accepted, robot=run.robot,
                           steps=int(r.steps) - run.steps_at_start, optimal=run.optimal)
        self.assign()

    # -------------------------------------------------------- allocation
    def assign(self) -> None:
        """Hand queued pick-lists to idle robots (``start_task`` of each)."""
        if self.fleet is None or self.alloc is None or not self.alloc.queue:
            return
        busy = ({run.robot for run in self.running.values()} | set(self.starting)
                | {k for k, _, _ in self.cancelling.values()})  # until it confirms the drop
        idle = [k for k, r in enumerate(self.fleet.robots)
                if not r.task_ids and r.mode != FleetRobotState.MODE_PAUSED and k not in busy
                and self.start[k].service_is_ready()]
        if not idle:
            return
        cells = [(self.fleet.robots[k].row, self.fleet.robots[k].col) for k in idle]
        arrived = {pid: q.arrived for pid, q in self.alloc.queue.items()}
        for a in self.alloc.assign(idle, cells):
            pid = a.pick_ids[0]
            q = self.skus.pop(pid)
            st = Starting(pid, q.skus, q.accepted, int(self.fleet.robots[a.robot].completed),
                          self.now(), deadline=q.deadline, queued=q, arrived=arrived.get(pid))
            self.starting[a.robot] = st
            self.send_start(a.robot, st)

    def send_start(self, k: int, st: Starting) -> None:
        """Call ``start_task`` of robot ``k`` for ``st`` (again, if its answer was lost)."""
        req = StartTask.Request(pick_list_id=st.pick_id, skus=st.skus,
                                layout_hash=self.layout_hash)
        st.sent_at = self.now()
        st.future = self.start[k].call_async(req)
        st.future.add_done_callback(lambda fut, k=k, st=st: self.on_started(fut, k, st))

    def on_started(self, fut, k: int, st: Starting) -> None:
        """Handle the fleet sim's answer to start_task (the tour started, or was refused)."""
        if self.starting.get(k) is not st or fut is not st.future:
            return  # settled already (from fleet_state, a cancel, or a re-sent request)
        del self.starting[k]
        res = fut.result()
        if (res is not None and not res.success and refused_as_inactive(res.message)
                and self.alloc is not None):
            # the fleet sim was deactivated meanwhile: the pick-list goes back to the queue
            # in its turn (its arrival kept) and waits for the fleet to be active again
            self.requeue_refused(st)
            return
        if res is None or not res.success:
            self.final(st.pick_id, S.STATE_FAILED, ErrorCode.POLICY,
                       f'fleet refused: {res.message if res else "no answer"}', len(st.skus),
                       st.accepted, robot=k)
            return
        self.begin(k, st, int(res.state.steps), (res.state.row, res.state.col))

    def requeue_refused(self, st: Starting) -> None:
        """Queue again, in its turn, a pick-list the fleet sim refused for not being active."""
        q = st.queued
        if not all(s in self.layout.sku_slots for s in q.skus):   # the layout changed meanwhile
            self.final(st.pick_id, S.STATE_FAILED, ErrorCode.LAYOUT_CHANGED,
                       'SKUs not in the new layout', len(q.skus), q.accepted)
            return
        self.alloc.submit(st.pick_id, queue_slots(self.layout, q.skus), q.robot_id, q.priority,
                          arrived=st.arrived)
        self.skus[st.pick_id] = q
        self.get_logger().warning(f'start_task for {st.pick_id!r} refused: the fleet sim is '
                                  'not active; it waits in the queue, in its turn')

    def begin(self, k: int, st: Starting, steps: int, cell: tuple[int, int]) -> None:
        """Follow the tour of ``st`` on robot ``k`` and report it IN_PROGRESS."""
        picks = int(self.fleet.robots[k].picks) if self.fleet is not None else 0
        self.running[st.pick_id] = Running(
            st.pick_id, k, st.skus, st.accepted, steps_at_start=steps,
            completed_before=st.completed_before, picks_at_start=picks,
            optimal=self.optimal(st.skus, cell), deadline=st.deadline)
        self.publish(S(pick_list_id=st.pick_id, robot_id=self.names[k],
                       state=S.STATE_IN_PROGRESS, picks_total=len(st.skus)))

    def settle_lost_starts(self, msg: FleetState) -> None:
        """Settle from ``fleet_state`` each ``start_task`` unanswered for :data:`ADOPT_AFTER_S`."""
        now = self.now()
        for k, st in list(self.starting.items()):
            if now - st.sent_at < ADOPT_AFTER_S:
                continue
            r = msg.robots[k]
            if st.pick_id in r.task_ids:
                del self.starting[k]
                self.start[k].remove_pending_request(st.future)
                self.get_logger().warning(f'no start_task answer for {st.pick_id!r} in '
                                          f'{now - st.sent_at:.1f} s; fleet_state shows it '
                                          f'running on {self.names[k]}')
                self.begin(k, st, int(r.steps), (int(r.row), int(r.col)))
            elif not r.task_ids and int(r.completed) > st.completed_before:
                del self.starting[k]  # it started, ran and ended before any word of it
                self.start[k].remove_pending_request(st.future)
                self.publish(S(pick_list_id=st.pick_id, robot_id=self.names[k],
                               state=S.STATE_IN_PROGRESS, picks_total=len(st.skus)))
                self.final(st.pick_id, S.STATE_COMPLETED, ErrorCode.NONE,
                           'completed (its start_task answer was lost)', len(st.skus),
                           st.accepted, robot=k)
            elif not r.task_ids and now - st.sent_at > self.timeout:
                self.get_logger().warning(f'no start_task answer for {st.pick_id!r} in '
                                          f'{self.timeout:.1f} s and {self.names[k]} is idle; '
                                          'asking again')
                self.start[k].remove_pending_request(st.future)
                self.send_start(k, st)

    def optimal(self, skus: list[int], start: tuple[int, int]) -> int:
        """Exact shortest tour from ``start`` over the items to the nearest station cell.

        Over every facing of each SKU (:meth:`Layout.pick_items`): the best any robot could do.
        """
        store = self.layout.store
        items = self.layout.pick_items(skus)
        try:
            return min(optimal_length(store, items, start, station)
                       for station in store.stations)
        except ValueError:  # more items than the exact router takes
            return 0

    def on_cancel(self, req: CancelPickList.Request,
                  res: CancelPickList.Response) -> CancelPickList.Response:
        """Service: a queued pick-list leaves the queue; a running one ends where it is."""
        res.success, res.message = self.cancel(req.pick_list_id, 'cancelled by a client')
        return res

    def cancel(self, pid: str, reason: str) -> tuple[bool, str]:
        """End an open pick-list CANCELLED (queued: it leaves the queue; running: it stops)."""
        return self.end(pid, S.STATE_CANCELLED, ErrorCode.CANCELLED, reason)

    def end(self, pid: str, state: int, code: int, reason: str) -> tuple[bool, str]:
        """End an open pick-list with ``state`` (queued: leaves the queue; on a robot: stops)."""
        if pid in self.skus and self.alloc is not None and self.alloc.cancel(pid):
            q = self.skus.pop(pid)
            self.final(pid, state, code, reason, len(q.skus), q.accepted)
            return True, 'cancelled (was queued)'
        for k, st in list(self.starting.items()):
            if st.pick_id == pid:  # in flight: if the tour started, the robot drops it
                del self.starting[k]
                self.start[k].remove_pending_request(st.future)
                self.send_cancel(k, pid)
                self.final(pid, state, code, reason, len(st.skus), st.accepted, robot=k)
                return True, f'cancelled on {self.names[k]}'
        if pid in self.running:
            run = self.running.pop(pid)
            self.send_cancel(run.robot, pid)
            self.final(pid, state, code, reason, len(run.skus), run.accepted, robot=run.robot,
                       picks=self.picks_of(run))
            return True, f'cancelled on {self.names[run.robot]}'
        return False, f'no open pick-list {shown_id(pid)!r}'

    def send_cancel(self, k: int, pid: str) -> None:
        """Ask robot ``k`` to drop ``pid``; :meth:`follow_cancels` checks that it did."""
        self.forget_cancel(pid)
        fut = self.cancel_clients[k].call_async(CancelPickList.Request(pick_list_id=pid))
        entry = (k, self.now(), fut)
        self.cancelling[pid] = entry
        fut.add_done_callback(lambda f, pid=pid, entry=entry: self.on_cancelled(f, pid, entry))

    def forget_cancel(self, pid: str) -> None:
        """Stop following ``pid``; an unanswered request of it is dropped from the client."""
        entry = self.cancelling.pop(pid, None)
        if entry is not None and not entry[2].done():
            self.cancel_clients[entry[0]].remove_pending_request(entry[2])

    def on_cancelled(self, fut, pid: str, entry: tuple[int, float, Any]) -> None:
        """Stop following ``pid`` once a ``cancel_task`` succeeded (the robot dropped the tour)."""
        res = fut.result()
        if res is not None and res.success and self.cancelling.get(pid) is entry:
            del self.cancelling[pid]

    def follow_cancels(self, msg: FleetState) -> None:
        """Re-send each ``cancel_task`` whose pick-list ``fleet_state`` still shows on its robot.

        A lost request (or a ``start_task`` that reached the fleet sim after the cancel)
        would leave the robot walking a tour already reported CANCELLED or FAILED, and
        busy for new work. A pick-list stays followed until a ``cancel_task`` succeeds or
        its robot has not shown it for ``answer_timeout``; until then a new pick-list with
        its id is refused (``ERROR_DUPLICATE_ID``, with the reason).
        """
        now = self.now()
        for pid, (k, sent, _) in list(self.cancelling.items()):
            if pid not in msg.robots[k].task_ids:
                if now - sent > self.timeout:
                    self.forget_cancel(pid)
            elif now - sent >= CANCEL_RESEND_S:
                self.get_logger().warning(f'{self.names[k]} still runs {shown_id(pid)!r} '
                                          f'{now - sent:.1f} s after cancel_task; asking again')
                self.send_cancel(k, pid)

    # ------------------------------------------------------------- action
    async def execute_goal(self, goal_handle) -> ExecutePickList.Result:
        """Run an action goal: submit its pick-list, then wait for its final status."""
        msg = goal_handle.request.pick_list
        if goal_handle.is_cancel_requested:  # cancelled before it started: never submitted
            goal_handle.canceled()
            return ExecutePickList.Result(status=S(
                pick_list_id=shown_id(msg.id), state=S.STATE_CANCELLED,
                error_code=int(ErrorCode.CANCELLED),
                reason='goal cancelled by the action client before it started'))
        if msg.id in self.goals:
            goal_handle.abort()
            return ExecutePickList.Result(status=S(
                pick_list_id=shown_id(msg.id), state=S.STATE_REJECTED,
                error_code=int(ErrorCode.DUPLICATE_ID),
                reason='a goal with this id is already running'))
        done = Future()
        key = bytes(goal_handle.goal_id.uuid)
        self.executing.add(key)
        self.goals[msg.id] = done
        self.handles[msg.id] = goal_handle
        try:
            self.on_pick_list(msg, goal_handle)
            status = await done
        finally:
            self.executing.discard(key)
            if not done.done():      # it raised before any status: forget the goal
                self.goals.pop(msg.id, None)
                self.handles.pop(msg.id, None)
        if status.state == S.STATE_COMPLETED:
            goal_handle.succeed()
        elif status.state == S.STATE_CANCELLED and goal_handle.is_cancel_requested:
            goal_handle.canceled()
        else:
            goal_handle.abort()
        return ExecutePickList.Result(status=status)

    def on_cancel_goal(self, goal_handle) -> CancelResponse:
        """Accept an action cancel while the pick-list is open; it ends CANCELLED.

        A goal whose execution has not begun yet is accepted too: ``execute_goal`` then
        ends it CANCELED at once, before its pick-list is queued (as the picker does).
        """
        if bytes(goal_handle.goal_id.uuid) not in self.executing:
            return CancelResponse.ACCEPT
        pid = goal_handle.request.pick_list.id
        if self.handles.get(pid) is not goal_handle:
            return CancelResponse.REJECT   # its pick-list has ended already
        if pid not in self.skus and pid not in self.running and pid not in {
                st.pick_id for st in self.starting.values()}:
            return CancelResponse.REJECT
        self.cancel(pid, 'goal cancelled by the action client')
        return CancelResponse.ACCEPT

    def picks_of(self, run: Running) -> int:
        """Return the picks done of a running pick-list, from the last ``fleet_state``."""
        if self.fleet is None:
            return 0
        done = int(self.fleet.robots[run.robot].picks) - run.picks_at_start
        return max(0, min(len(run.skus), done))

    def send_feedback(self, run: Running, r: FleetRobotState) -> None:
        """Feedback to the action client of a running pick-list, from its robot's state."""
        handle = self.handles.get(run.pick_id)
        if handle is None or not handle.is_active:
            return
        handle.publish_feedback(ExecutePickList.Feedback(
            robot_id=self.names[run.robot],
            picks_done=self.picks_of(run),
            picks_total=len(run.skus), steps=max(0, int(r.steps) - run.steps_at_start),
            row=int(r.row), col=int(r.col)))

    def settle(self, pid: str, msg: PickListStatus) -> None:
        """Hand a final status to the action goal waiting for it, if any."""
        self.handles.pop(pid, None)
        fut = self.goals.pop(pid, None)
        if fut is not None and not fut.done():
            fut.set_result(msg)

    def on_tick(self) -> None:
        """Fail running pick-lists when the fleet sim is gone; wait while it is paused.

        A fleet sim that is deactivated (e.g. to change its ``planner_*`` options) stops
        publishing ``fleet_state`` but keeps its publisher: its robots hold and go on
        after ``activate``, so their pick-lists wait. Only once no ``fleet_state``
        publisher is left do running pick-lists fail with ``ERROR_TIMEOUT``; each is also
        cancelled on its robot, so that a fleet sim that comes back does not finish work
        already reported failed.
        """
        self.fail_late()
        if not ((self.running or self.starting) and self.fleet is not None
                and self.now() - self.fleet_seen > self.timeout):
            return
        if self.count_publishers('fleet_state') > 0:
            if not self.paused_logged:
                self.paused_logged = True
                self.get_logger().info(
                    f'no fleet_state for {self.timeout:.1f} s but the fleet sim is there '
                    f'(deactivated?): {len(self.running)} running pick-list(s) wait')
            return
        for run in list(self.running.values()):
            del self.running[run.pick_id]
            self.send_cancel(run.robot, run.pick_id)
            self.final(run.pick_id, S.STATE_FAILED, ErrorCode.TIMEOUT,
                       f'no fleet_state for {self.timeout:.1f} s and no fleet sim',
                       len(run.skus), run.accepted, robot=run.robot, picks=self.picks_of(run))
        for pid in [st.pick_id for st in self.starting.values()]:  # their answer never came
            self.end(pid, S.STATE_FAILED, ErrorCode.TIMEOUT,
                     f'no fleet_state for {self.timeout:.1f} s and no fleet sim')
        self.fleet = None

    def fail_late(self) -> None:
        """End every open pick-list whose deadline has passed FAILED/DEADLINE (node clock).

        Queued ones leave the queue; one on a robot is cancelled there (followed like
        any cancel), as the single-robot picker does.
        """
        now = self.now()
        late = [pid for pid, q in self.skus.items()
                if q.deadline is not None and now >= q.deadline]
        late += [st.pick_id for st in self.starting.values()
                 if st.deadline is not None and now >= st.deadline]
        late += [pid for pid, run in self.running.items()
                 if run.deadline is not None and now >= run.deadline]
        for pid in late:
            self.end(pid, S.STATE_FAILED, ErrorCode.DEADLINE, 'deadline passed')

    # ------------------------------------------------------------ outputs
    def reject(self, pid: str, code: int, reason: str, total: int, goal: Any = None) -> None:
        """Publish a REJECTED status; it ends the action ``goal`` that submitted it, if any."""
        msg = S(pick_list_id=shown_id(pid), state=S.STATE_REJECTED, error_code=int(code),
                reason=reason, picks_total=total)
        self.publish(msg)
        if goal is not None and self.handles.get(pid) is goal:
            self.settle(pid, msg)

    def final(self, pid: str, state: int, code: int, reason: str, total: int,
              accepted: float, robot: int = -1, steps: int = 0, optimal: int = 0,
              picks: int = 0) -> None:
        """Publish a final status (``picks``: those done before it ended, if not COMPLETED)."""
        secs = max(0.0, self.now() - accepted)
        picks = total if state == S.STATE_COMPLETED else picks
        msg = S(pick_list_id=pid, robot_id=self.names[robot] if robot >= 0 else '',
                state=state, error_code=int(code), reason=reason, steps=steps,
                optimal_steps=optimal, picks_done=picks, picks_total=total,
                elapsed=Duration(sec=int(secs), nanosec=int((secs % 1) * 1e9)))
        self.publish(msg)
        self.settle(pid, msg)

    def publish(self, msg: PickListStatus) -> None:
        """Stamp, count and publish one status."""
        msg.header.stamp = self.get_clock().now().to_msg()
        kind = {S.STATE_REJECTED: 'rejected', S.STATE_COMPLETED: 'completed',
                S.STATE_FAILED: 'failed', S.STATE_CANCELLED: 'cancelled'}.get(msg.state)
        if kind:
            self.counts[kind] += 1
        if kind in ('rejected', 'failed'):
            self.get_logger().warning(f'pick-list {shown_id(msg.pick_list_id)!r} {kind}: '
                                      f'{msg.reason}')
        self.status_pub.publish(msg)

    def publish_diagnostics(self) -> None:
        """Readiness (layout and fleet known), queue and outcomes."""
        ready = self.alloc is not None and self.fleet is not None
        values = {'queued': len(self.skus), 'running': len(self.running), **self.counts}
        self.diag_pub.publish(diagnostics(
            f'{self.get_fully_qualified_name()}: picker', 'darkstore_fleet_dispatcher', ready,
            'ready' if ready else 'waiting for layout and fleet_state', values,
            self.get_clock().now().to_msg()))

    def shutdown(self) -> None:
        """Report every open pick-list FAILED/SHUTDOWN before the node goes."""
        for pid, q in list(self.skus.items()):
            self.final(pid, S.STATE_FAILED, ErrorCode.SHUTDOWN, 'dispatcher shut down',
                       len(q.skus), q.accepted)
        for run in list(self.running.values()):  # the robots stop their tours too
            self.send_cancel(run.robot, run.pick_id)
            self.final(run.pick_id, S.STATE_FAILED, ErrorCode.SHUTDOWN, 'dispatcher shut down',
                       len(run.skus), run.accepted, robot=run.robot, picks=self.picks_of(run))
        for k, st in list(self.starting.items()):
            self.send_cancel(k, st.pick_id)
            self.final(st.pick_id, S.STATE_FAILED, ErrorCode.SHUTDOWN, 'dispatcher shut down',
                       len(st.skus), st.accepted, robot=k)
        ended = bool(self.skus or self.running or self.starting)
        self.alloc = None   # nothing is assigned while the last messages go out
        self.skus.clear()
        self.running.clear()
        self.starting.clear()
        spin_for(self, 0.2)
        if ended and self.context.ok():
            # reliable readers (clients, the recorder) acknowledge the final statuses, as
            # the picker waits for them: a long queue is not cut off by the exit
            self.status_pub.wait_for_all_acked(RclDuration(seconds=2.0))


def main(args: list[str] | None = None) -> None:
    """Run the fleet dispatcher; on a stop signal report the open pick-lists."""
    run_node(FleetDispatcherNode, args, on_stop=FleetDispatcherNode.shutdown)


if __name__ == '__main__':
    main()
