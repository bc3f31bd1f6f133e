# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Unit tests of darkstore_sim.fleet: the conflict rule, dwell, drop-off, deadlocks, humans."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from darkstore_sim.fleet import DeadlockDetector, FleetTwin, Mode, resolve_moves, step_table
from darkstore_sim.planner_plugins import make_planner
from darkstore_sim.routers import optimal_route
from darkstore_sim.store import Direction, Store
from darkstore_sim.twin import Twin

U, R, DN, L, W = (int(Direction.UP), int(Direction.RIGHT), int(Direction.DOWN),
                  int(Direction.LEFT), int(Direction.WAIT))
OPEN = Store.from_rows(['D....',
                        '.....',
                        '..#..',
                        '.....'])


def resolve(store, cells, want, frozen=None, humans=()):
    """Run the conflict rule on (row, col) cells; return new cells, blocked, collided."""
    cols = store.cols
    cur = np.array([r * cols + c for r, c in cells], dtype=np.int64)
    forbidden = np.zeros(store.rows * cols, dtype=bool)
    for r, c in humans:
        forbidden[r * cols + c] = True
    occ = np.full(store.rows * cols, -1, dtype=np.int64)
    occ[cur] = np.arange(len(cells))
    fz = np.zeros(len(cells), dtype=bool) if frozen is None else np.array(frozen)
    new, blocked, collided = resolve_moves(step_table(store), cur, np.array(want), fz,
                                           forbidden if humans else None, occ)
    return [(int(f) // cols, int(f) % cols) for f in new], blocked.tolist(), collided.tolist()


# ------------------------------------------------------------ conflict rule
def test_vertex_conflict_lowest_index_wins_the_other_waits_blocked():
    new, blocked, collided = resolve(OPEN, [(1, 0), (1, 2)], [R, L])
    assert new == [(1, 1), (1, 2)]
    assert blocked == [False, True] and collided == [False, False]


def test_a_robot_that_stays_keeps_its_cell_against_all():
    new, blocked, _ = resolve(OPEN, [(1, 0), (1, 1), (1, 2)], [R, W, L])
    assert new == [(1, 0), (1, 1), (1, 2)]
    assert blocked == [True, False, True]


def test_swap_through_each_other_is_refused_for_both():
    new, blocked, collided = resolve(OPEN, [(1, 1), (1, 2)], [R, L])
    assert new == [(1, 1), (1, 2)]
    assert blocked == [True, True] and collided == [False, False]


def test_chain_of_three_follows_into_vacated_cells():
    new, blocked, _ = resolve(OPEN, [(1, 0), (1, 1), (1, 2)], [R, R, R])
    assert new == [(1, 1), (1, 2), (1, 3)]
    assert blocked == [False, False, False]


def test_chain_of_three_behind_a_blocked_head_waits_all_the_way_back():
    # the head runs into a robot that stays: the refusal propagates down the chain
    new, blocked, _ = resolve(OPEN, [(1, 0), (1, 1), (1, 2), (1, 3)], [R, R, R, W])
    assert new == [(1, 0), (1, 1), (1, 2), (1, 3)]
    assert blocked == [True, True, True, False]


def test_cycle_of_three_into_each_others_cells_is_refused():
    # a 4-connected grid has no 3-cycle of neighbours, so three robots that each want
    # the next one's cell in a loop end as a swap plus a follower: nobody moves through
    new, blocked, _ = resolve(OPEN, [(0, 1), (0, 2), (1, 2)], [R, DN, U])
    assert new == [(0, 1), (0, 2), (1, 2)]
    assert blocked == [True, True, True]


def test_rotation_around_a_cycle_of_four_is_allowed():
    cells = [(0, 1), (0, 2), (1, 2), (1, 1)]
    new, blocked, _ = resolve(OPEN, cells, [R, DN, L, U])
    assert new == [(0, 2), (1, 2), (1, 1), (0, 1)]
    assert not any(blocked)


def test_shelf_and_wall_moves_are_collisions_not_blocked_waits():
    new, blocked, collided = resolve(OPEN, [(1, 2), (0, 0)], [DN, U])
    assert new == [(1, 2), (0, 0)]
    assert collided == [True, True] and blocked == [False, False]


def test_frozen_robots_stay_and_robots_never_enter_a_human_cell():
    new, blocked, _ = resolve(OPEN, [(1, 0), (1, 1)], [R, R], frozen=[False, True])
    assert new == [(1, 0), (1, 1)] and blocked == [True, False]
    new, blocked, _ = resolve(OPEN, [(1, 0)], [R], humans=[(1, 1)])
    assert new == [(1, 0)] and blocked == [True]


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 30))
def test_random_fleets_never_share_a_cell_or_swap(seed, n):
    rng = np.random.default_rng(seed)
    store = Store.standard()
    twin = FleetTwin(store, n, humans=int(rng.integers(0, 3)), seed=seed)
    for _ in range(60):
        before = twin.cells()
        humans_before = {twin.cell(h) for h in twin.human_cells}
        twin.tick(rng.integers(0, 5, size=n))
        after = twin.cells()
        assert len(set(after)) == n
        for i in range(n):
            for j in range(i + 1, n):
                assert not (after[i] == before[j] and after[j] == before[i]
                            and before[i] != after[i])
            assert store.distance(before[i], after[i]) <= 1
        humans_now = {twin.cell(h) for h in twin.human_cells}
        assert not set(after) & (humans_now | humans_before)


# ------------------------------------------------------------- dwell & drop
def test_pick_dwell_blocks_the_cell_then_the_task_ends_on_a_station():
    store = Store.standard()
    slot = next(s for s in store.slots if s.faces == ((2, 6),))
    twin = FleetTwin(store, 2, starts=[(1, 6), (3, 6)], pick_ticks=3, drop_ticks=2)
    twin.assign(0, ['a'], [slot.index])
    assert twin.cell(twin.goal[0]) == (2, 6)
    twin.tick([DN, W])                      # robot 0 steps onto its face
    for k in range(3):                      # waits there: three ticks of pick dwell
        out = twin.tick([W, U])             # robot 1 wants the face cell and is refused
        assert out['blocked'].tolist() == [False, True]
        assert twin.cells()[0] == (2, 6)
        assert twin.modes()[0] == (Mode.PICKING if k < 2 else Mode.MOVING)
    assert twin.picks[0] == 1 and twin.tasks[0] is not None
    station = twin.cell(twin.goal[0])
    assert station in store.stations
    twin.tick([U, DN])                      # off it goes; robot 1 backs away
    twin.tick([U, W])
    assert twin.cells()[0] == (0, 6) == station
    twin.tick([W, W])
    assert twin.modes()[0] == Mode.DROPPING
    out = twin.tick([W, W])
    assert [c.task_ids for c in out['completed']] == [('a',)]
    assert twin.tasks[0] is None and twin.modes()[0] == Mode.IDLE
    assert twin.completed_count.tolist() == [1, 0]


def test_without_drop_off_the_task_ends_at_the_last_pick():
    store = Store.standard()
    a = next(s for s in store.slots if s.faces == ((2, 6),))
    b = next(s for s in store.slots if s.faces == ((4, 6),))
    twin = FleetTwin(store, 1, starts=[(1, 6)], pick_ticks=1, drop_off=False)
    twin.assign(0, ['x'], [b.index, a.index])
    twin.tick([DN])
    assert twin.cell(twin.goal[0]) == (2, 6)  # the tour picks a first
    twin.tick([W])
    assert twin.picks[0] == 1
    twin.tick([DN])
    twin.tick([DN])
    out = twin.tick([W])
    assert out['completed'][0].task_ids == ('x',) and twin.picks[0] == 2


def test_instant_picks_match_the_single_robot_rule():
    store = Store.standard()
    slot = next(s for s in store.slots if s.faces == ((2, 6),))
    twin = FleetTwin(store, 1, pick_ticks=0, drop_ticks=0)
    twin.assign(0, ['x'], [slot.index])
    twin.tick([DN])
    twin.tick([DN])                         # arriving on the face picks at once
    assert twin.picks[0] == 1 and twin.cell(twin.goal[0]) == (0, 6)
    twin.tick([U])
    out = twin.tick([U])                    # arriving on the station drops at once
    assert out['completed'] and twin.tasks[0] is None


# ------------------------------------------------------------------ deadlocks
def test_deadlock_detector_fires_on_a_head_on_meeting_in_an_aisle():
    store = Store.standard()
    top = next(s for s in store.slots if s.faces == ((10, 6),))
    bottom = next(s for s in store.slots if s.faces == ((2, 6),))
    twin = FleetTwin(store, 2, starts=[(3, 6), (9, 6)], deadlock_ticks=20)
    twin.assign(0, ['down'], [top.index])
    twin.assign(1, ['up'], [bottom.index])
    planner = make_planner('independent')
    planner.reset(twin)
    fired = [twin.tick(planner.plan(twin))['deadlock'] for _ in range(60)]
    assert twin.detector.count == 1 and fired.index(True) > 20
    assert twin.detector.deadlocked and twin.collisions.sum() == 0


def test_deadlock_detector_stays_quiet_on_a_busy_fleet():
    store = Store.standard()
    twin = FleetTwin(store, 8, deadlock_ticks=20)
    planner = make_planner('pibt')
    planner.reset(twin)
    rng = np.random.default_rng(1)
    for _ in range(1500):
        for i in twin.idle():
            twin.assign(i, ['t'], rng.choice(len(store.slots), size=4, replace=False))
        twin.tick(planner.plan(twin))
    assert len(twin.completed) > 50
    assert twin.detector.count == 0


def test_detector_counts_each_stall_once():
    d = DeadlockDetector(3)
    assert [d.update(False, True) for _ in range(5)] == [False, False, True, False, False]
    d.update(True, True)
    assert [d.update(False, True) for _ in range(3)] == [False, False, True]
    assert d.count == 2
    assert not any(d.update(False, False) for _ in range(10))
    with pytest.raises(ValueError, match='k >= 1'):
        DeadlockDetector(0)


# ------------------------------------------------------------------- humans
def test_humans_walk_and_robots_never_enter_their_cells():
    store = Store.standard()
    twin = FleetTwin(store, 4, humans=2, seed=3)
    planner = make_planner('pibt')
    planner.reset(twin)
    rng = np.random.default_rng(0)
    seen = set()
    for _ in range(400):
        for i in twin.idle():
            twin.assign(i, ['t'], rng.choice(len(store.slots), size=3, replace=False))
        before = twin.pos.copy()
        humans_before = twin.human_cells.copy()
        twin.tick(planner.plan(twin))
        assert twin.conflicts(before) == 0
        assert not np.isin(twin.pos, humans_before).any()
        seen.update(twin.human_cells.tolist())
    assert len(seen) > 20  # they walk their own routes


# ------------------------------------------------------------------ bad input
def test_bad_input_is_refused_with_the_reason():
    store = Store.standard()
    with pytest.raises(ValueError, match='cannot fit'):
        FleetTwin(store, len(store.walkable_cells))
    with pytest.raises(ValueError, match='at least 1 robot'):
        FleetTwin(store, 0)
    with pytest.raises(ValueError, match='not a walkable cell'):
        FleetTwin(store, 1, starts=[(1, 1)])
    with pytest.raises(ValueError, match='same cell'):
        FleetTwin(store, 2, starts=[(0, 0), (0, 0)])
    twin = FleetTwin(store, 2)
    with pytest.raises(ValueError, match='robot 5 does not exist'):
        twin.assign(5, ['x'], [0])
    with pytest.raises(ValueError, match='outside the 88 slots'):
        twin.assign(0, ['x'], [88])
    with pytest.raises(ValueError, match='need 2 intents'):
        twin.tick([W])
    with pytest.raises(ValueError, match='Direction values'):
        twin.tick([W, 9])
    twin.assign(0, ['x'], [0])
    with pytest.raises(ValueError, match='already runs'):
        twin.assign(0, ['y'], [1])


def test_robot_state_carries_fleet_state_fields():
    twin = FleetTwin(Store.standard(), 3)
    twin.assign(1, ['a', 'b'], [0, 5], lines=[1, 1])
    s = twin.robot_state(1)
    assert s['robot_id'] == 'robot_1' and s['task_ids'] == ['a', 'b']
    assert s['mode'] == Mode.MOVING and (s['row'], s['col']) == twin.cells()[1]
    twin.pause(2)
    assert twin.robot_state(2)['mode'] == Mode.PAUSED
    # a move into a shelf or off the grid is refused and counted on the robot's own entry
    bump = next(d for d in (Direction.UP, Direction.DOWN, Direction.LEFT, Direction.RIGHT)
                if twin.store.step(twin.cells()[0], d)[1])
    twin.tick([bump, Direction.WAIT, Direction.WAIT])
    assert twin.robot_state(0)['collisions'] == 1 and twin.robot_state(1)['collisions'] == 0
    assert twin.cancel(1).task_ids == ('a', 'b')
    assert twin.tasks[1] is None and twin.goal[1] == -1 and twin.cancel(1) is None
    with pytest.raises(ValueError, match='does not exist'):
        twin.cancel(7)


def test_one_robot_on_the_fleet_twin_walks_like_the_single_robot_twin():
    store = Store.standard()
    rng = np.random.default_rng(11)
    for _ in range(20):
        slots = [int(s) for s in rng.choice(len(store.slots), size=5, replace=False)]
        single = Twin(store)
        single.add_robot('r')
        single.start_task('r', 'x', slots)
        fleet = FleetTwin(store, 1, pick_ticks=0, drop_off=False)
        fleet.assign(0, ['x'], slots)
        route = optimal_route(store, [store.slots[s].faces for s in slots], store.depot)
        for k, move in enumerate(route.moves):
            res = single.move('r', move)
            out = fleet.tick([int(move)])
            assert fleet.cells()[0] == res.cell
            assert not out['collided'][0] and not res.collided
            assert bool(out['completed']) == (k == len(route.moves) - 1) == single.robots['r'].done


# ------------------------------------------------------------ look-ahead support
def _busy(store, n, humans=0, seed=0):
    twin = FleetTwin(store, n, humans=humans, seed=seed)
    rng = np.random.default_rng(seed)
    for i in range(n):
        twin.assign(i, [f'l{i}'], [int(s) for s in rng.choice(len(store.slots), 4, replace=False)])
    return twin


def _state(twin):
    return (twin.pos.tolist(), twin.goal.tolist(), twin.dwell.tolist(), twin.phase.tolist(),
            twin.picks.tolist(), twin.tick_count, len(twin.completed),
            [None if t is None else t.next_stop for t in twin.tasks],
            twin.human_cells.tolist(), [list(h.plan) for h in twin.humans])


def test_a_fork_plays_on_without_touching_its_twin_and_the_same_moves_give_the_same_run():
    store = Store.standard()
    twin = _busy(store, 4, humans=2, seed=5)
    planner = make_planner('pibt')
    planner.reset(twin)
    for _ in range(15):
        twin.tick(planner.plan(twin))
    frozen_state = _state(twin)
    fork = twin.fork()
    assert fork.store is twin.store and fork.completed == []
    moves = []
    for _ in range(60):     # the fork runs on: picks, drop-offs, humans' random detours
        moves.append(planner.plan(fork))
        fork.tick(moves[-1])
    assert _state(twin) == frozen_state
    assert fork.tick_count == twin.tick_count + 60 and fork.picks.sum() > twin.picks.sum()
    again = twin.fork()
    for m in moves:
        again.tick(m)
    assert _state(again) == _state(fork)
    fork.cancel(0)       # tasks are the fork's own too
    fork.assign(0, ['x'], [0])
    fork.pause(1)
    assert _state(twin) == frozen_state and not twin.paused.any()


def test_remaining_work_falls_by_one_each_tick_a_lone_robot_walks_its_tour():
    store = Store.standard()
    twin = FleetTwin(store, 1)
    twin.assign(0, ['x'], [3, 17, 40])
    planner = make_planner('pibt')
    planner.reset(twin)
    work = [int(twin.remaining_work()[0])]
    while twin.tasks[0] is not None:
        twin.tick(planner.plan(twin))
        work.append(int(twin.remaining_work()[0]))
    assert work[-1] == 0 and len(work) > 10
    assert np.diff(work).tolist() == [-1] * (len(work) - 1)
    assert FleetTwin(store, 3).remaining_work().tolist() == [0, 0, 0]


def test_a_fork_for_planning_sees_only_where_people_stand_and_step_next():
    store = Store.standard()
    twin = _busy(store, 3, humans=3, seed=2)
    for _ in range(4):
        twin.tick([W] * 3)
    assert all(len(h.plan) > 1 for h in twin.humans)
    mine = np.random.default_rng(99)
    fork = twin.fork(observed_only=True, rng=mine)
    assert fork.rng is mine
    assert [list(h.plan) for h in fork.humans] == [list(h.plan)[:1] for h in twin.humans]
    assert fork.human_next().tolist() == twin.human_next().tolist()
    assert all(len(h.plan) > 1 for h in twin.humans)      # the twin keeps its people's routes
