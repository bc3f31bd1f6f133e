# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The PIBT shield: another policy's moves as PIBT's first choices, collision-free, counted."""

import numpy as np
import pytest

from darkstore_picker.fleet_policy import FleetPolicyPlanner
from darkstore_picker.policy import PolicyError
from darkstore_sim.fleet import FleetTwin, WAIT
from darkstore_sim.fleet_env import FleetParallelEnv
from darkstore_sim.fleet_planners import graph_of, PIBTPlanner
from darkstore_sim.planner_plugins import make_planner, planner_counters, PLANNER_OPTIONS
from darkstore_sim.store import Direction, Store
from training.fleet_rl import FleetVecEnv


def busy(twin, rng, items=4):
    for i in twin.idle():
        twin.assign(i, ['t'], rng.choice(len(twin.store.slots), size=items, replace=False))


@pytest.mark.parametrize('store', [Store.standard(), Store.standard(22, 31, cross_aisle_every=7)],
                         ids=['13x13', '22x31'])
def test_random_first_choices_through_the_shield_never_collide_or_conflict(store):
    rng = np.random.default_rng(4)
    twin = FleetTwin(store, 10)
    shield = PIBTPlanner(seed=1)
    shield.reset(twin)
    for _ in range(300):
        busy(twin, rng)
        before = twin.pos.copy()
        twin.tick(shield.plan(twin, first=rng.integers(0, 5, size=twin.n)))
        assert twin.conflicts(before) == 0
    assert twin.collisions.sum() == 0              # not even into a shelf: PIBT's cells only


def test_a_robot_alone_gets_its_first_choice_and_none_is_pibts_own_order():
    store = Store.standard()
    twin = FleetTwin(store, 1)
    twin.assign(0, ['t'], [40])
    pibt = PIBTPlanner()
    pibt.reset(twin)
    own = pibt.plan(twin)                          # cost-to-go: a step towards the face
    g = graph_of(store)
    legal = [int(d) for _, d in g.nbrs[int(twin.pos[0])]]
    away = next(d for d in legal if d != int(own[0]))
    assert pibt.plan(twin, first=np.array([away]))[0] == away
    assert pibt.plan(twin, first=np.array([WAIT]))[0] == WAIT
    assert pibt.plan(twin)[0] == own[0]
    with pytest.raises(ValueError, match='one move per robot'):
        pibt.plan(twin, first=np.array([0, 1]))


def test_the_shield_gives_the_cell_to_the_robot_of_higher_priority():
    # two robots in the front aisle, both asked to step into the one cell between them
    store = Store.standard()
    twin = FleetTwin(store, 2, starts=[(0, 1), (0, 3)])
    pibt = PIBTPlanner(seed=0)
    pibt.reset(twin)
    pibt.base[:] = [0.4, 0.1]                      # robot 0 first (nobody has a goal, so
                                                   # both sit at their base priority)
    act = pibt.plan(twin, first=np.array([Direction.RIGHT, Direction.LEFT]))
    assert act[0] == Direction.RIGHT and act[1] != Direction.LEFT
    before = twin.pos.copy()
    twin.tick(act)
    assert twin.conflicts(before) == 0 and twin.pos[0] == 2


def test_a_ranking_orders_every_candidate_not_only_the_first():
    # robot 1's first choice is robot 0's cell (robot 0 stays, with priority): without a
    # ranking PIBT then walks it towards its goal; with one it takes its second choice
    store = Store.standard()
    twin = FleetTwin(store, 2, starts=[(0, 2), (0, 3)])
    twin.assign(1, ['t'], [2])                         # a shelf to its right: away from robot 0
    left, wait = int(Direction.LEFT), WAIT

    def plan(ranking):
        pibt = PIBTPlanner(seed=0)
        pibt.reset(twin)
        pibt.base[:] = [0.9, 0.1]
        return pibt.plan(twin, first=np.array([wait, left]), ranking=ranking)
    assert plan(None)[1] not in (left, wait)           # PIBT's own order after the first
    rank = np.full((2, 5), -1)
    rank[1] = [2, 3, 4, 0, 1]     # places of UP, RIGHT, DOWN, LEFT, WAIT: LEFT, then WAIT
    act = plan(rank)
    assert act[0] == wait and act[1] == wait
    with pytest.raises(ValueError, match='5 places per robot'):
        plan(np.zeros((1, 5), dtype=int))


def test_training_refuses_the_run_time_only_ranked_shield():
    from training.fleet_train import ENV_NAME, load_config

    assert load_config({ENV_NAME: {'shield': 'pibt'}})['shield'] == 'pibt'
    with pytest.raises(ValueError, match='shield must be one of'):
        load_config({ENV_NAME: {'shield': 'pibt_ranked'}})


@pytest.mark.parametrize('shield', ['pibt', 'pibt_ranked'])
def test_the_policy_with_the_pibt_shield_counts_what_the_shield_changed(shield):
    store = Store.standard()
    twin = FleetTwin(store, 8)
    planner = make_planner('mappo', {'shield': shield, 'seed': 3})
    assert planner.shield == shield
    planner.reset(twin)
    rng = np.random.default_rng(2)
    for _ in range(300):
        busy(twin, rng)
        before = twin.pos.copy()
        twin.tick(planner.plan(twin))
        assert twin.conflicts(before) == 0
    assert twin.collisions.sum() == 0 and len(twin.completed) > 10
    counts = planner_counters(planner)
    assert 0 < counts['shield_overrides'] <= counts['overrides'] <= counts['decisions']
    assert 0 < counts['mask_overrides'] <= counts['overrides']
    # a decision is an override only if the mask, the shield or the idle rule changed it
    # (no robot is idle here: the loop hands out lists at once)
    assert counts['idle_waits'] == 0
    assert counts['overrides'] <= counts['mask_overrides'] + counts['shield_overrides']
    with pytest.raises(PolicyError, match='shield must be one of mask, pibt, pibt_ranked'):
        FleetPolicyPlanner(shield='cbs')


def test_the_shield_option_is_a_checked_planner_parameter():
    opt = {o.name: o for o in PLANNER_OPTIONS}['shield']
    assert opt.parameter == 'planner_shield' and opt.default == 'pibt'
    assert opt.parse('mask') == 'mask'
    assert make_planner('mappo').shield == 'pibt' and make_planner(
        'mappo', {'shield': 'mask'}).shield == 'mask'
    with pytest.raises(ValueError, match='planner_shield must be one of mask, pibt'):
        opt.parse('PIBT ')
    with pytest.raises(ValueError, match='could not be loaded: shield must be'):
        make_planner('mappo', {'shield': 'none'})


def test_training_rollouts_execute_the_shielded_moves():
    # every agent asks for UP, which in the front row is off the grid: the mask would let
    # the twin count it as a shelf bump; the shield turns it into PIBT's legal choice
    envs = [FleetParallelEnv(store=Store.standard(), n_robots=4, max_ticks=20)]
    with pytest.raises(ValueError, match='shield must be one of'):
        FleetVecEnv(envs, shield='cbs')
    venv = FleetVecEnv(envs, shield='pibt')
    venv.seed(0)
    venv.reset()
    for _ in range(19):                            # the 20th tick ends the episode
        before = envs[0].twin.pos.copy()
        venv.step(np.full(venv.num_envs, Direction.UP))
        assert venv.envs[0].twin.conflicts(before) == 0
    assert venv.envs[0].twin.collisions.sum() == 0
