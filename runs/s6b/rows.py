"""Print the EXPERIMENTS.md rows and 3-seed means of the session-6b runs from their val_*.json."""
import json
import sys
from pathlib import Path

import numpy as np

CMD = {'gated2m': 'training/configs/experiments/dagger_prev_gated.yaml',
       'prev2': 'training/configs/experiments/dagger_prev2_gated.yaml'}


def cell(r):
    return (f"{100 * r['success_rate']:.2f} %, {r['steps_over_optimal_mean']:.4f}, "
            f"{r['collisions_per_episode']:.3f}")


for stem in sys.argv[1:]:
    figs = {}
    for s in (0, 1, 2):
        run = Path(f'runs/s6b/{stem}_s{s}')
        if not (run / 'val_10.json').is_file():
            continue
        card = json.loads((run / 'dagger_picker.json').read_text())
        v = {n: json.loads((run / f'val_{n}.json').read_text()) for n in (3, 10)}
        figs[s] = v
        print(f"| {stem}, 2M, seed {s} | `python -m training.imitation --config {CMD[stem]} "
              f"--timesteps 2000000 --seed {s}` | {card['timesteps']:,} | "
              f"{card['train_wall_time_s']:.0f} s | {cell(v[3]['ppo'])} | {cell(v[10]['ppo'])} | "
              f"{cell(v[3]['ppo_sampled'])} | {cell(v[10]['ppo_sampled'])} |")
    if len(figs) == 3:
        for pol in ('ppo', 'ppo_sampled'):
            for n in (3, 10):
                su = np.array([figs[s][n][pol]['success_rate'] for s in figs]) * 100
                so = np.array([figs[s][n][pol]['steps_over_optimal_mean'] for s in figs])
                co = sum(figs[s][n][pol]['collisions_per_episode'] for s in figs)
                print(f'{stem} {pol} {n} items: {su.mean():.2f} ± {su.std():.2f} %, '
                      f'{so.mean():.4f} ± {so.std():.4f}, collisions/ep summed {co:.3f}')
