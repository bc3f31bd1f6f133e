# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""``darkstore console``: the web console (and Foxglove server) of a running graph.

Runs the ``console_node`` of ``darkstore_console`` in this process, with the
options as its parameters; ``--create-token ROLE`` adds an access token to the
token file (stored hashed), prints it once, and exits.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

from darkstore_console.auth import default_state_dir, ROLES, TokenStore


def console_main(argv: list[str]) -> int:
    """``darkstore console [--host H] [--port P] ... | --create-token ROLE``."""
    parser = argparse.ArgumentParser(
        prog='darkstore console',
        description='Serve the operator console of the running graph: the store live, the '
                    'pick-list queue, charts, operator actions by role, uploads and re-slotting, '
                    'bag replay; and a Foxglove WebSocket server. As `ros2 run '
                    'darkstore_console console_node --ros-args -p port:=8080`.')
    parser.add_argument('--host', default='127.0.0.1',
                        help='address to bind (default 127.0.0.1: this machine only)')
    parser.add_argument('--port', type=int, default=8080, help='web port (0 = any free port)')
    parser.add_argument('--foxglove-port', type=int, default=8765,
                        help='Foxglove WebSocket port (-1 = none, 0 = any free port)')
    parser.add_argument('--state-dir', type=Path, default=None,
                        help='tokens, audit log, uploads (default $ROS_HOME/darkstore/console)')
    parser.add_argument('--bag-dir', type=Path, default=Path('bags'),
                        help='folder of bags offered for replay (default ./bags)')
    parser.add_argument('--rate', type=float, default=20.0,
                        help='most state updates per second per page (default 20)')
    parser.add_argument('--max-upload-mb', type=float, default=200.0,
                        help='largest accepted upload in MB (default 200)')
    parser.add_argument('--namespace', default='', help='namespace of the graph to serve')
    parser.add_argument('--create-token', choices=ROLES, metavar='ROLE',
                        help='create an access token for ROLE (viewer | operator | admin), '
                             'print it and exit')
    parser.add_argument('--label', default='',
                        help='who the new token belongs to (shown in the audit log)')
    ns = parser.parse_args(argv)
    state_dir = (ns.state_dir or default_state_dir()).resolve()
    if ns.create_token:
        store = TokenStore(state_dir / 'tokens.json')
        try:
            token = store.create(ns.create_token, ns.label)
        except ValueError as exc:
            sys.stderr.write(f'darkstore console: {exc}\n')
            return 2
        print(token)
        sys.stderr.write(f'darkstore console: {ns.create_token} token created in {store.path} '
                         f'(only its hash is kept; open http://{ns.host}:{ns.port}/#token=<token>)'
                         '\n')
        return 0
    from darkstore_console.console_node import main

    ros_args = ['--ros-args', '-p', f'host:={ns.host}', '-p', f'port:={ns.port}',
                '-p', f'foxglove_port:={ns.foxglove_port}', '-p', f'state_dir:={state_dir}',
                '-p', f'bag_dir:={ns.bag_dir.resolve()}', '-p', f'rate:={float(ns.rate)}',
                '-p', f'max_upload_mb:={float(ns.max_upload_mb)}']
    if ns.namespace:
        ros_args += ['-r', f'__ns:=/{ns.namespace.strip("/")}']
    main(ros_args)
    return 0
