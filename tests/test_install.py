# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The installed workspace is what `ros2 run` and `ros2 launch` need."""

import os
from pathlib import Path
import xml.etree.ElementTree as ET

import pytest

ROOT = Path(__file__).resolve().parents[1]
INSTALL = ROOT / 'ros2_ws' / 'install'
PY_PACKAGES = ['darkstore_sim', 'darkstore_slotting', 'darkstore_picker', 'darkstore_bag']
BRINGUP = 'darkstore_bringup'


def console_scripts(pkg: str) -> list[str]:
    """Return the node executables a package's setup.py declares."""
    text = (ROOT / 'ros2_ws' / 'src' / pkg / 'setup.py').read_text()
    return [line.split('=')[0].strip().strip("'") for line in text.splitlines()
            if ':main' in line]


@pytest.fixture(scope='module', autouse=True)
def built():
    if not (INSTALL / 'setup.bash').is_file():
        pytest.fail('workspace not built: run `make setup`')


@pytest.mark.parametrize('pkg', PY_PACKAGES)
def test_executables_under_lib_pkg(pkg):
    scripts = console_scripts(pkg)
    assert scripts, f'{pkg} declares no node'
    for name in scripts:
        path = INSTALL / pkg / 'lib' / pkg / name
        assert path.is_file() and os.access(path, os.X_OK), path


@pytest.mark.parametrize('pkg', PY_PACKAGES)
def test_each_executable_runs_its_own_packages_code(pkg):
    # `ros2 run PKG X` must not need another package: a script pointing at a module of
    # another package fails with ModuleNotFoundError after `colcon build --packages-up-to PKG`
    text = (ROOT / 'ros2_ws' / 'src' / pkg / 'setup.py').read_text()
    targets = {line.split('=')[0].strip().strip("'"): line.split('=')[1].split(':')[0].strip()
               for line in text.splitlines() if ':main' in line}
    assert targets
    for name, module in targets.items():
        assert module.split('.')[0] == pkg, f'{pkg} installs {name} from {module}'


@pytest.mark.parametrize('pkg', PY_PACKAGES + ['darkstore_msgs', BRINGUP])
def test_package_in_ament_index(pkg):
    from ament_index_python.packages import get_package_share_directory

    marker = INSTALL / pkg / 'share' / 'ament_index' / 'resource_index' / 'packages' / pkg
    assert marker.is_file()
    share = Path(get_package_share_directory(pkg))
    root = ET.parse(share / 'package.xml').getroot()
    assert root.get('format') == '3'
    assert root.findtext('name') == pkg


def test_interface_definitions_installed():
    share = INSTALL / 'darkstore_msgs' / 'share' / 'darkstore_msgs'
    src = ROOT / 'ros2_ws' / 'src' / 'darkstore_msgs'
    for kind in ('msg', 'srv', 'action'):
        names = sorted(p.name for p in (src / kind).iterdir())
        assert names
        for name in names:
            assert (share / kind / name).read_text() == (src / kind / name).read_text()


def test_launch_and_config_in_bringup_share():
    share = INSTALL / BRINGUP / 'share' / BRINGUP
    for sub in ('launch', 'config', 'rviz'):
        src = sorted(p.name for p in (ROOT / 'ros2_ws' / 'src' / BRINGUP / sub).glob('*')
                     if p.suffix in ('.py', '.yaml', '.rviz'))
        assert src
        assert sorted(p.name for p in (share / sub).glob('*')) == src


@pytest.mark.parametrize('pkg', PY_PACKAGES)
def test_node_packages_hold_no_bringup(pkg):
    for sub in ('launch', 'config'):
        path = ROOT / 'ros2_ws' / 'src' / pkg / sub
        assert not path.exists(), f'{pkg}/{sub}: belongs in {BRINGUP}'


def test_darkstore_command_in_venv():
    exe = ROOT / '.venv' / 'bin' / 'darkstore'
    assert exe.is_file() and os.access(exe, os.X_OK)


def test_launch_file_declares_documented_arguments_and_every_node():
    import ast

    path = ROOT / 'ros2_ws/src/darkstore_bringup/launch/darkstore.launch.py'
    tree = ast.parse(path.read_text())
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)
             and getattr(n.func, 'id', '') in ('DeclareLaunchArgument', 'Node', 'LifecycleNode')]
    args = [c for c in calls if c.func.id == 'DeclareLaunchArgument']
    names = {ast.unparse(a.args[0]).strip("'") for a in args}
    assert names >= {'namespace', 'params_file', 'policy', 'planner', 'use_sim_time',
                     'publish_clock'}
    # every node takes its launch overrides (sim time reaches all of them)
    for c in calls:
        if c.func.id in ('Node', 'LifecycleNode'):
            given = next(ast.unparse(k.value) for k in c.keywords if k.arg == 'parameters')
            assert 'over.get(' in given, given
    # the fleet sim's planner options: one argument per option, named as its parameter
    assert 'opt.parameter' in names and 'for opt in PLANNER_OPTIONS' in path.read_text()

    def documented(expr: ast.AST) -> bool:
        if isinstance(expr, ast.JoinedStr):   # an f-string: its own words and the option's
            return any(isinstance(v, ast.Constant) and v.value.strip() for v in expr.values)
        return isinstance(expr, ast.Constant) and bool(expr.value)

    for a in args:
        assert any(k.arg == 'description' and documented(k.value) for k in a.keywords), \
            ast.unparse(a.args[0])
    nodes = {next(k.value.value for k in c.keywords if k.arg == 'executable')
             for c in calls if c.func.id in ('Node', 'LifecycleNode')}
    assert nodes == {'slotting_node', 'sim_node', 'picker_node', 'recorder_node',
                     'lifecycle_manager', 'fleet_sim_node', 'fleet_dispatcher_node'}
    for pkg in PY_PACKAGES:
        for name in console_scripts(pkg):
            if name in nodes:
                assert (INSTALL / pkg / 'lib' / pkg / name).is_file()


def test_the_rviz_view_subscribes_with_the_qos_each_publisher_offers():
    """RViz2's default (volatile, reliable) misses the latched map and the best-effort poses."""
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    import yaml

    from darkstore_sim.qos import TOPICS

    view = yaml.safe_load((ROOT / 'ros2_ws' / 'src' / BRINGUP / 'rviz' / 'darkstore.rviz')
                          .read_text())
    manager = view['Visualization Manager']
    assert manager['Global Options']['Fixed Frame'] == 'map'   # the sim node's frame_id
    seen = {}
    for display in manager['Displays']:
        topic = display.get('Topic')
        if not topic:
            continue
        name = topic['Value'].lstrip('/')
        _, qos = TOPICS[name]
        latched = qos.durability == DurabilityPolicy.TRANSIENT_LOCAL
        best_effort = qos.reliability == ReliabilityPolicy.BEST_EFFORT
        assert topic['Durability Policy'] == ('Transient Local' if latched else 'Volatile')
        assert topic['Reliability Policy'] == ('Best Effort' if best_effort else 'Reliable')
        seen[name] = display['Class']
    assert seen == {'map': 'rviz_default_plugins/Map',
                    'markers': 'rviz_default_plugins/MarkerArray',
                    'pose': 'rviz_default_plugins/Pose', 'path': 'rviz_default_plugins/Path'}
