# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The fleet benchmark's own logic: order seeds in worker processes, look-ahead rows."""

from __future__ import annotations

import json
from pathlib import Path
import shutil
import sys

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'bench'))

import bench_fleet_rl  # noqa: E402

from darkstore_picker.policy import shipped_model_path  # noqa: E402

TIMINGS = ('plan_ms_mean', 'plan_ms_p99', 'wall_s')


def _rows(path: Path) -> list[dict]:
    runs = json.loads(path.read_text())['stores']['13x13']['runs']
    return [{k: v for k, v in r.items() if k not in TIMINGS} for r in runs]


def test_order_seeds_in_worker_processes_give_the_same_rows_and_look_ahead_rows_count(tmp_path):
    run = tmp_path / 'shipped'
    run.mkdir()
    src = shipped_model_path('mappo_fleet')
    shutil.copyfile(src.with_suffix('.zip'), run / 'model.zip')
    shutil.copyfile(src.with_suffix('.json'), run / 'model.json')
    common = ['--models', str(run), '--ticks', '60', '--orders', '400', '--robots', '6',
              '--eval-seeds', '901', '902', '--split', 'validation', '--stores', '13x13',
              '--shields', 'pibt', '--rule-betas', '2', '--lookahead', '6:4', '--bare-stores']
    assert bench_fleet_rl.main(common + ['--out', str(tmp_path / 'one.json')]) == 0
    assert bench_fleet_rl.main(common + ['--jobs', '2', '--out', str(tmp_path / 'two.json')]) == 0
    one, two = _rows(tmp_path / 'one.json'), _rows(tmp_path / 'two.json')
    assert one == two and {r['eval_seed'] for r in one} == {901, 902}
    body = json.loads((tmp_path / 'one.json').read_text())
    ahead = [s for s in body['stores']['13x13']['summary']
             if s['variant'] == 'mappo + pibt shield + look-ahead 6x4']
    assert len(ahead) == 1 and ahead[0]['decisions'] > 0
    assert 0 < ahead[0]['lookahead_overrides'] <= ahead[0]['decisions']
    rows = {s['variant']: s for s in body['stores']['13x13']['summary']}
    rule = rows['distance rule β=2 + pibt shield + look-ahead 6x4']
    assert rule['training_seeds'] == 0 and rule['decisions'] > 0
    assert rows['distance rule β=2 + pibt shield']['lookahead_overrides'] == 0
    assert body['settings']['lookahead'] == {
        'mappo + pibt shield + look-ahead 6x4': {'ticks': 6, 'rollouts': 4}}
    for bad in (['--lookahead', '6'], ['--lookahead', '0:4'], ['--lookahead', '6:1'],
                ['--lookahead', 'a:b'], ['--lookahead', '6:4', '6:4'], ['--jobs', '0']):
        with pytest.raises(SystemExit):
            bench_fleet_rl.main(common[:-3] + bad)


def test_a_planner_row_is_added_to_a_benchmark_and_a_different_setup_is_refused(tmp_path):
    common = ['--ticks', '40', '--orders', '400', '--robots', '4', '--eval-seeds', '901',
              '--split', 'validation', '--stores', '13x13', '--bare-stores']
    base, full = tmp_path / 'base.json', tmp_path / 'full.json'
    assert bench_fleet_rl.main(common + ['--planners', 'prioritized', 'pibt',
                                         '--out', str(base)]) == 0
    before = json.loads(base.read_text())
    assert bench_fleet_rl.main(common + ['--planners', 'prioritized', 'prioritized_orders',
                                         '--add-to', str(base), '--out', str(full)]) == 0
    body = json.loads(full.read_text())
    runs = body['stores']['13x13']['runs']
    # the file's rows are kept as they were, the row run again is not doubled, the new is added
    assert runs[:len(before['stores']['13x13']['runs'])] == before['stores']['13x13']['runs']
    assert sorted(r['variant'] for r in runs) == ['pibt', 'prioritized', 'prioritized_orders']
    summary = [s['variant'] for s in body['stores']['13x13']['summary']]
    assert summary == ['prioritized', 'pibt', 'prioritized_orders']
    mine = body['stores']['13x13']['summary'][2]
    assert mine['order_changes_total'] == next(r['order_changes'] for r in runs
                                               if r['variant'] == 'prioritized_orders')
    assert body['added'][0]['variants'] == ['prioritized_orders']
    assert body['shipped'] == before['shipped']
    # --replace: a planner whose code changed; its rows in the file are dropped, not compared
    edited = json.loads(full.read_text())
    for r in edited['stores']['13x13']['runs']:
        if r['variant'] == 'prioritized_orders':
            r['pick_lists'] += 1
    full.write_text(json.dumps(edited))
    again = tmp_path / 'again.json'
    assert bench_fleet_rl.main(common + ['--planners', 'prioritized', 'prioritized_orders',
                                         '--add-to', str(full), '--replace', 'prioritized_orders',
                                         '--out', str(again)]) == 0
    swapped = json.loads(again.read_text())
    assert ([r for r in swapped['stores']['13x13']['runs'] if r['variant'] != 'prioritized_orders']
            == [r for r in runs if r['variant'] != 'prioritized_orders'])
    mine = [r for r in swapped['stores']['13x13']['runs'] if r['variant'] == 'prioritized_orders']
    assert [r['pick_lists'] for r in mine] == [r['pick_lists'] for r in runs
                                               if r['variant'] == 'prioritized_orders']
    assert swapped['added'][-1]['replaced'] == ['prioritized_orders']
    # a variant replaced on one store only would leave the old code's rows on the others
    two = json.loads(full.read_text())
    two['stores']['22x31'] = json.loads(json.dumps(two['stores']['13x13']))
    with pytest.raises(ValueError, match='store 22x31 has rows of prioritized_orders that'):
        bench_fleet_rl.add_to(two, swapped, ['prioritized_orders'])
    with pytest.raises(SystemExit, match='this run has no rows of pibt'):
        bench_fleet_rl.main(common + ['--planners', 'prioritized', '--add-to', str(full),
                                      '--replace', 'pibt', '--out', str(tmp_path / 'w.json')])
    with pytest.raises(SystemExit):
        bench_fleet_rl.main(common + ['--planners', 'pibt', '--replace', 'pibt',
                                      '--out', str(tmp_path / 'v.json')])
    # another fleet size is another setup: refused with the reason, nothing written
    with pytest.raises(SystemExit, match='they differ in robots'):
        bench_fleet_rl.main([*common[:4], '--robots', '8', *common[6:], '--planners', 'pibt',
                             '--add-to', str(base), '--out', str(tmp_path / 'x.json')])
    assert not (tmp_path / 'x.json').exists()
    # another layout or order history is another setup, whatever the rows
    edited = json.loads(base.read_text())
    edited['stores']['13x13']['setup'][0]['split_lists'] += 1
    other = tmp_path / 'other.json'
    other.write_text(json.dumps(edited))
    with pytest.raises(SystemExit, match='was set up otherwise there'):
        bench_fleet_rl.main(common + ['--planners', 'pibt', '--add-to', str(other),
                                      '--out', str(tmp_path / 'z.json')])
    # a row run again that comes out different means the setup is not the same
    edited = json.loads(base.read_text())
    edited['stores']['13x13']['runs'][0]['pick_lists'] += 1
    base.write_text(json.dumps(edited))
    with pytest.raises(SystemExit, match='differs from the file in pick_lists'):
        bench_fleet_rl.main(common + ['--planners', 'prioritized', '--add-to', str(base),
                                      '--out', str(tmp_path / 'y.json')])
