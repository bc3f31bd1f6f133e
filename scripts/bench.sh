#!/usr/bin/env bash
# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
# Every benchmark, one after another (the machine has 2 cores: never two at once).
# JSON results land in bench/results/. Extra flags: BENCH_FULL=1 adds the
# Instacart-scale mining run, the 10,000 pick-list burst and a 3-minute soak.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
set +u
# shellcheck disable=SC1091
source env.sh
set -u
mkdir -p bench/results
python bench/bench_sim.py
if [[ "${BENCH_FULL:-0}" == 1 ]]; then
  python bench/bench_slotting.py --full-scale
  python bench/bench_graph.py --burst 10000 --soak-seconds 120
  python bench/bench_graph.py --burst 300 --latency-n 50 --soak-seconds 90 \
    --recorder-rates 2000 4000 --out bench/results/graph_soak.json
else
  python bench/bench_slotting.py
  python bench/bench_graph.py
fi
python bench/bench_picker.py
python bench/bench_fleet.py
python bench/summarize.py --write-readme   # the README's figures follow the new JSON
echo "results in bench/results/"
