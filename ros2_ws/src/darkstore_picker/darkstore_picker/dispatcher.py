# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The picker's queue and state machine, ROS-free.

The node feeds it pick-lists, robot states and clock ticks; it answers with
status updates and the next move. Every accepted pick-list ends with exactly
one final status (COMPLETED, FAILED or CANCELLED); every refused one gets
REJECTED. Nothing is dropped silently: a full queue rejects with QUEUE_FULL.

States (``State`` values equal ``darkstore_msgs/PickListStatus.STATE_*``)::

    submit ──invalid──▶ REJECTED
       │valid
       ▼
    ACCEPTED (queued, by priority then arrival) ──start──▶ IN_PROGRESS
       IN_PROGRESS ──all picked──▶ COMPLETED
       IN_PROGRESS ──timeout / step cap / deadline / layout changed──▶ FAILED
    ACCEPTED or IN_PROGRESS ──cancel──▶ CANCELLED

A paused dispatcher (an operator's pause) sends no move and starts nothing; the
running pick-list keeps its progress and its move timeout restarts on resume.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
import heapq
import itertools
from typing import Callable, Mapping, Sequence

from darkstore_picker.policy import Policy
from darkstore_picker.validation import ErrorCode, shown_id, validate_pick_list, Verdict
from darkstore_sim.layout import Layout
from darkstore_sim.routers import optimal_length
from darkstore_sim.store import Cell, Direction


class State(IntEnum):
    """Pick-list states (``PickListStatus.state``)."""

    ACCEPTED = 0
    REJECTED = 1
    IN_PROGRESS = 2
    COMPLETED = 3
    FAILED = 4
    CANCELLED = 5


FINAL = (State.REJECTED, State.COMPLETED, State.FAILED, State.CANCELLED)


@dataclass
class Job:
    """One accepted pick-list and its progress.

    ``slots`` (per SKU, in pick-list order) are the slots the twin targets, set
    when the task starts: the twin's answer, or :meth:`Layout.pick_slots` from
    the robot's cell (with several facings, the one of the shortest route).
    """

    pick_id: str
    skus: list[int]
    priority: int
    accepted_at: float
    deadline: float | None = None
    started_at: float | None = None
    steps: int = 0
    collisions: int = 0
    picks_done: int = 0
    optimal_steps: int = 0
    slots: list[int] | None = None


@dataclass(frozen=True)
class Status:
    """A status update to publish (``PickListStatus``)."""

    pick_id: str
    state: State
    code: ErrorCode = ErrorCode.NONE
    reason: str = ''
    steps: int = 0
    optimal_steps: int = 0
    collisions: int = 0
    picks_done: int = 0
    picks_total: int = 0
    elapsed: float = 0.0
    robot: str = ''


@dataclass(frozen=True)
class MoveCommand:
    """A move to publish (``Move``)."""

    seq: int
    pick_id: str
    direction: Direction


RESULT_FAILED = 4
"""``RobotState.RESULT_FAILED``: the drive could not execute the move (it did not move)."""


@dataclass(frozen=True)
class RobotView:
    """What the dispatcher reads from a ``RobotState``."""

    cell: Cell
    steps: int
    collisions: int
    task_id: str
    remaining: tuple[int, ...]
    picked: tuple[int, ...]
    last_seq: int
    result: int = 0
    e_stop: bool = False


@dataclass
class Dispatcher:
    """Queue, validation and the step loop of one robot's picker.

    Args:
        make_policy: builds the policy for a layout (called on each new layout).
        max_items: most SKUs per pick-list.
        queue_size: most pick-lists waiting (the running one not counted).
        step_cap: moves after which a pick-list fails with STEP_CAP.
        move_timeout: seconds without an answer from the twin before FAILED/TIMEOUT.
        robot: name of the robot this dispatcher drives (reported in every status).
        move_retries: how often a move is sent again: the same move when its answer is
            ``resend_after`` seconds late (a lost command or state), a fresh one when the
            drive reports it failed; past that the pick-list fails (TIMEOUT, HARDWARE).
        resend_after: seconds without an answer before the move is sent again.
        namespace: the picker node's namespace; with ``robot`` empty the robot is the one
            of the namespace, named by it (``/store/robot_0``: ``robot_0`` or
            ``store/robot_0``), as the sim names a robot ``''`` after its namespace.

    A robot that reports ``e_stop`` is waited for (no move, no timeout) and the move
    in flight is sent again when it is released. So is a twin that was deactivated
    (:meth:`set_twin_active`): an inactive sim answers nothing and drops the moves in flight.
    """

    make_policy: Callable[[Layout], Policy]
    max_items: int = 10
    queue_size: int = 100
    step_cap: int = 200
    move_timeout: float = 2.0
    robot: str = ''
    move_retries: int = 0
    resend_after: float = 0.5
    namespace: str = ''
    paused: bool = False
    e_stopped: bool = False
    twin_inactive: bool = False
    resends: int = 0
    failures: int = 0
    last_move: MoveCommand | None = None
    layout: Layout | None = None
    layout_hash: str = ''
    policy: Policy | None = None
    active: Job | None = None
    pending: Job | None = None
    seq: int = 0
    waiting_since: float = 0.0
    _queue: list = field(default_factory=list)
    _order: itertools.count = field(default_factory=itertools.count)
    _queued: dict[str, Job] = field(default_factory=dict)
    _next_policy: Policy | None = None
    _last_view: RobotView | None = None

    # ----------------------------------------------------------- layout
    def set_layout(self, layout: Layout, layout_hash: str, now: float) -> list[Status]:
        """Use a new layout; the running pick-list fails if the layout changed."""
        if layout_hash == self.layout_hash:
            return []
        out = []
        for job in (self.active, self.pending):
            if job is not None:
                out.append(self._final(job, State.FAILED, ErrorCode.LAYOUT_CHANGED,
                                       'a different layout arrived while running', now))
        self.layout, self.layout_hash = layout, layout_hash
        self.policy = self.make_policy(layout)
        for job in list(self._queued.values()):
            missing = [s for s in job.skus if s not in layout.sku_slots]
            if missing:
                self._drop(job.pick_id)
                out.append(self._final(job, State.FAILED, ErrorCode.LAYOUT_CHANGED,
                                       f'SKUs {missing[:5]} are not in the new layout', now))
        return out

    def replace_policy(self, policy: Policy) -> None:
        """Use ``policy`` from the next pick-list on (the running one keeps its policy)."""
        if self.active is None and self.pending is None:
            self.policy = policy
        else:
            self._next_policy = policy

    # ------------------------------------------------------------ queue
    @property
    def open_ids(self) -> set[str]:
        """Ids queued or running."""
        ids = set(self._queued)
        for job in (self.active, self.pending):
            if job is not None:
                ids.add(job.pick_id)
        return ids

    @property
    def name(self) -> str:
        """The robot's name in statuses: ``robot``, else the last part of the namespace.

        Empty only for the robot of the root namespace (``PickListStatus.robot_id``).
        """
        return self.robot or self.namespace.strip('/').rsplit('/', 1)[-1]

    @property
    def robot_names(self) -> set[str]:
        """Names a ``PickList.robot_id`` may give this robot ('' always means it)."""
        if self.robot:
            return {'', self.robot}
        ns = self.namespace.strip('/')
        return {'', ns, ns.rsplit('/', 1)[-1]}

    @property
    def queue_length(self) -> int:
        """Pick-lists waiting."""
        return len(self._queued)

    def submit(self, pick_id: str, skus: Sequence[int], quantities: Sequence[int],
               priority: int, deadline: float | None, now: float,
               robot_id: str = '') -> Status:
        """Validate and queue a pick-list: ACCEPTED or REJECTED (with the reason).

        ``robot_id`` (``PickList.robot_id``) must be empty or name this dispatcher's robot
        (:attr:`robot_names`).
        """
        verdict = validate_pick_list(pick_id, skus, quantities, self.layout, self.max_items,
                                     self.open_ids)
        if verdict.ok and robot_id not in self.robot_names:
            name = self.name
            drives = (f'only robot {name!r}' if name else
                      'only the unnamed robot of the root namespace: leave robot_id empty')
            verdict = Verdict(ErrorCode.UNKNOWN_ROBOT,
                              f'robot {shown_id(robot_id)!r} does not exist here (this picker '
                              f'drives {drives})')
        n = len(skus) if isinstance(skus, (list, tuple)) else 0
        if not verdict.ok:
            return Status(shown_id(pick_id), State.REJECTED, verdict.code, verdict.reason,
                          picks_total=n, robot=self.name)
        if len(self._queued) >= self.queue_size:
            return Status(pick_id, State.REJECTED, ErrorCode.QUEUE_FULL,
                          f'queue is full ({self.queue_size} waiting)', picks_total=n,
                          robot=self.name)
        job = Job(pick_id, list(skus), int(priority), now, deadline)
        self._queued[pick_id] = job
        heapq.heappush(self._queue, (-job.priority, next(self._order), pick_id))
        # its place in the serving order: every other queued one of at least its priority
        # (the equal ones arrived earlier) goes first
        place = 1 + sum(1 for j in self._queued.values()
                        if j is not job and j.priority >= job.priority)
        return Status(pick_id, State.ACCEPTED, picks_total=n,
                      reason=f'queued at position {place} of {len(self._queued)} (served by '
                             'priority, then arrival)', robot=self.name)

    def _drop(self, pick_id: str) -> None:
        self._queued.pop(pick_id, None)
        self._queue = [entry for entry in self._queue if entry[2] != pick_id]
        heapq.heapify(self._queue)

    def next_job(self) -> Job | None:
        """Take the next pick-list to start (highest priority, then oldest).

        It is pending until :meth:`start` or :meth:`fail_start`.
        """
        if self.active is not None or self.pending is not None or self.paused:
            return None
        while self._queue:
            _, _, pick_id = heapq.heappop(self._queue)
            job = self._queued.pop(pick_id, None)
            if job is not None:
                self.pending = job
                return job
        return None

    def requeue(self, job: Job) -> None:
        """Put a pending pick-list back at the head of its priority (the twin never took it)."""
        if self.pending is not job:
            return  # it ended meanwhile (layout change, cancel_all): its final is out
        self.pending = None
        job.slots = None  # the twin resolves it again when it takes it
        self._queued[job.pick_id] = job
        heapq.heappush(self._queue, (-job.priority, -next(self._order), job.pick_id))

    def cancel_all(self, code: ErrorCode, reason: str, now: float) -> list[Status]:
        """Fail the running and every queued pick-list (shutdown)."""
        out = []
        for job in (self.active, self.pending):
            if job is not None:
                out.append(self._final(job, State.FAILED, code, reason, now))
        for job in list(self._queued.values()):
            out.append(self._final(job, State.FAILED, code, reason, now))
        self._queued.clear()
        self._queue.clear()
        return out

    def cancel(self, pick_id: str, now: float, reason: str = 'cancelled by a client'
               ) -> list[Status]:
        """End a queued or running pick-list CANCELLED; ``[]`` when no open one has that id."""
        if pick_id in self._queued:
            job = self._queued[pick_id]
            self._drop(pick_id)
            return [self._final(job, State.CANCELLED, ErrorCode.CANCELLED, reason, now)]
        for job in (self.active, self.pending):
            if job is not None and job.pick_id == pick_id:
                return [self._final(job, State.CANCELLED, ErrorCode.CANCELLED, reason, now)]
        return []

    def set_paused(self, paused: bool, now: float) -> list[Status | MoveCommand]:
        """Pause (no move, no start) or resume (the next move of the running pick-list)."""
        was, self.paused = self.paused, bool(paused)
        if was and not self.paused and self.active is not None and self._last_view is not None:
            self.waiting_since = now
            return self.on_state(self._last_view, now, fresh=True)
        return []

    def set_twin_active(self, active: bool, now: float) -> list[Status | MoveCommand]:
        """Follow the twin's lifecycle: inactive holds the running pick-list, active resumes it.

        While the twin is inactive no move times out (it can answer nothing); when it is
        active again the move in flight, which it dropped, is sent again (the same sequence
        number: a move it did apply is not applied twice) and the timeout starts over.
        """
        was, self.twin_inactive = self.twin_inactive, not active
        if was and active and self.active is not None:
            self.waiting_since = now
            self.resends = 0
            seen = self._last_view
            if (self.last_move is not None and not self.paused
                    and (seen is None or seen.last_seq < self.seq)):
                return [self.last_move]   # not answered: dropped in flight
        return []

    def twin_gone(self, now: float) -> None:
        """End the hold of an inactive twin that will not come back (shut down, or gone).

        It is a silent twin again: the running pick-list fails with TIMEOUT after
        ``move_timeout`` unless an answer comes first.
        """
        if self.twin_inactive:
            self.twin_inactive = False
            self.waiting_since = now

    # ------------------------------------------------------------- run
    def start(self, job: Job, view: RobotView, now: float) -> list[Status | MoveCommand]:
        """Begin a task the twin accepted: IN_PROGRESS and the first move (or COMPLETED)."""
        if job is not self.pending:
            return []  # it ended meanwhile (layout change, cancel_all): its final is out
        self.pending = None
        self.active = job
        if self._next_policy is not None:
            self.policy, self._next_policy = self._next_policy, None
        self.seq = max(self.seq, view.last_seq)  # continue the twin's sequence (restarts)
        job.started_at = now
        store = self.layout.store
        if job.slots is None or len(job.slots) != len(job.skus):
            job.slots = self.layout.pick_slots(job.skus, view.cell)
        slots = job.slots
        try:
            job.optimal_steps = optimal_length(store, [store.slots[t].faces for t in slots],
                                               view.cell)
        except ValueError:
            job.optimal_steps = 0  # more items than the exact router takes: unknown
        try:
            self.policy.start(store, view.cell, slots)
        except Exception as exc:  # noqa: BLE001 - as in on_state: fail the job, not the node
            return [self._final(job, State.FAILED, ErrorCode.POLICY,
                                f'policy error: {exc}', now)]
        out: list[Status | MoveCommand] = [self._status(job, State.IN_PROGRESS, now)]
        return out + self.on_state(view, now, fresh=True)

    def slots_of(self, task_id: str) -> Mapping[int, int]:
        """Return SKU → slot for reading the twin's state of task ``task_id``.

        The running (or starting) pick-list's resolved slots when it has them,
        else each SKU's primary slot (:attr:`Layout.sku_slot`; the same on a
        layout without facings). Empty without a layout.
        """
        for job in (self.active, self.pending):
            if job is not None and job.pick_id == task_id and job.slots is not None:
                return dict(zip(job.skus, job.slots))
        return {} if self.layout is None else self.layout.sku_slot

    def fail_start(self, job: Job, reason: str, now: float) -> list[Status]:
        """Fail a pick-list whose task the twin refused (nothing if it ended meanwhile)."""
        if job is not self.pending:
            return []
        return [self._final(job, State.FAILED, ErrorCode.POLICY, f'twin refused: {reason}',
                            now)]

    def on_state(self, view: RobotView, now: float,
                 fresh: bool = False) -> list[Status | MoveCommand]:
        """Handle a robot state: when it answers our last move, send the next one."""
        job = self.active
        if job is None or view.task_id != job.pick_id:
            return []
        if view.e_stop or self.e_stopped:
            return self._on_e_stop(view, now)
        if not fresh and view.last_seq != self.seq:
            return []
        if not fresh and view.result == RESULT_FAILED:
            self.failures += 1
            if self.failures > self.move_retries:
                return [self._final(job, State.FAILED, ErrorCode.HARDWARE,
                                    f'the robot failed {self.failures} moves in a row', now)]
        else:
            self.failures = 0
        job.steps, job.collisions = view.steps, view.collisions
        job.picks_done = len(view.picked)
        self._last_view = view
        if not view.remaining:
            return [self._final(job, State.COMPLETED, ErrorCode.NONE, '', now)]
        if job.deadline is not None and now >= job.deadline:
            return [self._final(job, State.FAILED, ErrorCode.DEADLINE, 'deadline passed', now)]
        if job.steps >= self.step_cap:
            return [self._final(job, State.FAILED, ErrorCode.STEP_CAP,
                                f'{job.steps} moves without completing (step_cap)', now)]
        if self.paused:
            return []  # set_paused(False) sends the next move
        try:
            direction = self.policy.act(view.cell, list(view.remaining))
        except Exception as exc:  # noqa: BLE001 - any policy fault fails the job, not the node
            return [self._final(job, State.FAILED, ErrorCode.POLICY, f'policy error: {exc}', now)]
        self.seq += 1
        self.waiting_since = now
        self.resends = 0
        self.last_move = MoveCommand(self.seq, job.pick_id, direction)
        return [self.last_move]

    def _on_e_stop(self, view: RobotView, now: float) -> list[Status | MoveCommand]:
        """Wait while the robot is e-stopped; on release send again the move it missed."""
        if view.e_stop:
            self.e_stopped = True
            return []
        self.e_stopped = False
        self.waiting_since = now
        if self.last_move is not None and view.last_seq < self.seq:
            return [self.last_move]  # refused during the e-stop: same seq, not applied yet
        return self.on_state(view, now, fresh=True)

    def on_tick(self, now: float) -> list[Status | MoveCommand]:
        """Clock tick: deadlines; re-send a move whose answer is late; fail a silent twin.

        A pick-list whose ``deadline`` has passed fails (DEADLINE) here whether it is
        queued, running, paused or e-stopped: the robot's states alone would reach a
        queued one only at its start, and a stopped one never.
        """
        out: list[Status | MoveCommand] = self._expire(now)
        job = self.active
        if job is None or self.paused or self.e_stopped or self.twin_inactive:
            return out
        return out + self._on_late(job, now)

    def _expire(self, now: float) -> list[Status | MoveCommand]:
        out: list[Status | MoveCommand] = []
        for job in [j for j in self._queued.values()
                    if j.deadline is not None and now >= j.deadline]:
            self._drop(job.pick_id)
            out.append(self._final(job, State.FAILED, ErrorCode.DEADLINE,
                                   'deadline passed while queued', now))
        job = self.active
        if job is not None and job.deadline is not None and now >= job.deadline:
            why = ('deadline passed during the e-stop' if self.e_stopped else
                   'deadline passed while paused' if self.paused else 'deadline passed')
            out.append(self._final(job, State.FAILED, ErrorCode.DEADLINE, why, now))
        return out

    def _on_late(self, job: Job, now: float) -> list[Status | MoveCommand]:
        late = now - self.waiting_since
        if (self.last_move is not None and self.resends < self.move_retries
                and late > self.resend_after * (self.resends + 1) and late <= self.move_timeout):
            self.resends += 1  # a command or its answer was lost: the same seq again
            return [self.last_move]
        if late > self.move_timeout:
            return [self._final(job, State.FAILED, ErrorCode.TIMEOUT,
                                f'no answer from the twin for {self.move_timeout:.1f} s', now)]
        return []

    # --------------------------------------------------------- statuses
    def _status(self, job: Job, state: State, now: float, code: ErrorCode = ErrorCode.NONE,
                reason: str = '') -> Status:
        return Status(job.pick_id, state, code, reason, job.steps, job.optimal_steps,
                      job.collisions, job.picks_done, len(job.skus), now - job.accepted_at,
                      self.name)

    def _final(self, job: Job, state: State, code: ErrorCode, reason: str,
               now: float) -> Status:
        if self.active is job:
            self.active = None
            self._last_view = None
            self.last_move, self.resends, self.failures, self.e_stopped = None, 0, 0, False
            if self._next_policy is not None:
                self.policy, self._next_policy = self._next_policy, None
        if self.pending is job:
            self.pending = None
        return self._status(job, state, now, code, reason)
