# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Parameter descriptors of the darkstore nodes: one way to say live, read-only and range.

``ros2 param set`` answers success for any declared parameter unless the node
refuses. Every darkstore parameter is therefore *live* (a validating
set-parameters callback applies it at once, or refuses with a reason),
*inactive-only* (a managed node reads it at configure; its callback validates
and applies a change while the node is not active and refuses one while it is),
or *read-only* (a change needs a restart; rcl refuses it with "parameter is read
only"), and numbers carry their range, which ``ros2 param describe`` shows and
rcl enforces.
"""

from __future__ import annotations

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor


def live(description: str, *, int_range: tuple[int, int] | None = None,
         float_range: tuple[float, float] | None = None) -> ParameterDescriptor:
    """Descriptor of a parameter the node applies while running."""
    return _descriptor(description + ' [live]', False, int_range, float_range)


def inactive_only(description: str, *, int_range: tuple[int, int] | None = None,
                  float_range: tuple[float, float] | None = None) -> ParameterDescriptor:
    """Descriptor of a managed node's parameter read at configure, settable while not active."""
    return _descriptor(description + ' [read at configure; set while not active]', False,
                       int_range, float_range)


def read_only(description: str, *, int_range: tuple[int, int] | None = None,
              float_range: tuple[float, float] | None = None) -> ParameterDescriptor:
    """Descriptor of a parameter read at start: ``ros2 param set`` is refused."""
    return _descriptor(description + ' [read-only: restart to change]', True, int_range,
                       float_range)


def _descriptor(description: str, ro: bool, int_range: tuple[int, int] | None,
                float_range: tuple[float, float] | None) -> ParameterDescriptor:
    desc = ParameterDescriptor(description=description, read_only=ro)
    if int_range is not None:
        desc.integer_range = [IntegerRange(from_value=int(int_range[0]),
                                           to_value=int(int_range[1]), step=1)]
    if float_range is not None:
        desc.floating_point_range = [FloatingPointRange(from_value=float(float_range[0]),
                                                        to_value=float(float_range[1]),
                                                        step=0.0)]
    return desc
