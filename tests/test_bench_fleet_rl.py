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
