# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Checkpoints that cannot run code: pinned digests, ONNX at run time, zips read safely."""

import base64
import io
import json
import os
from pathlib import Path
import pickle
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from darkstore_picker.artefacts import SHA256
from darkstore_picker.policy import (
    DistanceRulePolicy,
    LearnedPolicy,
    load_model_card,
    make_policy,
    PolicyError,
    sha256_of,
)
from darkstore_sim.observation import build_observation
from darkstore_sim.store_families import store_set
from training.evaluate import evaluate, pick_lists

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / 'ros2_ws' / 'src' / 'darkstore_picker' / 'models'


class _Evil:
    """Unpickling this runs ``touch <marker>``."""

    def __init__(self, marker: Path) -> None:
        self.marker = str(marker)

    def __reduce__(self):
        return (os.system, (f'touch {self.marker}',))


def _evil_zip(path: Path, marker: Path, card_from: Path) -> Path:
    import torch

    buf = io.BytesIO()
    torch.save({'mlp_extractor.policy_net.0.weight': _Evil(marker)}, buf)
    evil_data = base64.b64encode(pickle.dumps(_Evil(marker))).decode()
    data = {'policy_class': {':type:': "<class 'abc.ABCMeta'>", ':serialized:': evil_data}}
    with zipfile.ZipFile(path, 'w') as zf:
        zf.writestr('data', json.dumps(data))
        zf.writestr('policy.pth', buf.getvalue())
    card = json.loads(card_from.read_text())
    card['sha256'] = sha256_of(path)  # a card that matches: only the pickle is wrong
    path.with_suffix('.json').write_text(json.dumps(card))
    return path


def test_every_shipped_file_is_pinned_and_matches():
    files = {p.name for p in MODELS.iterdir() if p.is_file()}
    assert files == set(SHA256), 'run python -m training.export --pin-only'
    for name, digest in SHA256.items():
        assert sha256_of(MODELS / name) == digest, name
    for name in ('ppo', 'paper'):
        policy = make_policy(name)
        assert policy.card.pinned and policy.backend == 'onnx'


def test_a_card_records_where_its_zip_came_from_without_the_machine_path():
    from training.export import provenance

    assert provenance(Path('/work/wt-x/runs/s6b/g2m_s0/a.zip')) == 'runs/s6b/g2m_s0/a.zip'
    assert provenance(Path('runs/s7_long_1/model.zip')) == 'runs/s7_long_1/model.zip'
    assert provenance(Path('/tmp/scratch/paper_picker.zip')) == 'scratch/paper_picker.zip'
    for name in ('dagger_picker', 'mappo_fleet', 'ppo_picker'):
        card = json.loads((MODELS / f'{name}.json').read_text())
        assert not card['shipped_from'].startswith('/'), name


def test_a_shipped_file_that_differs_from_its_pin_is_refused(tmp_path, monkeypatch):
    import darkstore_picker.policy as policy_mod

    copy = tmp_path / 'models'
    copy.mkdir()
    for name in SHA256:
        (copy / name).write_bytes((MODELS / name).read_bytes())
    monkeypatch.setattr(policy_mod, 'shipped_model_dir', lambda: copy)
    LearnedPolicy(copy / 'ppo_picker.onnx')  # intact copy in the shipped folder loads
    data = bytearray((copy / 'ppo_picker.onnx').read_bytes())
    data[len(data) // 2] ^= 0xFF
    (copy / 'ppo_picker.onnx').write_bytes(bytes(data))
    card = json.loads((copy / 'ppo_picker.json').read_text())
    with pytest.raises(PolicyError, match='integrity'):
        LearnedPolicy(copy / 'ppo_picker.onnx')
    # rewriting the card beside it does not help: the pin lives in the package
    card['onnx_sha256'] = sha256_of(copy / 'ppo_picker.onnx')
    (copy / 'ppo_picker.json').write_text(json.dumps(card))
    with pytest.raises(PolicyError, match='integrity'):
        LearnedPolicy(copy / 'ppo_picker.onnx')


def test_a_zip_whose_pickle_runs_code_is_refused_and_the_code_never_runs(tmp_path):
    marker = tmp_path / 'pwned'
    bad = _evil_zip(tmp_path / 'evil.zip', marker, MODELS / 'ppo_picker.json')
    with pytest.raises(PolicyError, match='refusing'):
        LearnedPolicy(bad)
    with pytest.raises(PolicyError):
        make_policy('ppo', bad)
    assert not marker.exists()
    # control: plain unpickling of the same zip's contents does run it
    control = tmp_path / 'control'
    code = ('import pickle, base64, json, zipfile, sys; '
            'd = json.loads(zipfile.ZipFile(sys.argv[1]).read("data")); '
            'pickle.loads(base64.b64decode(d["policy_class"][":serialized:"]))')
    _evil_zip(tmp_path / 'control.zip', control, MODELS / 'ppo_picker.json')
    subprocess.run([sys.executable, '-c', code, str(tmp_path / 'control.zip')], check=True,
                   cwd=str(Path(__file__).parent))
    assert control.exists()


def test_onnx_and_torch_pick_the_same_action_on_10000_recorded_observations():
    onnx_policy = make_policy('ppo')
    torch_policy = LearnedPolicy(MODELS / 'ppo_picker.zip')
    assert (onnx_policy.backend, torch_policy.backend) == ('onnx', 'torch')
    # record observations along the shipped policy's own walks on validation stores
    obs = []
    for k, fs in enumerate(store_set('validation')):
        for items in (2, 6, 10):
            for pick in pick_lists(fs.layout, items, 14, seed=k, split='validation'):
                slots = [fs.layout.sku_slot[s] for s in pick]
                cell, left = fs.store.depot, list(slots)
                onnx_policy.start(fs.store, cell, slots)
                for _ in range(3 * 60):
                    if not left:
                        break
                    obs.append(onnx_policy.observe(cell, left))
                    cell = fs.store.step(cell, onnx_policy.act(cell, left))[0]
                    left = [t for t in left if cell not in fs.store.slots[t].faces]
    assert len(obs) >= 10_000, len(obs)
    batch = np.stack(obs[:10_000])
    a = onnx_policy.logits(batch).argmax(axis=1)
    b = torch_policy.logits(batch).argmax(axis=1)
    assert len(batch) == 10_000
    assert np.array_equal(a, b)
    assert len(set(a.tolist())) > 1  # not a constant policy


def test_the_picker_runtime_never_imports_torch():
    code = ('import sys; from darkstore_picker.policy import make_policy; '
            'from darkstore_sim.store import Store; s = Store.standard(); '
            'p = make_policy("ppo"); p.start(s, s.depot, [3, 40]); p.act(s.depot, [3, 40]); '
            'print("torch" in sys.modules)')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True, env={**os.environ, 'PYTHONPATH': os.pathsep.join(sys.path)})
    assert out.stdout.split()[0] == 'False'


def test_the_distance_rule_is_argmax_of_the_first_ranked_item():
    fs = store_set('validation')[0]
    rule = make_policy('distance_rule')
    assert isinstance(rule, DistanceRulePolicy)
    slots = [fs.layout.sku_slot[s] for s in pick_lists(fs.layout, 4, 1, 5, split='validation')[0]]
    rule.start(fs.store, fs.store.depot, slots)
    obs = build_observation('ranked', fs.store, fs.store.depot, slots, [False] * 4, 4)
    assert int(rule.act(fs.store.depot, slots)) == int(np.argmax(obs[6:10]))
    res = evaluate('distance_rule', items=5, episodes=30, seed=3, layout=fs.layout,
                   split='validation')
    assert res['success_rate'] == 1.0 and res['steps_over_optimal_mean'] >= 1.0


def test_the_masked_variant_counts_every_override():
    fs = store_set('validation')[1]
    bare = evaluate('ppo', items=5, episodes=20, seed=1, layout=fs.layout, split='validation')
    masked = evaluate('ppo_masked', items=5, episodes=20, seed=1, layout=fs.layout,
                      split='validation')
    assert bare['shelf_overrides_per_episode'] == bare['revisit_overrides_per_episode'] == 0
    assert not bare['masked'] and masked['masked']
    assert masked['collisions_per_episode'] == 0.0  # the shelf mask never lets one through
    card = load_model_card(MODELS / 'ppo_picker.onnx')
    assert card.observation in ('ranked', 'ranked_prev') and card.max_items == 10


def _moves(policy, fs, slots, n=40):
    """Drive ``policy`` from the depot for ``n`` moves (picking when on a target); the moves."""
    policy.start(fs.store, fs.store.depot, slots)
    cell, left, out = fs.store.depot, list(slots), []
    for _ in range(n):
        if not left:
            break
        d = policy.act(cell, left)
        out.append(int(d))
        cell, _ = fs.store.step(cell, d)
        left = [s for s in left if cell not in fs.store.slots[s].faces]
    return out


def test_the_sampled_policy_is_the_bare_network_with_a_seeded_draw():
    from darkstore_picker.policy import SAMPLING_TEMPERATURE

    fs = store_set('validation')[2]
    slots = [fs.layout.sku_slot[s] for s in pick_lists(fs.layout, 6, 1, 9, split='validation')[0]]
    sampled = make_policy('ppo_sampled')
    assert sampled.temperature == SAMPLING_TEMPERATURE > 0 and not sampled.masked
    a = _moves(make_policy('ppo_sampled', seed=4), fs, slots)
    assert a == _moves(make_policy('ppo_sampled', seed=4), fs, slots)   # reproducible
    runs = {tuple(_moves(make_policy('ppo_sampled', temperature=5.0, seed=s), fs, slots))
            for s in range(6)}
    assert len(runs) > 1                                                  # and it does draw
    # a vanishing temperature is the most probable move: the bare policy
    assert _moves(make_policy('ppo_sampled', temperature=1e-9), fs, slots) == \
        _moves(make_policy('ppo'), fs, slots)
    for bad in (-0.1, float('nan'), float('inf')):
        with pytest.raises(PolicyError, match='temperature'):
            make_policy('ppo_sampled', temperature=bad)
    with pytest.raises(PolicyError, match='ppo_sampled and dagger_sampled only'):
        make_policy('ppo', temperature=0.5)
    from training.evaluate import eval_main

    assert eval_main(['--policy', 'ppo', '--temperature', '0.5', '--episodes', '1']) == 2


def test_dagger_serves_the_pinned_imitation_network_bare_or_sampled():
    """``dagger`` runs the shipped dagger_picker.onnx (pinned), not the PPO network."""
    from darkstore_picker.artefacts import SHA256
    from darkstore_picker.policy import (
        DAGGER_SAMPLING_TEMPERATURE,
        SAMPLING_TEMPERATURE,
        SAMPLING_TEMPERATURES,
    )

    assert {'dagger_picker.onnx', 'dagger_picker.json'} <= set(SHA256)
    card = load_model_card(MODELS / 'dagger_picker.onnx')
    assert card.pinned
    fs = store_set('validation')[1]
    slots = [fs.layout.sku_slot[s] for s in pick_lists(fs.layout, 8, 1, 5, split='validation')[0]]
    bare = make_policy('dagger')
    assert bare.name == 'dagger' and bare.temperature == 0 and not bare.masked
    assert _moves(bare, fs, slots) == _moves(LearnedPolicy(MODELS / 'dagger_picker.onnx'), fs,
                                             slots)
    sampled = make_policy('dagger_sampled', seed=3)
    # each network samples at its own temperature, chosen on validation for it
    assert sampled.temperature == DAGGER_SAMPLING_TEMPERATURE > 0
    assert make_policy('ppo_sampled').temperature == SAMPLING_TEMPERATURE
    assert SAMPLING_TEMPERATURES == {'ppo_sampled': SAMPLING_TEMPERATURE,
                                     'dagger_sampled': DAGGER_SAMPLING_TEMPERATURE}
    assert make_policy('dagger_sampled', temperature=0.9).temperature == 0.9
    assert _moves(sampled, fs, slots) == _moves(make_policy('dagger_sampled', seed=3), fs, slots)
    assert make_policy('ppo').card.path.name == 'ppo_picker.onnx'
    assert bare.card.path.name == 'dagger_picker.onnx'
    for name, stem in (('dagger', 'dagger_picker'), ('ppo', 'ppo_picker'),
                       ('paper', 'paper_picker')):   # darkstore eval runs the same files
        r = evaluate(name, items=2, episodes=1, split='validation')
        assert Path(r['model']['path']).stem == stem, (name, r['model'])
