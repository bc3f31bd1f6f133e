# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""training.fleet_diagnose: each robot-tick's kind and area; the recorder changes nothing."""

import numpy as np

from darkstore_sim.fleet import FleetTwin
from darkstore_sim.store import Direction, Store
from training.fleet_diagnose import area_of, AREAS, classify, diagnose, KINDS

STORE = Store.standard()


def test_one_tick_of_each_kind():
    # aisle column 3: 0 walks down to its goal, 1 walks up away from its goal below,
    # 2 is refused (its cell below is robot 3's, which waits on purpose), 4 picks, 5 idles
    cells = [(2, 3), (6, 3), (8, 0), (9, 0), (4, 6), (11, 9)]
    twin = FleetTwin(STORE, 6, starts=cells, pick_ticks=3)
    face = {f: s.index for s in STORE.slots for f in s.faces if len(s.faces) == 1}
    twin.assign(0, ['a'], [face[(9, 3)]])
    twin.assign(1, ['b'], [face[(10, 3)]])
    twin.assign(2, ['c'], [face[(10, 0)]])
    twin.assign(3, ['d'], [face[(5, 0)]])
    twin.assign(4, ['e'], [face[(4, 6)]])
    d, u, w = Direction.DOWN, Direction.UP, Direction.WAIT
    intents = np.array([d, u, d, w, w, w])
    pos, goal, frozen = twin.pos.copy(), twin.goal.copy(), twin.frozen().copy()
    twin.tick(intents)
    assert classify(STORE, pos, goal, frozen, intents, twin.pos) == [
        'progress', 'detour', 'refused', 'wait', 'work', 'idle']
    assert frozen.sum() == 0 and twin.frozen()[4]     # 4 now dwells: work again next tick
    assert classify(STORE, twin.pos, twin.goal, twin.frozen(), np.full(6, w),
                    twin.pos)[4] == 'work'


def test_areas():
    cols = STORE.cols
    assert area_of(STORE, 0 * cols + 6) == AREAS[0]     # a station
    assert area_of(STORE, 0 * cols + 0) == AREAS[1]
    assert area_of(STORE, 5 * cols + 3) == AREAS[2]
    assert area_of(STORE, 12 * cols + 3) == AREAS[3]


def test_the_recorder_counts_every_robot_tick_and_changes_nothing():
    from pathlib import Path
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'bench'))
    from bench_fleet import run_fleet, slotted_store

    out = diagnose('pibt', robots=6, ticks=150)
    assert out['robot_ticks'] == 6 * 150
    assert abs(sum(out['share'].values()) - 1) < 1e-9
    assert set(out['share']) == set(KINDS)
    for k in KINDS:
        assert sum(out['by_area'][k].values()) == round(out['share'][k] * 900)
    assert out['share']['progress'] > 0.3 and out['share']['work'] > 0
    assert abs(sum(out['per_pick_list'].values()) * out['pick_lists'] - 900) < 1e-6
    from training.splits import list_split

    layout, lists, _ = slotted_store(13, 13, 901, 3000)
    lists = [x for x in lists if list_split(x) == 'validation']
    plain = run_fleet(layout.store, lists, 'pibt', 6, 0, 150, 1e9, 901)
    assert plain['pick_lists'] == out['pick_lists']


def test_the_command_line_serves_the_network_as_the_fleet_sim_does(tmp_path, capsys):
    # the learned policy with the served look-ahead by default, 0 for the shield alone; a
    # name that is neither a planner nor a file is refused with the choices
    import json

    import pytest

    from training.fleet_diagnose import lookahead_spec, main

    assert lookahead_spec('0') == (0, 0) and lookahead_spec('4:3') == (4, 3)
    with pytest.raises(SystemExit):
        main(['--planners', 'no_such_planner'])
    assert 'neither a planner' in capsys.readouterr().err
    from darkstore_picker.fleet_policy import FLEET_MODEL_BASENAME
    from darkstore_picker.policy import shipped_model_path

    onnx = str(shipped_model_path(FLEET_MODEL_BASENAME))
    out = tmp_path / 'd.json'
    assert main(['--planners', onnx, '--robots', '4', '--ticks', '30', '--lookahead', '3:2',
                 '--out', str(out)]) == 0
    assert main(['--planners', onnx, '--robots', '4', '--ticks', '30', '--lookahead', '0']) == 0
    row = json.loads(out.read_text())[0]
    assert (row['shield'], row['lookahead'], row['rollouts']) == ('pibt', 3, 2)
    plain = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert plain['lookahead'] == 0 and plain['robot_ticks'] == 4 * 30


def test_one_parser_reads_a_look_ahead_for_every_command_line():
    # fleet_diagnose and bench_fleet_rl read TICKS:ROLLOUTS through the same parser
    import pytest

    from darkstore_sim.fleet_planners import parse_lookahead

    assert parse_lookahead('16:16') == (16, 16) and parse_lookahead('0', off=True) == (0, 0)
    for bad, reason in (('0', 'TICKS:ROLLOUTS, got'), ('4', 'TICKS:ROLLOUTS, got'),
                        ('a:b', 'TICKS:ROLLOUTS, got'), ('0:4', 'TICKS >= 1'),
                        ('4:1', 'ROLLOUTS >= 2')):
        with pytest.raises(ValueError, match=reason):
            parse_lookahead(bad)
