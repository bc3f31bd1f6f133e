# The twin's authoritative state of one robot, published on `robot_state`
# after every applied move, every new task and at a steady rate.

std_msgs/Header header

# Robot name (the last part of its namespace; empty for the root namespace).
string robot_id

# Current cell, (row, col) of the store grid.
int32 row
int32 col

# Moves applied and moves refused since the active pick-list started.
uint32 steps
uint32 collisions

# The active pick-list id (empty when idle), its SKUs picked and still to pick.
string active_pick_list
int64[] picked_skus
int64[] remaining_skus

# Seq of the last Move applied, and what it did.
uint64 last_move_seq
uint8 RESULT_NONE=0       # no move applied yet
uint8 RESULT_MOVED=1      # moved (or waited)
uint8 RESULT_COLLISION=2  # refused: shelf, wall or robot in the way
uint8 RESULT_REJECTED=3   # invalid command (bad direction, stale seq, wrong pick-list, e-stop)
uint8 RESULT_FAILED=4     # the drive could not execute it: the robot did not move (retry)
uint8 last_move_result

# The robot is emergency-stopped: it applies no move until released (then the
# picker re-sends the move it is waiting on).
bool e_stop

# Sha-256 of the layout the twin holds (Layout.layout_hash).
string layout_hash
