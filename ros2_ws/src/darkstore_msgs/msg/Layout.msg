# The store layout: geometry plus slotting, published latched on `layout`
# (TRANSIENT_LOCAL, RELIABLE, depth 1). Mirrors layout.json (darkstore_sim.layout).

std_msgs/Header header

# layout.json schema version this message was made from.
uint32 schema_version

# Sha-256 content hash of the layout.json document; equal hash, equal layout.
string layout_hash

# Grid size in cells.
uint32 rows
uint32 cols

# Row-major cell types, rows * cols entries.
uint8 CELL_FLOOR=0
uint8 CELL_SHELF=1
uint8 CELL_DEPOT=2
uint8 CELL_STATION=3  # a packing-station cell: walkable; pick-lists end with a drop-off there
uint8[] cells

# Depot cell, (row, col).
int32 depot_row
int32 depot_col

# Every shelf slot, row-major.
Slot[] slots

# What made the assignment ('ilp_swap', 'abc', 'frequency', 'random', 'file', ...),
# and its expected travel objective (lower is better; 0 if unknown).
string method
float64 objective
