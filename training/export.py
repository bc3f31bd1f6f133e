# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Ship a trained policy: export it to ONNX and pin every shipped file's SHA-256.

``python -m training.export RUN/ppo_picker.zip [--name ppo_picker]`` reads the
zip's weights without unpickling (:func:`darkstore_picker.checkpoint.load_actor`,
network rebuilt from the card's config), writes ``<name>.onnx``, copies the zip
and its card (with ``onnx_sha256`` added) into
``ros2_ws/src/darkstore_picker/models/``, checks that onnxruntime and torch pick
the same action on a batch of observations, and rewrites
:mod:`darkstore_picker.artefacts` with the digest of every file in that folder.
``python -m training.export --pin-only`` only rewrites the pins;
``--out DIR --no-zip`` exports a seed run's ONNX and card elsewhere (``bench/models``);
``--fleet RUN`` ships a fleet run (:mod:`training.fleet_train`) as ``mappo_fleet.onnx``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import shutil
import sys
from typing import Sequence

import numpy as np

from training import ensure_workspace_path, ROOT

ensure_workspace_path()

from darkstore_picker.checkpoint import export_onnx, load_actor  # noqa: E402
from darkstore_picker.policy import LearnedPolicy, PolicyError, sha256_of  # noqa: E402
from darkstore_sim.observation import observation_size  # noqa: E402

PICKER = ROOT / 'ros2_ws' / 'src' / 'darkstore_picker'
MODELS = PICKER / 'models'
PINS = PICKER / 'darkstore_picker' / 'artefacts.py'

_HEADER = '''# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""SHA-256 of every shipped artefact in ``share/darkstore_picker/models/``.

Written by ``python -m training.export`` (never by hand). A shipped file is
checked against this table before it is read (:func:`darkstore_picker.policy.load_model_card`);
the digests live in the package, not in a file beside the model.
"""

SHA256: dict[str, str] = {
'''


def write_pins(models: Path = MODELS, out: Path = PINS) -> dict[str, str]:
    """Rewrite :mod:`darkstore_picker.artefacts` with the digest of every file in ``models``."""
    pins = {p.name: sha256_of(p) for p in sorted(models.iterdir()) if p.is_file()}
    body = ''.join(f"    '{name}': '{digest}',\n" for name, digest in pins.items())
    out.write_text(_HEADER + body + '}\n"""File name → SHA-256 hex digest."""\n')
    import importlib

    import darkstore_picker.artefacts

    importlib.reload(darkstore_picker.artefacts)
    return pins


def provenance(zip_path: Path) -> str:
    """Return where a shipped zip came from, as a path from its ``runs/`` folder.

    The card records it for a reader; an absolute path (a scratch clone, a worktree)
    would say nothing on another machine, so it is cut to ``runs/...`` (else the run
    folder and the file name).
    """
    parts = Path(zip_path).parts
    if 'runs' in parts:
        i = len(parts) - 1 - parts[::-1].index('runs')
        return str(Path(*parts[i:]))
    return str(Path(*parts[-2:]))


def ship(zip_path: Path, name: str, models: Path = MODELS, copy_zip: bool = True) -> Path:
    """Export ``zip_path`` as ``<name>.onnx`` into ``models`` with its card (and the zip)."""
    card_path = zip_path.with_suffix('.json')
    card = json.loads(card_path.read_text())
    if card.get('sha256') != sha256_of(zip_path):
        raise PolicyError(f'{zip_path} does not match its card {card_path.name}')
    size = observation_size(card['observation'], int(card['max_items']))
    actor = load_actor(zip_path, card['config'], size)
    models.mkdir(parents=True, exist_ok=True)
    onnx_path = export_onnx(actor, size, models / f'{name}.onnx')
    if copy_zip and zip_path.resolve() != (models / f'{name}.zip').resolve():
        shutil.copyfile(zip_path, models / f'{name}.zip')
    card['onnx_sha256'] = sha256_of(onnx_path)
    card['shipped_from'] = provenance(zip_path)
    (models / f'{name}.json').write_text(json.dumps(card, indent=2, sort_keys=True) + '\n')
    if models == MODELS:
        write_pins(models)
    # the two backends must agree (the full 10,000-observation check is a test)
    onnx_p, torch_p = LearnedPolicy(onnx_path), LearnedPolicy(zip_path)
    obs = np.random.default_rng(0).uniform(-1, 1, (2000, size)).astype(np.float32)
    same = np.mean(onnx_p.logits(obs).argmax(1) == torch_p.logits(obs).argmax(1))
    if same < 1.0:
        raise PolicyError(f'ONNX and torch disagree on {1 - same:.2%} of random observations')
    return onnx_path


def ship_fleet(run: Path, name: str = 'mappo_fleet', models: Path = MODELS) -> Path:
    """Export a fleet run's ``model.zip`` as ``<name>.onnx`` with its card into ``models``.

    The zip is copied beside it (training and the ONNX-vs-torch test only: the
    fleet planner runs the ONNX file); the card keeps the zip's digest, the
    config and ``onnx_sha256``. The ONNX and torch planners
    must choose the same action on 2,000 observations of a random fleet (the
    10,000-observation check is a test).
    """
    from darkstore_picker.checkpoint import load_mlp_actor
    from darkstore_picker.fleet_policy import FleetPolicyPlanner, N_FLEET_ACTIONS

    zip_path = run / 'model.zip'
    card = json.loads((run / 'model.json').read_text())
    if card.get('sha256') != sha256_of(zip_path):
        raise PolicyError(f'{zip_path} does not match its card model.json')
    import tempfile

    torch_p = FleetPolicyPlanner(zip_path, deterministic=True)
    cfg = card['config']['darkstore/Fleet-v0']
    actor = load_mlp_actor(zip_path, torch_p.obs_size, cfg['net_arch'],
                           str(cfg['activation_fn']), N_FLEET_ACTIONS)
    with tempfile.TemporaryDirectory(prefix='darkstore-export-') as tmp:
        # exported and checked in a scratch folder: a mismatch never reaches the package
        scratch = export_onnx(actor, torch_p.obs_size, Path(tmp) / f'{name}.onnx')
        card['onnx_sha256'] = sha256_of(scratch)
        card['shipped_from'] = provenance(run / 'model.zip')
        (Path(tmp) / f'{name}.json').write_text(json.dumps(card, indent=2, sort_keys=True)
                                                + '\n')
        onnx_p = FleetPolicyPlanner(scratch, deterministic=True)
        obs = fleet_observations(torch_p.window, 2000, sight=torch_p.sight,
                                 intent=torch_p.intent, dwell_wants=torch_p.dwell_wants,
                                 sequential=torch_p.sequential)
        same = np.mean(onnx_p.logits(obs).argmax(1) == torch_p.logits(obs).argmax(1))
        if same < 1.0:
            raise PolicyError(f'ONNX and torch disagree on {1 - same:.2%} of fleet observations')
        models.mkdir(parents=True, exist_ok=True)
        onnx_path = models / f'{name}.onnx'
        shutil.copyfile(scratch, onnx_path)
        shutil.copyfile(Path(tmp) / f'{name}.json', models / f'{name}.json')
        shutil.copyfile(zip_path, models / f'{name}.zip')
    if models == MODELS:
        write_pins(models)
    return onnx_path


def fleet_observations(window: int, count: int, seed: int = 0, sight: int = 0,
                       intent: int = 0, dwell_wants: bool = False,
                       sequential: bool = False) -> np.ndarray:
    """Return ``count`` observations of 8 robots on 13 x 13 under random legal moves."""
    from darkstore_sim.fleet_env import decide_in_waves, FleetParallelEnv

    env = FleetParallelEnv(n_robots=8, n_items=5, window=window, max_ticks=10**9, sight=sight,
                           intent=intent, dwell_wants=dwell_wants, sequential=sequential)
    obs, infos = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = []
    while len(out) * env.n < count:
        rows = np.stack([obs[a] for a in env.possible_agents])
        masks = np.stack([infos[a]['action_mask'] for a in env.possible_agents])
        draw = np.argmax(rng.random((env.n, 5)) * masks, axis=1)
        if sequential:   # the commitment channel as a robot sees it at its turn
            decide_in_waves(env, rows, lambda robots, _, d=draw: d[robots])
        out.append(rows)
        obs, _, _, _, infos = env.step(dict(zip(env.possible_agents, draw.tolist())))
    return np.concatenate(out)[:count]


def export_main(argv: Sequence[str] | None = None) -> int:
    """Command line: ship one zip (or only re-pin) and print the pins."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('zip', nargs='?', help='trained SB3 zip with its card beside it')
    parser.add_argument('--name', default='ppo_picker',
                        help='shipped file stem (ppo_picker; mappo_fleet with --fleet)')
    parser.add_argument('--out', type=Path, default=MODELS,
                        help='target folder (default: the shipped models; pins only there)')
    parser.add_argument('--no-zip', action='store_true', help='do not copy the zip')
    parser.add_argument('--pin-only', action='store_true', help='only rewrite the pins')
    parser.add_argument('--fleet', type=Path, metavar='RUN',
                        help='ship a fleet run (training.fleet_train) as mappo_fleet.onnx')
    args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    try:
        if args.fleet is not None:
            name = 'mappo_fleet' if args.name == 'ppo_picker' else args.name
            print(f'wrote {ship_fleet(args.fleet, name, models=args.out)}')
        elif not args.pin_only:
            if not args.zip:
                parser.error('give a zip or --pin-only')
            print(f'wrote {ship(Path(args.zip), args.name, args.out, not args.no_zip)}')
        if args.out != MODELS:
            return 0
        pins = write_pins()
    except (ValueError, OSError) as exc:
        sys.stderr.write(f'export: {exc}\n')
        return 2
    for name, digest in pins.items():
        print(f'{digest}  {name}')
    return 0


if __name__ == '__main__':
    raise SystemExit(export_main())
