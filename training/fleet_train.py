# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Train the shared-parameter fleet policy (MaskablePPO over ``FleetVecEnv``).

Config: ``training/configs/mappo_fleet.yaml`` (one top-level key, the env name
``darkstore/Fleet-v0``; read with ``yaml.safe_load``). Training runs on the
``stores`` of the config (:func:`store_pool`: the 13 × 13 standard store and/or
the procedural family's training stores), with one parallel env per entry of ``fleets``
(robot count each) and pick-lists of 1–``max_items`` slots drawn uniformly from
the training seed's own stream (``np.random.default_rng(seed)``), only lists in
the ``'train'`` bucket of :mod:`training.splits` (keyed on their slots); the
benchmark evaluates on the validation or test bucket of a generated order
history (``bench/bench_fleet_rl.py --split``), so no evaluation list was trained on.

Each run writes ``runs/<name>_<seed>/``: ``config.yaml`` (resolved), ``model.zip``,
``monitor.csv`` (VecMonitor episodes) and the model card ``model.json`` (the
zip's SHA-256, the config, observation size, timesteps, wall time, the
command), which :class:`darkstore_picker.fleet_policy.FleetPolicyPlanner` and
``python -m training.export --fleet RUN`` read.
Run: ``python -m training.fleet_train --config FILE --seed S``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
import time
from typing import Any, Mapping, Sequence

import numpy as np
import yaml

from training import ensure_workspace_path, ROOT

ensure_workspace_path()

from darkstore_picker.policy import write_model_card  # noqa: E402
from darkstore_sim.fleet_env import FleetParallelEnv  # noqa: E402
from darkstore_sim.fleet_planners import TRAINING_SHIELDS  # noqa: E402
from darkstore_sim.store import Store  # noqa: E402
from training.fleet_rl import (  # noqa: E402
    CentralCriticPolicy,
    CRITICS,
    FleetVecEnv,
    SequentialMaskablePPO,
)
from training.splits import sample_pick_list  # noqa: E402

ENV_NAME = 'darkstore/Fleet-v0'
PPO_KEYS = ('learning_rate', 'n_steps', 'batch_size', 'n_epochs', 'gamma', 'gae_lambda',
            'clip_range', 'ent_coef', 'vf_coef', 'max_grad_norm')
DEFAULTS: dict[str, Any] = {
    'name': 'mappo_fleet', 'seed': 0, 'n_timesteps': 300_000, 'fleets': [4, 8],
    'max_items': 10, 'max_ticks': 500, 'window': 2, 'sight': 0, 'intent': 0,
    'dwell_wants': False, 'sequential': False, 'progress': 0.1,
    'blocked': 0.0,
    'team': 0.0, 'in_way': 0.0,
    'lists_per_env': 4000, 'stores': ['13x13'],
    'net_arch': [128, 128], 'activation_fn': 'relu',
    'critic': 'local', 'critic_arch': [256, 256], 'shield': 'mask',
}


def load_config(path: str | Path | Mapping[str, Any]) -> dict[str, Any]:
    """Return the resolved config (defaults overlaid); ``ValueError`` for unknown keys."""
    raw = path if isinstance(path, Mapping) else yaml.safe_load(Path(path).read_text())
    if not isinstance(raw, Mapping) or ENV_NAME not in raw:
        raise ValueError(f'a fleet config has one top-level key {ENV_NAME!r}')
    cfg = dict(DEFAULTS)
    cfg.update(raw[ENV_NAME] or {})
    unknown = sorted(set(cfg) - set(DEFAULTS) - set(PPO_KEYS))
    if unknown:
        raise ValueError(f'unknown config keys {unknown}')
    if not cfg['fleets'] or any(int(n) < 1 for n in cfg['fleets']):
        raise ValueError(f'fleets must list robot counts >= 1, got {cfg["fleets"]}')
    if int(cfg['max_items']) < 1:
        raise ValueError('max_items must be >= 1')
    if cfg['critic'] not in CRITICS:
        raise ValueError(f"critic must be one of {CRITICS}, got {cfg['critic']!r}")
    if cfg['shield'] not in TRAINING_SHIELDS:
        raise ValueError(f"shield must be one of {TRAINING_SHIELDS}, got {cfg['shield']!r}")
    for flag in ('dwell_wants', 'sequential'):
        if not isinstance(cfg[flag], bool):
            raise ValueError(f'{flag} must be true or false, got {cfg[flag]!r}')
    if int(cfg['intent']) < 0 or int(cfg['sight']) < 0:
        raise ValueError(f"sight and intent must be >= 0, got {cfg['sight']}, {cfg['intent']}")
    return cfg


def training_lists(store: Store, count: int, max_items: int, rng: np.random.Generator,
                   slots: Sequence[int] | None = None) -> list[list[int]]:
    """Return ``count`` training pick-lists of 1..``max_items`` distinct slots, drawn with ``rng``.

    ``slots`` limits the draw (default: every slot of the store). Every list is
    in the ``'train'`` bucket of :func:`training.splits.list_split` over its
    slot indices (what the policy sees), so the benchmark's validation and test
    lists (``bench_fleet_rl.py --split``) can never occur in training.
    """
    pool = list(range(len(store.slots))) if slots is None else [int(s) for s in slots]
    sizes = rng.integers(1, min(max_items, len(pool)) + 1, size=count)
    return [sample_pick_list(rng, pool, int(k), 'train') for k in sizes]


def store_pool(names: Sequence[str]) -> list[tuple[Store, list[int]]]:
    """Return the training stores and the slots that hold SKUs in each.

    ``'13x13'``: the standard store (the shipped fleet configuration trains on it:
    the fleet issue measures the policy on 13 x 13 and on an unseen larger store;
    note that the single-robot protocol of :mod:`darkstore_sim.store_families`
    reserves this store for its test set, so a fleet policy trained here must not
    be scored on that family's test set); ``'family-train'``: the 96 training
    stores of :func:`darkstore_sim.store_families.store_set` (never a validation
    or test store of that family). Raises ``ValueError`` otherwise.
    """
    out: list[tuple[Store, list[int]]] = []
    for name in names:
        if name == '13x13':
            store = Store.standard()
            out.append((store, list(range(len(store.slots)))))
        elif name == 'family-train':
            from darkstore_sim.store_families import store_set

            out += [(fs.store, sorted(fs.layout.assignment)) for fs in store_set('train')]
        else:
            raise ValueError(f"unknown training store {name!r}: use '13x13' or 'family-train'")
    if not out:
        raise ValueError('stores lists no training store')
    return out


def episode_env(cfg: Mapping[str, Any], store: Store, slots: Sequence[int], n_robots: int,
                rng: np.random.Generator) -> FleetParallelEnv:
    """Return a fresh env for one episode with its own training pick-lists (``'train'`` bucket).

    ``lists_per_env`` fresh lists per episode (an episode uses about 50 at N = 8), so the
    rollouts do not replay the first lists of one fixed set every episode.
    """
    return FleetParallelEnv(store=store, n_robots=int(n_robots), max_ticks=int(cfg['max_ticks']),
                            window=int(cfg['window']), sight=int(cfg['sight']),
                            intent=int(cfg['intent']), dwell_wants=bool(cfg['dwell_wants']),
                            sequential=bool(cfg['sequential']),
                            pick_lists=training_lists(store, int(cfg['lists_per_env']),
                                                      int(cfg['max_items']), rng, slots))


def make_vec_env(cfg: Mapping[str, Any], seed: int) -> FleetVecEnv:
    """Build the training VecEnv: one parallel env per entry of ``fleets``.

    Every episode of every env starts on a store drawn from the pool (seeded) with
    ``lists_per_env`` fresh training lists (an episode uses about 50 at N = 8). Until
    session 5 an env with one training store kept one fixed set and every reset
    replayed its first lists, so PPO saw the same ~50 lists in every episode.
    """
    pool = store_pool(cfg['stores'])
    sizes = sorted({(store.rows, store.cols) for store, _ in pool})
    if cfg['critic'] == 'central' and len(sizes) > 1:   # refuse now, not hours into learn()
        raise ValueError(f'critic: central needs training stores of one size; {cfg["stores"]} '
                         f'has {len(sizes)} sizes ({sizes[:3]}...)')
    rng = np.random.default_rng(seed)
    fleets = [int(n) for n in cfg['fleets']]

    def build(e: int) -> FleetParallelEnv:
        store, slots = pool[int(rng.integers(len(pool)))]
        return episode_env(cfg, store, slots, fleets[e], rng)

    envs = [build(e) for e in range(len(fleets))]
    return FleetVecEnv(envs, progress=float(cfg['progress']), blocked=float(cfg['blocked']),
                       team=float(cfg['team']), in_way=float(cfg['in_way']),
                       remake=build, critic=str(cfg['critic']), shield=str(cfg['shield']))


def train(cfg: Mapping[str, Any], seed: int, out_root: Path) -> Path:
    """Train one seed; return the run folder."""
    from sb3_contrib import MaskablePPO
    from stable_baselines3.common.vec_env import VecMonitor
    import torch
    import torch.nn as nn

    torch.set_num_threads(1)
    run = out_root / f'{cfg["name"]}_{seed}'
    run.mkdir(parents=True, exist_ok=True)
    (run / 'config.yaml').write_text(yaml.safe_dump({ENV_NAME: dict(cfg, seed=seed)}))
    venv = VecMonitor(make_vec_env(cfg, seed), filename=str(run / 'monitor.csv'))
    acts = {'relu': nn.ReLU, 'tanh': nn.Tanh}
    if cfg['activation_fn'] not in acts:
        raise ValueError(f'activation_fn must be one of {sorted(acts)}')
    policy_kwargs: dict[str, Any] = {'net_arch': list(cfg['net_arch']),
                                     'activation_fn': acts[cfg['activation_fn']]}
    policy: Any = 'MlpPolicy'
    if cfg['critic'] == 'central':
        policy = CentralCriticPolicy
        policy_kwargs.update(actor_obs=venv.unwrapped.actor_obs_size,
                             critic_arch=list(cfg['critic_arch']))
    algo = SequentialMaskablePPO if cfg['sequential'] else MaskablePPO
    model = algo(policy, venv, seed=seed, device='cpu', verbose=0,
                        policy_kwargs=policy_kwargs,
                        **{k: cfg[k] for k in PPO_KEYS if k in cfg})
    t0 = time.perf_counter()
    model.learn(total_timesteps=int(cfg['n_timesteps']))
    wall = time.perf_counter() - t0
    model.save(str(run / 'model.zip'))
    card = {'seed': seed, 'timesteps': int(model.num_timesteps), 'train_wall_s': wall,
            'agents_per_step': venv.num_envs,
            'obs_size': int(venv.unwrapped.actor_obs_size),
            'config': {ENV_NAME: dict(cfg, seed=seed)},
            'command': 'python -m training.fleet_train ' + ' '.join(sys.argv[1:])}
    write_model_card(run / 'model.zip', 'maskable_ppo', 'fleet', int(cfg['max_items']),
                     'fleet', **card)
    print(json.dumps({k: v for k, v in card.items() if k != 'config'}), flush=True)
    return run


def main(argv: list[str] | None = None) -> int:
    """Parse the command line and train."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('--config', type=Path, default=ROOT / 'training/configs/mappo_fleet.yaml')
    p.add_argument('--seed', type=int, default=None)
    p.add_argument('--timesteps', type=int, default=None, help='override n_timesteps')
    p.add_argument('--out', type=Path, default=ROOT / 'runs')
    args = p.parse_args(argv)
    cfg = load_config(args.config)
    if args.timesteps is not None:
        cfg['n_timesteps'] = args.timesteps
    train(cfg, cfg['seed'] if args.seed is None else args.seed, args.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
