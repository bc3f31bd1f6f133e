# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Every run dependency is in package.xml with its rosdep key, so `rosdep install` works."""

import ast
from pathlib import Path
import sys
import xml.etree.ElementTree as ET

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'ros2_ws' / 'src'
PACKAGES = sorted(p.name for p in SRC.iterdir() if (p / 'setup.py').is_file())

ROSDEP = {
    'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'matplotlib': 'python3-matplotlib',
    'PIL': 'python3-pil', 'pandas': 'python3-pandas', 'yaml': 'python3-yaml',
    'pulp': 'python3-pulp', 'tabulate': 'python3-tabulate', 'aiohttp': 'python3-aiohttp',
    # No Debian package (or one too old): the pip keys of rosdep.
    'gymnasium': 'python3-gymnasium-pip', 'pettingzoo': 'python3-pettingzoo-pip',
    'pyarrow': 'python3-pyarrow-pip', 'highspy': 'python3-highspy-pip',
    'mlxtend': 'python3-mlxtend-pip', 'torch': 'python3-torch-pip',
    'stable_baselines3': 'python3-stable-baselines3-pip',
    'sb3_contrib': 'python3-sb3-contrib-pip', 'onnx': 'python3-onnx-pip',
    'onnxruntime': 'python3-onnxruntime-pip', 'rosbags': 'python3-rosbags-pip',
    'mcap': 'python3-mcap-pip', 'mcap_ros2': 'python3-mcap-ros2-support-pip',
    'foxglove': 'python3-foxglove-sdk-pip', 'numba': 'python3-numba-pip',
}
"""Top-level import name -> rosdep key."""

ROS = {'rclpy', 'rcl_interfaces', 'builtin_interfaces', 'ament_index_python', 'std_msgs',
       'geometry_msgs', 'nav_msgs', 'visualization_msgs', 'diagnostic_msgs', 'rosgraph_msgs',
       'lifecycle_msgs', 'action_msgs', 'darkstore_msgs', 'launch', 'launch_ros'}
"""ROS packages: their rosdep key is their name."""


def imports_of(pkg: str) -> set[str]:
    names = set()
    for path in (SRC / pkg / pkg).rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {a.name.split('.')[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names.add(node.module.split('.')[0])
    ours = set(PACKAGES)
    return {n for n in names if n not in sys.stdlib_module_names and n not in ours
            and n != '__future__'}


def exec_depends(pkg: str) -> set[str]:
    root = ET.parse(SRC / pkg / 'package.xml').getroot()
    return {e.text for tag in ('exec_depend', 'depend') for e in root.iter(tag)}


@pytest.mark.parametrize('pkg', PACKAGES)
def test_every_import_has_its_rosdep_key_in_package_xml(pkg):
    declared = exec_depends(pkg)
    missing = []
    for name in sorted(imports_of(pkg)):
        if name in ROS:
            key = name
        elif name in ROSDEP:
            key = ROSDEP[name]
        else:
            pytest.fail(f'{pkg} imports {name!r}: add its rosdep key to ROSDEP here and to '
                        f'{pkg}/package.xml')
        if key not in declared:
            missing.append(f'{name} -> {key}')
    assert not missing, f'{pkg}/package.xml lacks exec_depend for: {missing}'
    deps = [d for d in declared if d.startswith('darkstore_') and d != 'darkstore_msgs']
    for dep in deps:
        assert (SRC / dep / 'package.xml').is_file(), f'{pkg} depends on unknown {dep}'


@pytest.mark.parametrize('module', sorted(
    f'{p.parent.name}.{p.stem}' for p in SRC.glob('*/*/*.py') if p.stem != '__init__'
    and p.parent.name in PACKAGES))
def test_every_module_imports(module):
    """A node whose module fails to import dies at `ros2 run`; catch it here."""
    import importlib

    importlib.import_module(module)
