# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The picker node: validates pick-lists, queues them and drives the robot through the twin.

Topics and services (relative names; run one picker per robot namespace):

* subscribes ``pick_list`` (``darkstore_msgs/PickList``), ``layout``
  (``darkstore_msgs/Layout``, latched) and ``robot_state``
  (``darkstore_msgs/RobotState``);
* publishes ``pick_list_status`` (``darkstore_msgs/PickListStatus``) and
  ``move`` (``darkstore_msgs/Move``);
* calls ``start_task`` (``darkstore_msgs/StartTask``) on the sim.

Every pick-list gets ACCEPTED or REJECTED (with an error code and reason),
then IN_PROGRESS and exactly one final COMPLETED or FAILED. Bad input never
stops the node. The queue and state machine live in
:mod:`darkstore_picker.dispatcher`; this module only adapts it to ROS.

Restart behaviour: open pick-lists are journalled (``journal_file``, by default
``$ROS_HOME/darkstore/<node name>.journal.jsonl``). A picker that is killed
and started again resumes them: each is validated again and queued (status
ACCEPTED, reason "resumed after a picker restart"); the one that was running
starts over. On a clean shutdown (SIGINT/SIGTERM) every open pick-list is
reported FAILED with ERROR_SHUTDOWN instead and leaves the journal.
"""

from __future__ import annotations

from dataclasses import replace
import os
from pathlib import Path
import traceback
from typing import Any

from builtin_interfaces.msg import Duration
from darkstore_msgs.action import ExecutePickList
from darkstore_msgs.msg import Layout as LayoutMsg
from darkstore_msgs.msg import Move, PickList, PickListStatus, RobotState
from darkstore_msgs.srv import CancelPickList, SetRobotPaused, StartTask
from diagnostic_msgs.msg import DiagnosticArray
from lifecycle_msgs.msg import State as LifecycleStateMsg
from lifecycle_msgs.msg import TransitionEvent
from rcl_interfaces.msg import SetParametersResult
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.duration import Duration as RclDuration
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rclpy.task import Future

from darkstore_picker.dispatcher import Dispatcher, Job, MoveCommand, RobotView, State, Status
from darkstore_picker.journal import Journal
from darkstore_picker.policy import make_policy, PolicyError
from darkstore_picker.validation import ErrorCode, shown_id
from darkstore_sim.layout import LayoutError, load_layout
from darkstore_sim.lifetime import declare_autostart, run_node, spin_for, spin_until
from darkstore_sim.messages import diagnostics, layout_from_msg, refused_as_inactive
from darkstore_sim.params import live, read_only
from darkstore_sim.qos import COMMANDS, DIAGNOSTICS, DIAGNOSTICS_TOPIC, LATCHED, STATUS


class PickerNode(LifecycleNode):
    """Adapter between the dispatcher and the ROS graph."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the parameters and interfaces; ``kwargs`` go to ``LifecycleNode`` (tests)."""
        super().__init__('picker_node', **kwargs)
        p = self.declare_parameter
        p('policy', 'ppo', live(
            "'ppo' (the learned policy, most probable move), 'ppo_sampled' (the same network "
            "sampled at its validated temperature, seeded), 'ppo_masked' (with shelf and "
            "revisit masks), 'dagger' / 'dagger_sampled' (the network trained by imitation "
            "of the exact router: most probable move / sampled), 'distance_rule', or a "
            'router: optimal, nearest, sshape, largest_gap, return; a change applies from '
            'the next pick-list'))
        p('sample_seed', 0, live(
            'ppo_sampled, dagger_sampled: seed their draw (a stream from the first pick-list '
            'of each layout); '
            'give each robot its own; other policies ignore it', int_range=(0, 2**31 - 1)))
        p('model_path', '', live(
            "learned policy: .onnx (or a training .zip) with its .json card; '' = the shipped "
            'ppo_picker.onnx (dagger_picker.onnx for dagger*)'))
        p('max_items', 10, live('most SKUs per pick-list', int_range=(1, 16)))
        p('queue_size', 100, live(
            'most pick-lists waiting; a full queue rejects with QUEUE_FULL',
            int_range=(1, 100000)))
        p('step_cap', 200, live('moves after which a pick-list fails with STEP_CAP',
                                int_range=(1, 1000000)))
        p('move_timeout', 2.0, live(
            'seconds (node clock) without a robot_state answer before FAILED/TIMEOUT',
            float_range=(0.01, 3600.0)))
        p('move_retries', 3, live(
            'times a move is sent again (lost answer, or the drive reported it failed) before '
            'the pick-list fails', int_range=(0, 100)))
        p('resend_after', 0.5, live(
            'seconds (node clock) without an answer before the move is sent again',
            float_range=(0.01, 3600.0)))
        p('start_timeout', 5.0, live(
            'seconds (node clock) to wait for the sim start_task service per pick-list',
            float_range=(0.01, 3600.0)))
        p('robot_id', '', read_only(
            "the robot this picker drives, reported in every status; a PickList.robot_id "
            "naming another robot is REJECTED/UNKNOWN_ROBOT ('' = the robot of the namespace)"))
        p('layout_file', '', read_only(
            "layout.json to use from the start; '' = the latched `layout` topic "
            '(a layout on the topic replaces the file)'))
        p('sim_node', 'sim_node', read_only(
            "the sim's node name, relative to this namespace (or absolute); its lifecycle "
            'transitions (<sim_node>/transition_event) hold a running pick-list while the sim '
            "is inactive, instead of failing it with TIMEOUT; '' = not watched"))
        p('journal_file', '', read_only(
            "journal of open pick-lists, resumed after a crash; '' = "
            '$ROS_HOME/darkstore/<node name>.journal.jsonl; "none" = no journal'))
        g = self.get_parameter
        self.policy_name = str(g('policy').value)
        self.model_path = str(g('model_path').value)
        self.sample_seed = int(g('sample_seed').value)
        self.start_timeout = float(g('start_timeout').value)
        self.configured = False
        self.configure_error = ''  # why the last configure failed, for autostart's exit
        self.topic_layout: tuple | None = None  # a layout that came before configure
        self.core = Dispatcher(
            make_policy=lambda _layout: make_policy(self.policy_name, self.model_path or None,
                                                    seed=self.sample_seed),
            max_items=int(g('max_items').value), queue_size=int(g('queue_size').value),
            step_cap=int(g('step_cap').value), move_timeout=float(g('move_timeout').value),
            robot=str(g('robot_id').value), move_retries=int(g('move_retries').value),
            resend_after=float(g('resend_after').value), namespace=self.get_namespace())
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.status_pub = self.create_publisher(PickListStatus, 'pick_list_status', STATUS)
        self.move_pub = self.create_publisher(Move, 'move', COMMANDS)
        # Raw, so bytes that do not decode are rejected with a reason, not dropped unseen.
        self.create_subscription(PickList, 'pick_list', self.on_pick_list_raw, COMMANDS,
                                 raw=True)
        self.create_subscription(LayoutMsg, 'layout', self.on_layout, LATCHED)
        self.create_subscription(RobotState, 'robot_state', self.on_state, COMMANDS)
        self.start_client = self.create_client(StartTask, 'start_task')
        sim_node = str(g('sim_node').value).rstrip('/')
        if sim_node:
            self.create_subscription(TransitionEvent, f'{sim_node}/transition_event',
                                     self.on_sim_transition, COMMANDS)
        self.create_service(CancelPickList, 'cancel_pick_list', self.on_cancel)
        self.create_service(SetRobotPaused, 'set_robot_paused', self.on_set_paused)
        self.goals: dict[str, Future] = {}  # pick-list id -> final status, for action goals
        self.feedback: dict[str, object] = {}  # pick-list id -> its goal handle
        self.executing: dict[bytes, object] = {}  # goal uuid -> handle, while execute_goal runs
        self.action_server = ActionServer(
            self, ExecutePickList, 'execute_pick_list', execute_callback=self.execute_goal,
            goal_callback=lambda _goal: GoalResponse.ACCEPT,
            cancel_callback=self.on_cancel_goal)
        self.starting: tuple[Job, float] | None = None  # job whose start_task is in flight
        self.twin_hash = ''  # layout hash the sim last reported: start only when it is ours
        self.states_seen = 0   # robot_state messages so far
        self.states_at_start = 0  # ... when the start_task in flight was sent
        self.counts = {'received': 0, 'rejected': 0, 'completed': 0, 'failed': 0,
                       'cancelled': 0}
        self.journal = self.open_journal(str(g('journal_file').value))
        self.resume = list(self.journal.recovered) if self.journal else []
        if self.resume:
            self.get_logger().info(f'journal: {len(self.resume)} open pick-lists to resume')
        self.diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC, DIAGNOSTICS)
        self.create_timer(0.05, self.on_tick)
        self.create_timer(1.0, self.publish_diagnostics)
        self.active = False
        self.operator_paused = False  # set_robot_paused, apart from the lifecycle's pause
        declare_autostart(self, exit_on_failure=True)

    # --------------------------------------------------------- lifecycle
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Load the policy and ``layout_file``; FAILURE with the reason if either is bad.

        A lifecycle manager hears the refusal at once (the node stays up, unconfigured:
        set a good ``policy``/``model_path`` and configure again); with ``autostart``
        (``ros2 run``) the node exits with the reason. A layout that came on the topic
        while unconfigured is used now (the topic replaces the file); else the first
        configure loads ``layout_file``, and one after cleanup keeps the layout held.
        """
        self.configure_error = ''
        try:
            make_policy(self.policy_name, self.model_path or None, seed=self.sample_seed)
        except PolicyError as exc:
            return self._refuse_configure(str(exc))
        except Exception as exc:  # noqa: BLE001 - rclpy would turn it into a silent ERROR
            self.get_logger().error(traceback.format_exc().rstrip())
            return self._refuse_configure(f'policy {self.policy_name!r}: '
                                          f'{type(exc).__name__}: {exc}')
        path = str(self.get_parameter('layout_file').value)
        if self.topic_layout is not None:  # the topic replaces the file, as it does later
            self.use_layout(*self.topic_layout, 'topic (came before configure)')
        elif path and self.core.layout is None:  # a configure after cleanup keeps its layout
            try:
                layout = load_layout(path)
            except LayoutError as exc:
                return self._refuse_configure(f'layout_file rejected: {exc}')
            self.use_layout(layout, layout.hash, f'file {path}')
        self.topic_layout = None
        self.configured = True
        self.get_logger().info(f'picker configured: policy={self.policy_name}, '
                               f'max_items={self.core.max_items}, '
                               f'queue_size={self.core.queue_size}')
        return TransitionCallbackReturn.SUCCESS

    def _refuse_configure(self, reason: str) -> TransitionCallbackReturn:
        self.configure_error = reason
        self.get_logger().error(f'configure refused: {reason}')
        return TransitionCallbackReturn.FAILURE

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Back to unconfigured; the layout and the queue are kept (configure loads again)."""
        self.configured = False
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Take pick-lists and drive the robot (a deactivated run resumes)."""
        result = super().on_activate(state)
        self.active = True
        # a robot an operator paused (set_robot_paused) stays paused through the cycle
        self.emit(self.core.set_paused(self.operator_paused, self.now()))
        self.try_start()
        return result

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop driving: the running pick-list pauses, new ones are REJECTED/NOT_ACTIVE."""
        self.active = False
        self.core.set_paused(True, self.now())
        return super().on_deactivate(state)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """End every open pick-list FAILED/SHUTDOWN and stop driving (lifecycle ``shutdown``).

        The node stays up (finalized) until the process ends, so its queue must not
        wait for a stop handler that may be long in coming; lifecycle publishers stop.
        """
        self.active = False
        now = self.now()
        self.core.set_paused(True, now)
        self.emit(self.core.cancel_all(ErrorCode.SHUTDOWN, 'picker_node shut down (lifecycle)',
                                       now))
        return super().on_deactivate(state)   # disables the lifecycle publishers

    # ------------------------------------------------------- parameters
    def on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Apply live parameters, or refuse the whole change with the reason."""
        values = {p.name: p.value for p in params}
        policy = str(values.get('policy', self.policy_name))
        model = str(values.get('model_path', self.model_path))
        seed = int(values.get('sample_seed', self.sample_seed))
        new_policy = None
        if 'policy' in values or 'model_path' in values or 'sample_seed' in values:
            try:
                new_policy = make_policy(policy, model or None, seed=seed)
            except PolicyError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
        if new_policy is not None:
            self.policy_name, self.model_path, self.sample_seed = policy, model, seed
            self.core.replace_policy(new_policy)
            self.get_logger().info(f'policy {policy} from the next pick-list on')
        for name, attr, kind in (('max_items', 'max_items', int),
                                 ('queue_size', 'queue_size', int),
                                 ('step_cap', 'step_cap', int),
                                 ('move_timeout', 'move_timeout', float),
                                 ('move_retries', 'move_retries', int),
                                 ('resend_after', 'resend_after', float)):
            if name in values:
                setattr(self.core, attr, kind(values[name]))
        if 'start_timeout' in values:
            self.start_timeout = float(values['start_timeout'])
        return SetParametersResult(successful=True)

    def open_journal(self, value: str) -> Journal | None:
        """Open the journal named by the ``journal_file`` parameter."""
        if value.lower() == 'none':
            return None
        if not value:
            home = Path(os.environ.get('ROS_HOME', Path.home() / '.ros'))
            name = self.get_fully_qualified_name().strip('/').replace('/', '.')
            value = str(home / 'darkstore' / f'{name}.journal.jsonl')
        return Journal(value)

    def resume_open(self) -> None:
        """Resubmit the pick-lists a previous run left open (once a layout is known)."""
        if not self.resume or self.core.layout is None:
            return
        for entry in self.resume:  # an old journal has no quantities, deadline nor robot_id
            st = self.core.submit(entry['id'], entry['skus'], entry.get('quantities', []),
                                  entry['priority'], entry.get('deadline'), self.now(),
                                  robot_id=entry.get('robot_id', ''))
            if st.state == State.ACCEPTED:
                st = replace(st, reason='resumed after a picker restart')
            else:
                self.journal.closed(entry['id'])
            self.publish_status(st)
        self.resume = []

    def publish_diagnostics(self) -> None:
        """Readiness and counters: layout held, twin seen, queue length, outcomes."""
        ready = bool(self.core.layout_hash) and self.twin_hash == self.core.layout_hash
        values = {'layout_hash': self.core.layout_hash, 'twin_layout_hash': self.twin_hash,
                  'policy': self.policy_name, 'queued': self.core.queue_length,
                  'active': self.core.active.pick_id if self.core.active else '', **self.counts}
        self.diag_pub.publish(diagnostics(
            f'{self.get_fully_qualified_name()}: picker', 'darkstore_picker', ready,
            'ready' if ready else 'waiting for layout and twin', values,
            self.get_clock().now().to_msg()))

    def now(self) -> float:
        """Seconds on the node's clock: every timeout and deadline is measured on it.

        With ``use_sim_time`` that is the sim's ``/clock``; otherwise the system clock.
        """
        return self.get_clock().now().nanoseconds * 1e-9

    # ---------------------------------------------------------- inputs
    def on_layout(self, msg: LayoutMsg) -> None:
        """Validate a (re)published layout and hand it to the dispatcher."""
        try:
            layout = layout_from_msg(msg)
        except LayoutError as exc:
            self.get_logger().error(f'layout rejected: {exc}')
            return
        if not self.configured:  # the policy is not checked yet: configure applies it
            self.topic_layout = (layout, msg.layout_hash)
            return
        self.use_layout(layout, msg.layout_hash, 'topic')

    def use_layout(self, layout, layout_hash: str, source: str) -> None:
        """Hand a valid layout to the dispatcher, resume the journal, start what waits."""
        self.emit(self.core.set_layout(layout, layout_hash, self.now()))
        self.get_logger().info(f'layout {layout_hash[:12]} from {source}: '
                               f'{len(layout.sku_slots)} SKUs in {len(layout.assignment)} slots')
        self.resume_open()
        self.try_start()

    def on_pick_list_raw(self, data: bytes) -> None:
        """Decode a pick-list; undecodable bytes get REJECTED/MALFORMED (id unknown: '')."""
        try:
            msg = deserialize_message(data, PickList)
        except Exception as exc:  # noqa: BLE001 - any decoding failure is the sender's
            self.counts['received'] += 1
            self.publish_status(Status('', State.REJECTED, ErrorCode.MALFORMED,
                                       f'{len(data)} bytes on pick_list do not decode as a '
                                       f'PickList ({type(exc).__name__})'))
            return
        self.on_pick_list(msg)

    def on_pick_list(self, msg: PickList) -> PickListStatus:
        """Validate, then ACCEPTED (queued) or REJECTED; return the status published."""
        self.counts['received'] += 1
        if not self.active:
            return self.publish_status(Status(
                shown_id(msg.id), State.REJECTED, ErrorCode.NOT_ACTIVE,
                'picker_node is not active (lifecycle)', picks_total=len(msg.skus),
                robot=self.core.name))
        deadline = None
        if msg.deadline.sec or msg.deadline.nanosec:  # a time on this node's clock
            deadline = msg.deadline.sec + msg.deadline.nanosec * 1e-9
        status = self.core.submit(msg.id, list(msg.skus), list(msg.quantities), msg.priority,
                                  deadline, self.now(), robot_id=msg.robot_id)
        if status.state == State.ACCEPTED and self.journal:
            self.journal.opened(msg.id, list(msg.skus), msg.priority,
                                quantities=list(msg.quantities), deadline=deadline,
                                robot_id=msg.robot_id)
        answer = self.publish_status(status)
        self.try_start()
        return answer

    def on_state(self, msg: RobotState) -> None:
        """Answer a robot state with the next move or a final status."""
        self.twin_hash = msg.layout_hash
        self.states_seen += 1
        view = self.view(msg)
        if view is not None:
            self.emit(self.core.on_state(view, self.now()))
            if self.feedback:
                self.send_feedback(view)
        self.try_start()

    def on_sim_transition(self, msg: TransitionEvent) -> None:
        """Follow the sim's lifecycle: inactive holds the running pick-list, active resumes."""
        goal = msg.goal_state.id
        if goal == LifecycleStateMsg.PRIMARY_STATE_ACTIVE:
            self.emit(self.core.set_twin_active(True, self.now()))
            self.try_start()
        elif goal == LifecycleStateMsg.PRIMARY_STATE_INACTIVE:
            if self.core.active is not None and not self.core.twin_inactive:
                self.get_logger().info(f'the sim is inactive: {self.core.active.pick_id!r} '
                                       'waits for it to be active again')
            self.emit(self.core.set_twin_active(False, self.now()))
        elif goal == LifecycleStateMsg.PRIMARY_STATE_FINALIZED:
            self.core.twin_gone(self.now())   # shut down: it will not answer again

    def on_tick(self) -> None:
        """Timeouts of the running pick-list and of a pending start."""
        now = self.now()
        if self.starting is not None and now - self.starting[1] > self.start_timeout:
            job, _ = self.starting
            self.starting = None
            self.twin_hash = ''  # the sim is gone: wait for a fresh robot_state
            self.core.requeue(job)
            self.get_logger().warning(f'start_task for {job.pick_id!r} not answered in '
                                      f'{self.start_timeout:.1f} s; it waits for the sim')
        if self.core.twin_inactive and self.count_publishers('robot_state') == 0:
            self.core.twin_gone(now)   # the inactive sim's process ended: no event will come
        events = self.core.on_tick(now)
        if any(isinstance(e, Status) and e.code == ErrorCode.TIMEOUT for e in events):
            self.twin_hash = ''  # the twin stopped answering: do not start the next blindly
        self.emit(events)
        self.try_start()

    def view(self, msg: RobotState) -> RobotView | None:
        """Return the dispatcher's view of a RobotState; None if it is not about our layout."""
        if self.core.layout is None or msg.layout_hash != self.core.layout_hash:
            return None
        slot_of = self.core.slots_of(msg.active_pick_list)
        try:
            remaining = tuple(slot_of[s] for s in msg.remaining_skus)
            picked = tuple(slot_of[s] for s in msg.picked_skus)
        except KeyError:
            return None
        return RobotView((msg.row, msg.col), msg.steps, msg.collisions, msg.active_pick_list,
                         remaining, picked, msg.last_move_seq, msg.last_move_result,
                         msg.e_stop)

    # ------------------------------------------------------------ runs
    def try_start(self) -> None:
        """Start the next queued pick-list on the sim when idle."""
        if not self.active or self.starting is not None or self.core.active is not None:
            return
        if self.twin_hash != self.core.layout_hash or not self.start_client.service_is_ready():
            return  # the twin is not up, or holds another layout: keep the queue
        job = self.core.next_job()
        if job is None:
            return
        self.starting = (job, self.now())
        self.states_at_start = self.states_seen
        req = StartTask.Request(pick_list_id=job.pick_id, skus=job.skus,
                                layout_hash=self.core.layout_hash)
        self.start_client.call_async(req).add_done_callback(
            lambda fut, job=job: self.on_started(job, fut))

    def on_started(self, job: Job, fut) -> None:
        """Handle the sim's answer to start_task."""
        if self.starting is None or self.starting[0] is not job:
            return  # timed out already; its final status was sent
        self.starting = None
        now = self.now()
        res = fut.result()
        if res is not None and not res.success and refused_as_inactive(res.message):
            # the sim is deactivated, not the pick-list wrong: keep it queued and wait for
            # the sim's next robot_state (it publishes again once active). A state that came
            # after the request may be the sim's burst on activation, which can overtake
            # this answer: then the sim is back, and the pick-list is tried again at once
            # (with state_rate:=0 no other state would come to start it)
            back = self.states_seen != self.states_at_start
            if not back:
                self.twin_hash = ''
            self.core.requeue(job)
            self.get_logger().warning(f'start_task for {job.pick_id!r} refused: '
                                      f'{res.message}; it waits for the sim')
            if back:
                self.try_start()
            return
        if res is None or not res.success:
            self.emit(self.core.fail_start(job, res.message if res else 'no response', now))
            self.try_start()
            return
        if len(res.slots) == len(job.skus):
            job.slots = [int(j) for j in res.slots]  # the facings the twin chose at intake
        view = self.view(res.state)
        if view is None:
            self.emit(self.core.fail_start(job, 'twin holds a different layout', now))
            self.try_start()
            return
        self.emit(self.core.start(job, view, now))

    # ------------------------------------------------- operator commands
    def on_cancel(self, req: CancelPickList.Request,
                  res: CancelPickList.Response) -> CancelPickList.Response:
        """Service: end a queued or running pick-list CANCELLED."""
        events = self.core.cancel(req.pick_list_id, self.now())
        self.emit(events)
        res.success = bool(events)
        res.message = ('cancelled' if events else
                       f'no open pick-list {shown_id(req.pick_list_id)!r}')
        self.try_start()
        return res

    def on_set_paused(self, req: SetRobotPaused.Request,
                      res: SetRobotPaused.Response) -> SetRobotPaused.Response:
        """Service: pause or resume this picker's robot."""
        if req.robot_id and req.robot_id not in self.core.robot_names:
            res.success = False
            drives = (repr(self.core.name) if self.core.name
                      else 'the unnamed robot of the root namespace')
            res.message = (f'robot {shown_id(req.robot_id)!r} does not exist here '
                           f'(this picker drives {drives})')
            return res
        self.operator_paused = bool(req.paused)
        # while the node is inactive the lifecycle keeps the robot paused; activate applies this
        self.emit(self.core.set_paused(self.operator_paused or not self.active, self.now()))
        res.success, res.message = True, 'paused' if req.paused else 'resumed'
        self.get_logger().info(f'robot {self.core.name!r} {res.message} by a client')
        self.try_start()
        return res

    async def execute_goal(self, goal_handle) -> ExecutePickList.Result:
        """Run an action goal: submit its pick-list, then wait for the final status."""
        msg = goal_handle.request.pick_list
        if goal_handle.is_cancel_requested:  # cancelled before it started: never submitted
            goal_handle.canceled()
            return ExecutePickList.Result(status=PickListStatus(
                pick_list_id=shown_id(msg.id), robot_id=self.core.name,
                state=PickListStatus.STATE_CANCELLED, error_code=PickListStatus.ERROR_CANCELLED,
                reason='goal cancelled by the action client before it started'))
        if msg.id in self.goals:
            status = PickListStatus(pick_list_id=shown_id(msg.id),
                                    state=PickListStatus.STATE_REJECTED,
                                    error_code=PickListStatus.ERROR_DUPLICATE_ID,
                                    reason='a goal with this id is already running')
            goal_handle.abort()
            return ExecutePickList.Result(status=status)
        key = bytes(goal_handle.goal_id.uuid)
        self.executing[key] = goal_handle
        done = Future()
        self.goals[msg.id] = done
        self.feedback[msg.id] = goal_handle
        answer = self.on_pick_list(msg)
        if answer.state == PickListStatus.STATE_REJECTED:
            self.settle(msg.id, answer)  # by the raw id: the answer echoes shown_id(id)
        status = await done
        if status.state == PickListStatus.STATE_COMPLETED:
            goal_handle.succeed()
        elif status.state == PickListStatus.STATE_CANCELLED and goal_handle.is_cancel_requested:
            goal_handle.canceled()
        else:
            goal_handle.abort()
        self.executing.pop(key, None)
        return ExecutePickList.Result(status=status)

    def on_cancel_goal(self, goal_handle) -> CancelResponse:
        """Accept an action cancel while the goal's pick-list is open; it ends CANCELLED.

        A goal whose execution has not begun yet is accepted too: ``execute_goal`` then
        ends it CANCELED at once. A pick-list of the same id from the topic is not touched.
        """
        if bytes(goal_handle.goal_id.uuid) not in self.executing:
            return CancelResponse.ACCEPT
        pick_id = goal_handle.request.pick_list.id
        if self.feedback.get(pick_id) is not goal_handle or pick_id not in self.core.open_ids:
            return CancelResponse.REJECT  # its pick-list has ended already
        self.emit(self.core.cancel(pick_id, self.now(), 'goal cancelled by the action client'))
        self.try_start()
        return CancelResponse.ACCEPT

    def send_feedback(self, view: RobotView) -> None:
        """Feedback to the action client of the running pick-list."""
        job = self.core.active
        handle = self.feedback.get(job.pick_id) if job is not None else None
        if handle is None or not handle.is_active:
            return
        handle.publish_feedback(ExecutePickList.Feedback(
            robot_id=self.core.name, picks_done=len(view.picked),
            picks_total=len(job.skus), steps=view.steps, row=view.cell[0], col=view.cell[1]))

    # --------------------------------------------------------- outputs
    def emit(self, events: list) -> None:
        """Publish statuses and moves produced by the dispatcher."""
        for ev in events:
            if isinstance(ev, MoveCommand):
                msg = Move(seq=ev.seq, pick_list_id=ev.pick_id, direction=int(ev.direction))
                msg.header.stamp = self.get_clock().now().to_msg()
                self.move_pub.publish(msg)
            elif isinstance(ev, Status):
                self.publish_status(ev)

    def publish_status(self, st: Status) -> PickListStatus:
        """Publish one PickListStatus (returned); rejections and failures are logged.

        A final state (COMPLETED, FAILED, CANCELLED) of an action goal's pick-list settles
        the goal. A REJECTED does not: it answers a submission (``execute_goal`` settles its
        own), e.g. a topic pick-list that reuses the id of a goal's running one.
        """
        msg = PickListStatus(pick_list_id=st.pick_id, robot_id=st.robot, state=int(st.state),
                             error_code=int(st.code), reason=st.reason, steps=st.steps,
                             optimal_steps=st.optimal_steps, collisions=st.collisions,
                             picks_done=st.picks_done, picks_total=st.picks_total)
        msg.header.stamp = self.get_clock().now().to_msg()
        secs = max(0.0, st.elapsed)
        msg.elapsed = Duration(sec=int(secs), nanosec=int((secs % 1) * 1e9))
        self.status_pub.publish(msg)
        kind = {PickListStatus.STATE_REJECTED: 'rejected', PickListStatus.STATE_COMPLETED:
                'completed', PickListStatus.STATE_FAILED: 'failed',
                PickListStatus.STATE_CANCELLED: 'cancelled'}.get(msg.state)
        if kind:
            self.counts[kind] += 1
        if kind in ('completed', 'failed', 'cancelled') and self.journal:
            self.journal.closed(st.pick_id)
        if kind in ('rejected', 'failed'):
            self.get_logger().warning(f'pick-list {shown_id(st.pick_id)!r} {kind} '
                                      f'(code {int(st.code)}): {st.reason}')
        if kind in ('completed', 'failed', 'cancelled'):
            self.settle(st.pick_id, msg)
        return msg

    def settle(self, pick_id: str, msg: PickListStatus) -> None:
        """Hand a status to the action goal waiting for pick-list ``pick_id`` (raw id), if any."""
        self.feedback.pop(pick_id, None)
        goal = self.goals.pop(pick_id, None)
        if goal is not None and not goal.done():
            goal.set_result(msg)

    def shutdown(self) -> None:
        """Report every open pick-list FAILED/SHUTDOWN before the node goes.

        Action goals get that status as their result (aborted): the node spins until
        every goal has ended (at most about 1 s) so the results reach their clients.
        """
        if self.context.ok():
            self.active = False  # nothing starts, and goals not begun yet are REJECTED
            events = self.core.cancel_all(ErrorCode.SHUTDOWN, 'picker shut down', self.now())
            self.emit(events)  # each final status closes its journal entry and settles its goal
            if self.executing:
                spin_until(self, lambda: not self.executing, 1.0)
                spin_for(self, 0.1)  # the result responses are sent from executor tasks
            if events:
                # Reliable readers (clients, the recorder) acknowledge what they got.
                self.status_pub.wait_for_all_acked(RclDuration(seconds=2.0))
        if self.journal:
            self.journal.close()


def main(args: list[str] | None = None) -> None:
    """Run the picker; on SIGINT/SIGTERM report open pick-lists, then stop."""
    run_node(PickerNode, args, on_stop=PickerNode.shutdown)


if __name__ == '__main__':
    main()
