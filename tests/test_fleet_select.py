# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Per-seed early stopping and the paired ship decision read validation benchmarks only."""

from __future__ import annotations

import json

import numpy as np
import pytest

from training.fleet_select import decide, main, select, VARIANT


def _bench(values, cards=None, split='validation', faults=None):
    """Return a benchmark of ``values``: {model: {robots: {order seed: pick-lists}}}.

    ``faults``: {model: (collisions, deadlocks)} of each of its runs (default none).
    """
    faults = faults or {}
    runs = [{'model': m, 'robots': n, 'eval_seed': s, 'variant': VARIANT,
             'pick_lists_per_1000_ticks': v, 'collisions': faults.get(m, (0, 0))[0],
             'deadlocks': faults.get(m, (0, 0))[1]}
            for m, by_n in values.items() for n, by_s in by_n.items() for s, v in by_s.items()]
    runs.append({'model': None, 'robots': 8, 'eval_seed': 1, 'variant': 'prioritized',
                 'pick_lists_per_1000_ticks': 999.0})
    return {'stores': {'13x13': {'setup': [{'split': split}], 'runs': runs}},
            'models': cards or {m: {} for m in values}}


def _ckpt(run, steps):
    return {'checkpoint_of': run, 'finetune': {'ppo_timesteps': steps}}


def test_select_takes_each_runs_best_checkpoint_and_breaks_ties_towards_fewer_steps():
    vals = {'a_p1': {4: {1: 50, 2: 52}, 8: {1: 80, 2: 84}},     # score 66.5
            'a_p2': {4: {1: 60, 2: 60}, 8: {1: 90, 2: 90}},     # 75: a's best
            'a_p3': {4: {1: 58, 2: 58}, 8: {1: 80, 2: 80}},
            'b_p1': {4: {1: 60, 2: 60}, 8: {1: 90, 2: 90}},     # 75, tie with b_p2
            'b_p2': {4: {1: 55, 2: 65}, 8: {1: 95, 2: 85}}}
    cards = {'a_p1': _ckpt('runs/a', 100), 'a_p2': _ckpt('runs/a', 200),
             'a_p3': _ckpt('runs/a', 300), 'b_p2': _ckpt('runs/b', 200),
             'b_p1': _ckpt('runs/b', 100)}
    out = select([_bench(vals, cards)])
    assert out['runs/a']['selected'] == 'a_p2' and out['runs/a']['score'] == 75.0
    assert out['runs/b']['selected'] == 'b_p1' and out['runs/b']['selected_ppo_timesteps'] == 100
    assert [c['model'] for c in out['runs/a']['checkpoints']] == ['a_p1', 'a_p2', 'a_p3']
    assert out['runs/a']['checkpoints'][0]['per_robots'] == {'4': 51.0, '8': 82.0}


def test_dagger_iteration_checkpoints_tie_towards_fewer_iterations():
    # DAgger-only checkpoints (checkpoint_iterations) all have 0 PPO steps: a tie in score
    # goes to the fewer DAgger iterations, whatever order the benchmark lists them in
    vals = {'u_d8': {4: {1: 60, 2: 60}, 8: {1: 90, 2: 90}},
            'u_d4': {4: {1: 60, 2: 60}, 8: {1: 90, 2: 90}},
            'u_d12': {4: {1: 50, 2: 50}, 8: {1: 80, 2: 80}}}
    cards = {m: {'checkpoint_of': 'runs/u', 'finetune': None, 'timesteps': 0,
                 'dagger_iteration': int(m.split('_d')[1])} for m in vals}
    out = select([_bench(vals, cards)])['runs/u']
    assert out['selected'] == 'u_d4'
    assert [c['dagger_iteration'] for c in out['checkpoints']] == [4, 8, 12]


def test_a_test_split_or_a_missing_model_is_refused(tmp_path):
    vals = {'a': {8: {1: 1.0, 2: 2.0}}}
    with pytest.raises(ValueError, match='validation runs only'):
        select([_bench(vals, split='test')])
    with pytest.raises(ValueError, match=r"not in the benchmark: \['z'\]"):
        decide(_bench(vals), ['a'], ['z'])
    f = tmp_path / 'b.json'
    f.write_text(json.dumps(_bench(vals, split='test')))
    assert main(['select', str(f)]) == 2
    # a choice written with --out is stamped like every benchmark JSON
    f.write_text(json.dumps(_bench({'a': {8: {1: 1.0, 2: 2.0}}}, {'a': _ckpt('runs/a', 5)})))
    assert main(['select', str(f), '--out', str(tmp_path / 'choice.json')]) == 0
    doc = json.loads((tmp_path / 'choice.json').read_text())
    assert 'generated_at' in doc and doc['runs/a']['selected'] == 'a'


def test_decide_pairs_by_order_seed_and_applies_both_thresholds():
    seeds = range(1, 7)
    old = {f'o{k}': {4: {s: 60.0 + s for s in seeds}, 8: {s: 80.0 + 2 * s for s in seeds}}
           for k in range(2)}
    # new: +3 at N = 8 on every order seed (SE 0 < 3), N = 4 level: ships
    new = {f'n{k}': {4: {s: 60.0 + s for s in seeds},
                     8: {s: 83.0 + 2 * s + (k - 0.5) for s in seeds}} for k in range(2)}
    out = decide(_bench({**old, **new}), list(new), list(old))
    assert out['ships'] and out['per_robots']['8']['diff_mean'] == pytest.approx(3.0)
    assert out['per_robots']['8']['diff_se'] == pytest.approx(0.0)
    assert out['per_robots']['4']['passes'] and out['new_best'] == 'n1'
    # a gain at N = 8 does not ship when N = 4 loses by more than its SE
    worse = {m: {4: {s: v - 2.0 + 0.1 * (s % 2) for s, v in t[4].items()}, 8: t[8]}
             for m, t in new.items()}
    out = decide(_bench({**old, **worse}), list(worse), list(old))
    assert not out['per_robots']['4']['passes'] and not out['ships']
    # a noisy N = 8 gain smaller than its standard error does not ship either
    noisy = {m: {4: t[4], 8: {s: 80.0 + 2 * s + (6.0 if s % 2 else -5.0) for s in seeds}}
             for m, t in new.items()}
    out = decide(_bench({**old, **noisy}), list(noisy), list(old))
    assert out['per_robots']['8']['diff_mean'] == pytest.approx(0.5)
    assert not out['per_robots']['8']['passes'] and not out['ships']


def test_select_refuses_a_model_without_a_card_or_an_uneven_grid():
    vals = {'a_p1': {8: {1: 50.0, 2: 52.0}}, 'a_p2': {8: {1: 60.0}}}
    cards = {'a_p1': _ckpt('runs/a', 100), 'a_p2': _ckpt('runs/a', 200)}
    with pytest.raises(ValueError, match='same robot counts and order seeds'):
        select([_bench(vals, cards)])
    with pytest.raises(ValueError, match='a_p2: no model card'):
        select([_bench(vals, {'a_p1': cards['a_p1']})])


def test_decide_thresholds_are_strict_at_the_deciding_count_and_inclusive_elsewhere():
    # d = +2 on three order seeds and 0 on three: mean 1, SE = std(ddof=1) / sqrt(6) ~ 0.447;
    # a constant shift c makes mean(d) = 1 + c with the same SE
    seeds = range(1, 7)
    old = {'o': {4: {s: 60.0 for s in seeds}, 8: {s: 90.0 for s in seeds}}}
    bump = {s: (2.0 if s <= 3 else 0.0) for s in seeds}
    se = float(np.std([2.0] * 3 + [0.0] * 3, ddof=1) / np.sqrt(6))

    def run(shift8, shift4):
        new = {'n': {4: {s: 60.0 + bump[s] - 1.0 + shift4 for s in seeds},
                     8: {s: 90.0 + bump[s] - 1.0 + shift8 for s in seeds}}}
        return decide(_bench({**old, **new}), ['n'], ['o'])

    assert run(se + 1e-9, 0.0)['ships']                      # N = 8: mean > SE
    out = run(se - 1e-9, 0.0)
    assert not out['per_robots']['8']['passes'] and not out['ships']
    assert run(1.0, -se + 1e-9)['per_robots']['4']['passes']     # N = 4: mean >= -SE
    assert not run(1.0, -se - 1e-9)['per_robots']['4']['passes']
    with pytest.raises(ValueError, match='deciding robot count 8 was not run'):
        decide(_bench({'o': {4: old['o'][4]}, 'n': {4: old['o'][4]}}), ['n'], ['o'])
    with pytest.raises(ValueError, match='validation runs only'):
        decide(_bench({**old, 'n': old['o']}, split='test'), ['n'], ['o'])


def test_decide_takes_the_old_side_from_another_benchmark_of_the_same_networks():
    # rule t: the same networks at another sampling temperature, one benchmark per setting
    seeds = range(1, 7)
    at_one = {m: {4: {s: 60.0 for s in seeds}, 8: {s: 90.0 + s for s in seeds}}
              for m in ('a', 'b')}
    hotter = {m: {4: {s: 60.0 for s in seeds}, 8: {s: 92.0 + s for s in seeds}}
              for m in ('a', 'b')}
    out = decide(_bench(hotter), ['a', 'b'], ['a', 'b'], old_bench=_bench(at_one))
    assert out['ships'] and out['per_robots']['8']['diff_mean'] == pytest.approx(2.0)
    assert out['per_robots']['4']['diff_mean'] == pytest.approx(0.0)
    with pytest.raises(ValueError, match=r"not in the benchmark: \['c'\]"):
        decide(_bench(hotter), ['a'], ['c'], old_bench=_bench(at_one))
    with pytest.raises(ValueError, match='validation runs only'):
        decide(_bench(hotter), ['a'], ['a'], old_bench=_bench(at_one, split='test'))


def test_decide_takes_the_old_side_from_another_row_of_the_same_benchmark():
    # the same networks through two safety layers in one benchmark
    seeds = range(1, 7)
    pibt = {m: {4: {s: 60.0 for s in seeds}, 8: {s: 90.0 + s for s in seeds}} for m in 'ab'}
    ranked = {m: {4: {s: 59.0 for s in seeds}, 8: {s: 93.0 + s for s in seeds}} for m in 'ab'}
    bench = _bench(pibt)
    other = _bench(ranked)
    for r in other['stores']['13x13']['runs']:
        if r['variant'] == VARIANT:
            r['variant'] = 'mappo + ranked pibt shield'
            bench['stores']['13x13']['runs'].append(r)
    out = decide(bench, ['a', 'b'], ['a', 'b'], variant='mappo + ranked pibt shield',
                 old_variant=VARIANT)
    assert out['per_robots']['8']['diff_mean'] == pytest.approx(3.0)
    assert out['per_robots']['4']['diff_mean'] == pytest.approx(-1.0)
    assert not out['ships']                            # N = 4 below by more than its SE (0)


def test_a_validation_benchmark_on_test_order_seeds_is_refused():
    # the split label alone is not enough: a validation run on test histories would leak
    from training.splits import check_order_seeds

    vals = {'a': {8: {1001: 1.0, 1002: 2.0}}}
    with pytest.raises(ValueError, match=r'order-history seeds \[1001, 1002\] are not '
                                         'validation seeds'):
        select([_bench(vals)])
    check_order_seeds('test', [1001, 5000])
    check_order_seeds('validation', [0, 999])
    with pytest.raises(ValueError, match=r'\[999\] are not test seeds'):
        check_order_seeds('test', [999, 1001])
    with pytest.raises(ValueError, match='validation or test'):
        check_order_seeds('train', [1])


def test_share_scores_each_robot_count_against_prioritized_and_needs_it():
    from training.fleet_select import REFERENCE

    # a_p1 is ahead at N = 8 in raw throughput, a_p2 at N = 4: share weighs N = 4 more
    vals = {'a_p1': {4: {1: 58, 2: 58}, 8: {1: 96, 2: 96}},     # mean 77.0
            'a_p2': {4: {1: 62, 2: 62}, 8: {1: 90, 2: 90}}}     # mean 76.0
    cards = {'a_p1': _ckpt('runs/a', 100), 'a_p2': _ckpt('runs/a', 200)}
    bench = _bench(vals, cards)
    bench['stores']['13x13']['runs'] = [r for r in bench['stores']['13x13']['runs']
                                        if r['variant'] != REFERENCE]
    for n, v in ((4, 62.0), (8, 100.0)):
        for sd in (1, 2):
            bench['stores']['13x13']['runs'].append(
                {'model': None, 'robots': n, 'eval_seed': sd, 'variant': REFERENCE,
                 'pick_lists_per_1000_ticks': v})
    assert select([bench])['runs/a']['selected'] == 'a_p1'
    out = select([bench], score_kind='share')['runs/a']
    # a_p1: (58/62 + 96/100) / 2 = 0.9478; a_p2: (1 + 0.9) / 2 = 0.95
    assert out['selected'] == 'a_p2' and out['score'] == pytest.approx(0.95)
    bench['stores']['13x13']['runs'] = [r for r in bench['stores']['13x13']['runs']
                                        if not (r['variant'] == REFERENCE and r['robots'] == 4
                                                and r['eval_seed'] == 2)]
    with pytest.raises(ValueError, match=r'prioritized at N = 4 on order seeds \[2\]'):
        select([bench], score_kind='share')
    with pytest.raises(ValueError, match='unknown score'):
        select([bench], score_kind='median')


def test_decide_refuses_a_new_side_that_collides_or_deadlocks():
    # the rules ship only with 0 collisions and 0 deadlocks; the verdict once read throughput alone
    old = {'o': {4: {1: 60.0, 2: 61.0, 3: 60.5}, 8: {1: 90.0, 2: 91.0, 3: 92.0}}}
    new = {'n': {4: {1: 61.0, 2: 62.0, 3: 61.5}, 8: {1: 99.0, 2: 98.0, 3: 99.5}}}
    assert decide(_bench({**old, **new}), ['n'], ['o'])['ships']
    for fault in ((1, 0), (0, 2)):
        out = decide(_bench({**old, **new}, faults={'n': fault}), ['n'], ['o'])
        assert not out['ships']
        assert (out['new_collisions'], out['new_deadlocks']) == tuple(3 * 2 * f for f in fault)
    # the old side's faults are not the new side's
    assert decide(_bench({**old, **new}, faults={'o': (5, 5)}), ['n'], ['o'])['ships']


def test_decide_compares_the_networks_with_a_planner_row_by_its_name():
    # `--old prioritized --old-variant prioritized`: the planner's rows have no model
    seeds = range(1, 7)
    bench = _bench({m: {4: {s: 60.0 + s for s in seeds}, 8: {s: 100.0 + s for s in seeds}}
                    for m in 'ab'})
    runs = [r for r in bench['stores']['13x13']['runs'] if r['variant'] != 'prioritized']
    runs += [{'model': None, 'robots': n, 'eval_seed': s, 'variant': 'prioritized',
              'pick_lists_per_1000_ticks': v + s} for n, v in ((4, 61.0), (8, 98.0))
             for s in seeds]
    bench['stores']['13x13']['runs'] = runs
    out = decide(bench, ['a', 'b'], ['prioritized'], old_variant='prioritized')
    assert out['per_robots']['8']['diff_mean'] == pytest.approx(2.0)
    assert out['per_robots']['4']['diff_mean'] == pytest.approx(-1.0)
    assert not out['ships']
    with pytest.raises(ValueError, match='not in the benchmark'):
        decide(bench, ['a', 'b'], ['pibt'], old_variant='prioritized')
