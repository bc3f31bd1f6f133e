# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""How every darkstore node lives and ends: one ``main`` body for all of them.

A signal must never kill a node in the middle of a callback, nor shut the
context down under it (rclpy's own handlers do both: a publish after SIGINT
raised ``RCLError: publisher's context is invalid`` and the sim died with exit
code 1). So :func:`run_node` installs its own handlers for SIGINT, SIGTERM and
SIGHUP (whatever the process inherited: a node started from a non-interactive
shell inherits SIGINT *ignored*). A signal only sets a flag; the spin loop
checks it between callbacks, so the callback in progress always finishes.
Then ``on_stop(node)`` runs with the context still up (the picker reports its
open pick-lists, the recorder drains and closes its bag; both may keep
spinning through :func:`spin_for` / :func:`spin_until`), the node is
destroyed and the context shut down. A second signal during ``on_stop`` asks
it to hurry (:func:`stop_requested` counts them).
"""

from __future__ import annotations

import signal
import threading
import time
import traceback
from typing import Callable, TypeVar

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

N = TypeVar('N', bound=Node)
RCLError = rclpy_implementation.RCLError

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
"""Signals that end a node cleanly."""

_signals = {'count': 0}
_stop = threading.Event()
_exit_reason: list[str] = []  # set when the node cannot run (autostart configure failed)


def _on_signal(signum: int, frame: object) -> None:
    _signals['count'] += 1
    _stop.set()


def stop_requested() -> int:
    """Return how many stop signals this process has received (0 = keep running)."""
    return _signals['count']


def end_node(reason: str = '') -> None:
    """Ask :func:`run_node` to stop after the callback in progress, as a signal would.

    With a ``reason`` (the node cannot do its job) the process then exits with it
    (status 1) once the node is cleaned up.
    """
    if reason:
        _exit_reason.append(reason)
    _stop.set()


def install_stop_handlers() -> None:
    """Make SIGINT, SIGTERM and SIGHUP set the stop flag (also when inherited as ignored)."""
    for sig in STOP_SIGNALS:
        signal.signal(sig, _on_signal)


def spin_until(node: Node, predicate: Callable[[], bool], timeout: float,
               hurry_after: int = 0) -> bool:
    """Spin ``node``'s executor until ``predicate()`` holds or ``timeout`` seconds pass.

    With ``hurry_after = k > 0`` it also returns once more than ``k`` stop
    signals arrived (a second Ctrl-C). Returns the predicate's last value.
    """
    executor = node.executor
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        if hurry_after and stop_requested() > hurry_after:
            break
        if executor is None or not node.context.ok():
            time.sleep(0.05)
        else:
            executor.spin_once(timeout_sec=0.05)
    return predicate()


def spin_for(node: Node, seconds: float) -> None:
    """Keep serving ``node``'s callbacks for ``seconds`` (e.g. to let DDS deliver)."""
    spin_until(node, lambda: False, seconds)


def declare_autostart(node, callback_group=None, exit_on_failure: bool = False) -> None:
    """Give a managed node the ``autostart`` parameter: configure and activate itself.

    True (the default, for ``ros2 run``): the node goes unconfigured -> inactive ->
    active at start. False: it waits for a lifecycle manager (the bring-up's).
    ``exit_on_failure``: a failed autostart configure ends the process (through
    :func:`run_node`, exit status 1, whatever the executor) with the node's
    ``configure_error`` (a bad parameter it cannot serve without), instead of leaving
    it unconfigured.
    """
    from rclpy.lifecycle import TransitionCallbackReturn

    from darkstore_sim.params import read_only

    node.declare_parameter('autostart', True, read_only(
        'configure and activate at start; false leaves it to a lifecycle manager'))
    if not node.get_parameter('autostart').value:
        return

    def start() -> None:
        node.destroy_timer(timer)
        if node.trigger_configure() == TransitionCallbackReturn.SUCCESS:
            node.trigger_activate()
        elif exit_on_failure:  # run_node stops, cleans up, then exits with this reason
            end_node(f'{node.get_name()}: '
                     f'{getattr(node, "configure_error", "") or "configure failed"}')

    timer = node.create_timer(0.0, start, callback_group=callback_group)


def run_node(factory: Callable[[], N], args: list[str] | None = None,
             on_stop: Callable[[N], None] | None = None,
             executor: Callable[[], Executor] = SingleThreadedExecutor) -> None:
    """Build the node, spin it until a stop signal, run ``on_stop``, then clean up.

    An exception from a callback (a service, a timer, a subscription) is logged with its
    traceback and the node spins on: one bad request must not kill a node that holds the
    store's state (the callbacks themselves refuse bad input with a reason; this is the
    net under them). ``executor`` builds the executor once rclpy is initialised (default
    single-threaded); nodes with long work pass a multi-threaded one.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    install_stop_handlers()
    executor = executor()
    node = None
    try:
        node = factory()
        executor.add_node(node)
        while not _stop.is_set() and rclpy.ok():
            try:
                executor.spin_once(timeout_sec=0.1)
            except RCLError as exc:  # e.g. `ros2 lifecycle set` of a transition not allowed
                node.get_logger().error(f'request refused: {exc}')
            except ExternalShutdownException:
                raise
            except Exception:  # noqa: BLE001 - one failed callback must not take the node down
                node.get_logger().error('a callback failed; the node goes on:\n'
                                        + traceback.format_exc().rstrip())
        if on_stop is not None and rclpy.ok():
            on_stop(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown()
    if _exit_reason:
        raise SystemExit(_exit_reason[0])
