# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The fleet benchmark's env-speed section: paired rounds, and re-measuring it alone."""

from __future__ import annotations

import json
from pathlib import Path
import sys

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'bench'))

import bench_fleet  # noqa: E402


def test_env_speed_alone_replaces_its_section_and_keeps_the_fleet_runs(tmp_path):
    out = tmp_path / 'fleet.json'
    kept = {'benchmark': 'darkstore fleet', 'stores': {'13x13': {'runs': [{'robots': 4}]}},
            'env_speed': {'ratio_4': -1.0}}
    out.write_text(json.dumps(kept))
    assert bench_fleet.main(['--env-speed-only', '--env-steps', '400', '--env-rounds', '4',
                             '--out', str(out)]) == 0
    got = json.loads(out.read_text())
    assert got['stores'] == kept['stores'] and got['benchmark'] == kept['benchmark']
    env = got['env_speed']
    assert env['rounds'] == 4 and env['command'].endswith('--out ' + str(out))
    for n in (4, 8):
        ours = env[f'darkstore_fleet_{n}']
        assert ours['agents'] == n and ours['steps'] == 400
        low, high = ours['agent_steps_per_s_min_max']
        assert 0 < low <= ours['agent_steps_per_s'] <= high
        q1, q3 = env[f'ratio_{n}_quartiles']
        assert 0 < q1 <= q3
    for ref in ('rware-tiny-4ag-v2', 'rware-small-8ag-v2'):
        assert env[ref]['steps'] == 4 * 250                 # at least 250 steps a round
        assert ref + ' (gymnasium.make wrappers)' in env
    # the kernels' first start: compiling into the empty cache, then loading from it
    kc = env['kernel_compile']
    assert 0 < kc['cached']['build_reset_step_s'] < kc['cold']['build_reset_step_s']
    assert kc['cold']['import_s'] > 0 and kc['cached']['import_s'] > 0


def test_env_speed_pairs_each_round_not_the_medians(monkeypatch):
    # a fake clock: every timed run takes 1 s, except RWARE-tiny's in the second of
    # three rounds (the host slowed down under it alone): 2 s. The runs of a round: ours,
    # RWARE, RWARE wrapped at N = 4, then at N = 8; every other round in reverse
    def times():
        t = 0.0
        for rnd in range(3):
            for runner in range(6):
                yield t
                t += 2.0 if (rnd, runner) == (1, 4) else 1.0
                yield t
    clock = times()
    monkeypatch.setattr(bench_fleet.time, 'perf_counter', lambda: next(clock))
    env = bench_fleet.env_speed(60, rounds=3)
    # per round 20 steps x 4 agents against 250 x 4: 0.08, 0.16, 0.08
    assert env['ratio_4'] == 0.08
    assert env['ratio_4_quartiles'] == [0.08, 0.12]
    assert env['rware-tiny-4ag-v2']['agent_steps_per_s_min_max'] == [500.0, 1000.0]
    assert env['ratio_8'] == 0.08 and env['ratio_8_quartiles'] == [0.08, 0.08]
