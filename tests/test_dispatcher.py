# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Unit tests of the picker's Dispatcher and RouterPolicy, driven with a Twin (no DDS)."""

from dataclasses import replace
import itertools
import random

import pytest

from darkstore_picker.dispatcher import (
    Dispatcher,
    FINAL,
    MoveCommand,
    RESULT_FAILED,
    RobotView,
    State,
    Status,
)
from darkstore_picker.policy import PolicyError, ROUTER_POLICIES, RouterPolicy
from darkstore_picker.validation import ErrorCode
from darkstore_sim.env import default_layout
from darkstore_sim.layout import Layout
from darkstore_sim.store import Direction
from darkstore_sim.twin import Twin

LAYOUT = default_layout()
STORE = LAYOUT.store
ROBOT = 'r'


def make(**kw):
    d = Dispatcher(make_policy=lambda layout: RouterPolicy('optimal'), **kw)
    assert d.set_layout(LAYOUT, 'hash-1', 0.0) == []
    return d


def brute_optimal(store, slots, start):
    """Shortest walk from start that stands on a face of every slot (any order)."""
    if not slots:
        return 0
    best = None
    for order in itertools.permutations(slots):
        cost = {start: 0}
        for s in order:
            faces = store.slots[s].faces
            cost = {f: min(c + store.distance(p, f) for p, c in cost.items()) for f in faces}
        total = min(cost.values())
        best = total if best is None else min(best, total)
    return best


class Sim:
    """The sim side: a Twin answering start_task and moves as the sim node does."""

    def __init__(self, layout=LAYOUT, cell=None):
        self.layout = layout
        self.twin = Twin(layout.store)
        self.twin.add_robot(ROBOT, cell)
        self.last_seq = 0
        self.moves = 0

    @property
    def robot(self):
        return self.twin.robots[ROBOT]

    def view(self, seq=None, task=None):
        r = self.robot
        return RobotView(r.cell, r.steps, r.collisions, r.task_id if task is None else task,
                         tuple(r.remaining), tuple(r.picked),
                         self.last_seq if seq is None else seq)

    def start_task(self, job):
        # as the sim node: resolve the facings from the robot's cell, answer the slots
        slots = self.layout.pick_slots(job.skus, self.robot.cell)
        self.twin.start_task(ROBOT, job.pick_id, slots)
        job.slots = slots  # what picker_node.on_started takes from the answer
        return self.view()

    def apply(self, cmd):
        if cmd.pick_id != self.robot.task_id:
            return
        self.twin.move(ROBOT, cmd.direction)
        self.last_seq = cmd.seq
        self.moves += 1


def statuses(events):
    return [e for e in events if isinstance(e, Status)]


def moves(events):
    return [e for e in events if isinstance(e, MoveCommand)]


def run_next(d, sim, now=1.0, limit=1000):
    """Start the next job and answer every move at once; return all events."""
    job = d.next_job()
    assert job is not None
    events = d.start(job, sim.start_task(job), now)
    out = list(events)
    for _ in range(limit):
        mv = moves(events)
        if not mv:
            return out
        assert len(mv) == 1
        sim.apply(mv[0])
        events = d.on_state(sim.view(), now)
        out += events
    raise AssertionError('did not finish')


def as_list(x):
    if x is None:
        return []
    return list(x) if isinstance(x, list) else [x]


def final_statuses(events):
    return [s for s in statuses(as_list(events)) if s.state in FINAL]


# ------------------------------------------------------------ completion
def test_completes_with_optimal_steps_random_lists():
    rng = random.Random(2)
    d = make()
    sim = Sim()
    for k in range(12):
        skus = rng.sample(LAYOUT.skus, rng.randint(1, 4))
        start = sim.robot.cell
        want = brute_optimal(STORE, [LAYOUT.sku_slot[s] for s in skus], start)
        st = d.submit(f'p{k}', skus, [], 1, None, 0.5)
        assert st.state == State.ACCEPTED and st.picks_total == len(skus)
        events = run_next(d, sim, now=2.0 + k)
        sts = statuses(events)
        assert [s.state for s in sts] == [State.IN_PROGRESS, State.COMPLETED]
        assert sts[0].optimal_steps == want and sts[0].picks_total == len(skus)
        done = sts[-1]
        assert done.pick_id == f'p{k}' and done.code == ErrorCode.NONE
        assert done.steps == done.optimal_steps == want == sim.robot.steps
        assert done.collisions == 0
        assert done.picks_done == done.picks_total == len(skus)
        assert done.elapsed == pytest.approx(1.5 + k)
        assert len(moves(events)) == want
        assert sim.robot.done
        assert d.active is None and d.open_ids == set()


def test_already_at_the_face_completes_without_moves():
    sim = Sim(cell=(0, 1))  # a face of slot 0 (sku 1)
    d = make()
    d.submit('a', [1], [], 1, None, 0.0)
    events = run_next(d, sim)
    assert [(s.state, s.steps, s.optimal_steps) for s in statuses(events)] == [
        (State.IN_PROGRESS, 0, 0), (State.COMPLETED, 0, 0)]
    assert moves(events) == []


def test_move_seq_increases_across_jobs():
    d = make()
    sim = Sim()
    d.submit('a', [5], [], 1, None, 0.0)
    first = moves(run_next(d, sim))
    d.submit('b', [80], [], 1, None, 0.0)
    second = moves(run_next(d, sim))
    seqs = [m.seq for m in first + second]
    assert seqs == list(range(1, len(seqs) + 1))
    assert {m.pick_id for m in first} == {'a'} and {m.pick_id for m in second} == {'b'}


# ------------------------------------------------------------ rejections
def test_rejected_reasons():
    nolayout = Dispatcher(make_policy=lambda layout: RouterPolicy('optimal'))
    st = nolayout.submit('a', [1], [], 1, None, 0.0)
    assert (st.state, st.code) == (State.REJECTED, ErrorCode.NO_LAYOUT)
    d = make(max_items=3)
    cases = [
        ('', [1], [], ErrorCode.BAD_ID),
        ('b', [], [], ErrorCode.EMPTY),
        ('c', [1, 999], [], ErrorCode.UNKNOWN_SKU),
        ('d', [1, 'x'], [], ErrorCode.UNKNOWN_SKU),
        ('e', [1, 1], [], ErrorCode.DUPLICATE_SKU),
        ('f', [1, 2, 3, 4], [], ErrorCode.TOO_MANY_ITEMS),
        ('g', [1, 2], [1], ErrorCode.BAD_QUANTITIES),
        ('h', [1, 2], [1, 0], ErrorCode.BAD_QUANTITIES),
    ]
    for pid, skus, q, code in cases:
        st = d.submit(pid, skus, q, 1, None, 0.0)
        assert (st.pick_id, st.state, st.code) == (pid, State.REJECTED, code)
        assert st.reason
        assert st.picks_total == len(skus)
    assert d.queue_length == 0 and d.open_ids == set()
    st = d.submit(None, [1], [], 1, None, 0.0)
    assert (st.pick_id, st.code) == ('None', ErrorCode.BAD_ID)


def test_queue_full_rejects_and_running_job_not_counted():
    d = make(queue_size=3)
    for k in range(3):
        assert d.submit(f'q{k}', [k + 1], [], 1, None, 0.0).state == State.ACCEPTED
    st = d.submit('q3', [4], [], 1, None, 0.0)
    assert (st.state, st.code) == (State.REJECTED, ErrorCode.QUEUE_FULL)
    assert 'queue is full (3 waiting)' in st.reason
    assert d.queue_length == 3
    d.next_job()  # pending: no longer waiting
    assert d.queue_length == 2
    assert d.submit('q3', [4], [], 1, None, 0.0).state == State.ACCEPTED
    # an invalid list on a full queue gets its own reason, not QUEUE_FULL
    assert d.submit('q4', [999], [], 1, None, 0.0).code == ErrorCode.UNKNOWN_SKU
    assert d.submit('q0', [9], [], 1, None, 0.0).code == ErrorCode.DUPLICATE_ID


def test_priority_then_arrival_order():
    d = make()
    sim = Sim()
    for pid, prio in [('low', 0), ('n1', 1), ('high', 2), ('n2', 1), ('high2', 2), ('n3', 1)]:
        d.submit(pid, [LAYOUT.skus[len(pid)]], [], prio, None, 0.0)
    order = []
    while d.queue_length:
        events = run_next(d, sim)
        order.append(statuses(events)[-1].pick_id)
    assert order == ['high', 'high2', 'n1', 'n2', 'n3', 'low']
    assert d.next_job() is None


def test_the_accepted_reason_gives_the_place_in_the_serving_order():
    # the place counts priority first: a later, more urgent pick-list is ahead of the
    # ones already waiting, and the reason says so (it said the arrival count)
    d = make()
    got = [d.submit(pid, [LAYOUT.skus[k]], [], prio, None, 0.0).reason
           for k, (pid, prio) in enumerate([('a', 0), ('b', 0), ('c', 5), ('d', 0), ('e', 5)])]
    assert [r.split(' (')[0] for r in got] == [
        'queued at position 1 of 1', 'queued at position 2 of 2', 'queued at position 1 of 3',
        'queued at position 4 of 4', 'queued at position 2 of 5']
    order = []
    sim = Sim()
    while d.queue_length:
        order.append(statuses(run_next(d, sim))[-1].pick_id)
    assert order == ['c', 'e', 'a', 'b', 'd']


def test_duplicate_id_while_queued_pending_running_then_reusable():
    d = make()
    sim = Sim()
    d.submit('a', [40], [], 1, None, 0.0)
    assert d.submit('a', [41], [], 1, None, 0.0).code == ErrorCode.DUPLICATE_ID
    job = d.next_job()
    assert d.pending is job
    assert d.submit('a', [41], [], 1, None, 0.0).code == ErrorCode.DUPLICATE_ID
    events = d.start(job, sim.start_task(job), 1.0)
    assert d.active is job
    assert d.submit('a', [41], [], 1, None, 0.0).code == ErrorCode.DUPLICATE_ID
    while moves(events):
        sim.apply(moves(events)[0])
        events = d.on_state(sim.view(), 1.0)
    assert statuses(events)[-1].state == State.COMPLETED
    assert d.submit('a', [41], [], 1, None, 0.0).state == State.ACCEPTED


def test_next_job_none_while_busy():
    d = make()
    d.submit('a', [1], [], 1, None, 0.0)
    d.submit('b', [2], [], 1, None, 0.0)
    job = d.next_job()
    assert job.pick_id == 'a'
    assert d.next_job() is None
    assert d.open_ids == {'a', 'b'}


# ------------------------------------------------------------- failures
def start_one(d, sim, pid='a', skus=(70, 3), now=1.0, deadline=None):
    d.submit(pid, list(skus), [], 1, deadline, 0.0)
    job = d.next_job()
    return job, d.start(job, sim.start_task(job), now)


def test_timeout_via_on_tick_and_late_answer_ignored():
    d = make(move_timeout=2.0)
    sim = Sim()
    _, events = start_one(d, sim, now=10.0)
    mv = moves(events)[0]
    assert d.on_tick(11.9) == []
    assert d.on_tick(12.0) == []
    out = d.on_tick(12.01)
    assert [(s.pick_id, s.state, s.code) for s in out] == [
        ('a', State.FAILED, ErrorCode.TIMEOUT)]
    assert 'no answer from the twin for 2.0 s' in out[0].reason
    assert d.on_tick(100.0) == []
    sim.apply(mv)
    assert d.on_state(sim.view(), 12.5) == []
    assert d.active is None


def test_on_tick_resets_with_each_answer():
    d = make(move_timeout=1.0)
    sim = Sim()
    _, events = start_one(d, sim, now=0.0)
    t = 0.0
    for _ in range(5):
        sim.apply(moves(events)[0])
        t += 0.9
        assert d.on_tick(t) == []
        events = d.on_state(sim.view(), t)
        assert moves(events)
    assert d.on_tick(t + 0.99) == []
    assert d.on_tick(t + 1.01)[0].code == ErrorCode.TIMEOUT


def test_step_cap():
    d = make(step_cap=3)
    sim = Sim()
    _, events = start_one(d, sim, skus=(88,))
    assert statuses(events)[0].optimal_steps > 3
    out = []
    while moves(events):
        sim.apply(moves(events)[0])
        events = d.on_state(sim.view(), 2.0)
        out += events
    finals = final_statuses(out)
    assert [(s.state, s.code, s.steps) for s in finals] == [
        (State.FAILED, ErrorCode.STEP_CAP, 3)]
    assert sim.moves == 3


def test_step_cap_exactly_reached_on_completion_completes():
    sim = Sim()
    need = brute_optimal(STORE, [LAYOUT.sku_slot[88]], sim.robot.cell)
    d = make(step_cap=need)
    d.submit('a', [88], [], 1, None, 0.0)
    events = run_next(d, sim)
    assert statuses(events)[-1].state == State.COMPLETED
    assert statuses(events)[-1].steps == need


def test_deadline():
    d = make()
    sim = Sim()
    _, events = start_one(d, sim, skus=(88,), now=1.0, deadline=1.5)
    sim.apply(moves(events)[0])
    events = d.on_state(sim.view(), 1.2)
    assert moves(events)
    sim.apply(moves(events)[0])
    out = d.on_state(sim.view(), 1.5)
    assert [(s.state, s.code, s.steps) for s in out] == [
        (State.FAILED, ErrorCode.DEADLINE, 2)]
    assert out[0].reason == 'deadline passed'


def test_deadline_already_passed_at_start_fails_before_moving():
    d = make()
    sim = Sim()
    _, events = start_one(d, sim, skus=(88,), now=5.0, deadline=4.0)
    assert [(s.state, s.code) for s in statuses(events)] == [
        (State.IN_PROGRESS, ErrorCode.NONE), (State.FAILED, ErrorCode.DEADLINE)]
    assert moves(events) == []


def test_deadline_fails_a_queued_and_an_e_stopped_pick_list_on_the_clock():
    # the robot's states reach only the running pick-list: a queued one behind a long run,
    # or one whose robot is e-stopped, must still fail at its deadline, on the tick
    d = make()
    sim = Sim()
    _, events = start_one(d, sim, skus=(88,), now=1.0, deadline=50.0)
    d.submit('late', [3], [], 1, 2.0, 1.0)
    d.submit('fine', [5], [], 1, None, 1.0)
    assert final_statuses(d.on_tick(1.9)) == []
    out = d.on_tick(2.0)
    assert [(s.pick_id, s.state, s.code, s.reason) for s in out] == [
        ('late', State.FAILED, ErrorCode.DEADLINE, 'deadline passed while queued')]
    assert d.open_ids == {'a', 'fine'}
    assert d.on_state(replace(sim.view(), e_stop=True), 3.0) == []
    assert d.on_tick(49.0) == []
    out = d.on_tick(50.0)
    assert [(s.pick_id, s.state, s.code, s.reason) for s in out] == [
        ('a', State.FAILED, ErrorCode.DEADLINE, 'deadline passed during the e-stop')]
    assert d.active is None and d.open_ids == {'fine'}


def test_layout_change_with_active_and_queued_jobs():
    d = make()
    sim = Sim()
    start_one(d, sim, pid='run', skus=(70,))
    d.submit('keep', [5, 6], [], 1, None, 0.0)
    d.submit('lose', [7, 88], [], 1, None, 0.0)
    d.submit('lose2', [88], [], 2, None, 0.0)
    assert d.set_layout(LAYOUT, 'hash-1', 2.0) == []  # same hash: nothing happens
    new = Layout(STORE, {i: v for i, v in LAYOUT.assignment.items() if v.sku != 88},
                 method='other')
    out = d.set_layout(new, 'hash-2', 3.0)
    got = {(s.pick_id, s.state, s.code) for s in out}
    assert got == {('run', State.FAILED, ErrorCode.LAYOUT_CHANGED),
                   ('lose', State.FAILED, ErrorCode.LAYOUT_CHANGED),
                   ('lose2', State.FAILED, ErrorCode.LAYOUT_CHANGED)}
    assert len(out) == 3
    assert d.layout is new and d.layout_hash == 'hash-2'
    assert d.open_ids == {'keep'}
    sim.layout = new
    events = run_next(d, sim, now=4.0)
    assert statuses(events)[-1].pick_id == 'keep'
    assert statuses(events)[-1].state == State.COMPLETED
    assert d.next_job() is None
    # SKU 88 is now unknown
    assert d.submit('x', [88], [], 1, None, 5.0).code == ErrorCode.UNKNOWN_SKU


def test_layout_change_fails_pending_job_once():
    d = make()
    d.submit('p', [3], [], 1, None, 0.0)
    job = d.next_job()
    other = Layout(STORE, dict(LAYOUT.assignment), method='again')
    out = d.set_layout(other, 'hash-2', 1.0)
    assert [(s.pick_id, s.state, s.code) for s in out] == [
        ('p', State.FAILED, ErrorCode.LAYOUT_CHANGED)]
    assert d.pending is None and d.open_ids == set()
    assert job.pick_id == 'p'


@pytest.mark.parametrize('how', ['fail_start', 'start'])
@pytest.mark.parametrize('ended_by', ['layout', 'cancel_all'])
def test_no_second_final_for_a_pending_job_already_ended(how, ended_by):
    d = make()
    sim = Sim()
    d.submit('p', [88], [], 1, None, 0.0)
    job = d.next_job()
    if ended_by == 'layout':
        first = d.set_layout(Layout(STORE, dict(LAYOUT.assignment)), 'hash-2', 1.0)
    else:
        first = d.cancel_all(ErrorCode.SHUTDOWN, 'bye', 1.0)
    assert len(final_statuses(first)) == 1
    if how == 'fail_start':
        later = as_list(d.fail_start(job, 'start_task not answered', 2.0))
    else:
        later = as_list(d.start(job, sim.start_task(job), 2.0))
    assert final_statuses(later) == []
    assert moves(later) == []
    assert d.active is None and d.open_ids == set()


def test_requeue_of_an_ended_pending_job_does_not_revive_it():
    if not hasattr(Dispatcher, 'requeue'):
        pytest.skip('no Dispatcher.requeue in this tree')
    d = make()
    d.submit('p', [88], [], 1, None, 0.0)
    job = d.next_job()
    without = Layout(STORE, {i: v for i, v in LAYOUT.assignment.items() if v.sku != 88})
    assert len(final_statuses(d.set_layout(without, 'hash-2', 1.0))) == 1
    d.requeue(job)  # the node's start_task timeout path
    assert d.open_ids == set()
    assert d.next_job() is None


def test_requeue_puts_a_pending_job_back_first():
    if not hasattr(Dispatcher, 'requeue'):
        pytest.skip('no Dispatcher.requeue in this tree')
    d = make()
    d.submit('a', [1], [], 1, None, 0.0)
    d.submit('b', [2], [], 1, None, 0.0)
    job = d.next_job()
    d.requeue(job)
    assert d.pending is None and d.open_ids == {'a', 'b'}
    assert d.next_job() is job


def test_cancel_all():
    d = make()
    sim = Sim()
    start_one(d, sim, pid='run', skus=(70,))
    for pid in ('q1', 'q2'):
        d.submit(pid, [1], [], 1, None, 0.0)
    out = d.cancel_all(ErrorCode.SHUTDOWN, 'picker shutting down', 9.0)
    assert sorted((s.pick_id, s.state, s.code) for s in out) == [
        ('q1', State.FAILED, ErrorCode.SHUTDOWN), ('q2', State.FAILED, ErrorCode.SHUTDOWN),
        ('run', State.FAILED, ErrorCode.SHUTDOWN)]
    assert all(s.reason == 'picker shutting down' for s in out)
    assert d.open_ids == set() and d.queue_length == 0 and d.next_job() is None
    assert d.cancel_all(ErrorCode.SHUTDOWN, 'again', 10.0) == []
    assert d.on_tick(100.0) == []


def test_cancel_all_with_pending_job():
    d = make()
    d.submit('p', [1], [], 1, None, 0.0)
    d.submit('q', [2], [], 1, None, 0.0)
    d.next_job()
    out = d.cancel_all(ErrorCode.SHUTDOWN, 'bye', 1.0)
    assert sorted(s.pick_id for s in out) == ['p', 'q']


def test_fail_start():
    d = make()
    d.submit('p', [1], [], 1, None, 0.0)
    job = d.next_job()
    [st] = as_list(d.fail_start(job, 'busy', 1.0))  # a Status (or a list of one)
    assert (st.pick_id, st.state, st.code) == ('p', State.FAILED, ErrorCode.POLICY)
    assert st.reason == 'twin refused: busy'
    assert d.pending is None and d.open_ids == set()


class _BrokenPolicy:
    name = 'broken'

    def start(self, store, cell, target_slots):
        pass

    def act(self, cell, remaining_slots):
        raise RuntimeError('boom')


def test_policy_error_fails_the_job():
    d = Dispatcher(make_policy=lambda layout: _BrokenPolicy())
    d.set_layout(LAYOUT, 'h', 0.0)
    sim = Sim()
    _, events = start_one(d, sim, skus=(50,))
    assert [(s.state, s.code) for s in statuses(events)] == [
        (State.IN_PROGRESS, ErrorCode.NONE), (State.FAILED, ErrorCode.POLICY)]
    assert 'policy error: boom' in statuses(events)[-1].reason


def test_oversize_list_for_the_exact_router_fails_not_raises():
    d = make(max_items=20)
    sim = Sim()
    d.submit('big', LAYOUT.skus[:17], [], 1, None, 0.0)
    job = d.next_job()
    events = d.start(job, sim.start_task(job), 1.0)
    assert [s.state for s in final_statuses(events)] == [State.FAILED]


# ----------------------------------------------------------- stale states
def test_stale_states_ignored():
    d = make()
    sim = Sim()
    _, events = start_one(d, sim, skus=(88,))
    mv = moves(events)[0]
    # before the move landed: the twin still reports the previous seq
    assert d.on_state(sim.view(), 1.0) == []
    sim.apply(mv)
    assert d.on_state(sim.view(task='other'), 1.0) == []
    assert d.on_state(sim.view(seq=mv.seq - 1), 1.0) == []
    assert d.on_state(sim.view(seq=mv.seq + 5), 1.0) == []
    nxt = d.on_state(sim.view(), 1.0)
    assert [m.seq for m in moves(nxt)] == [mv.seq + 1]
    # a repeat of the same state (the twin's steady-rate publish) sends nothing more
    assert d.on_state(sim.view(seq=mv.seq), 1.0) == []


def test_state_without_active_job_ignored():
    d = make()
    sim = Sim()
    assert d.on_state(sim.view(), 0.0) == []
    assert d.on_tick(100.0) == []


def test_resubmitted_id_after_layout_drop_keeps_its_new_priority():
    d = make()
    d.submit('x', [1], [], 2, None, 0.0)   # high
    d.submit('y', [2], [], 1, None, 0.0)   # normal
    without = Layout(STORE, {i: v for i, v in LAYOUT.assignment.items() if v.sku != 1})
    assert [s.pick_id for s in d.set_layout(without, 'h2', 1.0)] == ['x']
    d.set_layout(LAYOUT, 'h3', 2.0)
    assert d.submit('x', [1], [], 0, None, 3.0).state == State.ACCEPTED  # low now
    assert d.next_job().pick_id == 'y'


# ------------------------------------------------------- model-based walk
class Tracker:
    """Checks the event stream: one final per accepted id, moves only for open ids."""

    def __init__(self):
        self.open_ids, self.finals, self.accepted = set(), {}, 0
        self.move = None  # the move in flight

    def record(self, events):
        for ev in events:
            if isinstance(ev, MoveCommand):
                assert self.move is None, 'two moves in flight'
                assert ev.pick_id in self.open_ids
                self.move = ev
            elif ev.state == State.ACCEPTED:
                assert ev.pick_id not in self.open_ids
                self.open_ids.add(ev.pick_id)
                self.accepted += 1
            elif ev.state == State.REJECTED:
                if ev.code == ErrorCode.DUPLICATE_ID:
                    assert ev.pick_id in self.open_ids
            elif ev.state == State.IN_PROGRESS:
                assert ev.pick_id in self.open_ids
            else:
                assert ev.pick_id in self.open_ids, f'second final for {ev.pick_id}'
                self.open_ids.discard(ev.pick_id)
                self.finals[ev.state] = self.finals.get(ev.state, 0) + 1


@pytest.mark.parametrize('seed', range(6))
def test_random_walk_every_accepted_id_ends_once(seed):
    alt = Layout(STORE, {i: v for i, v in LAYOUT.assignment.items() if v.sku % 7 != 0},
                 method='alt')
    layouts = [(LAYOUT, 'hash-1'), (alt, 'hash-alt')]
    rng = random.Random(seed)
    d = make(queue_size=4, step_cap=30, move_timeout=1.0, max_items=4)
    sim = Sim()
    t = Tracker()
    now = 0.0

    def start_next():
        job = d.next_job()
        if job is not None:
            t.record(d.start(job, sim.start_task(job), now))

    for _ in range(600):
        op = rng.random()
        if op < 0.25:
            skus = rng.sample(range(1, 92), rng.randint(0, 5))
            if rng.random() < 0.1 and skus:
                skus.append(skus[0])
            deadline = now + rng.uniform(0, 20) if rng.random() < 0.2 else None
            t.record([d.submit(f'id{rng.randint(0, 12)}', skus, [], rng.randint(0, 2),
                               deadline, now)])
        elif op < 0.30:
            now += rng.uniform(0, 1.5)
            t.record(d.on_tick(now))
        elif op < 0.32:
            layout, h = rng.choice(layouts)
            t.record(d.set_layout(layout, h, now))
            sim.layout = layout
        elif op < 0.33:
            t.record(d.cancel_all(ErrorCode.SHUTDOWN, 'restart', now))
        elif d.active is None and d.pending is None:
            start_next()
        elif t.move is not None:
            mv, t.move = t.move, None
            fate = rng.random()
            if fate < 0.05:
                continue  # the move is lost: only the timeout ends this job
            sim.apply(mv)
            if fate < 0.15:
                t.record(d.on_state(sim.view(seq=sim.last_seq - 1), now))  # stale
            now += 0.01
            t.record(d.on_state(sim.view(), now))
            if fate > 0.95:
                t.record(d.on_state(sim.view(), now))  # duplicate state
        if d.active is None:
            t.move = None
    # drain: answer everything, then shut down
    for _ in range(5000):
        if d.active is None and d.pending is None:
            if not d.queue_length:
                break
            start_next()
        elif t.move is not None:
            mv, t.move = t.move, None
            sim.apply(mv)
            t.record(d.on_state(sim.view(), now))
        else:
            now += 2.0
            t.record(d.on_tick(now))
        if d.active is None:
            t.move = None
    assert d.queue_length == 0
    t.record(d.cancel_all(ErrorCode.SHUTDOWN, 'end', now))
    assert t.open_ids == set(), f'never ended: {t.open_ids}'
    assert sum(t.finals.values()) == t.accepted
    assert t.accepted >= 20
    assert t.finals.get(State.COMPLETED, 0) >= 5
    assert t.finals.get(State.FAILED, 0) >= 1


# ------------------------------------------------------------ RouterPolicy
def drive(policy, twin, slots, limit=400):
    robot = twin.robots[ROBOT]
    twin.start_task(ROBOT, 't', slots)
    policy.start(twin.store, robot.cell, slots)
    for _ in range(limit):
        if not robot.remaining:
            return robot.steps
        twin.move(ROBOT, policy.act(robot.cell, robot.remaining))
    raise AssertionError(f'{policy.name} did not finish {slots}')


@pytest.mark.parametrize('name', ROUTER_POLICIES)
def test_each_router_completes_lists_in_the_twin(name):
    assert set(ROUTER_POLICIES) == {'largest_gap', 'nearest', 'optimal', 'return', 'sshape'}
    rng = random.Random(hash(name) % 1000)
    twin = Twin(STORE)
    twin.add_robot(ROBOT)
    policy = RouterPolicy(name)
    for _ in range(8):
        slots = rng.sample(range(len(STORE.slots)), rng.randint(1, 5))
        start = twin.robots[ROBOT].cell
        steps = drive(policy, twin, slots)
        best = brute_optimal(STORE, slots, start)
        assert steps >= best
        if name == 'optimal':
            assert steps == best
        assert twin.robots[ROBOT].collisions == 0
    assert policy.replans == 0


def test_router_replans_after_an_unexpected_cell():
    twin = Twin(STORE)
    twin.add_robot(ROBOT)
    robot = twin.robots[ROBOT]
    policy = RouterPolicy('optimal')
    slots = [LAYOUT.sku_slot[88], LAYOUT.sku_slot[1]]
    twin.start_task(ROBOT, 't', slots)
    policy.start(STORE, robot.cell, slots)
    twin.move(ROBOT, policy.act(robot.cell, robot.remaining))
    surprise = next(d for d in (Direction.DOWN, Direction.LEFT, Direction.RIGHT)
                    if not STORE.step(robot.cell, d)[1])
    assert not twin.move(ROBOT, surprise).collided  # a move the plan did not make
    surprise_cell, left = robot.cell, list(robot.remaining)
    assert robot.steps == 2 and left
    for _ in range(200):
        if not robot.remaining:
            break
        twin.move(ROBOT, policy.act(robot.cell, robot.remaining))
    assert not robot.remaining
    assert policy.replans == 1
    assert robot.collisions == 0
    # after the surprise it walked an optimal route from where it was
    assert robot.steps - 2 == brute_optimal(STORE, left, surprise_cell)


def test_router_replans_when_blocked_by_another_robot():
    twin = Twin(STORE)
    twin.add_robot(ROBOT, (0, 0))
    twin.add_robot('other', (0, 3))  # in the front aisle, on the way
    policy = RouterPolicy('optimal')
    slot = STORE.slot_at((11, 10)).index
    robot = twin.robots[ROBOT]
    twin.start_task(ROBOT, 't', [slot])
    policy.start(STORE, robot.cell, [slot])
    for _ in range(100):
        if not robot.remaining:
            break
        res = twin.move(ROBOT, policy.act(robot.cell, robot.remaining))
        if res.collided:
            assert not twin.move('other', Direction.DOWN).collided  # it steps aside
    assert not robot.remaining
    assert robot.collisions == 1
    assert policy.replans == 1


def test_router_policy_errors():
    with pytest.raises(PolicyError, match='unknown router'):
        RouterPolicy('teleport')
    policy = RouterPolicy('optimal')
    slot = STORE.slot_at((1, 1)).index
    policy.start(STORE, (0, 1), [slot])
    with pytest.raises(PolicyError, match='no move left'):
        policy.act((0, 1), [slot])


# ------------------------------------------------- hardware faults, cancel, pause
def _started(d, sim, skus=(5, 40, 77), now=1.0):
    assert d.submit('hw', list(skus), [], 1, None, 0.0).state == State.ACCEPTED
    job = d.next_job()
    events = d.start(job, sim.start_task(job), now)
    (first,) = moves(events)
    return first


def test_a_lost_answer_resends_the_same_move_then_times_out():
    d = make(move_retries=2, resend_after=0.5, move_timeout=2.0)
    sim = Sim()
    first = _started(d, sim)
    assert d.on_tick(1.3) == []
    again = d.on_tick(1.6)  # 0.6 s late: the same command, same seq
    assert again == [first]
    assert d.on_tick(2.7) == [first]  # the second resend
    assert d.on_tick(2.9) == []  # retries spent: wait for the timeout
    (final,) = statuses(d.on_tick(3.1))
    assert final.state == State.FAILED and final.code == ErrorCode.TIMEOUT


def test_a_resent_move_applied_once_goes_on_normally():
    d = make(move_retries=2, resend_after=0.5)
    sim = Sim()
    first = _started(d, sim)
    d.on_tick(1.6)  # resend
    sim.apply(first)  # the twin applies seq 1 once (a duplicate would be stale)
    (nxt,) = moves(d.on_state(sim.view(), 1.7))
    assert nxt.seq == first.seq + 1


def test_failed_moves_are_retried_then_fail_with_hardware():
    d = make(move_retries=2)
    sim = Sim()
    cmd = _started(d, sim)
    for k in range(2):
        view = replace(sim.view(seq=cmd.seq), result=RESULT_FAILED)
        (cmd,) = moves(d.on_state(view, 1.0 + k))  # a fresh move, next seq
    view = replace(sim.view(seq=cmd.seq), result=RESULT_FAILED)
    (final,) = statuses(d.on_state(view, 5.0))
    assert final.state == State.FAILED and final.code == ErrorCode.HARDWARE
    assert 'failed 3 moves' in final.reason


def test_e_stop_waits_without_timeout_and_resends_on_release():
    d = make(move_timeout=1.0)
    sim = Sim()
    first = _started(d, sim)
    assert d.on_state(replace(sim.view(), e_stop=True), 1.1) == []
    assert d.on_tick(30.0) == []  # no TIMEOUT while the robot is e-stopped
    released = d.on_state(replace(sim.view(), e_stop=False), 31.0)
    assert released == [first]  # the move it refused during the e-stop
    sim.apply(first)
    assert moves(d.on_state(sim.view(), 31.1))


def test_a_deactivated_twin_holds_the_running_pick_list_and_gets_the_dropped_move_again():
    d = make(move_timeout=1.0)
    sim = Sim()
    first = _started(d, sim)
    assert d.set_twin_active(False, 1.1) == []
    assert d.on_tick(30.0) == []          # no TIMEOUT while the sim is inactive
    assert d.active is not None
    assert d.set_twin_active(True, 31.0) == [first]   # it dropped the move: the same seq
    assert d.on_tick(31.5) == []          # the timeout starts over at activation
    (late,) = statuses(d.on_tick(32.1))   # with no answer then, it times out as before
    assert late.code == ErrorCode.TIMEOUT
    d1, sim = make(move_timeout=1.0), Sim()
    _started(d1, sim)
    d1.set_twin_active(False, 1.1)
    assert d1.on_tick(9.0) == []
    d1.twin_gone(10.0)                    # shut down while inactive: a silent twin again
    assert d1.on_tick(10.5) == []
    (gone,) = statuses(d1.on_tick(11.1))
    assert gone.code == ErrorCode.TIMEOUT
    d2, sim = make(move_timeout=1.0), Sim()
    first = _started(d2, sim)
    sim.apply(first)
    assert moves(d2.on_state(sim.view(), 1.2))   # answered: the next move goes out
    assert d2.set_twin_active(True, 1.3) == []   # active already: nothing is sent again


def test_cancel_queued_and_running_and_pause_resume():
    d = make()
    sim = Sim()
    first = _started(d, sim)
    assert d.submit('later', [3, 4], [], 1, None, 0.0).state == State.ACCEPTED
    (c,) = d.cancel('later', 1.2)
    assert c.state == State.CANCELLED and c.code == ErrorCode.CANCELLED
    assert d.cancel('nope', 1.2) == []
    assert d.set_paused(True, 1.3) == []
    sim.apply(first)
    assert d.on_state(sim.view(), 1.4) == []  # paused: no move
    assert d.on_tick(100.0) == []  # and no timeout
    assert moves(d.set_paused(False, 101.0))
    (c,) = d.cancel('hw', 101.5)
    assert c.state == State.CANCELLED and d.active is None


# --------------------------------------------------------------- facings
@pytest.mark.parametrize('answered', [True, False])
def test_a_pick_list_completes_at_the_nearer_extra_facing(answered):
    """The twin's chosen facings reach the policy; without an answer the same ones are resolved."""
    from facings_fixture import EXTRA, facings_layout, PICK, SKU

    layout = facings_layout()
    d = Dispatcher(make_policy=lambda layout: RouterPolicy('optimal'))
    d.set_layout(layout, 'hash-f', 0.0)
    sim = Sim(layout)
    assert d.submit('f', PICK, [], 1, None, 0.5).state == State.ACCEPTED
    job = d.next_job()
    view = sim.start_task(job)
    if not answered:
        job.slots = None
    events = d.start(job, view, 1.0)
    assert job.slots[0] == EXTRA and d.slots_of('f')[SKU] == EXTRA
    out = list(events)
    for _ in range(200):
        mv = moves(events)
        if not mv:
            break
        sim.apply(mv[0])
        remaining = [d.slots_of('f')[s] for s in
                     [layout.assignment[t].sku for t in sim.robot.remaining]]
        assert remaining == list(sim.robot.remaining)
        events = d.on_state(sim.view(), 1.0)
        out += events
    done = final_statuses(out)[-1]
    assert done.state == State.COMPLETED and done.picks_done == 2
    assert done.steps == done.optimal_steps == 16 == sim.robot.steps
    assert EXTRA in sim.robot.picked and layout.sku_slot[SKU] not in sim.robot.picked


def test_statuses_name_the_robot_of_the_namespace_when_robot_id_is_empty():
    # PickListStatus.robot_id is empty only for the robot of the root namespace: under
    # namespace:=robot1 a bag or a console must tell which robot did the work
    sim = Sim()
    d = make(namespace='/store/robot1')
    assert d.submit('a', [70], [], 1, None, 0.0).robot == 'robot1'
    job = d.next_job()
    events = d.start(job, sim.start_task(job), 1.0)
    assert {s.robot for s in statuses(events)} == {'robot1'}
    assert d.submit('b', [3], [], 1, None, 0.0, robot_id='nobody').robot == 'robot1'
    assert make().submit('a', [70], [], 1, None, 0.0).robot == ''
    assert make(robot='r7', namespace='/x').submit('a', [70], [], 1, None, 0.0).robot == 'r7'
