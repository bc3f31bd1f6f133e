# One robot of the fleet as the twin sees it (one entry of FleetState; Open-RMF's
# rmf_fleet_msgs/RobotState is the model).

# Robot name (its namespace, e.g. 'robot_0').
string robot_id

# Current cell, (row, col) of the store grid.
int32 row
int32 col

# What the robot is doing.
uint8 MODE_IDLE=0      # no task
uint8 MODE_MOVING=1    # walking its route
uint8 MODE_PICKING=2   # standing at a pick face, picking (blocks its cell)
uint8 MODE_BLOCKED=3   # wanted to move, another robot or a person was in the way
uint8 MODE_DROPPING=4  # at a station cell, handing over its totes
uint8 MODE_PAUSED=5    # paused by an operator
uint8 mode

# Pick-lists the robot carries (more than one when orders are batched).
string[] task_ids

# Counters since the robot came up: moves made; blocked waits (ticks with work
# spent standing still, neither picking nor dropping: a move the conflict rule
# refused, or one the traffic planner held back for another robot); items
# picked; pick-lists completed.
uint64 steps
uint64 blocked_waits
uint64 picks
uint64 completed

# Moves into a shelf or off the grid since the robot came up (refused: the robot stays;
# RobotState.collisions counts the same per pick-list). 0 under every shipped planner; the
# bare learned policy, without its action mask, makes them.
uint64 collisions
