# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""Conversions between the ROS-free core and ROS messages (no rclpy node code here).

One home for: ``Layout`` ↔ ``darkstore_msgs/Layout``, the store as a
``nav_msgs/OccupancyGrid``, shelves/SKUs/targets as a
``visualization_msgs/MarkerArray``, a robot as ``RobotState`` and
``PoseStamped``. Grid cells map to metric ``x = col``, ``y = row`` (cell
centres at ``+0.5``), see :func:`darkstore_sim.store.cell_to_xy`.
"""

from __future__ import annotations

from typing import Iterable, Sequence

from builtin_interfaces.msg import Time
from darkstore_msgs.msg import Layout as LayoutMsg
from darkstore_msgs.msg import RobotState
from darkstore_msgs.msg import Slot as SlotMsg
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PoseStamped
from nav_msgs.msg import OccupancyGrid
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray

from darkstore_sim.layout import Layout, layout_from_message_fields, SCHEMA_VERSION, SKU_EMPTY
from darkstore_sim.store import Cell, cell_to_xy, CellType, Store
from darkstore_sim.twin import RobotTwin

NOT_ACTIVE = 'not active (lifecycle): retry after activation'
"""End of a ``StartTask`` refusal from a sim that is not active (``sim_node``,
``fleet_sim_node``): nothing is wrong with the pick-list, so a caller keeps it queued and
waits for the sim to come back (:func:`refused_as_inactive`)."""


def refused_as_inactive(message: str) -> bool:
    """Return whether a ``StartTask`` refusal only says that the sim is not active."""
    return message.endswith(NOT_ACTIVE)


def layout_to_msg(layout: Layout, stamp: Time | None = None, frame_id: str = 'map') -> LayoutMsg:
    """Build the ``Layout`` message of a layout (hash and objective included)."""
    doc = layout.to_dict()
    msg = LayoutMsg()
    msg.header = Header(stamp=stamp or Time(), frame_id=frame_id)
    msg.schema_version = SCHEMA_VERSION
    msg.layout_hash = doc['hash']
    msg.rows, msg.cols = layout.store.rows, layout.store.cols
    msg.cells = [int(v) for v in layout.store.grid.ravel()]
    msg.depot_row, msg.depot_col = layout.store.depot
    slots = []
    for slot in layout.store.slots:
        info = layout.assignment.get(slot.index)
        slots.append(SlotMsg(row=slot.cell[0], col=slot.cell[1],
                             sku=SKU_EMPTY if info is None else info.sku,
                             name='' if info is None else info.name,
                             abc_class='' if info is None else info.abc,
                             frequency=0.0 if info is None else float(info.frequency)))
    msg.slots = slots
    msg.method = layout.method
    total = layout.objective.get('objective', 0.0)
    msg.objective = float(total) if isinstance(total, (int, float)) else 0.0
    return msg


def layout_from_msg(msg: LayoutMsg) -> Layout:
    """Rebuild a :class:`Layout` from its message; :class:`LayoutError` says what is wrong."""
    return layout_from_message_fields(msg)


def occupancy_grid(store: Store, stamp: Time | None = None, frame_id: str = 'map',
                   resolution: float = 1.0) -> OccupancyGrid:
    """Return the store as a map: shelves 100 (occupied), floor and depot 0 (free)."""
    msg = OccupancyGrid()
    msg.header = Header(stamp=stamp or Time(), frame_id=frame_id)
    msg.info.resolution = float(resolution)
    msg.info.width, msg.info.height = store.cols, store.rows
    msg.info.origin.orientation.w = 1.0
    # OccupancyGrid rows run along +y: grid row r is map row r (y = row).
    msg.data = [100 if v == CellType.SHELF else 0 for v in store.grid.ravel()]
    return msg


def _point(cell: Cell, resolution: float, z: float = 0.0) -> Point:
    x, y = cell_to_xy(cell, resolution)
    return Point(x=x, y=y, z=z)


def markers(layout: Layout, targets: Iterable[int] = (), stamp: Time | None = None,
            frame_id: str = 'map', resolution: float = 1.0) -> MarkerArray:
    """Shelves (coloured by ABC class), the depot, SKU labels and the target slots."""
    header = Header(stamp=stamp or Time(), frame_id=frame_id)
    colours = {'A': ColorRGBA(r=0.85, g=0.2, b=0.2, a=1.0),
               'B': ColorRGBA(r=0.95, g=0.6, b=0.1, a=1.0),
               'C': ColorRGBA(r=0.3, g=0.5, b=0.85, a=1.0),
               '': ColorRGBA(r=0.6, g=0.6, b=0.6, a=1.0)}
    shelves = Marker(header=header, ns='shelves', id=0, type=Marker.CUBE_LIST,
                     action=Marker.ADD)
    shelves.scale.x = shelves.scale.y = 0.9 * resolution
    shelves.scale.z = 0.5 * resolution
    shelves.pose.orientation.w = 1.0
    labels = []
    for slot in layout.store.slots:
        info = layout.assignment.get(slot.index)
        shelves.points.append(_point(slot.cell, resolution, 0.25 * resolution))
        shelves.colors.append(colours['' if info is None else info.abc])
        if info is not None:
            text = Marker(header=header, ns='sku', id=slot.index, type=Marker.TEXT_VIEW_FACING,
                          action=Marker.ADD, text=str(info.sku))
            text.pose.position = _point(slot.cell, resolution, 0.7 * resolution)
            text.pose.orientation.w = 1.0
            text.scale.z = 0.3 * resolution
            text.color = ColorRGBA(r=1.0, g=1.0, b=1.0, a=1.0)
            labels.append(text)
    depot = Marker(header=header, ns='depot', id=0, type=Marker.CYLINDER, action=Marker.ADD)
    depot.pose.position = _point(layout.store.depot, resolution, 0.05)
    depot.pose.orientation.w = 1.0
    depot.scale.x = depot.scale.y = 0.8 * resolution
    depot.scale.z = 0.1
    depot.color = ColorRGBA(r=0.1, g=0.8, b=0.2, a=1.0)
    tgt = Marker(header=header, ns='targets', id=0, type=Marker.SPHERE_LIST, action=Marker.ADD)
    tgt.pose.orientation.w = 1.0
    tgt.scale.x = tgt.scale.y = tgt.scale.z = 0.5 * resolution
    tgt.color = ColorRGBA(r=1.0, g=1.0, b=0.0, a=1.0)
    tgt.points = [_point(layout.store.slots[t].cell, resolution, 0.8 * resolution)
                  for t in targets]
    if not tgt.points:
        tgt.action = Marker.DELETE
    return MarkerArray(markers=[shelves, depot, tgt, *labels])


def robot_state_msg(robot: RobotTwin, layout: Layout, last_seq: int, last_result: int,
                    layout_hash: str, stamp: Time | None = None,
                    frame_id: str = 'map') -> RobotState:
    """Return the twin's state of one robot as a ``RobotState`` message."""
    slots = layout.assignment
    msg = RobotState()
    msg.header = Header(stamp=stamp or Time(), frame_id=frame_id)
    msg.robot_id = robot.robot_id
    msg.row, msg.col = robot.cell
    msg.steps, msg.collisions = robot.steps, robot.collisions
    msg.active_pick_list = robot.task_id
    msg.picked_skus = [slots[t].sku for t in robot.picked]
    msg.remaining_skus = [slots[t].sku for t in robot.remaining]
    msg.last_move_seq = int(last_seq)
    msg.last_move_result = int(last_result)
    msg.layout_hash = layout_hash
    return msg


def pose_msg(cell: Cell, stamp: Time | None = None, frame_id: str = 'map',
             resolution: float = 1.0) -> PoseStamped:
    """Return a robot cell as a pose at the cell centre."""
    msg = PoseStamped()
    msg.header = Header(stamp=stamp or Time(), frame_id=frame_id)
    msg.pose.position = _point(cell, resolution)
    msg.pose.orientation.w = 1.0
    return msg


def trail_poses(cells: Sequence[Cell], stamp: Time | None = None, frame_id: str = 'map',
                resolution: float = 1.0) -> list[PoseStamped]:
    """Poses of a trail of cells (for ``nav_msgs/Path``)."""
    return [pose_msg(c, stamp, frame_id, resolution) for c in cells]


def diagnostics(name: str, hardware_id: str, ok: bool, message: str,
                values: dict[str, object], stamp: Time | None = None) -> DiagnosticArray:
    """Return a one-status ``DiagnosticArray`` (OK or WARN) with ``values`` as key/values."""
    status = DiagnosticStatus(name=name, hardware_id=hardware_id, message=message,
                              level=DiagnosticStatus.OK if ok else DiagnosticStatus.WARN)
    status.values = [KeyValue(key=str(k), value=str(v)) for k, v in values.items()]
    arr = DiagnosticArray(status=[status])
    arr.header.stamp = stamp or Time()
    return arr
