# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""What the console shows, built from the graph's messages alone. ROS-free.

:class:`ConsoleState` folds messages in (``on_layout``, ``on_robot_state``,
``on_fleet_state``, ``on_status``, ``on_diagnostics``) and renders a JSON-able
:meth:`ConsoleState.snapshot`. Messages are duck-typed: an rclpy message and a
message decoded from a bag by ``rosbags`` have the same fields, so the live
page and the bag replay (:mod:`darkstore_console.replay`) draw from one model.

Times are the messages' header stamps (seconds), so charts of a replayed bag
are the charts of the live run; a zero stamp falls back to the receive time.

Figures on the page:

* throughput: pick-lists COMPLETED per minute, over the last ``window_s`` seconds;
* first-move latency: from the moment a robot could start a pick-list (its
  ACCEPTED status, or the final status of the robot's previous pick-list if
  that came later: queueing is not latency) to the first ``robot_state`` that
  shows a move made for it (milliseconds);
* blocked share: of the moves made in the window, the share the twin refused
  (``RobotState.collisions``: a shelf, a wall or another robot in the way).
"""

from __future__ import annotations

from collections import deque, OrderedDict
from dataclasses import dataclass, field
import math
from typing import Any

from darkstore_picker.validation import ErrorCode
from darkstore_sim.layout import Layout, layout_from_message_fields, LayoutError

STATE_NAMES = ('ACCEPTED', 'REJECTED', 'IN_PROGRESS', 'COMPLETED', 'FAILED', 'CANCELLED')
"""``PickListStatus.STATE_*`` by value (a test keeps them equal to the message)."""
FINAL_STATES = frozenset({'REJECTED', 'COMPLETED', 'FAILED', 'CANCELLED'})
MODE_NAMES = ('IDLE', 'MOVING', 'PICKING', 'BLOCKED', 'DROPPING', 'PAUSED')
"""``FleetRobotState.MODE_*`` by value (a test keeps them equal to the message)."""
RESULT_COLLISION = 2
"""``RobotState.RESULT_COLLISION``."""


def stamp_seconds(msg: Any, fallback: float) -> float:
    """Return ``msg.header.stamp`` in seconds, or ``fallback`` when it is zero or absent."""
    header = getattr(msg, 'header', None)
    stamp = getattr(header, 'stamp', None)
    if stamp is None:
        return fallback
    t = int(stamp.sec) + int(stamp.nanosec) * 1e-9
    return t if t > 0 else fallback


def layout_view(layout: Layout, layout_hash: str) -> dict[str, Any]:
    """Return what the page draws of a layout: grid rows, depot, slots with their SKU."""
    slots = []
    for slot in layout.store.slots:
        info = layout.assignment.get(slot.index)
        slots.append({'r': slot.cell[0], 'c': slot.cell[1],
                      'sku': None if info is None else info.sku,
                      'name': '' if info is None else info.name,
                      'abc': '' if info is None else info.abc,
                      'f': 0.0 if info is None else round(float(info.frequency), 5)})
    return {'hash': layout_hash, 'rows': layout.store.rows, 'cols': layout.store.cols,
            'cells': layout.store.grid_rows(), 'depot': list(layout.store.depot),
            'method': layout.method, 'slots': slots}


def status_view(msg: Any) -> dict[str, Any]:
    """Return a ``darkstore_msgs/PickListStatus`` as the page shows it (names, not codes)."""
    state = STATE_NAMES[msg.state] if 0 <= int(msg.state) < len(STATE_NAMES) else '?'
    try:
        error = ErrorCode(int(msg.error_code)).name
    except ValueError:
        error = str(int(msg.error_code))
    return {'id': str(msg.pick_list_id), 'state': state, 'robot': str(msg.robot_id),
            'steps': int(msg.steps), 'optimal': int(msg.optimal_steps),
            'collisions': int(msg.collisions), 'picks_done': int(msg.picks_done),
            'picks_total': int(msg.picks_total), 'error': error if error != 'NONE' else '',
            'reason': str(msg.reason)}


@dataclass
class RobotView:
    """One robot as the page shows it."""

    robot_id: str
    topic: str
    row: int = 0
    col: int = 0
    mode: str = 'IDLE'
    active: str = ''
    steps: int = 0
    collisions: int = 0
    picked: list[int] = field(default_factory=list)
    remaining: list[int] = field(default_factory=list)
    trail: deque = field(default_factory=lambda: deque(maxlen=40))
    stamp: float = 0.0
    last_seq: int = -1
    fleet_mode: str | None = None
    previous: str = ''
    cumulative: bool = False
    """Its counters run over the robot's life (a fleet robot), not per pick-list."""

    def to_dict(self) -> dict[str, Any]:
        """Return the JSON form."""
        return {'id': self.robot_id, 'topic': self.topic, 'row': self.row, 'col': self.col,
                'mode': self.fleet_mode or self.mode, 'active': self.active,
                'steps': self.steps, 'collisions': self.collisions, 'picked': self.picked,
                'remaining': self.remaining, 'trail': [list(c) for c in self.trail],
                'stamp': self.stamp}


@dataclass
class _Bucket:
    completed: int = 0
    moves: int = 0
    blocked: int = 0
    latencies: list[float] = field(default_factory=list)


class ConsoleState:
    """The console's model of the graph; ``version`` grows with every change."""

    def __init__(self, trail: int = 40, max_lists: int = 500, window_s: float = 30.0,
                 history_s: int = 180) -> None:
        if trail < 1 or max_lists < 1 or window_s <= 0 or history_s < 1:
            raise ValueError('trail, max_lists, window_s and history_s must be positive')
        self.trail = trail
        self.max_lists = max_lists
        self.window_s = window_s
        self.history_s = history_s
        self.version = 0
        self.now = 0.0
        self.layout: dict[str, Any] | None = None
        self.layout_error = ''
        self.robots: dict[str, RobotView] = {}
        self.lists: OrderedDict[str, dict[str, Any]] = OrderedDict()
        self.counts = dict.fromkeys(STATE_NAMES, 0)
        self.diagnostics: dict[str, dict[str, Any]] = {}
        self.fleet: dict[str, Any] | None = None
        self._accepted_at: dict[str, float] = {}
        self._finished_at: dict[str, float] = {}
        self._buckets: OrderedDict[int, _Bucket] = OrderedDict()

    # ------------------------------------------------------------- input
    def _touch(self, t: float) -> None:
        self.version += 1
        self.now = max(self.now, t)

    def _bucket(self, t: float) -> _Bucket:
        key = int(math.floor(t))
        bucket = self._buckets.get(key)
        if bucket is None:
            bucket = self._buckets[key] = _Bucket()
            while len(self._buckets) > self.history_s + int(self.window_s) + 1:
                self._buckets.popitem(last=False)
        return bucket

    def on_layout(self, msg: Any, received: float) -> None:
        """Fold in a ``darkstore_msgs/Layout``; an invalid one is reported, the last good stays."""
        try:
            layout = layout_from_message_fields(msg)
        except LayoutError as exc:
            self.layout_error = str(exc)
        else:
            self.layout = layout_view(layout, str(msg.layout_hash))
            self.layout_error = ''
        self._touch(stamp_seconds(msg, received))

    def robot_name(self, msg: Any, topic: str) -> str:
        """Return the robot's name: ``robot_id``, else its topic namespace, else ``robot``."""
        if msg.robot_id:
            return str(msg.robot_id)
        ns = topic.rsplit('/', 1)[0].strip('/')
        return ns or 'robot'

    def on_robot_state(self, topic: str, msg: Any, received: float) -> None:
        """Fold in a ``darkstore_msgs/RobotState`` received on ``topic``."""
        t = stamp_seconds(msg, received)
        name = self.robot_name(msg, topic)
        robot = self.robots.get(name)
        first = robot is None
        if robot is None:
            robot = self.robots[name] = RobotView(name, topic, trail=deque(maxlen=self.trail))
        cell = (int(msg.row), int(msg.col))
        if not robot.trail or robot.trail[-1] != cell:
            robot.trail.append(cell)
        robot.row, robot.col = cell
        active = str(msg.active_pick_list)
        steps, collisions = int(msg.steps), int(msg.collisions)
        # Deltas of the counters count every move even when the console skipped a sample
        # (its reader keeps only the newest few). The sim's counters run per pick-list;
        # a fleet robot's over its life. What came before the first sample is not counted.
        if active != robot.active and robot.active:
            robot.previous = robot.active
        if first:
            d_moves = d_blocked = 0
        elif active != robot.active and not robot.cumulative:
            d_moves, d_blocked = steps + collisions, collisions
        else:
            d_moves = max(0, steps + collisions - robot.steps - robot.collisions)
            d_blocked = max(0, collisions - robot.collisions)
        if active and d_moves:
            bucket = self._bucket(t)
            bucket.moves += d_moves
            bucket.blocked += d_blocked
            started = self._accepted_at.pop(active, None)
            if started is not None:
                # From when the robot was free for it: accepted, and its previous one ended.
                started = max(started, self._finished_at.get(robot.previous, started))
                bucket.latencies.append(max(0.0, t - started) * 1e3)
        robot.active, robot.steps, robot.collisions = active, steps, collisions
        robot.picked = [int(s) for s in msg.picked_skus]
        robot.remaining = [int(s) for s in msg.remaining_skus]
        robot.stamp = t
        robot.last_seq = int(msg.last_move_seq)
        collided = int(msg.last_move_result) == RESULT_COLLISION
        if getattr(msg, 'e_stop', False):  # bags recorded before the field have none
            robot.mode = 'E_STOP'
        else:
            robot.mode = 'IDLE' if not robot.active else 'BLOCKED' if collided else 'MOVING'
        self._touch(t)

    def on_fleet_state(self, msg: Any, received: float) -> None:
        """Fold in a ``darkstore_msgs/FleetState``: its modes win over what states suggest."""
        t = stamp_seconds(msg, received)
        robots = []
        for r in msg.robots:
            mode = MODE_NAMES[r.mode] if 0 <= int(r.mode) < len(MODE_NAMES) else str(r.mode)
            robots.append({'id': str(r.robot_id), 'mode': mode, 'tasks': list(r.task_ids),
                           'steps': int(r.steps), 'blocked_waits': int(r.blocked_waits),
                           'picks': int(r.picks), 'completed': int(r.completed)})
            view = self.robots.get(str(r.robot_id) or 'robot')
            if view is not None:
                view.fleet_mode = mode
                view.cumulative = True
        self.fleet = {'name': str(msg.name), 'tick': int(msg.tick), 'robots': robots}
        self._touch(t)

    def on_status(self, msg: Any, received: float) -> None:
        """Fold in a ``darkstore_msgs/PickListStatus``."""
        t = stamp_seconds(msg, received)
        view = status_view(msg)
        pid, state = view.pop('id'), view['state']
        entry = self.lists.get(pid)
        if entry is None:
            entry = self.lists[pid] = {'id': pid, 'first': t}
            self._trim_lists()
        elif entry['state'] in FINAL_STATES and state not in FINAL_STATES:
            return  # a late or repeated status never reopens a finished pick-list
        if state != entry.get('state'):
            if entry.get('state'):
                self.counts[entry['state']] -= 1
            self.counts[state] = self.counts.get(state, 0) + 1
        if state == 'ACCEPTED' and pid not in self._accepted_at:
            self._accepted_at[pid] = t
        if state in FINAL_STATES:
            self._accepted_at.pop(pid, None)
            self._finished_at[pid] = t
            while len(self._finished_at) > self.max_lists:
                self._finished_at.pop(next(iter(self._finished_at)))
            if state == 'COMPLETED':
                self._bucket(t).completed += 1
        entry.update(view, last=t)
        self.lists.move_to_end(pid)
        self._touch(t)

    def _trim_lists(self) -> None:
        while len(self.lists) > self.max_lists:
            victim = next((k for k, v in self.lists.items()
                           if v.get('state') in FINAL_STATES), next(iter(self.lists)))
            self.lists.pop(victim)
            self._accepted_at.pop(victim, None)

    def on_diagnostics(self, msg: Any, received: float) -> None:
        """Fold in a ``diagnostic_msgs/DiagnosticArray``: the latest status per name is kept."""
        t = stamp_seconds(msg, received)
        for st in msg.status:
            level = st.level if isinstance(st.level, int) else int.from_bytes(st.level, 'little')
            self.diagnostics[str(st.name)] = {
                'name': str(st.name), 'level': level, 'message': str(st.message),
                'values': {kv.key: kv.value for kv in st.values}, 't': t}
        self._touch(t)

    # ------------------------------------------------------------ output
    def charts(self) -> dict[str, list[list[float | None]]]:
        """Return the three series ``[t, value]`` over the last ``history_s`` seconds.

        The series start at the first second with data; each value covers the
        ``window_s`` seconds up to its time.
        """
        if not self._buckets:
            return {'throughput': [], 'latency': [], 'blocked': []}
        end = int(math.floor(self.now))
        win = int(self.window_s)
        first = max(end - self.history_s + 1, next(iter(self._buckets)))
        keys = range(first, end + 1)
        empty = _Bucket()
        per = [self._buckets.get(k, empty) for k in range(first - win, end + 1)]
        out: dict[str, list[list[float | None]]] = {'throughput': [], 'latency': [],
                                                    'blocked': []}
        for i, k in enumerate(keys):
            window = per[i + 1:i + win + 1]
            done = sum(b.completed for b in window)
            moves = sum(b.moves for b in window)
            lat = [x for b in window for x in b.latencies]
            out['throughput'].append([k, round(done * 60.0 / win, 3)])
            out['latency'].append([k, round(sorted(lat)[len(lat) // 2], 2) if lat else None])
            out['blocked'].append([k, round(sum(b.blocked for b in window) / moves, 4)
                                   if moves else None])
        return out

    def snapshot(self, max_lists: int = 60) -> dict[str, Any]:
        """Return the current state as JSON-able data (no layout: see :attr:`layout`)."""
        lists = list(self.lists.values())[-max_lists:][::-1]
        return {'version': self.version, 'now': self.now,
                'layout_hash': self.layout['hash'] if self.layout else '',
                'layout_error': self.layout_error,
                'robots': [r.to_dict() for r in sorted(self.robots.values(),
                                                       key=lambda r: r.robot_id)],
                'lists': lists, 'counts': dict(self.counts),
                'fleet': self.fleet, 'charts': self.charts(),
                'diagnostics': sorted(self.diagnostics.values(), key=lambda d: d['name'])}
