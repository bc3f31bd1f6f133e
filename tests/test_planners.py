# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Unit tests of darkstore_sim.fleet_planners: reservations, PIBT reachability, plans."""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from darkstore_sim.fleet import FleetTwin
from darkstore_sim.fleet_planners import (
    DEFAULT_ORDERS,
    graph_of,
    PLANNERS,
    PrioritizedOrders,
    PrioritizedPlanner,
    ReservationTable,
)
from darkstore_sim.planner_plugins import make_planner
from darkstore_sim.routers import optimal_length
from darkstore_sim.store import Direction, Store


def run(twin, planner, ticks, items=4, seed=0):
    """Keep every robot busy for ``ticks`` ticks; return the rule violations seen."""
    rng = np.random.default_rng(seed)
    planner.reset(twin)
    n_slots = len(twin.store.slots)
    conflicts = 0
    for _ in range(ticks):
        for i in twin.idle():
            twin.assign(i, ['t'], rng.choice(n_slots, size=items, replace=False))
        before = twin.pos.copy()
        twin.tick(planner.plan(twin))
        conflicts += twin.conflicts(before)
    return conflicts


# --------------------------------------------------------- reservation table
def test_reservation_table_refuses_a_double_booking():
    table = ReservationTable()
    table.reserve(0, 5, 17)
    with pytest.raises(ValueError, match='already reserved by robot 0'):
        table.reserve(1, 5, 17)
    table.reserve(0, 5, 17)  # the same robot again is fine
    table.reserve_from(2, 10, 40)
    with pytest.raises(ValueError, match='already reserved by robot 2'):
        table.reserve(1, 99, 40)
    with pytest.raises(ValueError, match='from tick 3 on'):
        table.reserve_from(1, 3, 17)
    table.release(0)
    table.reserve(1, 5, 17)
    assert table.holder(5, 17) == 1 and table.holder(11, 40) == 2 and table.holder(9, 40) == -1


def test_reservation_table_sees_swaps_as_edge_conflicts():
    table = ReservationTable()
    table.reserve(0, 0, 1)
    table.reserve(0, 1, 2)          # robot 0 goes 1 -> 2
    assert not table.move_free(0, 2, 1, robot=1)  # robot 1 going 2 -> 1 would swap
    assert table.move_free(0, 3, 1, robot=1)      # following into 1 as robot 0 leaves it
    assert not table.move_free(0, 3, 2, robot=1)  # 2 is robot 0's at t = 1


@settings(max_examples=30, deadline=None)
@given(ops=st.lists(st.tuples(st.integers(0, 4), st.integers(0, 30), st.integers(0, 8),
                              st.booleans()), max_size=120))
def test_reservation_table_never_double_books(ops):
    table = ReservationTable()
    for robot, t, cell, forever in ops:
        try:
            (table.reserve_from if forever else table.reserve)(robot, t, cell)
        except ValueError:
            pass
        for tt in range(0, 40):
            for c in range(9):
                holders = {k for (cc, ts) in table.at.items() if cc == c
                           for when, k in ts.items() if when == tt}
                f = table.forever.get(c)
                if f is not None and tt >= f[0]:
                    holders.add(f[1])
                assert len(holders) <= 1


# ---------------------------------------------------------------------- PIBT
@pytest.mark.parametrize('n, seed', [(4, 0), (12, 1), (20, 2), (28, 3)])
def test_pibt_reaches_every_goal_on_the_ladder(n, seed):
    store = Store.standard()
    twin = FleetTwin(store, n, drop_off=False, pick_ticks=1, seed=seed)
    planner = make_planner('pibt')
    planner.reset(twin)
    rng = np.random.default_rng(seed)
    for _round in range(3):
        goals = rng.choice(len(store.slots), size=n, replace=False)
        for i in range(n):
            twin.assign(i, [f'g{i}'], [int(goals[i])])
        for _ in range(400):
            twin.tick(planner.plan(twin))
            if not any(t is not None for t in twin.tasks):
                break
        assert all(t is None for t in twin.tasks), f'round {_round}: goals not reached'
    assert twin.collisions.sum() == 0


def test_pibt_works_on_a_larger_store_with_cross_aisles():
    store = Store.standard(rows=22, cols=31, cross_aisle_every=9)
    twin = FleetTwin(store, 16)
    assert run(twin, make_planner('pibt'), 600) == 0
    assert len(twin.completed) > 10 and twin.detector.count == 0


# --------------------------------------------------------------- prioritized
def test_prioritized_plans_are_followed_without_a_blocked_wait():
    twin = FleetTwin(Store.standard(), 4)
    planner = PrioritizedPlanner()
    assert run(twin, planner, 800) == 0
    assert len(twin.completed) > 20
    assert twin.blocked_waits.sum() == 0 and twin.collisions.sum() == 0
    assert planner.replans >= len(twin.completed)


def test_prioritized_reserves_the_pick_dwell():
    store = Store.standard()
    slot = next(s for s in store.slots if s.faces == ((5, 6),))
    twin = FleetTwin(store, 1, starts=[(1, 6)], pick_ticks=3)
    planner = PrioritizedPlanner()
    planner.reset(twin)
    twin.assign(0, ['a'], [slot.index])
    planner.plan(twin)
    f = twin.flat((5, 6))
    held = sorted(t for t, k in planner.table.at[f].items() if k == 0)
    assert held[:4] == [4, 5, 6, 7]  # arrives at tick 4, stays for the 3 pick ticks


# ---------------------------------------------------------------- all planners
@pytest.mark.parametrize('name', sorted(PLANNERS))
def test_every_planner_is_collision_free_with_humans(name):
    twin = FleetTwin(Store.standard(), 4, humans=2, seed=5)
    assert run(twin, make_planner(name), 300) == 0
    assert twin.collisions.sum() == 0


def test_single_robot_runs_its_exact_tour_with_every_planner():
    store = Store.standard()
    for name in PLANNERS:
        twin = FleetTwin(store, 1, pick_ticks=0, drop_off=False)
        planner = make_planner(name)
        planner.reset(twin)
        twin.assign(0, ['x'], [3, 40, 77])
        ticks = 0
        while twin.tasks[0] is not None:
            twin.tick(planner.plan(twin))
            ticks += 1
        want = optimal_length(store, [store.slots[s].faces for s in (3, 40, 77)], store.depot)
        assert ticks == want, name


def test_next_hop_table_walks_shortest_paths():
    store = Store.standard()
    g = graph_of(store)
    start, goal = (12, 0), (0, 12)
    cell, steps = start, 0
    while cell != goal:
        d = Direction(int(g.next_hop[g.widx[cell[0] * 13 + cell[1]],
                                     g.widx[goal[0] * 13 + goal[1]]]))
        cell, collided = store.step(cell, d)
        assert not collided
        steps += 1
    assert steps == store.distance(start, goal)


def test_unknown_planner_names_the_known_ones():
    # the built-ins first, then the installed plug-ins (darkstore_picker's learned policy)
    known = "'independent', 'pibt', 'prioritized', 'prioritized_orders', 'mappo'"
    with pytest.raises(ValueError, match=f'known: \\[{known}\\]'):
        make_planner('astar')


# ------------------------------------------------------- options and counters
def test_options_reach_only_the_planners_whose_constructor_names_them():
    from darkstore_sim.planner_plugins import ignored_options

    opts = {'model_path': '/nowhere.onnx', 'seed': 7, 'deterministic': True}
    assert make_planner('pibt', opts).seed == 7                # pibt takes the seed
    assert make_planner('prioritized', opts).seed == 7
    make_planner('independent', opts)                          # takes none, ignores all
    assert ignored_options('independent', opts) == ['deterministic', 'model_path', 'seed']
    assert ignored_options('pibt', opts) == ['deterministic', 'model_path']
    # defaults are not reported as ignored: nothing was asked of the planner
    assert ignored_options('pibt', {'model_path': '', 'seed': 0, 'deterministic': False}) == []


def test_the_seed_option_changes_pibt_priorities_and_the_default_changes_nothing():
    twin = FleetTwin(Store.standard(), 4)
    base = [make_planner(name, opts) for name, opts in
            (('pibt', None), ('pibt', {'seed': 0}), ('pibt', {'seed': 5}))]
    for p in base:
        p.reset(twin)
    assert (base[0].base == base[1].base).all()
    assert not (base[0].base == base[2].base).all()


def test_a_planner_that_refuses_its_options_is_a_value_error_with_the_reason():
    class Picky:
        name = 'picky'

        def __init__(self, seed: int = 0) -> None:
            if seed < 0:
                raise RuntimeError('seed must be >= 0')

    PLANNERS['picky'] = Picky
    try:
        with pytest.raises(ValueError, match="'picky'.*seed must be >= 0"):
            make_planner('picky', {'seed': -1})
    finally:
        del PLANNERS['picky']


def test_planner_parameters_type_launch_texts_and_leave_empty_ones_to_the_params_file():
    from darkstore_sim.planner_plugins import planner_parameters

    assert planner_parameters({'model_path': '', 'seed': '', 'deterministic': ''}) == {}
    assert planner_parameters({'model_path': 'a.onnx', 'seed': '3', 'deterministic': 'True'}) \
        == {'planner_model_path': 'a.onnx', 'planner_seed': 3, 'planner_deterministic': True}
    assert planner_parameters({'deterministic': 'false'}) == {'planner_deterministic': False}
    with pytest.raises(ValueError, match='planner_seed must be an integer'):
        planner_parameters({'seed': 'three'})
    with pytest.raises(ValueError, match='planner_deterministic must be true or false'):
        planner_parameters({'deterministic': 'maybe'})
    with pytest.raises(ValueError, match='unknown planner option'):
        planner_parameters({'temperature': '0.5'})


def test_planner_counters_for_any_planner_that_keeps_them():
    from darkstore_sim.planner_plugins import planner_counters

    class Shielded:
        decisions, overrides = 40, 3

    assert planner_counters(Shielded()) == {'decisions': 40, 'overrides': 3,
                                            'override_share': 0.075}
    fresh = Shielded()
    fresh.decisions, fresh.overrides = 0, 0
    assert planner_counters(fresh)['override_share'] == 0.0
    assert planner_counters(make_planner('pibt')) == {}       # no safety layer, no counters
    assert planner_counters(None) == {}
    odd = Shielded()
    odd.overrides = 'many'                                      # not a count: not reported
    assert planner_counters(odd) == {}


def test_prioritized_reports_its_replans_and_failures_as_counters():
    from darkstore_sim.planner_plugins import planner_counters

    planner = make_planner('prioritized')
    assert planner_counters(planner) == {}                      # nothing counted before reset
    run(FleetTwin(Store.standard(), n_robots=4, seed=0), planner, ticks=200)
    c = planner_counters(planner)
    assert set(c) == {'replans', 'failures', 'full_replans', 'make_ways'}
    assert c['full_replans'] == planner.full_replans >= 1       # the first tick plans all
    assert c['replans'] == planner.replans > 0                  # robots that got a new task
    assert c['failures'] == planner.failures

    class Odd:
        counters = ('ghost', 'label', 3)
        label = 'text'                                          # not a count: not reported

    assert planner_counters(Odd()) == {}


# ------------------------------------------------------ prioritized_orders (a like budget)
def _moves_of(planner, ticks=150, n=6, seed=3):
    twin = FleetTwin(Store.standard(), n, seed=seed)
    rng = np.random.default_rng(seed)
    planner.reset(twin)
    out = []
    for _ in range(ticks):
        for i in twin.idle():
            twin.assign(i, ['t'], rng.choice(len(twin.store.slots), size=4, replace=False))
        act = planner.plan(twin)
        out.append(act.copy())
        twin.tick(act)
    return np.array(out), twin


@pytest.mark.parametrize('name', ['prioritized', 'prioritized_orders'])
def test_idle_robots_make_way_when_the_cells_they_hold_seal_the_station(name):
    # 8 robots from their start cells; only robots 0, 2, 4, 6 ever get pick-lists. The idle
    # robots 1 (0,4), 3 (2,6), 5 (0,9) and 7 (0,2) wall the station in: held forever, as
    # prioritized planning held them, no drop-off could be planned and the fleet stood
    # still (0 pick-lists in 300 ticks, a deadlock). Now they step aside
    twin = FleetTwin(Store.standard(), 8, seed=899)
    planner = make_planner(name, {'orders': 4} if name == 'prioritized_orders' else {})
    planner.reset(twin)
    rng = np.random.default_rng(0)
    for t in range(200):
        for i in twin.idle():
            if i % 2 == 0:
                twin.assign(int(i), [f'l{t}'], rng.choice(len(twin.store.slots), 4,
                                                          replace=False))
        twin.tick(planner.plan(twin))
    assert planner.make_ways > 0
    assert (twin.completed_count[[0, 2, 4, 6]] > 0).all()
    assert twin.collisions.sum() == 0 and twin.detector.count == 0
    # with every robot busy (the bench, training) nobody is idle when it plans: no make-way
    busy = make_planner(name, {'orders': 4} if name == 'prioritized_orders' else {})
    _moves_of(busy)
    assert busy.make_ways == 0


def test_make_way_walks_to_the_nearest_cell_nobody_needs_and_reserves_it():
    twin = FleetTwin(Store.standard(), 2, seed=0)
    planner = PrioritizedPlanner()
    planner.reset(twin)
    cell = int(twin.pos[1])
    # robot 0 will come to robot 1's cell at now + 2 and stay there
    planner.table.reserve(0, 2, cell)
    planner.table.reserve_from(0, 3, cell)
    planner.table.reserve(1, 0, cell)
    planner.table.reserve(1, 1, cell)
    assert planner._plan_robot(twin, 1, 0, set(), make_way=True)
    path = planner.plans[1]
    assert path[0] == cell and cell not in path[2:]             # gone before robot 0 comes
    assert planner.table.free_from(len(path) - 1, path[-1], 1)
    assert not planner.table.free(5, path[-1], 0)                    # held for robot 1 now
    # without make_way it fails, as before: the cell is needed after now
    other = PrioritizedPlanner()
    other.reset(twin)
    other.table.reserve_from(0, 3, cell)
    assert not other._plan_robot(twin, 1, 0, set())


def test_prioritized_orders_with_one_order_is_prioritized():
    plain, _ = _moves_of(PrioritizedPlanner())
    one, _ = _moves_of(PrioritizedOrders(orders=1))
    assert np.array_equal(plain, one)


def test_prioritized_orders_keeps_the_cheapest_complete_joint_plan(monkeypatch):
    kept, tried = [], []
    real = PrioritizedPlanner.replan_in_order

    def spy(self, twin, order):
        act = real(self, twin, order)
        if act is not None:
            tried.append((twin.tick_count, PrioritizedOrders.cost(self, twin.tick_count)))
        return act

    monkeypatch.setattr(PrioritizedPlanner, 'replan_in_order', spy)
    planner = PrioritizedOrders(orders=8)
    plain, _ = _moves_of(PrioritizedPlanner())
    moves, twin = _moves_of(planner)
    assert planner.planning_ticks > 0 and planner.order_changes > 0
    assert not np.array_equal(plain, moves)      # it changed what prioritized does
    assert twin.collisions.sum() == 0
    # the plan it holds after a planning tick is never dearer than a complete candidate's
    planner2 = PrioritizedOrders(orders=8)
    twin2 = FleetTwin(Store.standard(), 6, seed=3)
    rng = np.random.default_rng(3)
    planner2.reset(twin2)
    tried.clear()
    for _ in range(80):
        for i in twin2.idle():
            twin2.assign(i, ['t'], rng.choice(len(twin2.store.slots), size=4, replace=False))
        tried_now = len(tried)
        act = planner2.plan(twin2)
        now = [c for t, c in tried[tried_now:] if t == twin2.tick_count]
        if now:
            kept.append(PrioritizedOrders.cost(planner2.base, twin2.tick_count) <= min(now))
        twin2.tick(act)
    assert kept and all(kept)


def test_prioritized_orders_cost_counts_a_plan_that_ended_as_ending_next_tick():
    # robot 0 finished its plan at tick 3 (planned at 2, one cell) and has no task; robot 1
    # is on a three-cell plan since tick 10. A full replan at tick 10 gives robot 0 the
    # one-cell plan [cell] from 10 (ends 11): the kept plan must cost that much too
    planner = PrioritizedPlanner()
    planner.plans, planner.start = [[5], [3, 4, 5]], np.array([2, 10])
    assert PrioritizedOrders.cost(planner, 10) == 11 + 13
    replanned = PrioritizedPlanner()
    replanned.plans, replanned.start = [[5], [3, 4, 5]], np.array([10, 10])
    assert PrioritizedOrders.cost(replanned, 10) == PrioritizedOrders.cost(planner, 10)


def test_prioritized_orders_refuses_what_it_cannot_do():
    with pytest.raises(ValueError, match='orders must be in 1..1024, got 0'):
        PrioritizedOrders(orders=0)
    planner = make_planner('prioritized_orders', {'seed': 3, 'lookahead': 8})
    assert planner.orders == DEFAULT_ORDERS and planner.seed == 3   # other options ignored
