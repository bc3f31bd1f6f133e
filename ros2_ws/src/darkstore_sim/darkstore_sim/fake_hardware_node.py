# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A stand-in for a robot driver: the twin's contract with real-world timing and faults.

It speaks exactly the hardware-in-the-loop contract of ``docs/HIL.md`` (the
topics and services of the sim node), so a picker cannot tell it from a
driver, and adds what a real robot does:

* a move takes ``move_time`` seconds (node clock) plus uniform jitter of
  ``± move_jitter``;
* with probability ``drop_rate`` a move is lost (no state comes back: the
  picker re-sends it after ``resend_after`` with the same ``seq``; a duplicate
  is never applied twice);
* with probability ``fail_rate`` the drive reports ``RESULT_FAILED`` (the robot
  did not move; the picker retries with a fresh move, then fails the pick-list
  with ``ERROR_HARDWARE``);
* ``e_stop`` (``std_msgs/Bool``, latched): while true every move is refused,
  moves in motion stop where they are, and ``robot_state.e_stop`` is true; the
  picker waits and re-sends its move on release.

Randomness comes from ``seed``, so a run is repeatable.
"""

from __future__ import annotations

import random
from typing import Any

from darkstore_msgs.msg import Move, RobotState
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Bool

from darkstore_sim.lifetime import run_node
from darkstore_sim.params import live, read_only
from darkstore_sim.qos import LATCHED
from darkstore_sim.sim_node import SimNode


class FakeHardwareNode(SimNode):
    """The sim node's interface with a robot's timing, lost commands, failures and e-stop."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare the fault parameters; ``kwargs`` go to ``LifecycleNode`` (tests)."""
        super().__init__('fake_hardware_node', **kwargs)
        p = self.declare_parameter
        p('move_time', 0.2, live('seconds a move takes', float_range=(0.0, 60.0)))
        p('move_jitter', 0.05, live('uniform jitter of a move, seconds',
                                    float_range=(0.0, 60.0)))
        p('drop_rate', 0.0, live('share of moves lost without an answer',
                                 float_range=(0.0, 1.0)))
        p('fail_rate', 0.0, live('share of moves the drive reports FAILED',
                                 float_range=(0.0, 1.0)))
        p('seed', 0, read_only('seed of the fault draws'))
        self.rng = random.Random(int(self.get_parameter('seed').value))
        self.in_motion: dict[tuple[str, int], object] = {}   # (robot, seq) -> arrival timer
        self.faults = {'dropped': 0, 'failed': 0, 'e_stop_refused': 0}
        self.create_subscription(Bool, 'e_stop', self.on_e_stop, LATCHED)

    def value(self, name: str) -> float:
        """Return a float parameter."""
        return float(self.get_parameter(name).value)

    def on_e_stop(self, msg: Bool) -> None:
        """Engage or release the emergency stop; motion in progress stops at once."""
        if bool(msg.data) == self.e_stop:
            return
        self.e_stop = bool(msg.data)
        if self.e_stop:
            for timer in self.in_motion.values():
                timer.cancel()
                self.destroy_timer(timer)
            self.in_motion.clear()
        self.get_logger().warning(f'e-stop {"ENGAGED" if self.e_stop else "released"}')
        self.publish_all_states()

    def on_move(self, name: str, msg: Move) -> None:
        """Refuse every move during an e-stop; otherwise the sim node's checks."""
        if self.e_stop:
            self.faults['e_stop_refused'] += 1
            self._reject(name, msg, 'e-stop engaged')
            return
        super().on_move(name, msg)

    def apply(self, name: str, msg: Move) -> None:
        """Drop, fail or perform the move after its travel time."""
        io = self.io[name]
        key = (name, int(msg.seq))   # each robot numbers its own moves
        if msg.seq <= io.last_seq or key in self.in_motion:
            return  # a re-send of a move done or under way
        draw = self.rng.random()
        if draw < self.value('drop_rate'):
            self.faults['dropped'] += 1
            return
        if draw < self.value('drop_rate') + self.value('fail_rate'):
            self.faults['failed'] += 1
            io.last_seq, io.last_result = msg.seq, RobotState.RESULT_FAILED
            self.publish_state(name)
            return
        jitter = self.value('move_jitter')
        delay = max(0.0, self.value('move_time') + self.rng.uniform(-jitter, jitter))

        def arrive() -> None:
            timer = self.in_motion.pop(key, None)
            if timer is None:
                return  # stopped by an e-stop
            timer.cancel()
            self.destroy_timer(timer)
            robot = self.twin.robots.get(name) if self.twin is not None else None
            if robot is None or (msg.pick_list_id and robot.task_id != msg.pick_list_id):
                return  # its pick-list ended while it travelled (another task or layout now)
            SimNode.apply(self, name, msg)

        self.in_motion[key] = self.create_timer(delay, arrive)

    def publish_diagnostics(self) -> None:
        """Publish the sim's counters plus the faults injected."""
        self.counts.update(self.faults)
        super().publish_diagnostics()


def main(args: list[str] | None = None) -> None:
    """Run the fake robot driver until shutdown."""
    run_node(FakeHardwareNode, args, executor=SingleThreadedExecutor)


if __name__ == '__main__':
    main()
