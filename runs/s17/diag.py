"""Session 17, rule runs/s17/rule_s.txt, the diagnostic (deciding nothing): DAgger-only networks.

Pairs by order seed, on S17 (the selection sample), through the pibt shield: S's networks after
DAgger from prioritized_orders (checkpoints s17_por_S_d10, rows in runs/s17/sel_S.json) against
the same configuration after DAgger from prioritized (runs/s17_qdag_S, rows in
runs/s17/diag_dagger.json); each side the mean over its three training seeds. Also the DAgger
logs' held-out agreement (mean of the last four iterations). Writes runs/s17/diag.json.

Run: python runs/s17/diag.py
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

VARIANT = 'mappo + pibt shield'
RUNS = Path('runs')


def per_seed(paths: list[Path], models: list[str]) -> dict[int, dict[int, float]]:
    """Return {N: {order seed: mean over models of pick-lists per 1,000 ticks}}."""
    by: dict[tuple[int, int], list[float]] = {}
    for p in paths:
        for r in json.loads(p.read_text())['stores']['13x13']['runs']:
            if r['variant'] == VARIANT and r['model'] in models:
                by.setdefault((r['robots'], r['eval_seed']), []).append(
                    r['pick_lists_per_1000_ticks'])
    out: dict[int, dict[int, float]] = {}
    for (n, seed), v in by.items():
        if len(v) != len(models):
            raise SystemExit(f'N={n} seed {seed}: {len(v)} of {len(models)} networks')
        out.setdefault(n, {})[seed] = float(np.mean(v))
    return out


def agreement(log: Path) -> float:
    rows = [json.loads(line) for line in log.read_text().splitlines() if line.strip()]
    return float(np.mean([r['agree_before_training_on_new'] for r in rows[-4:]]))


def main() -> int:
    s_models = [f's17_por_{s}_d10' for s in range(3)]
    q_models = [f's17_qdag_{s}' for s in range(3)]
    s_rows = per_seed([RUNS / f's17/sel_{s}.json' for s in range(3)], s_models)
    q_rows = per_seed([RUNS / 's17/diag_dagger.json'], q_models)
    out: dict = {'rule': 'runs/s17/rule_s.txt (diagnostic)', 'variant': VARIANT,
                 'agreement_held_out_last4': {
                     **{m: agreement(RUNS / m.rsplit('_', 1)[0] / 'dagger_log.jsonl')
                        for m in s_models},
                     **{m: agreement(RUNS / m / 'dagger_log.jsonl') for m in q_models}},
                 'robots': {}}
    for n in sorted(s_rows):
        seeds = sorted(s_rows[n])
        if seeds != sorted(q_rows[n]):
            raise SystemExit(f'N={n}: other order seeds {seeds} / {sorted(q_rows[n])}')
        d = np.array([s_rows[n][k] - q_rows[n][k] for k in seeds])
        out['robots'][str(n)] = {
            'seeds': seeds, 'S_d10': float(np.mean([s_rows[n][k] for k in seeds])),
            'Q_dagger': float(np.mean([q_rows[n][k] for k in seeds])),
            'S_minus_Q_mean': float(d.mean()),
            'S_minus_Q_se': float(d.std(ddof=1) / np.sqrt(len(d)))}
        r = out['robots'][str(n)]
        print(f"N={n}: S after DAgger {r['S_d10']:.2f}, Q's configuration after DAgger "
              f"{r['Q_dagger']:.2f}, S - Q {r['S_minus_Q_mean']:+.2f} +- {r['S_minus_Q_se']:.2f} "
              f'({len(seeds)} order seeds)')
    for m, a in out['agreement_held_out_last4'].items():
        print(f'{m}: held-out agreement {a:.3f}')
    Path('runs/s17/diag.json').write_text(json.dumps(out, indent=1) + '\n')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
