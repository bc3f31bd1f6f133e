# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Training curves of a run and a trajectory GIF of a learned policy.

``python -m training.plots curves RUN_DIR [--out FILE.png]``: episode reward and
length against timesteps from the run's ``monitor/*.monitor.csv`` (training
episodes, moving average) and ``eval/evaluations.npz`` (EvalCallback).

``python -m training.plots gif [--model ZIP] [--items 3] [--seed S] --out FILE.gif``:
the policy (shipped ``ppo`` by default) walking one held-out pick-list, driven
through ``darkstore_picker.policy`` like the evaluation, drawn by
:func:`darkstore_sim.render.trajectory_gif`.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path
import sys
from typing import Sequence

import numpy as np

from training import ensure_workspace_path

ensure_workspace_path()


def monitor_episodes(run_dir: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return (timesteps at episode end, reward, length) over all envs, in time order."""
    rows = []
    for path in sorted((run_dir / 'monitor').glob('*.monitor.csv')):
        with path.open() as fh:
            fh.readline()  # the JSON header line
            rows += [(float(r['t']), float(r['r']), int(r['l'])) for r in csv.DictReader(fh)]
    if not rows:
        raise ValueError(f'no monitor episodes under {run_dir / "monitor"}')
    rows.sort()
    reward = np.array([r for _, r, _ in rows])
    length = np.array([n for _, _, n in rows])
    return np.cumsum(length), reward, length


def _smooth(x: np.ndarray, k: int) -> np.ndarray:
    k = max(1, min(k, len(x)))
    return np.convolve(x, np.ones(k) / k, mode='valid')


def plot_curves(run_dir: str | Path, out: str | Path | None = None, window: int = 100) -> Path:
    """Write reward and episode length vs timesteps of a run to a PNG; return its path."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    run = Path(run_dir)
    steps, reward, length = monitor_episodes(run)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    k = max(1, min(window, len(reward)))
    axes[0].plot(steps[k - 1:], _smooth(reward, k), label=f'train (mean of {k} episodes)')
    axes[1].plot(steps[k - 1:], _smooth(length.astype(float), k), label='train')
    evals = run / 'eval' / 'evaluations.npz'
    if evals.is_file():
        data = np.load(evals)
        axes[0].errorbar(data['timesteps'], data['results'].mean(1), data['results'].std(1),
                         fmt='o-', label='eval (3 items, deterministic)')
        axes[1].plot(data['timesteps'], data['ep_lengths'].mean(1), 'o-', label='eval')
    axes[0].set(xlabel='timesteps', ylabel='episode reward', title=run.name)
    axes[1].set(xlabel='timesteps', ylabel='episode length (steps)')
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    target = Path(out) if out is not None else run / 'curves.png'
    fig.savefig(target, dpi=110)
    plt.close(fig)
    return target


def policy_gif(out: str | Path, policy_name: str = 'ppo', model_path: str | Path | None = None,
               items: int = 3, seed: int = 0, fps: int = 4, store: str = 'standard') -> Path:
    """Render one test pick-list on ``store`` walked by a policy to a GIF; return its path."""
    from darkstore_picker.policy import make_policy
    from darkstore_sim.env import DarkStoreEnv, default_layout
    from darkstore_sim.render import trajectory_gif
    from training.evaluate import default_step_cap, pick_lists, resolve_stores

    layout = default_layout() if store == 'standard' else resolve_stores(store)[0].layout
    pick = pick_lists(layout, items, 1, seed, split='test')[0]
    policy = make_policy(policy_name, model_path)
    env = DarkStoreEnv(layout=layout, n_items=1, max_items=max(items, 10),
                       observation='paper', reward='sparse')
    _, info = env.reset(options={'pick_list': pick})
    env.max_steps = default_step_cap(items, info['optimal_length'])
    slots = env.targets  # resolved once by the env (the nearest facing's slot)
    slot_of = dict(zip(pick, slots))
    policy.start(env.store, info['cell'], slots)
    cells = [info['cell']]
    done = bool(info['is_success'])
    while not done:
        remaining = [slot_of[s] for s in pick if s not in set(info['picked'])]
        _, _, term, trunc, info = env.step(int(policy.act(info['cell'], remaining)))
        cells.append(info['cell'])
        done = term or trunc
    return Path(trajectory_gif(env.store, cells, out, targets=slots, fps=fps))


def plots_main(argv: Sequence[str] | None = None) -> int:
    """``python -m training.plots curves RUN_DIR | gif --out FILE``."""
    parser = argparse.ArgumentParser(prog='python -m training.plots')
    sub = parser.add_subparsers(dest='cmd', required=True)
    c = sub.add_parser('curves', help='training curves of a run → PNG')
    c.add_argument('run_dir')
    c.add_argument('--out')
    g = sub.add_parser('gif', help='trajectory GIF of a policy on one pick-list')
    g.add_argument('--policy', default='ppo')
    g.add_argument('--model')
    g.add_argument('--items', type=int, default=3)
    g.add_argument('--seed', type=int, default=0)
    g.add_argument('--store', default='standard', help='a store name (default the 13 x 13)')
    g.add_argument('--out', required=True)
    args = parser.parse_args(list(sys.argv[1:] if argv is None else argv))
    try:
        if args.cmd == 'curves':
            path = plot_curves(args.run_dir, args.out)
        else:
            path = policy_gif(args.out, args.policy, args.model, args.items, args.seed,
                              store=args.store)
    except (ValueError, OSError) as exc:
        sys.stderr.write(f'training.plots: {exc}\n')
        return 2
    print(f'wrote {path}')
    return 0


if __name__ == '__main__':
    raise SystemExit(plots_main())
