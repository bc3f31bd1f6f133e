# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The slotting pipeline end to end, the held-out split and ``darkstore slot``."""

import json

import pytest

from darkstore_sim.layout import load_layout
from darkstore_slotting.cli import slot_main
from darkstore_slotting.generator import generate_instacart
from darkstore_slotting.pipeline import run_pipeline, SlottingParams, split_last_order
from darkstore_slotting.problem import SlottingError
from darkstore_slotting.report import layout_heatmap
from darkstore_slotting.transactions import load_instacart, TransactionError


@pytest.fixture(scope='module')
def data_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp('pipe')
    generate_instacart(d, n_orders=1200, n_products=500, seed=2,
                       corrupt={'unknown_product': 2, 'duplicate_line': 3})
    return d


def test_pipeline_round_trip(data_dir, tmp_path):
    layout, report = run_pipeline(SlottingParams(data=str(data_dir), time_limit=3,
                                                 method='ilp_swap'))
    assert len(layout.assignment) == 88 == report['skus']['slotted']
    assert report['validation']['counts']['unknown_product'] == 2
    assert report['validation']['counts']['duplicate_line'] == 3
    assert sum(report['abc']['counts'].values()) == 88
    assert report['solver']['status'] in ('Optimal', 'Time limit reached')
    assert report['objective']['total'] <= report['objective']['baselines']['frequency'] + 1e-9
    assert report['top_pairs'] and report['rules']
    path = layout.save(tmp_path / 'layout.json')
    back = load_layout(path)
    assert back.hash == layout.hash == report['layout_hash']
    assert back.assignment == layout.assignment
    top = max(back.assignment.values(), key=lambda i: i.frequency)
    assert top.abc == 'A' and top.name
    json.dumps(report)


def test_pipeline_generates_without_data():
    layout, report = run_pipeline(method='frequency', generate_orders=600, rows=7, cols=7)
    assert report['data']['generated'] and len(layout.assignment) == len(layout.store.slots)
    assert report['solver']['status'] == 'n/a'


def test_pipeline_errors(tmp_path):
    with pytest.raises(SlottingError, match='do not fit'):
        run_pipeline(method='frequency', generate_orders=300, n_skus=100)
    with pytest.raises(SlottingError, match='unknown slotting parameter'):
        run_pipeline(bogus=1)
    (tmp_path / 'log.csv').write_text('order_id,sku\n')
    with pytest.raises(SlottingError, match='empty'):
        run_pipeline(data=str(tmp_path), fmt='csv')
    with pytest.raises(TransactionError):
        run_pipeline(data=str(tmp_path / 'missing'))


def test_split_by_last_order(data_dir):
    tx = load_instacart(data_dir)
    train, held = split_last_order(tx)
    assert len(train.lines) + len(held.lines) == len(tx.lines)
    assert not set(train.lines['order_id']) & set(held.lines['order_id'])
    per_user = held.lines.groupby('user_id')['order_id'].nunique()
    assert (per_user == 1).all()
    assert len(per_user) == tx.lines['user_id'].nunique()
    last = tx.lines.groupby('user_id')['order_number'].max()
    assert (held.lines.groupby('user_id')['order_number'].max() == last).all()


def test_cli_success(data_dir, tmp_path, capsys):
    out, rep, png = tmp_path / 'l.json', tmp_path / 'r.json', tmp_path / 'h.png'
    code = slot_main(['--data', str(data_dir), '--moves', '300', '--out', str(out),
                      '--report', str(rep), '--heatmap', str(png), '--holdout', 'last-order'])
    text = capsys.readouterr().out
    assert code == 0
    assert 'validation:' in text and 'classes: A' in text
    assert load_layout(out).method == 'route'
    assert 'held-out (' in text and 'mean pick route' in text
    assert json.loads(rep.read_text())['layout_hash'] == load_layout(out).hash
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_cli_generates_and_says_so(tmp_path, capsys):
    code = slot_main(['--orders', '400', '--method', 'abc', '--rows', '7', '--cols', '7',
                      '--out', str(tmp_path / 'l.json')])
    assert code == 0
    assert 'generating 400 synthetic' in capsys.readouterr().out


@pytest.mark.parametrize('argv,needle', [
    (['--data', '/nonexistent/dir'], 'data directory not found'),
    (['--skus', 'many'], "invalid int value: 'many'"),
    (['--format', 'xml'], 'invalid choice'),
    (['--rows', '2', '--method', 'frequency'], 'store:'),
    (['--lambda', '-1'], 'lambda'),
])
def test_cli_errors(argv, needle, tmp_path, capsys):
    code = slot_main(argv + ['--out', str(tmp_path / 'l.json')])
    err = capsys.readouterr().err
    assert code == 2
    assert needle in err
    assert len(err.strip().splitlines()) == 1 and 'Traceback' not in err


def test_heatmap(tmp_path):
    layout, _ = run_pipeline(method='frequency', generate_orders=300, rows=7, cols=7)
    path = layout_heatmap(layout, tmp_path / 'x' / 'h.png')
    assert path.stat().st_size > 1000


def test_the_ilp_stops_at_its_gap_so_the_layout_does_not_depend_on_the_clock(data_dir):
    """ilp_gap is the work limit: two runs agree, and a tighter gap is a different stop."""
    kw = dict(data=str(data_dir), method='ilp_swap', top_k=8, time_limit=60.0, rows=9, cols=9)
    first, rep = run_pipeline(SlottingParams(ilp_gap=0.05, **kw))
    assert rep['solver']['status'] == 'Optimal'                # HiGHS stopped at the gap
    assert rep['solver']['gap'] <= 0.05 + 1e-9
    again, _ = run_pipeline(SlottingParams(ilp_gap=0.05, **kw))
    assert again.hash == first.hash
    _, tight = run_pipeline(SlottingParams(ilp_gap=1e-6, **{**kw, 'time_limit': 0.05}))
    assert tight['solver']['status'] != 'Optimal'               # the cap, not the gap
    assert not tight['solver']['proven_optimal']
    with pytest.raises(SlottingError, match='ilp_gap'):
        run_pipeline(SlottingParams(ilp_gap=1.0, **kw))
    with pytest.raises(SlottingError, match='ilp_gap'):
        run_pipeline(SlottingParams(ilp_gap=-0.1, **kw))
