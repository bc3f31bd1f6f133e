# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""DAgger from the exact router: the single-robot picker trained by imitation.

The expert exists at training time only: in any state (the robot's cell, the
items still to pick, the episode's end condition) the exact remaining route
length :class:`~darkstore_sim.routers.DistanceToGo` says which of the four moves
start a shortest walk: move ``a`` is optimal when ``1 + D(next cell, items left
after picking there) == D(now)`` (a move into a shelf never is). The label of a
state is that *set* of optimal first moves, not one of them: the loss is the
masked cross-entropy ``-log sum_{a optimal} p(a)`` (``target: set``; the network
may put its mass on any optimal move) or the cross-entropy to the uniform
distribution over them (``target: uniform``).

DAgger (Ross, Gordon and Bagnell 2011): iteration ``i`` rolls out the mixture
that takes the expert's move (uniform among the optimal ones) with probability
``beta_i = beta0 * beta_decay ** i`` and the learner's most probable move
otherwise, labels every visited state, adds it to the aggregated data set and
trains the network on the whole set for ``epochs`` passes. Every rollout step is
an environment step and counts toward ``n_timesteps`` (split evenly over the
iterations).

The network is the one a PPO config builds (:func:`training.train.build_model`:
same observation, same architecture, same SB3 zip), so
:mod:`training.export`, ONNX and the picker node serve the result unchanged; at
run time the policy is the network alone. The environments are
:func:`training.train.make_env`'s: training stores and training pick-lists only
(:mod:`training.splits`), the same step cap.

Config: a PPO config (:func:`training.train.load_config`, every key checked)
plus one ``imitation`` mapping with the keys of :data:`IMITATION_DEFAULTS`; see
``training/configs/dagger_picker.yaml``. Each run writes
``runs/<name>_<seed>_<timestamp>/``: ``config.yaml``, ``<name>.zip`` +
``<name>.json`` (the model card; ``timesteps`` = environment steps of the
rollouts, ``train_wall_time_s`` = rollouts + training) and ``dagger_log.json``
(per iteration: beta, data set size, the rollout's success and steps / optimal,
the agreement of the network with the expert on that iteration's states before it
trained on them, the loss).

Run: ``python -m training.imitation --config training/configs/dagger_picker.yaml
[--seed S] [--timesteps N] [--out DIR]``.
"""

from __future__ import annotations

import json
from pathlib import Path
import time
from typing import Any, Mapping, Sequence

import numpy as np
import yaml

from training import ensure_workspace_path, ROOT

ensure_workspace_path()

from darkstore_sim.env import ENV_ID  # noqa: E402
from darkstore_sim.routers import DistanceToGo  # noqa: E402
from darkstore_sim.store import Cell, MOVE_DIRECTIONS, Store  # noqa: E402
from training.train import (  # noqa: E402
    _vec_env,
    build_model,
    config_cli,
    load_config,
    make_env,
    read_config,
    run_dir_for,
    save_run,
)

TARGETS = ('set', 'uniform')
IMITATION_DEFAULTS: dict[str, Any] = {
    'iterations': 10,          # DAgger iterations (rollout, aggregate, train)
    'beta0': 1.0,              # probability of the expert's move in iteration 0
    'beta_decay': 0.5,         # beta_i = beta0 * beta_decay ** i
    'epochs': 2,               # passes over the aggregated data per iteration
    'batch_size': 512,         # minibatch of the cross-entropy
    'learning_rate': 1e-3,     # Adam step size of the cross-entropy
    'target': 'set',           # 'set': -log P(optimal set); 'uniform': CE to uniform over it
}
"""Keys of the ``imitation`` mapping and their defaults."""


# ----------------------------------------------------------------- expert
class RouterExpert:
    """The exact router's optimal first moves for one episode (training time only).

    Built from the episode's store, target slots (pick-list order) and end
    condition (``return_to`` = the depot in ``'return'`` mode, else ``None``).
    """

    def __init__(self, store: Store, targets: Sequence[int], return_to: Cell | None) -> None:
        self.store = store
        self.targets = [int(t) for t in targets]
        self.faces = [frozenset(store.slots[t].faces) for t in self.targets]
        self.to_go = DistanceToGo(store, [sorted(f) for f in self.faces], return_to)

    def optimal_moves(self, cell: Cell, remaining: Sequence[bool]) -> np.ndarray:
        """Return ``bool[4]``: the moves (UP, RIGHT, DOWN, LEFT) that start a shortest walk."""
        now = self.to_go.to_go(cell, remaining)
        out = np.zeros(len(MOVE_DIRECTIONS), dtype=bool)
        for k, d in enumerate(MOVE_DIRECTIONS):
            new, hit = self.store.step(cell, d)
            if hit:
                continue
            left = [r and new not in f for r, f in zip(remaining, self.faces)]
            out[k] = 1 + self.to_go.to_go(new, left) == now
        return out


def expert_for(env: Any) -> RouterExpert:
    """Return the expert of the episode an env (any wrapper of DarkStoreEnv) has just reset."""
    base = env.unwrapped
    home = base.store.depot if base.mode == 'return' else None
    return RouterExpert(base.store, base.targets, home)


def start_episode(env: Any, seed: int | None = None) -> list[Any]:
    """Reset ``env`` until its episode has something to do; return ``[obs, info, expert]``.

    A list whose items are all picked at the start cell is over before its first
    move (it takes no step and has no optimal move to learn), so it is redrawn.
    """
    obs, info = env.reset(seed=seed)
    while info['is_success']:
        obs, info = env.reset()
    return [obs, info, expert_for(env)]


def remaining_flags(info: Mapping[str, Any]) -> list[bool]:
    """Return, per target of the episode, whether it is still to pick (from ``info``)."""
    picked = set(info['picked'])
    return [sku not in picked for sku in info['pick_list']]


# ----------------------------------------------------------------- config
def load_imitation_config(config: str | Path | Mapping[str, Any]
                          ) -> tuple[dict[str, Any], dict[str, Any]]:
    """Return ``(network config, imitation settings)``; every key is checked.

    The network config is a PPO config (:func:`training.train.load_config`
    refuses its unknown keys); ``imitation`` holds :data:`IMITATION_DEFAULTS`'s
    keys only. Raises ``ValueError`` naming the offending key or value.
    """
    doc = read_config(config)
    im = doc.pop('imitation', None)
    if not isinstance(im, dict):
        raise ValueError('an imitation config needs an `imitation` mapping '
                         f'(keys {sorted(IMITATION_DEFAULTS)})')
    unknown = set(im) - set(IMITATION_DEFAULTS)
    if unknown:
        raise ValueError(f'unknown imitation keys {sorted(unknown)}; allowed: '
                         f'{sorted(IMITATION_DEFAULTS)}')
    cfg = load_config(doc)
    im = {**IMITATION_DEFAULTS, **im}
    for key in ('iterations', 'epochs', 'batch_size'):
        v = im[key]
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ValueError(f'imitation.{key} must be a positive integer, got {v!r}')
    for key in ('beta0', 'beta_decay'):
        v = im[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 <= v <= 1.0:
            raise ValueError(f'imitation.{key} must be a number in [0, 1], got {v!r}')
        im[key] = float(v)
    lr = im['learning_rate']
    if isinstance(lr, bool) or not isinstance(lr, (int, float)) or not lr > 0:
        raise ValueError(f'imitation.learning_rate must be a positive number, got {lr!r}')
    im['learning_rate'] = float(lr)
    if im['target'] not in TARGETS:
        raise ValueError(f'imitation.target must be one of {TARGETS}, got {im["target"]!r}')
    if cfg['n_timesteps'] < im['iterations']:
        raise ValueError(f'n_timesteps={cfg["n_timesteps"]} is fewer than one step per '
                         f'iteration ({im["iterations"]})')
    return cfg, im


# ----------------------------------------------------------------- learning
def policy_logits(policy: Any, obs: np.ndarray) -> Any:
    """Return the SB3 policy's action logits (torch, with grad) for a batch of observations."""
    import torch

    t = torch.as_tensor(obs, dtype=torch.float32)
    return policy.get_distribution(t).distribution.logits


def imitation_loss(logits: Any, optimal: Any, target: str = 'set') -> Any:
    """Masked cross-entropy of logits ``[B, 4]`` against optimal-move masks ``[B, 4]`` (bool).

    ``'set'``: ``-log sum_{a optimal} softmax(logits)_a``; ``'uniform'``: cross-entropy to
    the uniform distribution over the optimal moves. Every row needs an optimal move.
    """
    import torch

    logp = torch.log_softmax(logits, dim=1)
    if target == 'set':
        return -torch.logsumexp(logp.masked_fill(~optimal, -torch.inf), dim=1).mean()
    weight = optimal.float() / optimal.float().sum(dim=1, keepdim=True)
    return -(weight * logp.masked_fill(~optimal, 0.0)).sum(dim=1).mean()


def fit(policy: Any, optimizer: Any, obs: np.ndarray, optimal: np.ndarray, epochs: int,
        batch_size: int, rng: np.random.Generator, target: str = 'set') -> list[float]:
    """Train ``policy``'s actor on labelled states; return the mean loss of each epoch."""
    import torch

    n = len(obs)
    if n and not np.asarray(optimal).any(axis=1).all():
        raise ValueError('a labelled state has no optimal move (an episode that was over)')
    losses = []
    policy.set_training_mode(True)
    for _ in range(int(epochs)):
        order = rng.permutation(n)
        total = 0.0
        for lo in range(0, n, batch_size):
            idx = order[lo:lo + batch_size]
            loss = imitation_loss(policy_logits(policy, obs[idx]),
                                  torch.as_tensor(optimal[idx]), target)
            optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(policy.parameters(), 1.0)
            optimizer.step()
            total += loss.item() * len(idx)
        losses.append(total / max(1, n))
    policy.set_training_mode(False)
    return losses


def agreement(policy: Any, obs: np.ndarray, optimal: np.ndarray) -> float:
    """Share of states whose most probable move is an optimal one."""
    import torch

    if not len(obs):
        return float('nan')
    hits = 0
    with torch.no_grad():
        for lo in range(0, len(obs), 4096):
            best = policy_logits(policy, obs[lo:lo + 4096]).argmax(dim=1).numpy()
            hits += int(optimal[lo:lo + 4096][np.arange(len(best)), best].sum())
    return hits / len(obs)


def collect(policy: Any, envs: list[Any], state: list[Any], steps: int, beta: float,
            rng: np.random.Generator) -> dict[str, Any]:
    """Roll out the beta-mixture for ``steps`` env steps (all envs together); label each state.

    ``state`` holds, per env, ``[obs, info, expert]`` and is advanced in place
    (episodes run on across calls). Returns the observations, optimal-move
    masks and the finished episodes' success and steps / optimal.
    """
    import torch

    n = len(envs)
    obs_out, opt_out = [], []
    ok, ratios = [], []
    done_steps = 0
    while done_steps < steps:
        batch = np.stack([s[0] for s in state])
        labels = np.stack([s[2].optimal_moves(s[1]['cell'], remaining_flags(s[1]))
                           for i, s in enumerate(state)])
        with torch.no_grad():
            learner = policy_logits(policy, batch).argmax(dim=1).numpy()
        take = min(n, steps - done_steps)
        for i in range(take):
            obs_out.append(batch[i])
            opt_out.append(labels[i])
            if rng.random() < beta:
                a = int(rng.choice(np.flatnonzero(labels[i])))
            else:
                a = int(learner[i])
            obs, _, terminated, truncated, info = envs[i].step(a)
            if terminated or truncated:
                ok.append(bool(info['is_success']))
                ratios.append(info['steps'] / max(1, info['optimal_length']))
                state[i] = start_episode(envs[i])
            else:
                state[i][0], state[i][1] = obs, info
        done_steps += take
    return {'obs': np.asarray(obs_out, dtype=np.float32), 'optimal': np.asarray(opt_out),
            'episodes': len(ok), 'success_rate': float(np.mean(ok)) if ok else float('nan'),
            'steps_over_optimal_mean': float(np.mean(ratios)) if ratios else float('nan')}


def reproduce_command(config_path: str | None, cfg: Mapping[str, Any]) -> str:
    """Return the command line that repeats this imitation run."""
    if config_path is None:
        return 'training.imitation.imitate(<config dict recorded in the card>)'
    try:
        rel = str(Path(config_path).resolve().relative_to(ROOT))
    except ValueError:
        rel = str(config_path)
    return (f'python -m training.imitation --config {rel} --timesteps {cfg["n_timesteps"]} '
            f'--seed {cfg["seed"]}')


def imitate(config: str | Path | Mapping[str, Any], run_dir: str | Path | None = None,
            overrides: Mapping[str, Any] | None = None) -> Path:
    """Train by DAgger from the exact router; return the saved model zip (card beside it)."""
    from stable_baselines3.common.utils import set_random_seed
    import torch

    cfg, im = load_imitation_config(config)
    if overrides:
        cfg, im = load_imitation_config({**cfg, **dict(overrides), 'imitation': im})
    out = Path(run_dir) if run_dir is not None else run_dir_for(cfg)
    out.mkdir(parents=True, exist_ok=True)
    (out / 'config.yaml').write_text(yaml.safe_dump({ENV_ID: {**cfg, 'imitation': im}},
                                                    sort_keys=False))
    seed = cfg['seed']
    torch.set_num_threads(1)
    set_random_seed(seed)
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0xDA66,)))
    t0 = time.perf_counter()
    shape_env = _vec_env(cfg, 1, cfg['items'], None)
    model = build_model(cfg, shape_env)
    shape_env.close()
    policy = model.policy
    policy.set_training_mode(False)
    optimizer = torch.optim.Adam(policy.parameters(), lr=im['learning_rate'])

    envs = [make_env(cfg, cfg['items']) for _ in range(cfg['n_envs'])]
    state = [start_episode(env, seed + i)  # env i seeded seed + i, as train.py's vec env
             for i, env in enumerate(envs)]
    total = cfg['n_timesteps']
    per_iter = [total // im['iterations'] + (k < total % im['iterations'])
                for k in range(im['iterations'])]
    data_obs: list[np.ndarray] = []
    data_opt: list[np.ndarray] = []
    log = []
    steps = 0
    for k, n_steps in enumerate(per_iter):
        beta = im['beta0'] * im['beta_decay'] ** k
        tk = time.perf_counter()
        roll = collect(policy, envs, state, n_steps, beta, rng)
        steps += n_steps
        held = agreement(policy, roll['obs'], roll['optimal'])  # before training on them
        data_obs.append(roll['obs'])
        data_opt.append(roll['optimal'])
        t_roll = time.perf_counter() - tk
        obs_all, opt_all = np.concatenate(data_obs), np.concatenate(data_opt)
        losses = fit(policy, optimizer, obs_all, opt_all, im['epochs'], im['batch_size'], rng,
                     im['target'])
        entry = {'iteration': k, 'beta': beta, 'env_steps': steps, 'dataset': len(obs_all),
                 'rollout_episodes': roll['episodes'],
                 'rollout_success_rate': roll['success_rate'],
                 'rollout_steps_over_optimal': roll['steps_over_optimal_mean'],
                 'agreement_before_training': held, 'loss': losses,
                 'optimal_moves_per_state': float(roll['optimal'].sum(1).mean()),
                 'rollout_s': round(t_roll, 1),
                 'fit_s': round(time.perf_counter() - tk - t_roll, 1)}
        log.append(entry)
        print(json.dumps(entry), flush=True)
    wall = time.perf_counter() - t0
    for env in envs:
        env.close()
    (out / 'dagger_log.json').write_text(json.dumps(log, indent=2) + '\n')
    config_path = None if isinstance(config, Mapping) else str(config)
    return save_run(model, cfg, out, wall, reproduce_command(config_path, cfg), timesteps=steps,
                    trainer='dagger_from_exact_router', imitation=im,
                    dagger_last=log[-1] if log else None)


def imitation_main(argv: Sequence[str] | None = None) -> int:
    """``python -m training.imitation --config FILE [--out DIR] [--timesteps N] [--seed S]``."""
    return config_cli('python -m training.imitation', __doc__.splitlines()[0], imitate, argv,
                      'YAML config with an imitation mapping',
                      'override n_timesteps (env steps)')


if __name__ == '__main__':
    raise SystemExit(imitation_main())
