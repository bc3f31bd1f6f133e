# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Train the picking policy with PPO or MaskablePPO from a YAML config.

Configs follow the rl-baselines3-zoo layout: one top-level key, the env id
``darkstore/DarkStore-v0``, mapping to the hyperparameters (see
``training/configs/ppo_picker.yaml``). Besides the PPO arguments the config
holds ``algo`` (``ppo`` or ``maskable_ppo``), ``name``, ``seed``,
``n_timesteps``, ``n_envs``, ``items`` (the pick-list length, or ``[lo, hi]``
to draw it uniformly per episode), ``env_kwargs`` (arguments of
:class:`~darkstore_sim.env.DarkStoreEnv`), ``policy_kwargs`` (``net_arch``
and ``activation_fn`` by name), ``eval_freq``, ``eval_episodes``,
``checkpoint_freq`` and ``final_eval_episodes``. YAML is read with
``yaml.safe_load``; nothing is evaluated.

Each run writes ``runs/<name>_<seed>_<timestamp>/``: ``config.yaml`` (the
resolved config), ``<name>.zip`` + ``<name>.json`` (the model card),
``monitor/`` (per-env episode logs), ``eval/`` (EvalCallback log and best
model), ``checkpoints/``, ``tb/`` (TensorBoard) and ``eval.json`` (the
held-out evaluation of the final model by :func:`training.evaluate.evaluate`).

Seeds: training env ``i`` is reset with ``seed + i``; the evaluation callback's
env with ``seed + 1000``. :mod:`training.evaluate` draws its pick-lists from a
separate seed stream (see there), so held-out lists never reuse these.
"""

from __future__ import annotations

import argparse
import copy
from datetime import datetime, timezone
import json
import os
from pathlib import Path
import platform
import sys
import time
from typing import Any, Callable, Mapping, Sequence

import gymnasium
import numpy as np
import yaml

from training import ensure_workspace_path, ROOT

ensure_workspace_path()

from darkstore_picker.checkpoint import PREV_MOVE_LOGITS  # noqa: E402
from darkstore_sim.env import DarkStoreEnv, ENV_ID  # noqa: E402

ALGOS = ('ppo', 'maskable_ppo')
ACTIVATIONS = ('tanh', 'relu', 'elu', 'leaky_relu')
PPO_KEYS = ('learning_rate', 'n_steps', 'batch_size', 'n_epochs', 'gamma', 'gae_lambda',
            'clip_range', 'ent_coef', 'vf_coef', 'max_grad_norm', 'normalize_advantage',
            'target_kl')
RUN_KEYS = ('algo', 'name', 'seed', 'n_timesteps', 'n_envs', 'policy', 'policy_kwargs',
            'env_kwargs', 'items', 'eval_freq', 'eval_episodes', 'checkpoint_freq',
            'final_eval_episodes', 'vec_env', 'progress_bar', 'stores', 'cap_factor')
DEFAULTS: dict[str, Any] = {
    'algo': 'maskable_ppo', 'name': 'ppo_picker', 'seed': 0, 'n_timesteps': 200_000,
    'n_envs': 8, 'policy': 'MlpPolicy', 'policy_kwargs': {}, 'env_kwargs': {}, 'items': 3,
    'eval_freq': 20_000, 'eval_episodes': 200, 'checkpoint_freq': 50_000,
    'final_eval_episodes': 1000, 'vec_env': 'dummy', 'progress_bar': True,
    'stores': 'standard', 'cap_factor': None,
}
ENV_KEYS = ('layout', 'max_items', 'mode', 'max_steps', 'reward', 'observation',
            'shaping_gamma')
EVAL_SEED_OFFSET = 1000
"""The evaluation callback's env is seeded with ``seed + EVAL_SEED_OFFSET``."""


STORE_SOURCES = ('standard', 'train')
"""``stores`` config values: the default 13 x 13 layout only, or the training store set."""


def episode_step_cap(optimal: int, factor: float, minimum: int) -> int:
    """Return the truncation of one episode: ``max(minimum, ceil(factor * optimal))``."""
    return max(int(minimum), int(np.ceil(float(factor) * int(optimal))))


class ItemCountWrapper(gymnasium.Wrapper):
    """Draw each episode's store, pick-list length and training pick-list.

    The length is uniform in ``lo..hi``; the SKUs are distinct SKUs of the
    episode's layout drawn by :func:`training.splits.sample_pick_list` from the
    ``'train'`` split only, so no validation or test list is ever trained on.
    With ``stores`` (a sequence of :class:`~darkstore_sim.layout.Layout`) each
    episode runs on one of them, drawn uniformly; otherwise on the env's layout.
    With ``cap_factor`` the episode is truncated after
    :func:`episode_step_cap` ``(optimal, cap_factor, env.max_steps)`` moves.
    Everything is drawn with the wrapped env's ``np_random``, so the env's seed
    fixes the whole stream. A ``pick_list`` passed in ``reset(options=...)`` is
    used as given.
    """

    def __init__(self, env: DarkStoreEnv, lo: int, hi: int, stores: Sequence[Any] | None = None,
                 cap_factor: float | None = None) -> None:
        super().__init__(env)
        base = env.unwrapped
        if not 1 <= lo <= hi <= base.max_items:
            raise ValueError(f'items range must satisfy 1 <= lo <= hi <= max_items='
                             f'{base.max_items}, got [{lo}, {hi}]')
        self.lo, self.hi = int(lo), int(hi)
        self.stores = list(stores) if stores is not None else None
        if self.stores is not None and not self.stores:
            raise ValueError('stores must hold at least one layout')
        self.cap_factor = None if cap_factor is None else float(cap_factor)
        self.min_steps = int(base.max_steps)

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset on a drawn store with a training pick-list (unless ``options`` has one)."""
        from training.splits import sample_pick_list

        base = self.env.unwrapped
        if seed is not None:
            base.reset(seed=seed)  # seeds np_random before we draw from it
        options = dict(options or {})
        rng = base.np_random
        if self.stores is not None and options.get('layout') is None:
            options['layout'] = self.stores[int(rng.integers(len(self.stores)))]
        if options.get('pick_list') is None:
            skus = (options.get('layout') or base.layout).skus
            k = min(int(rng.integers(self.lo, self.hi + 1)), len(skus))
            options['pick_list'] = sample_pick_list(rng, skus, k, 'train')
        if self.cap_factor is not None:
            base.max_steps = 10**9  # set below, once the optimal length is known
        obs, info = self.env.reset(options=options)
        if self.cap_factor is not None:
            base.max_steps = episode_step_cap(info['optimal_length'], self.cap_factor,
                                              self.min_steps)
        return obs, info

    def action_masks(self) -> np.ndarray:
        """Forward the wrapped env's action masks."""
        return self.env.unwrapped.action_masks()


# ----------------------------------------------------------------- config
def read_config(config: str | Path | Mapping[str, Any]) -> dict[str, Any]:
    """Return a config's hyperparameter mapping (a copy), unwrapped from its zoo-style key.

    ``config`` is a YAML file or a mapping, either the hyperparameters themselves
    or ``{ENV_ID: hyperparameters}``. Raises ``ValueError`` for a missing file,
    invalid YAML or a document that is not such a mapping.
    """
    if isinstance(config, Mapping):
        doc: Any = copy.deepcopy(dict(config))
    else:
        path = Path(config)
        if not path.is_file():
            raise ValueError(f'config file not found: {path}')
        try:
            doc = yaml.safe_load(path.read_text())
        except yaml.YAMLError as exc:
            raise ValueError(f'config {path} is not valid YAML: {exc}') from None
    if not isinstance(doc, dict):
        raise ValueError('a config must be a mapping')
    if ENV_ID in doc:
        if len(doc) != 1:
            raise ValueError(f'a zoo-style config has one top-level key {ENV_ID!r}, '
                             f'got {sorted(doc)}')
        doc = doc[ENV_ID]
        if not isinstance(doc, dict):
            raise ValueError(f'{ENV_ID!r} must map to the hyperparameters')
    return dict(doc)


def load_config(config: str | Path | Mapping[str, Any]) -> dict[str, Any]:
    """Read a config (file or mapping), check every key and return it resolved.

    Raises ``ValueError`` naming the offending key or value.
    """
    doc = read_config(config)
    unknown = set(doc) - set(RUN_KEYS) - set(PPO_KEYS)
    if unknown:
        raise ValueError(f'unknown config keys {sorted(unknown)}; allowed: '
                         f'{sorted(RUN_KEYS + PPO_KEYS)}')
    cfg = {**copy.deepcopy(DEFAULTS), **doc}
    if cfg['algo'] not in ALGOS:
        raise ValueError(f'algo must be one of {ALGOS}, got {cfg["algo"]!r}')
    if cfg['policy'] not in ('MlpPolicy', 'PointerPolicy'):
        raise ValueError(f"policy must be 'MlpPolicy' or 'PointerPolicy', got {cfg['policy']!r}")
    if cfg['policy'] == 'PointerPolicy' and (
            cfg['env_kwargs'].get('observation') not in ('ranked', 'ranked_prev', 'ranked_prev2')
            or cfg['algo'] != 'ppo'):
        raise ValueError('PointerPolicy needs algo ppo and env_kwargs.observation ranked, '
                         'ranked_prev or ranked_prev2')
    if cfg['vec_env'] not in ('dummy', 'subproc'):
        raise ValueError(f"vec_env must be 'dummy' or 'subproc', got {cfg['vec_env']!r}")
    for key in ('seed', 'n_timesteps', 'n_envs', 'eval_freq', 'eval_episodes',
                'checkpoint_freq', 'final_eval_episodes'):
        value = cfg[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != int(value):
            raise ValueError(f'{key} must be an integer, got {value!r}')
        cfg[key] = int(value)
        if key != 'seed' and cfg[key] < (1 if key in ('n_timesteps', 'n_envs') else 0):
            raise ValueError(f'{key} must be positive, got {value!r}')
    if cfg['seed'] < 0:
        raise ValueError(f'seed must be >= 0, got {cfg["seed"]}')
    items = cfg['items']
    if isinstance(items, int) and not isinstance(items, bool):
        items = [items, items]
    if (not isinstance(items, (list, tuple)) or len(items) != 2
            or not all(isinstance(i, int) and not isinstance(i, bool) for i in items)):
        raise ValueError(f'items must be an integer or [lo, hi], got {cfg["items"]!r}')
    cfg['items'] = [int(items[0]), int(items[1])]
    env_kwargs = cfg['env_kwargs']
    if not isinstance(env_kwargs, dict):
        raise ValueError('env_kwargs must be a mapping')
    bad = set(env_kwargs) - set(ENV_KEYS)
    if bad:
        raise ValueError(f'unknown env_kwargs {sorted(bad)}; allowed: {list(ENV_KEYS)}')
    if 'layout' in env_kwargs and env_kwargs['layout'] is not None:
        raise ValueError('env_kwargs.layout: training uses the default layout '
                         '(evaluate re-slotted layouts with `darkstore eval --reslot`)')
    gamma = float(cfg.get('gamma', 0.99))
    shaping = float(env_kwargs.setdefault('shaping_gamma', gamma))
    if env_kwargs.get('reward', 'shaped') == 'shaped' and abs(shaping - gamma) > 1e-12:
        raise ValueError(f'env_kwargs.shaping_gamma={shaping} must equal gamma={gamma}: '
                         'otherwise the shaping changes the optimal policy')
    max_items = int(env_kwargs.get('max_items', 10))
    if not 1 <= cfg['items'][0] <= cfg['items'][1] <= max_items:
        raise ValueError(f'items {cfg["items"]} must satisfy 1 <= lo <= hi <= max_items='
                         f'{max_items}')
    if cfg['stores'] not in STORE_SOURCES:
        raise ValueError(f'stores must be one of {STORE_SOURCES}, got {cfg["stores"]!r}')
    if cfg['cap_factor'] is not None:
        cf = cfg['cap_factor']
        if isinstance(cf, bool) or not isinstance(cf, (int, float)) or not cf >= 1.0:
            raise ValueError(f'cap_factor must be a number >= 1 or null, got {cf!r}')
        cfg['cap_factor'] = float(cf)
    pk = cfg['policy_kwargs']
    if not isinstance(pk, dict) or set(pk) - {'net_arch', 'activation_fn', 'ortho_init',
                                              'prev_move_logits'}:
        raise ValueError('policy_kwargs may hold net_arch, activation_fn, ortho_init and '
                         'prev_move_logits only')
    if 'prev_move_logits' in pk:
        if pk['prev_move_logits'] not in PREV_MOVE_LOGITS:
            raise ValueError(f'policy_kwargs.prev_move_logits must be one of {PREV_MOVE_LOGITS}, '
                             f'got {pk["prev_move_logits"]!r}')
        obs_mode = cfg['env_kwargs'].get('observation')
        if pk['prev_move_logits'] != 'off' and (
                cfg['policy'] != 'PointerPolicy'
                or not (obs_mode == 'ranked_prev'
                        or (obs_mode == 'ranked_prev2' and pk['prev_move_logits'] == 'gated'))):
            raise ValueError('policy_kwargs.prev_move_logits needs policy PointerPolicy and '
                             'env_kwargs.observation ranked_prev (gated: or ranked_prev2)')
    if 'activation_fn' in pk and pk['activation_fn'] not in ACTIVATIONS:
        raise ValueError(f'policy_kwargs.activation_fn must be one of {ACTIVATIONS}, '
                         f'got {pk["activation_fn"]!r}')
    for key in PPO_KEYS:
        if key in cfg and key not in ('normalize_advantage',) and cfg[key] is not None:
            if isinstance(cfg[key], bool) or not isinstance(cfg[key], (int, float)):
                raise ValueError(f'{key} must be a number, got {cfg[key]!r}')
    return cfg


def _policy_kwargs(pk: Mapping[str, Any]) -> dict[str, Any]:
    import torch.nn as nn

    out = dict(pk)
    if 'activation_fn' in out:
        out['activation_fn'] = {'tanh': nn.Tanh, 'relu': nn.ReLU, 'elu': nn.ELU,
                                'leaky_relu': nn.LeakyReLU}[out['activation_fn']]
    if 'net_arch' in out and isinstance(out['net_arch'], dict):
        out['net_arch'] = {k: list(v) for k, v in out['net_arch'].items()}
    return out


def make_env(cfg: Mapping[str, Any], items: Sequence[int], monitor_file: str | None = None
             ) -> gymnasium.Env:
    """Build one training env: DarkStoreEnv → ItemCountWrapper → Monitor."""
    from stable_baselines3.common.monitor import Monitor

    kwargs = dict(cfg['env_kwargs'])
    kwargs['n_items'] = int(items[1])
    stores = None
    if cfg.get('stores', 'standard') == 'train':
        from darkstore_sim.store_families import store_set

        stores = [fs.layout for fs in store_set('train')]
    env = ItemCountWrapper(DarkStoreEnv(**kwargs), int(items[0]), int(items[1]), stores=stores,
                           cap_factor=cfg.get('cap_factor'))
    return Monitor(env, filename=monitor_file, info_keywords=('is_success',))


def _vec_env(cfg: Mapping[str, Any], n: int, items: Sequence[int], monitor_dir: Path | None,
             subproc: bool = False) -> Any:
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    def thunk(rank: int) -> Any:
        def _init() -> gymnasium.Env:
            import torch

            torch.set_num_threads(1)
            name = None if monitor_dir is None else str(monitor_dir / str(rank))
            return make_env(cfg, items, name)
        return _init

    fns = [thunk(i) for i in range(n)]
    return SubprocVecEnv(fns, start_method='fork') if subproc else DummyVecEnv(fns)


def run_dir_for(cfg: Mapping[str, Any], base: Path | None = None) -> Path:
    """``runs/<name>_<seed>_<UTC timestamp>/`` under ``base`` (default: the repo's runs/)."""
    stamp = datetime.now(timezone.utc).strftime('%Y%m%dT%H%M%S%f')
    return (base or ROOT / 'runs') / f'{cfg["name"]}_{cfg["seed"]}_{stamp}'


def reproduce_command(config_path: str | None, cfg: Mapping[str, Any]) -> str:
    """Return the command line that repeats this training run."""
    if config_path is None:
        return 'training.train.train(<config dict recorded in the card>)'
    try:
        rel = str(Path(config_path).resolve().relative_to(ROOT))
    except ValueError:
        rel = str(config_path)
    return (f'darkstore train --config {rel} --timesteps {cfg["n_timesteps"]} '
            f'--seed {cfg["seed"]}')


def build_model(cfg: Mapping[str, Any], venv: Any, tb_dir: Path | None = None) -> Any:
    """Return the SB3 model (PPO or MaskablePPO, MLP or pointer policy) a config names.

    One home for the network a config builds: :func:`train` trains it with PPO,
    :mod:`training.imitation` by imitation, and both save the same zip.
    """
    if cfg['algo'] == 'maskable_ppo':
        from sb3_contrib import MaskablePPO as Algo  # noqa: N811
    else:
        from stable_baselines3 import PPO as Algo  # noqa: N811
    ppo_args = {k: cfg[k] for k in PPO_KEYS if k in cfg}
    policy: Any = cfg['policy']
    policy_kwargs = _policy_kwargs(cfg['policy_kwargs'])
    if policy == 'PointerPolicy':
        from training.pointer import PointerPolicy

        policy = PointerPolicy
        policy_kwargs['max_items'] = int(cfg['env_kwargs'].get('max_items', 10))
    return Algo(policy, venv, seed=cfg['seed'], device='cpu', verbose=0,
                tensorboard_log=None if tb_dir is None else str(tb_dir),
                policy_kwargs=policy_kwargs, **ppo_args)


def save_run(model: Any, cfg: Mapping[str, Any], out: Path, wall: float, reproduce: str,
             timesteps: int | None = None, **extra: Any) -> Path:
    """Save ``<name>.zip`` in ``out`` with its model card; return the zip's path.

    ``timesteps`` (default the model's own count) is the environment steps the
    run used; ``extra`` adds fields to the card.
    """
    import torch

    from darkstore_picker.policy import write_model_card

    model_path = out / f'{cfg["name"]}.zip'
    model.save(str(model_path))
    meta = {
        'name': cfg['name'], 'seed': cfg['seed'],
        'timesteps': int(model.num_timesteps if timesteps is None else timesteps),
        'train_wall_time_s': round(wall, 1), 'n_envs': cfg['n_envs'],
        'train_items': cfg['items'], 'env_kwargs': cfg['env_kwargs'],
        'reproduce': reproduce, 'config': {ENV_ID: dict(cfg)},
        'trained_at': datetime.now(timezone.utc).isoformat(timespec='seconds'),
        'machine': {'platform': platform.platform(), 'cpu_count': os.cpu_count(),
                    'torch_threads': torch.get_num_threads()},
        **extra,
    }
    env_kwargs = cfg['env_kwargs']
    write_model_card(model_path, cfg['algo'], env_kwargs.get('observation', 'distance'),
                     int(env_kwargs.get('max_items', 10)), env_kwargs.get('mode', 'no_depot'),
                     **meta)
    return model_path


# ----------------------------------------------------------------- train
def train(config: str | Path | Mapping[str, Any], run_dir: str | Path | None = None,
          overrides: Mapping[str, Any] | None = None, evaluate_final: bool = True) -> Path:
    """Train from ``config`` (a YAML path or a mapping); return the saved model zip.

    ``overrides`` replace config keys (the CLI's ``--timesteps`` and ``--seed``).
    With ``evaluate_final`` the model is evaluated on held-out 3-item lists
    (``final_eval_episodes``) and the result lands in ``eval.json`` and the card.
    """
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.utils import set_random_seed
    import torch

    cfg = load_config(config)
    if overrides:
        cfg = load_config({**cfg, **dict(overrides)})
    out = Path(run_dir) if run_dir is not None else run_dir_for(cfg)
    out.mkdir(parents=True, exist_ok=True)
    (out / 'config.yaml').write_text(yaml.safe_dump({ENV_ID: cfg}, sort_keys=False))

    # --- seeding: one block. Torch, numpy and random; env i gets seed + i.
    seed = cfg['seed']
    torch.set_num_threads(1)
    set_random_seed(seed)
    n_envs = cfg['n_envs']
    subproc = cfg['vec_env'] == 'subproc'
    (out / 'monitor').mkdir(exist_ok=True)
    venv = _vec_env(cfg, n_envs, cfg['items'], out / 'monitor', subproc=subproc)
    venv.seed(seed)
    eval_items = [3, 3] if 3 <= cfg['env_kwargs'].get('max_items', 10) else cfg['items']
    eval_env = _vec_env(cfg, 1, eval_items, None)
    eval_env.seed(seed + EVAL_SEED_OFFSET)

    if cfg['algo'] == 'maskable_ppo':
        from sb3_contrib.common.maskable.callbacks import MaskableEvalCallback as Eval
    else:
        from stable_baselines3.common.callbacks import EvalCallback as Eval
    model = build_model(cfg, venv, out / 'tb')

    callbacks = []
    if cfg['eval_freq'] > 0:
        (out / 'eval').mkdir(exist_ok=True)
        callbacks.append(Eval(eval_env, n_eval_episodes=cfg['eval_episodes'],
                              eval_freq=max(1, cfg['eval_freq'] // n_envs),
                              log_path=str(out / 'eval'), best_model_save_path=str(out / 'eval'),
                              deterministic=True, verbose=0))
    if cfg['checkpoint_freq'] > 0:
        callbacks.append(CheckpointCallback(save_freq=max(1, cfg['checkpoint_freq'] // n_envs),
                                            save_path=str(out / 'checkpoints'),
                                            name_prefix=cfg['name']))
    t0 = time.perf_counter()
    model.learn(total_timesteps=cfg['n_timesteps'], callback=CallbackList(callbacks),
                progress_bar=bool(cfg['progress_bar']), tb_log_name=cfg['name'])
    wall = time.perf_counter() - t0
    venv.close()
    eval_env.close()

    config_path = None if isinstance(config, Mapping) else str(config)
    model_path = save_run(model, cfg, out, wall, reproduce_command(config_path, cfg))
    env_kwargs = cfg['env_kwargs']
    if evaluate_final and cfg['final_eval_episodes'] > 0:
        from training.evaluate import evaluate

        policy = 'ppo' if env_kwargs.get('observation', 'distance') != 'paper' else 'paper'
        result = evaluate(policy, model_path=model_path, items=3,
                          episodes=cfg['final_eval_episodes'],
                          mode=env_kwargs.get('mode', 'no_depot'))
        (out / 'eval.json').write_text(json.dumps(result, indent=2, sort_keys=True) + '\n')
    return model_path


def config_cli(prog: str, description: str, run: Callable[..., Path],
               argv: Sequence[str] | None, config_help: str, timesteps_help: str,
               progress_flag: bool = False) -> int:
    """Run the command line shared by ``darkstore train`` and ``training.imitation``.

    ``--config FILE [--out DIR] [--timesteps N] [--seed S]`` (and ``--no-progress`` with
    ``progress_flag``) → ``run(config, out, overrides=...)``; a ``ValueError`` (a bad config)
    is printed after ``prog`` and exits 2, a saved checkpoint prints its path and exits 0.
    """
    parser = argparse.ArgumentParser(prog=prog, description=description)
    parser.add_argument('--config', required=True, help=config_help)
    parser.add_argument('--out', help='run directory (default runs/<name>_<seed>_<time>/)')
    parser.add_argument('--timesteps', type=int, help=timesteps_help)
    parser.add_argument('--seed', type=int, help='override seed')
    if progress_flag:
        parser.add_argument('--no-progress', action='store_true', help='no progress bar')
    args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    overrides: dict[str, Any] = {}
    if args.timesteps is not None:
        overrides['n_timesteps'] = args.timesteps
    if args.seed is not None:
        overrides['seed'] = args.seed
    if progress_flag and args.no_progress:
        overrides['progress_bar'] = False
    try:
        path = run(args.config, args.out, overrides=overrides)
    except ValueError as exc:
        sys.stderr.write(f'{prog}: {exc}\n')
        return 2
    print(f'saved {path} (card {path.with_suffix(".json").name})')
    return 0


def train_main(argv: Sequence[str] | None = None) -> int:
    """``darkstore train --config FILE [--out DIR] [--timesteps N] [--seed S]``."""
    return config_cli('darkstore train', 'Train the picking policy from a YAML config.', train,
                      argv, 'YAML config (rl-zoo style)', 'override n_timesteps',
                      progress_flag=True)


if __name__ == '__main__':
    raise SystemExit(train_main())
