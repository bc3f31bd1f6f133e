# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""``darkstore launch`` and ``darkstore pick``: bring-up and a pick-list from the terminal.

:class:`Graph` starts the same nodes as ``darkstore.launch.py`` with the same
parameter file (``share/darkstore_bringup/config/darkstore.yaml``), each node a
process in its own process group, and stops them in an order that lets the
recorder see the last statuses (picker, sim, slotting, then recorder).

Nodes never outlive their launcher: ``darkstore launch`` stops them on SIGINT,
SIGTERM and SIGHUP whatever dispositions it inherited (a launcher started in
the background of a non-interactive shell inherits SIGINT ignored), and every
node is started with the parent-death signal set (Linux ``PR_SET_PDEATHSIG``),
so even a launcher killed with SIGKILL takes its nodes with it (each then
stops cleanly on its SIGTERM).
"""

from __future__ import annotations

import argparse
import ctypes
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from darkstore_cli.ros import executable_path

NODES = (('darkstore_bag', 'recorder_node'), ('darkstore_sim', 'lifecycle_manager'),
         ('darkstore_slotting', 'slotting_node'), ('darkstore_sim', 'sim_node'),
         ('darkstore_picker', 'picker_node'))
"""Start order: the recorder first, so it sees every message; the lifecycle manager
configures and activates slotting, sim and picker (``autostart: false`` in the file)."""

FLEET_NODES = (('darkstore_bag', 'recorder_node'), ('darkstore_sim', 'lifecycle_manager'),
               ('darkstore_slotting', 'slotting_node'), ('darkstore_sim', 'fleet_sim_node'),
               ('darkstore_picker', 'fleet_dispatcher_node'))
"""With ``robots > 1``: the fleet sim (fleet twin and traffic planner, a namespace per
robot) and the fleet dispatcher (allocation, statuses) instead of sim and picker."""


_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    """In the child before exec: get SIGTERM when the launcher dies (Linux)."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM))
    except (OSError, AttributeError):  # not Linux: the launcher's handlers still stop nodes
        pass


def _raise_interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def install_launcher_signals() -> None:
    """Turn SIGINT, SIGTERM and SIGHUP into KeyboardInterrupt, even if inherited as ignored."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _raise_interrupt)


def default_params_file() -> Path:
    """Return the bring-up parameter file installed with darkstore_picker."""
    from ament_index_python.packages import get_package_share_directory

    return Path(get_package_share_directory('darkstore_bringup')) / 'config' / 'darkstore.yaml'


class Graph:
    """The darkstore node processes of one bring-up."""

    def __init__(self, params_file: Path | None = None, namespace: str = '',
                 overrides: dict[str, dict[str, object]] | None = None, record: bool = True,
                 log_dir: Path | None = None, env: dict[str, str] | None = None,
                 robots: int = 1) -> None:
        self.params_file = Path(params_file or default_params_file())
        if not self.params_file.is_file():
            raise FileNotFoundError(f'parameter file not found: {self.params_file}')
        if int(robots) < 1:
            raise ValueError(f'robots must be >= 1, got {robots}')
        self.namespace = namespace
        self.robots = int(robots)
        self.overrides = {k: dict(v) for k, v in (overrides or {}).items()}
        nodes = NODES
        if self.robots > 1:
            nodes = FLEET_NODES
            for name in ('fleet_sim_node', 'fleet_dispatcher_node'):
                self.overrides.setdefault(name, {})['robot_count'] = self.robots
            self.overrides.setdefault('lifecycle_manager', {})['node_names'] = \
                '[slotting_node, fleet_sim_node]'
        self.ready_node = 'fleet_dispatcher_node' if self.robots > 1 else 'picker_node'
        self.nodes = [n for n in nodes if record or n[1] != 'recorder_node']
        self.log_dir = log_dir
        self.env = env
        self.procs: dict[str, subprocess.Popen] = {}
        self.bring_up_error = ''  # the lifecycle manager's report of a refused transition

    def command(self, package: str, name: str) -> list[str]:
        """Return the command line of one node, as ``ros2 run`` with ``--ros-args`` would."""
        cmd = [sys.executable, str(executable_path(package, name)), '--ros-args',
               '--params-file', str(self.params_file)]
        if self.namespace:
            cmd += ['-r', f'__ns:=/{self.namespace.strip("/")}']
        for key, value in self.overrides.get(name, {}).items():
            text = str(value).lower() if isinstance(value, bool) else str(value)
            cmd += ['-p', f'{key}:={text}']
        return cmd

    def start(self) -> None:
        """Start every node (recorder first)."""
        for package, name in self.nodes:
            out = None
            if self.log_dir is not None:
                self.log_dir.mkdir(parents=True, exist_ok=True)
                out = open(self.log_dir / f'{name}.log', 'w')  # noqa: SIM115
            self.procs[name] = subprocess.Popen(
                self.command(package, name), env=self.env, stdout=out,
                stderr=subprocess.STDOUT if out else None, start_new_session=True,
                preexec_fn=_die_with_parent)
            if name == 'recorder_node':
                time.sleep(0.5)

    def wait_ready(self, timeout: float = 60.0) -> bool:
        """Wait until the graph can take pick-lists and the recorder hears everything.

        Ready means: the picker reports on ``diagnostics`` that it holds the
        layout and has seen the twin with the same layout, and (with a recorder)
        the recorder's subscriptions to ``pick_list``, ``pick_list_status``,
        ``move`` and ``robot_state`` are discovered. It returns False at once when
        a node exits (:meth:`failed`) or the lifecycle manager reports that a node
        refused its transition (:attr:`bring_up_error`, the manager's words).
        """
        from diagnostic_msgs.msg import DiagnosticArray
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        from darkstore_sim.qos import DIAGNOSTICS, DIAGNOSTICS_TOPIC

        rec = int('recorder_node' in self.procs)
        pre = f'/{self.namespace.strip("/")}/' if self.namespace.strip('/') else '/'
        need = {'pick_list': 1 + rec, 'move': 1 + rec, 'robot_state': 1 + rec,
                'pick_list_status': rec}
        if self.robots > 1:
            need = {'pick_list': 1 + rec, 'pick_list_status': rec, 'fleet_state': 1 + rec}
        picker_ready: list[bool] = []
        self.bring_up_error = ''

        def on_diag(msg: DiagnosticArray) -> None:
            for st in msg.status:
                if st.name == f'{pre}{self.ready_node}: picker' and st.message == 'ready':
                    picker_ready.append(True)
                elif st.name == f'{pre}lifecycle_manager: lifecycle' and st.level != st.OK:
                    self.bring_up_error = st.message  # e.g. 'configure picker_node failed'

        context = rclpy.Context()
        domain = (self.env or os.environ).get('ROS_DOMAIN_ID')
        rclpy.init(context=context, **({'domain_id': int(domain)} if domain else {}))
        node = rclpy.create_node('darkstore_graph_probe', context=context)
        node.create_subscription(DiagnosticArray, DIAGNOSTICS_TOPIC, on_diag, DIAGNOSTICS)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        try:
            deadline = time.monotonic() + timeout
            while time.monotonic() < deadline:
                if self.failed() or self.bring_up_error:
                    return False
                executor.spin_once(timeout_sec=0.1)
                if picker_ready and all(node.count_subscribers(pre + t) >= n
                                        for t, n in need.items()):
                    time.sleep(0.3)  # matching follows discovery closely; give it a moment
                    return True
            return False
        finally:
            executor.shutdown()
            node.destroy_node()
            context.try_shutdown()

    def failed(self) -> list[str]:
        """Return the nodes that have exited."""
        return [n for n, p in self.procs.items() if p.poll() is not None]

    def stop(self, timeout: float = 10.0) -> dict[str, int]:
        """SIGTERM picker, sim, slotting, then the recorder; SIGKILL what hangs.

        The recorder drains while other publishers remain (``shutdown_grace``);
        once this graph's own nodes are gone, a second SIGTERM tells it that
        whatever still publishes is not ours to wait for.
        """
        codes = {}
        for name in reversed(list(self.procs)):
            if name == 'recorder_node':
                continue
            codes[name] = self._stop_one(name, timeout)
        if 'recorder_node' in self.procs:
            codes['recorder_node'] = self._stop_one('recorder_node', timeout, hurry_after=1.0)
        self.procs.clear()
        return codes

    def _stop_one(self, name: str, timeout: float, hurry_after: float | None = None) -> int:
        proc = self.procs[name]
        if proc.poll() is None:
            self._signal(proc, signal.SIGTERM)
            if hurry_after is not None:
                try:
                    proc.wait(timeout=hurry_after)
                except subprocess.TimeoutExpired:
                    self._signal(proc, signal.SIGTERM)
            try:
                proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self._signal(proc, signal.SIGKILL)
                proc.wait(timeout=5)
        return proc.returncode

    @staticmethod
    def _signal(proc: subprocess.Popen, sig: int) -> None:
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            pass


def launch_args(argv: list[str]) -> tuple[argparse.Namespace, dict[str, dict[str, object]]]:
    """Parse ``darkstore launch`` arguments; return them and the per-node parameter overrides.

    Only what is given overrides the parameter file (exit 2 with the reason for a bad value).
    """
    from darkstore_picker.fleet_policy import launch_overrides, time_overrides
    from darkstore_sim.planner_plugins import PLANNER_OPTIONS

    parser = argparse.ArgumentParser(
        prog='darkstore launch',
        description='Start slotting, sim, picker and recorder nodes as `ros2 launch '
                    'darkstore_bringup darkstore.launch.py` does, from the same parameter file.')
    parser.add_argument('--params-file', type=Path, default=None,
                        help='parameter file (default: share/darkstore_bringup/config/'
                             'darkstore.yaml)')
    parser.add_argument('--namespace', default='', help='namespace of every node')
    parser.add_argument('--policy', default=None,
                        help='picker policy (ppo, ppo_sampled, ppo_masked, dagger, '
                             'dagger_sampled, distance_rule or a router name); with '
                             '--robots > 1, ppo is the learned fleet policy (planner mappo)')
    parser.add_argument('--layout-file', default=None,
                        help='ready layout.json for the slotting node')
    parser.add_argument('--bag-path', default=None, help='bag folder for the recorder')
    parser.add_argument('--no-record', action='store_true', help='do not start the recorder')
    parser.add_argument('--robots', type=int, default=1,
                        help='robots in the store; > 1 runs the fleet sim (robot_0 ... in '
                             'their own namespaces) and the fleet dispatcher')
    parser.add_argument('--planner', default=None,
                        help='fleet planner with --robots > 1: pibt, prioritized, independent, '
                             'or mappo (the learned fleet policy)')
    parser.add_argument('--use-sim-time', action='store_true',
                        help="every node on /clock's time (sim time)")
    parser.add_argument('--publish-clock', action='store_true',
                        help='the sim node owns /clock (one robot only; its real_time_factor '
                             'from the parameter file)')
    for opt in PLANNER_OPTIONS:
        parser.add_argument(f'--{opt.parameter.replace("_", "-")}', default=None,
                            dest=opt.parameter, metavar=type(opt.default).__name__.upper(),
                            help=f'with --robots > 1, {opt.description} (default: the '
                                 'parameter file)')
    ns = parser.parse_args(argv)
    try:   # the launch file's rule (one home: darkstore_picker.fleet_policy.launch_overrides)
        overrides = launch_overrides(ns.robots, ns.policy, ns.planner,
                                     {opt.name: getattr(ns, opt.parameter)
                                      for opt in PLANNER_OPTIONS})
        names = [n for _, n in (FLEET_NODES if ns.robots > 1 else NODES)]
        for name, values in time_overrides(ns.robots, names, ns.use_sim_time,
                                           ns.publish_clock).items():
            overrides.setdefault(name, {}).update(values)
    except ValueError as exc:
        parser.error(str(exc))
    fleet = overrides.get('fleet_sim_node', {})
    if fleet.get('planner_model_path'):   # the node runs elsewhere: an absolute path
        fleet['planner_model_path'] = str(Path(str(fleet['planner_model_path'])).resolve())
    if ns.layout_file:
        overrides['slotting_node'] = {'layout_file': str(Path(ns.layout_file).resolve())}
    if ns.bag_path:
        overrides['recorder_node'] = {'bag_path': ns.bag_path}
    return ns, overrides


class _BringUpFailedError(Exception):
    """The lifecycle manager reported a refused transition: the launcher stops the graph."""


def launch_main(argv: list[str]) -> int:
    """``darkstore launch``: the graph of darkstore.launch.py, until Ctrl-C."""
    ns, overrides = launch_args(argv)
    try:
        graph = Graph(ns.params_file, ns.namespace, overrides, record=not ns.no_record,
                      robots=ns.robots)
    except (FileNotFoundError, LookupError, ValueError) as exc:
        sys.stderr.write(f'darkstore launch: {exc}\n')
        return 2
    install_launcher_signals()
    try:
        graph.start()
        if not graph.wait_ready():
            if graph.bring_up_error:  # a node refused configure/activate: nothing will serve
                sys.stderr.write(f'darkstore launch: bring-up failed: {graph.bring_up_error}; '
                                 "see that node's log; stopping\n")
                raise _BringUpFailedError
            sys.stderr.write(f'darkstore launch: graph not ready (exited: {graph.failed()})\n')
        print(f'darkstore launch: started {", ".join(graph.procs)}; Ctrl-C stops', flush=True)
        while not graph.failed():
            time.sleep(0.5)
        sys.stderr.write(f'darkstore launch: {graph.failed()} exited; stopping the rest\n')
        return_code = 1
    except KeyboardInterrupt:
        return_code = 0
    except _BringUpFailedError:
        return_code = 1
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_IGN)  # a second signal must not cut the stop short
    graph.stop()
    return return_code


def pick_main(argv: list[str]) -> int:
    """``darkstore pick SKU ...``: publish one pick-list and wait for its final status."""
    parser = argparse.ArgumentParser(
        prog='darkstore pick',
        description='Publish a darkstore_msgs/msg/PickList on pick_list and print its statuses '
                    'until the final one (like `ros2 topic pub --once pick_list '
                    'darkstore_msgs/msg/PickList "{id: a, skus: [1, 2]}"` and `ros2 topic '
                    'echo pick_list_status`). Exit 0 when COMPLETED.')
    parser.add_argument('skus', nargs='+', type=int, help='product ids to pick')
    parser.add_argument('--id', default=None, help='pick-list id (default: pick-<time>)')
    parser.add_argument('--namespace', default='', help='namespace of the picker')
    parser.add_argument('--priority', type=int, default=1, help='0 low, 1 normal, 2 high')
    parser.add_argument('--timeout', type=float, default=60.0, help='seconds to wait')
    ns = parser.parse_args(argv)
    from darkstore_cli.client import PickClient

    client = PickClient(ns.namespace)
    try:
        final = client.pick(ns.id or f'pick-{int(time.time() * 1000)}', ns.skus, ns.priority,
                            ns.timeout, echo=True)
    finally:
        client.close()
    if final is None:
        sys.stderr.write('darkstore pick: no final status in time (is the graph running?)\n')
        return 1
    return 0 if final.state == final.STATE_COMPLETED else 1
