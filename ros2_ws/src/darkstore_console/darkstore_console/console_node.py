# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""The console node: the web console and the Foxglove server, fed by what the graph publishes.

The node subscribes raw (CDR bytes) to every darkstore topic in its namespace and below, and
the absolute ones (discovered every ``discovery_period`` seconds, with the recorder's rule:
another store's graph in a sibling namespace of the domain is not shown): the bytes
go to the Foxglove server unchanged, and ``layout``, ``robot_state``,
``fleet_state``, ``pick_list_status`` and ``diagnostics`` are decoded and handed
to the web server's asyncio loop with ``loop.call_soon_threadsafe``. The rclpy
executor spins in a thread; aiohttp runs on the main thread's loop.

Messages are handed over in batches: the executor thread appends to an inbox
and schedules one drain on the loop when none is pending, so at 900 messages a
second the loop wakes once per batch, not once per message.

Operator actions go through the graph's interfaces only: a pick-list is a goal
of the picker's ``execute_pick_list`` action (``darkstore_msgs/action/ExecutePickList``:
its feedback and result are shown in the pick-list's row) or, when no action
server is there (the fleet dispatcher takes pick-lists on the topic only), a
message on ``pick_list``; ``cancel_pick_list`` (``darkstore_msgs/srv/CancelPickList``),
``set_robot_paused`` (``darkstore_msgs/srv/SetRobotPaused``) and the slotting
node's ``compute_layout`` action (``darkstore_msgs/action/ComputeLayout``, whose
feedback is the progress shown on the page) or, without it, its ``recompute_layout``
service (``darkstore_msgs/srv/RecomputeLayout``). A service nobody offers is
answered 503 with the reason.
"""

from __future__ import annotations

import asyncio
import importlib
from pathlib import Path
import signal
import threading
import time
from typing import Any, Callable

from aiohttp import web
from darkstore_msgs.action import ComputeLayout, ExecutePickList
from darkstore_msgs.msg import PickList
from darkstore_msgs.srv import CancelPickList, RecomputeLayout, SetRobotPaused
import rclpy
from rclpy.action import ActionClient
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions

from darkstore_console.actions import BackendError, Feedback, Submission
from darkstore_console.auth import default_state_dir
from darkstore_console.replay import KINDS
from darkstore_console.server import ConsoleServer, ServerConfig
from darkstore_console.state import status_view
from darkstore_sim.params import live, read_only
from darkstore_sim.qos import COMMANDS, in_namespace, LATCHED, TOPICS

KNOWN = {**{k: v for k, v in TOPICS.items() if k not in ('/clock', 'e_stop')},
         'fleet_state': ('darkstore_msgs/msg/FleetState', COMMANDS)}
"""Topics the console subscribes to at once (relative, or absolute as ``/diagnostics``)."""
WATCHED = {name.rsplit('/', 1)[-1]: entry for name, entry in KNOWN.items()}
"""The same by base name: found by discovery in the console's namespaces, with type and QoS."""

LIVE_DEPTH = 10
"""Reader queue of the high-rate topics: the console wants the newest sample, never a
backlog (a slow console skips samples; the state model counts moves from counters)."""


def message_class(msgtype: str) -> Any:
    """Import the Python class of ``pkg/msg/Type``."""
    pkg, kind, name = msgtype.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


def web_dir() -> Path:
    """Return the folder of the page assets (``share/darkstore_console/web``), resolved.

    A ``--symlink-install`` share folder holds links to the sources; the static
    file server follows no link, so the folder the links point into is served.
    """
    try:
        from ament_index_python.packages import get_package_share_directory

        path = Path(get_package_share_directory('darkstore_console')) / 'web'
    except (ImportError, LookupError, OSError):
        path = Path(__file__).resolve().parents[1] / 'web'
    if not (path / 'index.html').is_file():
        path = Path(__file__).resolve().parents[1] / 'web'
    return (path / 'index.html').resolve().parent


GOAL_ANSWER_S = 5.0
"""Seconds to wait for the action server to accept or refuse a pick-list goal."""


class ConsoleNode(Node):
    """Subscriptions, service clients and the bridge to the web server's loop."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('console_node', **kwargs)
        p = self.declare_parameter
        p('host', '127.0.0.1', read_only(
            'address the web console binds to (127.0.0.1: this machine only)'))
        p('port', 8080, read_only('web console port; 0 = any free port', int_range=(0, 65535)))
        p('foxglove_port', 8765, read_only(
            'Foxglove WebSocket server port; -1 = no Foxglove server, 0 = any',
            int_range=(-1, 65535)))
        p('state_dir', '', read_only(
            "tokens, audit log and uploads; '' = $ROS_HOME/darkstore/console"))
        p('bag_dir', 'bags', read_only('folder of bags offered for replay'))
        p('rate', 20.0, read_only('most state updates per second per page'))
        p('max_upload_mb', 200.0, read_only('largest upload (MB)'))
        p('discovery_period', 1.0, read_only('seconds between scans'))
        p('service_timeout', 5.0, live(
            'seconds to wait for cancel_pick_list / set_robot_paused (read at each call)'))
        p('reslot_timeout', 600.0, live(
            'seconds to wait for a re-slot (read at each call)'))
        p('pick_list_timeout', 3600.0, live(
            'seconds to wait for the result of an execute_pick_list goal (read at each call)'))
        v = self.get_parameter
        state_dir = Path(v('state_dir').value or default_state_dir())
        self.config = ServerConfig(
            state_dir=state_dir, bag_dir=Path(v('bag_dir').value).resolve(), web_dir=web_dir(),
            rate=float(v('rate').value),
            max_upload_bytes=int(float(v('max_upload_mb').value) * 1024 * 1024))
        self.loop: asyncio.AbstractEventLoop | None = None
        self.server: ConsoleServer | None = None
        self.bridge = None
        fox_port = int(v('foxglove_port').value)
        if fox_port >= 0:
            from darkstore_console.foxglove_bridge import FoxgloveBridge

            self.bridge = FoxgloveBridge(str(v('host').value), fox_port)
            self.get_logger().info(f'Foxglove server on ws://{v("host").value}:'
                                   f'{self.bridge.port}')
        self.subs: dict[str, Any] = {}
        self.pick_pub = self.create_publisher(PickList, 'pick_list', COMMANDS)
        self.cancel_client = self.create_client(CancelPickList, 'cancel_pick_list')
        self.pause_client = self.create_client(SetRobotPaused, 'set_robot_paused')
        self.robot_pause_clients: dict[str, Any] = {}
        self.recompute_client = self.create_client(RecomputeLayout, 'recompute_layout')
        self.compute_action = ActionClient(self, ComputeLayout, 'compute_layout')
        self.execute_action = ActionClient(self, ExecutePickList, 'execute_pick_list')
        self._inbox: list[tuple[str, Any, float]] = []
        self._inbox_lock = threading.Lock()
        self._drain_pending = False

    # ------------------------------------------------------- subscribing
    def start(self, loop: asyncio.AbstractEventLoop, server: ConsoleServer) -> None:
        """Hand messages to ``server`` on ``loop`` from now on; begin discovery."""
        self.loop, self.server = loop, server
        for name, (msgtype, _) in KNOWN.items():
            self.subscribe(self.resolve_topic_name(name), msgtype)
        self.discover()
        self.create_timer(float(self.get_parameter('discovery_period').value), self.discover)

    def discover(self) -> None:
        """Subscribe to darkstore topics that appeared in this store's namespaces.

        The console's namespace and below, and the absolute topics
        (:func:`darkstore_sim.qos.in_namespace`, the recorder's rule): another store's graph in
        a sibling namespace of the same domain is not shown (its robots would merge with this
        store's by name). At the root it watches every namespace.
        """
        for topic, types in self.get_topic_names_and_types():
            base = topic.rsplit('/', 1)[-1]
            if topic in self.subs or not types or base not in WATCHED:
                continue
            if not in_namespace(topic, self.get_namespace()):
                continue
            if types[0] == WATCHED[base][0]:
                self.subscribe(topic, types[0])

    def subscribe(self, topic: str, msgtype: str) -> None:
        """Subscribe raw to ``topic``."""
        if topic in self.subs:
            return
        base = topic.rsplit('/', 1)[-1]
        profile = WATCHED[base][1]
        if profile is COMMANDS:  # deep for lossless commands; the console wants the newest
            profile = QoSProfile(depth=LIVE_DEPTH, history=COMMANDS.history,
                                 reliability=COMMANDS.reliability,
                                 durability=COMMANDS.durability)
        cls = message_class(msgtype)
        if self.bridge is not None:
            try:
                self.bridge.add_topic(topic, msgtype, latched=profile is LATCHED)
            except ValueError as exc:
                self.get_logger().warning(f'Foxglove: {exc}')
        decode = cls if base in KINDS else None
        self.subs[topic] = self.create_subscription(
            cls, topic, lambda data, t=topic, c=decode: self.on_raw(t, c, data), profile,
            raw=True)

    def on_raw(self, topic: str, cls: Any, data: bytes) -> None:
        """One message: to Foxglove as it is; to the page decoded."""
        now = time.time()
        if self.bridge is not None:
            self.bridge.log(topic, data, time.time_ns())
        if cls is None or self.loop is None or self.server is None:
            return
        msg = deserialize_message(data, cls)
        with self._inbox_lock:
            self._inbox.append((topic, msg, now))
            if self._drain_pending:
                return
            self._drain_pending = True
        try:
            self.loop.call_soon_threadsafe(self._drain)
        except RuntimeError:
            pass  # the loop is closed: shutting down

    def _drain(self) -> None:
        """On the loop: fold in every message received since the last drain."""
        with self._inbox_lock:
            batch, self._inbox = self._inbox, []
            self._drain_pending = False
        self.server.ingest_batch(batch)

    # --------------------------------------------------- the Backend API
    async def submit(self, pick_list: dict[str, Any], feedback: Feedback) -> Submission:
        """Send a pick-list as an ``execute_pick_list`` goal, else publish it on ``pick_list``."""
        msg = PickList(id=pick_list['id'], robot_id=pick_list['robot_id'],
                       skus=pick_list['skus'], quantities=pick_list['quantities'],
                       priority=pick_list['priority'])
        msg.header.stamp = self.get_clock().now().to_msg()
        action = self.resolve_topic_name('execute_pick_list')
        if self.execute_action.server_is_ready():
            loop = asyncio.get_running_loop()

            def on_feedback(m: Any) -> None:
                fb = m.feedback
                loop.call_soon_threadsafe(feedback, {
                    'robot_id': str(fb.robot_id), 'picks_done': int(fb.picks_done),
                    'picks_total': int(fb.picks_total), 'steps': int(fb.steps),
                    'row': int(fb.row), 'col': int(fb.col)})

            try:
                handle = await asyncio.wait_for(self._bridge(self.execute_action.send_goal_async(
                    ExecutePickList.Goal(pick_list=msg), feedback_callback=on_feedback)),
                    GOAL_ANSWER_S)
            except asyncio.TimeoutError:
                # DDS can deliver the goal while its answer is lost (the server's reply
                # writer not yet matched to this client); the pick-list runs all the same
                # and its row follows pick_list_status. Re-sending would duplicate it.
                self.get_logger().warning(f'no answer to the {action} goal {msg.id!r} in '
                                          f'{GOAL_ANSWER_S:.0f} s; following its status topic')
                return Submission(f'goal sent to the {action} action, no answer in '
                                  f'{GOAL_ANSWER_S:.0f} s: the row follows pick_list_status',
                                  'execute_pick_list', None)
            if not handle.accepted:
                raise BackendError(409, f'the picker refused the {action} goal')
            return Submission(f'goal accepted by the {action} action', 'execute_pick_list',
                              self._goal_result(handle))
        readers = self.pick_pub.get_subscription_count()
        if readers == 0:
            raise BackendError(503, f'nobody offers the {action} action nor subscribes to '
                                    'pick_list (is the picker or the fleet dispatcher running?)')
        self.pick_pub.publish(msg)
        return Submission(f'published on {self.resolve_topic_name("pick_list")} ({readers} '
                          f'readers; no {action} action: a fleet takes pick-lists on the topic)',
                          'pick_list')

    async def _goal_result(self, handle: Any) -> dict[str, Any]:
        """Wait for a pick-list goal's result; return its final status as the page shows it."""
        timeout = float(self.get_parameter('pick_list_timeout').value)
        try:
            res = await asyncio.wait_for(self._bridge(handle.get_result_async()), timeout)
        except asyncio.TimeoutError:
            raise BackendError(504, f'execute_pick_list gave no result in {timeout:.0f} s'
                               ) from None
        return status_view(res.result.status)

    @staticmethod
    def _bridge(future: Any) -> asyncio.Future:
        """Return an asyncio future of this loop settled when the rclpy ``future`` is."""
        loop = asyncio.get_running_loop()
        done: asyncio.Future = loop.create_future()

        def settle() -> None:
            if done.done():
                return
            if future.exception() is not None:
                done.set_exception(future.exception())
            else:
                done.set_result(future.result())

        future.add_done_callback(lambda _: loop.call_soon_threadsafe(settle))
        return done

    async def _call(self, client: Any, request: Any, timeout: float) -> Any:
        if not client.service_is_ready():
            raise BackendError(503, f'the picker offers no {client.srv_name} service'
                               if 'recompute' not in client.srv_name else
                               f'the slotting node offers no {client.srv_name} service')
        future = client.call_async(request)
        try:
            return await asyncio.wait_for(self._bridge(future), timeout)
        except asyncio.TimeoutError:
            client.remove_pending_request(future)
            raise BackendError(504, f'{client.srv_name} did not answer in {timeout:.0f} s'
                               ) from None

    async def cancel(self, pick_list_id: str) -> dict[str, Any]:
        """Call ``cancel_pick_list``."""
        res = await self._call(self.cancel_client, CancelPickList.Request(
            pick_list_id=pick_list_id), float(self.get_parameter('service_timeout').value))
        return {'success': bool(res.success), 'message': str(res.message)}

    def pause_client_for(self, robot_id: str) -> Any:
        """Return the ``set_robot_paused`` client for a robot.

        A robot whose ``robot_state`` comes from a namespace with its own picker
        (``/<ns>/set_robot_paused`` offered) is paused there; any other robot through
        the console's own namespace, with its name in the request.
        """
        view = self.server.state.robots.get(robot_id) if self.server else None
        ns = view.topic.rsplit('/', 1)[0] if view is not None else ''
        name = f'{ns}/set_robot_paused'
        if not ns or name == self.pause_client.srv_name:
            return self.pause_client
        if name not in {n for n, _ in self.get_service_names_and_types()}:
            return self.pause_client
        if name not in self.robot_pause_clients:
            self.robot_pause_clients[name] = self.create_client(SetRobotPaused, name)
        return self.robot_pause_clients[name]

    async def pause(self, robot_id: str, paused: bool) -> dict[str, Any]:
        """Call ``set_robot_paused`` (the robot's own picker's, when it has one)."""
        client = self.pause_client_for(robot_id)
        res = await self._call(client, SetRobotPaused.Request(
            robot_id=robot_id, paused=paused), float(self.get_parameter('service_timeout').value))
        return {'success': bool(res.success), 'message': str(res.message)}

    async def recompute(self, data_dir: str, fmt: str, n_skus: int,
                        progress: Callable[[str, float, float], None] | None = None
                        ) -> dict[str, Any]:
        """Slot again: the ``compute_layout`` action (with progress), else ``recompute_layout``."""
        timeout = float(self.get_parameter('reslot_timeout').value)
        if not self.compute_action.server_is_ready():
            res = await self._call(self.recompute_client, RecomputeLayout.Request(
                data_dir=data_dir, format=fmt, n_skus=n_skus), timeout)
        else:
            loop = asyncio.get_running_loop()

            def feedback(msg: Any) -> None:
                fb = msg.feedback
                if progress is not None:
                    loop.call_soon_threadsafe(progress, str(fb.stage), float(fb.progress),
                                              float(fb.best_objective))

            goal = ComputeLayout.Goal(data_dir=data_dir, format=fmt, n_skus=n_skus)
            handle = await self._bridge(self.compute_action.send_goal_async(
                goal, feedback_callback=feedback))
            if not handle.accepted:
                raise BackendError(409, 'the slotting node refused the compute_layout goal')
            try:
                res = (await asyncio.wait_for(self._bridge(handle.get_result_async()),
                                              timeout)).result
            except asyncio.TimeoutError:
                handle.cancel_goal_async()
                raise BackendError(504, f'compute_layout did not finish in {timeout:.0f} s'
                                   ) from None
        return {'success': bool(res.success), 'message': str(res.message),
                'layout_hash': str(res.layout_hash), 'objective': float(res.objective),
                'gap': float(res.gap)}

    def close(self) -> None:
        """Stop the Foxglove server."""
        if self.bridge is not None:
            self.bridge.stop()


async def serve(node: ConsoleNode, stop: asyncio.Event) -> None:
    """Run the web server until ``stop`` is set."""
    loop = asyncio.get_running_loop()
    server = ConsoleServer(node.config, node)
    node.start(loop, server)
    runner = web.AppRunner(server.app(), access_log=None)
    await runner.setup()
    host = str(node.get_parameter('host').value)
    site = web.TCPSite(runner, host, int(node.get_parameter('port').value))
    await site.start()
    port = site._server.sockets[0].getsockname()[1]  # the real port when 0 was asked
    node.get_logger().info(f'console on http://{host}:{port}/ ({len(server.tokens)} tokens in '
                           f'{server.tokens.path}; bags from {node.config.bag_dir})')
    if not len(server.tokens):
        node.get_logger().warning('no token exists yet: create one with '
                                  '`darkstore console --create-token admin`')
    try:
        await stop.wait()
    finally:
        await runner.cleanup()


def _spin(executor: SingleThreadedExecutor) -> None:
    try:
        executor.spin()
    except (ExternalShutdownException, KeyboardInterrupt):
        pass


def main(args: list[str] | None = None) -> None:
    """Serve the console until SIGINT/SIGTERM."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    executor = SingleThreadedExecutor()
    loop = asyncio.new_event_loop()
    thread = threading.Thread(target=_spin, args=(executor,), daemon=True)
    try:
        node = ConsoleNode()
        executor.add_node(node)
        stop = asyncio.Event()
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(sig, stop.set)
        thread.start()
        loop.run_until_complete(serve(node, stop))
    except KeyboardInterrupt:
        pass
    finally:
        if node is not None:
            node.close()
        executor.shutdown()
        thread.join(timeout=2)
        if node is not None:
            node.destroy_node()
        loop.close()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
