# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The temperature rule of ``training.sweep_temperature``: no fallback when nothing passes."""

from training.sweep_temperature import choose


def _row(success: float, ratio: float, coll: float = 0.0) -> dict:
    return {'success_rate': success, 'steps_over_optimal_mean': ratio,
            'collisions_per_episode': coll}


def _figures() -> dict:
    return {
        '0.2': {'3': [_row(1.0, 1.01)] * 3, '10': [_row(0.998, 1.02)] * 3},
        '0.5': {'3': [_row(1.0, 1.01)] * 3, '10': [_row(1.0, 1.03)] * 3},
        '1.0': {'3': [_row(1.0, 1.01)] * 3, '10': [_row(1.0, 1.00, coll=0.01)] * 3},
    }


def test_the_rule_drops_collisions_then_takes_the_shortest_ten_item_routes():
    assert choose(_figures()) == 0.2            # 1.0 collides; 0.2 walks shorter than 0.5
    assert choose(_figures(), min_success=0.999) == 0.5   # 0.2 misses the success floor


def test_no_temperature_is_chosen_when_none_passes():
    figures = _figures()
    assert choose(figures, min_success=1.01) is None
    del figures['0.5']
    assert choose(figures, min_success=0.999) is None
