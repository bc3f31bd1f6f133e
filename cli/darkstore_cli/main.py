# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""``darkstore``: one command line for the project's jobs and for what ``ros2`` cannot do here.

Usable as ``.venv/bin/darkstore`` with no sourcing: before a subcommand that
needs ROS runs, the command re-executes itself in a shell that sourced the
workspace (``ros2_ws/install/setup.bash``), so rclpy, ``darkstore_msgs`` and the
nodes import. Each subcommand is a function ``name_main(argv) -> int`` in the
package that owns it; this module only dispatches.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path
import shlex
import subprocess
import sys
import warnings

ROOT = Path(__file__).resolve().parents[2]
"""The repository checkout this command was installed from."""

WS = ROOT / 'ros2_ws'
ENV_MARK = 'DARKSTORE_ROS_ENV'

# name -> (module, function, one-line help). Kept sorted by name.
COMMANDS: dict[str, tuple[str, str, str]] = {
    'bag': ('darkstore_cli.bag', 'bag_main',
            'bag info | report | repair | play: inspect, analyse, repair and replay runs'),
    'console': ('darkstore_cli.console', 'console_main',
                'the web console (live store, queue, charts, roles, replay) and Foxglove'),
    'demo': ('darkstore_cli.demo', 'demo_main',
             'the main job: generate, slot, bring up the graph, stream, record, report'),
    'eval': ('training.evaluate', 'eval_main',
             'evaluate policies (ppo, paper, routers) on held-out pick-lists'),
    'launch': ('darkstore_cli.graph', 'launch_main',
               'bring up slotting, sim, picker and recorder (as ros2 launch would)'),
    'pick': ('darkstore_cli.graph', 'pick_main',
             'publish a pick-list and wait for its final status'),
    'run': ('darkstore_cli.ros', 'run_main',
            'start one node as `ros2 run PKG EXECUTABLE [--ros-args ...]` would'),
    'slot': ('darkstore_slotting.cli', 'slot_main',
             'mine a transaction log and write layout.json (ABC, Apriori, route search)'),
    'test': ('darkstore_cli.ros', 'test_main',
             'run the test suite (pytest) in the ROS environment'),
    'train': ('training.train', 'train_main',
              'train a PPO picking policy from a YAML config'),
}


def _usage() -> str:
    width = max(len(n) for n in COMMANDS)
    lines = ['usage: darkstore COMMAND [ARGS ...]', '', 'commands:']
    lines += [f'  {name:<{width}}  {info[2]}' for name, info in sorted(COMMANDS.items())]
    lines += ['', "Run 'darkstore COMMAND --help' for a command's options."]
    return '\n'.join(lines)


def ros_environment_ready() -> bool:
    """Return whether this process already runs in the sourced workspace environment."""
    return os.environ.get(ENV_MARK) == str(ROOT)


def reexec_in_ros_environment(argv: list[str]) -> None:
    """Replace this process by itself in a shell that sourced the workspace."""
    setup = WS / 'install' / 'setup.bash'
    if not setup.is_file():
        sys.stderr.write(f'darkstore: the workspace is not built ({setup} is missing); '
                         f'run `make setup` in {ROOT}\n')
        raise SystemExit(2)
    venv = Path(sys.prefix)
    script = ''
    system_ros = Path('/opt/ros/jazzy/setup.bash')
    if (venv / 'local_setup.bash').is_file():
        script += f'source {shlex.quote(str(venv / "local_setup.bash"))}; '
    elif system_ros.is_file():
        script += f'source {system_ros}; '
    script += f'source {shlex.quote(str(setup))}; exec "$@"'
    env = dict(os.environ, **{ENV_MARK: str(ROOT)})
    cmd = ['bash', '-c', script, 'darkstore', sys.executable, '-m', 'darkstore_cli', *argv]
    os.execvpe('bash', cmd, env)


def main(argv: list[str] | None = None) -> int:
    """Dispatch ``darkstore COMMAND ...``."""
    argv = list(sys.argv[1:] if argv is None else argv)
    # rosidl's parser imports lark-parser, which imports sre_parse: not the user's concern.
    warnings.filterwarnings('ignore', category=DeprecationWarning, module='lark')
    if not argv or argv[0] in ('-h', '--help', 'help'):
        print(_usage())
        return 0
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        sys.stderr.write(f'darkstore: unknown command {name!r}\n\n{_usage()}\n')
        return 2
    if not ros_environment_ready():
        reexec_in_ros_environment(argv)
    module, func, _ = COMMANDS[name]
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))  # training/ lives at the repository root
    try:
        handler = getattr(importlib.import_module(module), func)
    except ImportError as exc:
        sys.stderr.write(f'darkstore {name}: cannot import {module} ({exc}); '
                         'is the workspace built (`make setup`)?\n')
        return 2
    try:
        return int(handler(rest) or 0)
    except KeyboardInterrupt:
        return 130
    except subprocess.CalledProcessError as exc:
        return exc.returncode or 1
