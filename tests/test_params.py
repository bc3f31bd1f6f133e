# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Every parameter of every node says whether it is live, inactive-only or read-only."""

import ast
from pathlib import Path

import pytest

from darkstore_sim.params import inactive_only, live, read_only

ROOT = Path(__file__).resolve().parents[1]
NODES = sorted((ROOT / 'ros2_ws' / 'src').glob('*/*/*_node.py')) + sorted(
    (ROOT / 'ros2_ws' / 'src').glob('*/*/lifecycle_manager.py'))


def declared(path: Path) -> list[tuple[str, ast.AST | None]]:
    """(name, descriptor expression) of every declare_parameter call in a node module."""
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        name = f.attr if isinstance(f, ast.Attribute) else getattr(f, 'id', '')
        if name in ('declare_parameter', 'p') and node.args:
            first = node.args[0]
            label = first.value if isinstance(first, ast.Constant) else ast.unparse(first)
            out.append((str(label), node.args[2] if len(node.args) > 2 else None))
    return out


@pytest.mark.parametrize('path', NODES, ids=lambda p: p.name)
def test_every_parameter_is_live_or_read_only(path):
    params = declared(path)
    assert params, f'{path.name} declares no parameter'
    for name, desc in params:
        assert isinstance(desc, ast.Call), f'{path.name}: {name} has no descriptor'
        fn = desc.func.id if isinstance(desc.func, ast.Name) else ''
        assert fn in ('live', 'inactive_only', 'read_only'), (
            f'{path.name}: parameter {name} must use live(), inactive_only() or read_only() '
            '(a plain descriptor lets `ros2 param set` report a change that never happens)')


def test_descriptors_carry_the_flag_and_the_range():
    ro = read_only('x', int_range=(1, 5))
    assert ro.read_only and ro.integer_range[0].from_value == 1
    lv = live('y', float_range=(0.0, 2.0))
    assert not lv.read_only and lv.floating_point_range[0].to_value == 2.0
    ia = inactive_only('z')
    assert not ia.read_only and 'set while not active' in ia.description
