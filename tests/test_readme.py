# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The README stays true to the code: its topic table, its commands."""

from pathlib import Path
import re
import sys

from darkstore_cli.main import COMMANDS

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / 'bench'))
README = (ROOT / 'README.md').read_text()


def test_every_topic_is_in_the_table_with_its_type():
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    from darkstore_sim.qos import TOPICS

    for name, (msgtype, qos) in TOPICS.items():
        row = re.search(rf'^\| `{name}` \| `([^`]+)` \| ([^|]+) \|', README, re.M)
        assert row, f'topic {name} missing from the README table'
        assert row.group(1) == msgtype
        text = row.group(2)
        best_effort = qos.reliability == ReliabilityPolicy.BEST_EFFORT
        assert ('best effort' in text) == best_effort, (name, text)
        latched = qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
        assert ('transient local' in text or 'latched' in text) == latched, (name, text)


def test_every_service_is_in_the_table():
    for srv in (ROOT / 'ros2_ws/src/darkstore_msgs/srv').glob('*.srv'):
        assert f'darkstore_msgs/srv/{srv.stem}' in README, srv.stem


def test_the_darkstore_commands_the_readme_uses_exist():
    used = set(re.findall(r'darkstore (\w+)', README))
    assert {'demo', 'slot', 'launch', 'pick', 'bag', 'eval', 'train'} <= used
    missing = sorted(u for u in used if u not in COMMANDS)
    assert not missing, f'README uses unknown darkstore commands: {missing}'
    assert 'make demo' in README and 'make test' in README


def test_readme_figures_are_the_benchmark_json_rendered():
    import summarize

    assert summarize.readme_block(README) == summarize.render(), (
        'README figures differ from bench/results/*.json: run '
        '`python bench/summarize.py --write-readme`')


def test_the_aims_line_names_every_missed_aim_of_a_learned_row():
    import summarize

    def seeds(success, ratio, coll=0.0):
        return {'seeds': 3, 'success_rate': {'mean': success},
                'steps_over_optimal_mean': {'mean': ratio},
                'collisions_per_episode': {'mean': coll}}

    d = {'conditions': {
        'test_3': {'dagger': seeds(1.0, 1.01), 'ppo': seeds(0.99, 1.03, 0.001)},
        'test_10': {'dagger': seeds(0.9995, 1.03), 'ppo': seeds(1.0, 1.05),
                    'nearest': {'steps_over_optimal_mean': 1.04}}}}
    line = summarize.picker_aims(d)[-1]
    assert '`dagger`: every aim met' in line
    ppo = line.split('`ppo`: ')[1]
    for missed in ('success 99.00 % at 3', '1.0300× at 3', 'collisions at 3', '1.0500× at 10',
                   'not shorter than nearest at 10'):
        assert missed in ppo, missed
    assert 'at 10, success' not in ppo   # 100 % at 10 items meets the success aim
    assert summarize.picker_aims({'conditions': {}}) == []


def test_fleet_cards_count_ppo_steps_apart_from_the_warm_up():
    import summarize

    assert summarize.ppo_steps({'timesteps': 600_000}) == (600_000, 0)   # PPO alone
    assert summarize.ppo_steps({'timesteps': 2_042_880, 'finetune': {
        'ppo_timesteps': 2_001_920, 'value_warmup': 40_960}}) == (2_001_920, 40_960)
    assert summarize.ppo_steps({'timesteps': 0, 'finetune': None}) == (0, 0)   # DAgger only
    # checkpoints chosen per seed say so; whole runs say nothing
    words = summarize.early_stopping({'a_p4': {'checkpoint_of': 'runs/a'},
                                      'b_p5': {'checkpoint_of': 'runs/b'}})
    assert 'checkpoint chosen on validation' in words and 'fleet_select' in words
    assert summarize.early_stopping({'a': {'seed': 0}}) == ''


def test_a_run_started_from_another_runs_weights_carries_its_training():
    import summarize

    q = {'method': 'DAgger from prioritized, then PPO', 'timesteps': 3_040_000,
         'finetune': {'ppo_timesteps': 3_000_000, 'value_warmup': 40_000}}
    assert summarize.lineage(q) == ('DAgger from prioritized, then PPO', 3_000_000, 40_000)
    u = {'method': 'DAgger from lookahead 16x16 over s12_seq_0_p3000320, starting from '
                   's12_seq_0_p3000320', 'timesteps': 0, 'finetune': None, 'init_of': q,
         'init': 'runs/s12_seq_0/checkpoints/s12_seq_0_p3000320'}
    assert summarize.lineage(u) == (
        'DAgger from prioritized, then PPO, then DAgger from the look-ahead 16x16 over that '
        'network from its weights', 3_000_000, 40_000)
    # its own PPO stage is kept and counted, and another teacher network keeps its name
    v = {**u, 'method': 'DAgger from lookahead 8x8 over other_run, starting from '
                        's12_seq_0_p3000320, then PPO',
         'finetune': {'ppo_timesteps': 500_000, 'value_warmup': 40_000}}
    assert summarize.lineage(v) == (
        'DAgger from prioritized, then PPO, then DAgger from the look-ahead 8x8 over other_run, '
        'then PPO from its weights', 3_500_000, 80_000)


def test_never_seen_in_training_is_read_from_the_models_training_stores():
    # it was hard-coded: a model trained on 22x31 would still have been called unseen there
    import copy
    import json

    import summarize

    cmd = 'python -m training.fleet_imitation --config training/configs/experiments/s8_es.yaml'
    assert summarize.training_stores({'command': cmd}) == ['13x13']     # from the config
    assert summarize.training_stores({'training_stores': ['family-train']}) == ['family-train']
    data = json.loads((ROOT / 'bench/results/fleet_rl.json').read_text())
    text = '\n'.join(summarize.fleet_rl(data))
    assert '**22x31 standard** (never seen in training)' in text
    assert 'trained on 13×13 only' in text
    both = copy.deepcopy(data)
    for card in both['models'].values():
        card['training_stores'] = ['13x13', '22x31']
    text = '\n'.join(summarize.fleet_rl(both))
    assert 'never seen in training' not in text and 'trained on 13×13, 22×31 only' in text


def test_the_readme_pick_list_examples_name_skus_of_the_default_layout():
    """`ros2 launch` slots generated data by default: the examples must be stored there."""
    from darkstore_slotting.pipeline import run_pipeline, SlottingParams

    examples = {tuple(int(s) for s in m.split(','))
                for m in re.findall(r'skus: \[([0-9, ]+)\]', README)}
    examples |= {tuple(int(s) for s in m.split())
                 for m in re.findall(r'darkstore pick ((?:\d+ ?)+)', README)}
    assert examples
    layout, _ = run_pipeline(SlottingParams(method='frequency', generate_orders=5000))
    stored = set(layout.skus)
    for skus in examples:
        assert set(skus) <= stored, f'README example {skus} names SKUs the default layout lacks'


def test_rows_replaced_by_a_later_run_are_credited_to_that_run_only():
    import summarize

    d = {'added': [{'variants': ['p'], 'command': 'first'},
                   {'variants': ['q'], 'command': 'second'},
                   {'variants': [], 'replaced': ['p'], 'command': 'third'}]}
    assert [(a['command'], a['variants']) for a in summarize._live_additions(d)] == [
        ('second', ['q']), ('third', ['p'])]
    assert summarize._live_additions({}) == []
