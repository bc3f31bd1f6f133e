# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The learned fleet policy as a planner: the shipped ONNX file, the plug-in, export parity."""

import json
import shutil

import numpy as np
import pytest

from darkstore_picker.fleet_policy import FleetPolicyPlanner
from darkstore_picker.policy import PolicyError, shipped_model_path
from darkstore_sim.fleet import FleetTwin
from darkstore_sim.planner_plugins import make_planner, planner_names
from darkstore_sim.store import Store
from training.export import fleet_observations, ship_fleet
from training.fleet_train import load_config, train, training_lists


def test_the_learned_policy_is_a_fleet_planner_plug_in():
    assert 'mappo' in planner_names()
    planner = make_planner('mappo')
    assert isinstance(planner, FleetPolicyPlanner)
    assert planner.backend == 'onnx' and planner.card.pinned   # the shipped, pinned file
    with pytest.raises(ValueError, match='mappo'):
        make_planner('no-such-planner')          # the error lists the plug-in too


def test_the_shipped_policy_drives_a_fleet_without_collisions_or_conflicts():
    store = Store.standard()
    twin = FleetTwin(store, 4)
    planner = make_planner('mappo')
    planner.reset(twin)
    lists = training_lists(store, 200, 6, np.random.default_rng(5))
    fed = 0
    for _ in range(400):
        for i in twin.idle():
            twin.assign(i, [f'l{fed}'], lists[fed % len(lists)])
            fed += 1
        before = twin.pos.copy()
        twin.tick(planner.plan(twin))
        assert twin.conflicts(before) == 0
    assert twin.collisions.sum() == 0
    assert len(twin.completed) >= 15             # it delivers (PIBT: about 23), not only waits
    assert 0 <= planner.overrides <= planner.decisions


def test_onnx_and_torch_choose_the_same_action_on_10000_recorded_observations():
    onnx = FleetPolicyPlanner(shipped_model_path('mappo_fleet'), deterministic=True)
    torch_p = FleetPolicyPlanner(shipped_model_path('mappo_fleet').with_suffix('.zip'),
                                 deterministic=True)
    assert torch_p.backend == 'torch'
    obs = fleet_observations(onnx.window, 10_000, seed=3, sight=onnx.sight, intent=onnx.intent,
                             dwell_wants=onnx.dwell_wants, sequential=onnx.sequential)
    assert obs.shape == (10_000, onnx.obs_size)
    a, b = onnx.logits(obs), torch_p.logits(obs)
    assert (a.argmax(1) == b.argmax(1)).all()
    np.testing.assert_allclose(a, b, atol=1e-4)


def test_a_tampered_fleet_policy_is_refused(tmp_path):
    src = shipped_model_path('mappo_fleet')
    for suffix in ('.onnx', '.json'):
        shutil.copyfile(src.with_suffix(suffix), tmp_path / f'mine{suffix}')
    FleetPolicyPlanner(tmp_path / 'mine.onnx')            # an intact copy loads (card digest)
    raw = bytearray((tmp_path / 'mine.onnx').read_bytes())
    raw[len(raw) // 2] ^= 0xFF
    (tmp_path / 'mine.onnx').write_bytes(bytes(raw))
    with pytest.raises(PolicyError, match='integrity'):
        FleetPolicyPlanner(tmp_path / 'mine.onnx')
    card = json.loads((tmp_path / 'mine.json').read_text())
    card['observation'] = 'ranked'                         # a single-robot card is not a fleet
    card['onnx_sha256'] = __import__('hashlib').sha256(bytes(raw)).hexdigest()
    (tmp_path / 'mine.json').write_text(json.dumps(card))
    with pytest.raises(PolicyError, match='not a fleet policy'):
        FleetPolicyPlanner(tmp_path / 'mine.onnx')


def test_a_training_run_writes_a_card_and_exports_to_an_equal_onnx_policy(tmp_path):
    cfg = load_config({'darkstore/Fleet-v0': {
        'fleets': [3], 'lists_per_env': 40, 'max_ticks': 64, 'n_timesteps': 192,
        'n_steps': 32, 'batch_size': 32, 'n_epochs': 1, 'net_arch': [16],
        'dwell_wants': True}})
    run = train(cfg, seed=0, out_root=tmp_path)
    card = json.loads((run / 'model.json').read_text())
    assert card['algo'] == 'maskable_ppo' and card['observation'] == 'fleet'
    assert card['config']['darkstore/Fleet-v0']['net_arch'] == [16]
    planner = FleetPolicyPlanner(run / 'model.zip', seed=2)
    twin = FleetTwin(Store.standard(), 3)
    act = planner.plan(twin)                                  # resets itself on a new twin
    assert act.shape == (3,) and planner.decisions == 3
    assert planner.env.dwell_wants                            # the card's observation option
    onnx_path = ship_fleet(run, 'tiny', models=tmp_path / 'models')
    assert (tmp_path / 'models' / 'tiny.zip').is_file()
    onnx = FleetPolicyPlanner(onnx_path, deterministic=True)
    assert onnx.dwell_wants
    obs = fleet_observations(onnx.window, 2000, dwell_wants=True)
    np.testing.assert_allclose(onnx.logits(obs), FleetPolicyPlanner(
        run / 'model.zip', deterministic=True).logits(obs), atol=1e-4)


def _fleet_copy(tmp_path, stem='mine'):
    src = shipped_model_path('mappo_fleet')
    for suffix in ('.onnx', '.json'):
        shutil.copyfile(src.with_suffix(suffix), tmp_path / f'{stem}{suffix}')
    return tmp_path / f'{stem}.onnx'


def _feeding(twin, lists, ticks):
    """Yield ``ticks`` times, each time first giving every idle robot the next of ``lists``."""
    fed = 0
    for _ in range(ticks):
        for i in twin.idle():
            twin.assign(i, [f'l{fed}'], lists[fed % len(lists)])
            fed += 1
        yield


def _drive(planner, ticks=60, n=4):
    """Run a busy fleet; return every tick's intents."""
    twin = FleetTwin(Store.standard(), n)
    planner.reset(twin)
    seen = []
    for _ in _feeding(twin, training_lists(twin.store, 50, 3, np.random.default_rng(1)), ticks):
        act = planner.plan(twin)
        seen.append(act.copy())
        twin.tick(act)
    return np.array(seen)


def test_the_plug_in_takes_model_path_seed_and_deterministic_as_options(tmp_path):
    from darkstore_sim.planner_plugins import planner_counters

    mine = _fleet_copy(tmp_path)
    planner = make_planner('mappo', {'model_path': str(mine), 'seed': 4, 'deterministic': True})
    assert planner.card.path == mine and not planner.card.pinned   # checked by its card
    assert planner.seed == 4 and planner.deterministic
    shipped = make_planner('mappo', {'model_path': '', 'seed': 0, 'deterministic': False})
    assert shipped.card.pinned and not shipped.deterministic       # '' = the shipped model
    # 200 ticks: a confident network can match one draw for the first 60 (session 17's does)
    a = _drive(make_planner('mappo', {'seed': 1}), ticks=200)
    assert (a == _drive(make_planner('mappo', {'seed': 1}), ticks=200)).all()  # a seed replays
    assert not (a == _drive(make_planner('mappo', {'seed': 2}), ticks=200)).all()
    det = [_drive(make_planner('mappo', {'seed': s, 'deterministic': True})) for s in (1, 2)]
    assert (det[0] == det[1]).all()                                 # argmax: no draw at all
    counted = make_planner('mappo')
    _drive(counted, ticks=30)
    c = planner_counters(counted)
    assert c['decisions'] > 0 and 0 <= c['overrides'] <= c['decisions']
    assert c['override_share'] == round(c['overrides'] / c['decisions'], 4)


def test_the_plug_in_refuses_a_model_that_cannot_apply_with_the_reason(tmp_path):
    with pytest.raises(ValueError, match='checkpoint not found'):
        make_planner('mappo', {'model_path': str(tmp_path / 'absent.onnx')})
    mine = _fleet_copy(tmp_path)
    raw = bytearray(mine.read_bytes())
    raw[len(raw) // 2] ^= 0xFF
    mine.write_bytes(bytes(raw))
    with pytest.raises(ValueError, match='integrity'):
        make_planner('mappo', {'model_path': str(mine)})
    picker = shipped_model_path('ppo_picker')                       # a single-robot card
    for suffix in ('.onnx', '.json'):
        shutil.copyfile(picker.with_suffix(suffix), tmp_path / f'picker{suffix}')
    with pytest.raises(ValueError, match='not a fleet policy'):
        make_planner('mappo', {'model_path': str(tmp_path / 'picker.onnx')})
    wide = _fleet_copy(tmp_path, 'wide')                            # card says window 3
    card = json.loads(wide.with_suffix('.json').read_text())
    card['config']['darkstore/Fleet-v0']['window'] = 3
    wide.with_suffix('.json').write_text(json.dumps(card))
    from darkstore_sim.fleet_env import fleet_observation_size

    cfg = card['config']['darkstore/Fleet-v0']
    shipped = card['obs_size']
    assert shipped == fleet_observation_size(2, cfg.get('sight', 0), cfg.get('intent', 0),
                                             cfg.get('sequential', False))
    three = fleet_observation_size(3, cfg.get('sight', 0), cfg.get('intent', 0),
                                   cfg.get('sequential', False))
    with pytest.raises(ValueError, match=f'observations of size {shipped}.*window 3 and sight 0 '
                                         f'has {three}'):
        make_planner('mappo', {'model_path': str(wide)})
    card['config']['darkstore/Fleet-v0']['window'] = 3
    card['obs_size'] = three                                        # card agrees, graph not
    wide.with_suffix('.json').write_text(json.dumps(card))
    with pytest.raises(ValueError, match=f'takes observations of size {shipped}'):
        make_planner('mappo', {'model_path': str(wide)})


def test_a_cold_draw_tends_to_the_most_likely_action_and_a_bad_temperature_is_refused():
    cold = _drive(FleetPolicyPlanner(seed=3, temperature=1e-6), ticks=200)
    assert (cold == _drive(FleetPolicyPlanner(seed=5, deterministic=True), ticks=200)).all()
    # T = 1 does draw (over three seeds and 200 ticks: a confident network can match the
    # most likely action for all 60 ticks of one seed, as the session 7 network did with
    # seed 3, and session 17's with every seed)
    assert sum(int((_drive(FleetPolicyPlanner(seed=s), ticks=200) != cold).sum())
               for s in (3, 4, 5)) > 0
    for bad in (0.0, -1.0, float('nan')):
        with pytest.raises(PolicyError, match='temperature'):
            FleetPolicyPlanner(temperature=bad)


def test_an_idle_robot_waits_under_the_shield_and_never_blocks_a_working_one():
    # training never has an idle robot (the env hands out the next list at once). With the
    # pibt shield an idle robot hands PIBT WAIT, counted, and PIBT pushes it aside; with
    # the mask alone it keeps its draw, so it cannot park for good on the working robot's
    # way (a station: every task ends on one), and the bare policy is left as it is
    from darkstore_sim.fleet import WAIT
    from darkstore_sim.planner_plugins import planner_counters

    store = Store.standard()
    lists = training_lists(store, 60, 4, np.random.default_rng(3))
    for shield in ('pibt', 'mask'):
        default = FleetTwin(store, 2)
        for parked in [None, *store.stations]:    # robot 1 idle at its start or on a station
            starts = None if parked is None else [default.cell(default.pos[0]), parked]
            twin = FleetTwin(store, 2, starts=starts)
            planner = FleetPolicyPlanner(seed=0, shield=shield)
            planner.reset(twin)
            fed = 0
            for _ in range(600):
                if 0 in twin.idle():
                    twin.assign(0, [f'l{fed}'], lists[fed % len(lists)])
                    fed += 1
                twin.tick(planner.plan(twin))
            assert len(twin.completed) >= 5, (shield, parked)
            c = planner_counters(planner)
            assert c['overrides'] <= c['mask_overrides'] + c['shield_overrides'] + c['idle_waits']
            assert (c['idle_waits'] > 0) == (shield == 'pibt'), (shield, parked, c)
    bare = FleetPolicyPlanner(seed=0, masked=False)
    twin = FleetTwin(store, 4)
    bare.reset(twin)
    assert any((bare.plan(twin) != WAIT).any() for _ in range(10))
    assert bare.idle_waits == 0


def test_the_look_ahead_plays_its_best_scored_draw_and_leaves_the_twin_as_it_was():
    from darkstore_sim.planner_plugins import planner_counters

    store = Store.standard()
    twin = FleetTwin(store, 8)
    planner = FleetPolicyPlanner(seed=2, lookahead=6, rollouts=5)
    planner.reset(twin)
    scored = []
    score = planner._score

    def recording(*args):
        scored.append((args[1].copy(), score(*args)))
        return scored[-1][1]

    planner._score = recording
    played = 0
    for _ in _feeding(twin, training_lists(store, 80, 4, np.random.default_rng(2)), 80):
        before = (twin.pos.copy(), twin.goal.copy(), twin.dwell.copy(), twin.tick_count,
                  [None if t is None else t.next_stop for t in twin.tasks])
        scored.clear()
        act = planner.plan(twin)
        assert planner.env.twin is twin
        after = (twin.pos, twin.goal, twin.dwell, twin.tick_count,
                 [None if t is None else t.next_stop for t in twin.tasks])
        assert all(np.array_equal(a, b) for a, b in zip(before[:3], after[:3]))
        assert before[3:] == after[3:]
        if scored:
            played += 1
            assert len(scored) >= 2 and len({a.tobytes() for a, _ in scored}) == len(scored)
            best = max(s for _, s in scored)
            first_best = next(a for a, s in scored if s == best)   # ties keep the own draw
            assert np.array_equal(act, first_best)
        twin.tick(act)
    c = planner_counters(planner)
    assert played == c['lookahead_ticks'] > 10 and c['lookahead_overrides'] > 0
    # `overrides` stays the safety layer's (of the tick's own draw)
    assert c['overrides'] <= c['mask_overrides'] + c['shield_overrides'] + c['idle_waits']
    assert twin.collisions.sum() == 0


def test_a_look_ahead_that_cannot_apply_is_refused_with_the_reason():
    for kwargs, reason in (({'lookahead': -1}, 'lookahead must be'),
                           ({'lookahead': 65}, 'lookahead must be'),
                           ({'lookahead': 4, 'rollouts': 1}, 'rollouts >= 2'),
                           ({'lookahead': 4, 'masked': False}, 'bare policy'),
                           ({'lookahead': 4, 'deterministic': True}, 'sampled draws')):
        with pytest.raises(PolicyError, match=reason):
            FleetPolicyPlanner(**kwargs)


def test_the_look_ahead_starts_from_the_draw_the_fleet_would_play_without_it():
    # candidate 0 of every tick is what the same planner without the layer plays on that
    # state: the same draw of the same generator, the same PIBT priorities
    store = Store.standard()
    twin = FleetTwin(store, 6)
    ahead = FleetPolicyPlanner(seed=5, lookahead=5, rollouts=4)
    plain = FleetPolicyPlanner(seed=5)
    ahead.reset(twin)
    plain.reset(twin)
    owns = []
    look = ahead._look_ahead

    def recording(twin, own, *rest):
        owns.append(own.copy())
        return look(twin, own, *rest)

    ahead._look_ahead = recording
    changed = 0
    for _ in _feeding(twin, training_lists(store, 60, 4, np.random.default_rng(5)), 60):
        want = plain.plan(twin)
        act = ahead.plan(twin)
        assert np.array_equal(owns[-1], want)
        changed += int((act != want).any())
        twin.tick(act)
    assert changed > 0 and plain.shield_overrides == ahead.shield_overrides


def test_the_look_ahead_drives_a_fleet_among_people_without_a_collision():
    store = Store.standard()
    twin = FleetTwin(store, 4, humans=2, seed=3)
    planner = FleetPolicyPlanner(seed=3, lookahead=6, rollouts=4)
    planner.reset(twin)
    conflicts = 0
    for _ in _feeding(twin, training_lists(store, 60, 3, np.random.default_rng(3)), 300):
        before = twin.pos.copy()
        twin.tick(planner.plan(twin))
        conflicts += twin.conflicts(before)
    assert conflicts == 0 and twin.collisions.sum() == 0 and len(twin.completed) >= 8
    assert planner.lookahead_ticks > 0
