# Copyright 2026 The darkstore authors.
# SPDX-License-Identifier: Apache-2.0
"""A layout with an extra facing that a pick-list should use (shared by several tests)."""

from darkstore_sim.env import default_layout
from darkstore_sim.layout import Layout

SKU = 41
"""Stands in its slot of the default layout and in :data:`EXTRA` too."""
EXTRA = 71
"""Slot index of SKU 41's extra facing (it held SKU 72, which leaves the store)."""
PICK = [SKU, 80]
"""From the depot: 16 steps picking SKU 41 at :data:`EXTRA`, 32 at its primary facing."""


def facings_layout() -> Layout:
    """Return the default 13 x 13 layout with SKU 41 in a second slot, next to SKU 80's."""
    base = default_layout()
    assignment = dict(base.assignment)
    assignment[EXTRA] = assignment[base.sku_slot[SKU]]
    return Layout(base.store, assignment, method='test_facings')
