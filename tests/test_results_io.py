# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Result JSON files (benchmarks, fleet selection): written whole, stamped when produced."""

from datetime import datetime, timedelta, timezone
import json

from training.results_io import write_result


def test_a_result_is_stamped_with_its_generation_time_and_written_whole(tmp_path):
    before = datetime.now(timezone.utc).replace(microsecond=0)
    path = write_result(tmp_path / 'sub' / 'r.json', {'b': 2, 'a': 1.5}, indent=2,
                        sort_keys=True)
    doc = json.loads(path.read_text())
    stamp = datetime.fromisoformat(doc.pop('generated_at'))
    assert before <= stamp <= datetime.now(timezone.utc) + timedelta(seconds=1)
    assert doc == {'a': 1.5, 'b': 2}
    assert path.read_text().startswith('{\n  "a": 1.5')      # the dumps options apply
    assert not list(path.parent.glob('*.tmp'))                 # no half file left behind
    # a result that carries its own stamp keeps it
    kept = write_result(tmp_path / 'k.json', {'generated_at': '2026-01-01T00:00:00+00:00'})
    assert json.loads(kept.read_text())['generated_at'] == '2026-01-01T00:00:00+00:00'
