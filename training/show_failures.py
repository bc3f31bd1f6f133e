# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""List the failed validation episodes of a learned policy, with its last decisions.

A diagnostic, not a figure: it replays the lists of ``darkstore eval --stores validation
--split validation`` (the same seeds per store) one at a time through
:func:`training.evaluate.evaluate` and prints, for every list that ends unfinished, the
store, how many items were left and the last ``--last`` decisions (cell, move), which shows
whether the robot was looping. Run: ``python -m training.show_failures MODEL --items 10
[--policy ppo] [--episodes 50]``.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, Sequence

from training import ensure_workspace_path

ensure_workspace_path()

from darkstore_picker.policy import make_policy  # noqa: E402
from darkstore_sim.store_families import store_set  # noqa: E402
from training.evaluate import DEFAULT_SEED, evaluate, pick_lists, store_seed  # noqa: E402


def failures(policy_name: str, model: str | None, items: int, episodes: int,
             stores: Sequence[Any] | None = None, last: int = 6) -> list[dict[str, Any]]:
    """Return one record per failed list: store, items left and the last decisions."""
    policy = make_policy(policy_name, model)
    trail: list[tuple[tuple[int, int], str, int]] = []
    act, start = policy.act, policy.start

    def recording_act(cell, remaining):
        move = act(cell, remaining)
        trail.append((tuple(cell), move.name, len(remaining)))
        return move

    def recording_start(store, cell, targets):
        trail.clear()
        start(store, cell, targets)

    policy.act, policy.start = recording_act, recording_start
    out = []
    for k, fs in enumerate(store_set('validation') if stores is None else stores):
        # the seed darkstore eval gives store k (training.evaluate.evaluate_stores)
        for pick in pick_lists(fs.layout, items, episodes, store_seed(DEFAULT_SEED, k),
                               split='validation'):
            r = evaluate(policy_name, items=items, layout=fs.layout, policy=policy,
                         split='validation', lists=[pick])
            if r['success_rate'] < 1:
                out.append({'store': fs.name, 'items_left': trail[-1][2] if trail else items,
                            'last': trail[-last:]})
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Print the failures of one model on the validation lists."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('model', help='.onnx or SB3 .zip with its card')
    p.add_argument('--policy', default='ppo', help='ppo (argmax) or ppo_sampled')
    p.add_argument('--items', type=int, default=10)
    p.add_argument('--episodes', type=int, default=50, help='validation lists per store')
    p.add_argument('--last', type=int, default=6, help='decisions shown per failure')
    args = p.parse_args(argv)
    found = failures(args.policy, args.model, args.items, args.episodes, last=args.last)
    for f in found:
        print(f"{f['store']}: {f['items_left']} items left; last {f['last']}")
    print(f'{len(found)} failed lists')
    return 0


if __name__ == '__main__':
    sys.exit(main())
