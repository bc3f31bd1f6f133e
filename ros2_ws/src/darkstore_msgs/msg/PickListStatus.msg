# The life of one pick-list, published on `pick_list_status` by the picker.
# Every pick-list gets exactly one final status: REJECTED, COMPLETED, FAILED or CANCELLED.

std_msgs/Header header

# The PickList.id this status is about.
string pick_list_id

# The robot that runs or ran it (empty until one is assigned, and for the
# single robot in the root namespace).
string robot_id

# Lifecycle state.
uint8 STATE_ACCEPTED=0     # valid and queued
uint8 STATE_REJECTED=1     # invalid; see error_code and reason (final)
uint8 STATE_IN_PROGRESS=2  # the robot is working on it
uint8 STATE_COMPLETED=3    # every SKU picked (final)
uint8 STATE_FAILED=4       # stopped before completion; see error_code (final)
uint8 STATE_CANCELLED=5    # withdrawn (final)
uint8 state

# Why a pick-list was rejected or failed; ERROR_NONE otherwise.
uint16 ERROR_NONE=0
uint16 ERROR_EMPTY=1            # no SKUs
uint16 ERROR_UNKNOWN_SKU=2      # a SKU not stored in the layout
uint16 ERROR_DUPLICATE_SKU=3    # a SKU listed twice
uint16 ERROR_TOO_MANY_ITEMS=4   # more SKUs than the picker's max_items
uint16 ERROR_UNREACHABLE=5      # a SKU whose slot has no reachable pick face
uint16 ERROR_DUPLICATE_ID=6     # id already queued or running
uint16 ERROR_QUEUE_FULL=7       # the bounded queue is full
uint16 ERROR_NO_LAYOUT=8        # no layout received yet
uint16 ERROR_BAD_QUANTITIES=9   # quantities length differs from skus, or a zero quantity
uint16 ERROR_BAD_ID=10          # empty or over-long id
uint16 ERROR_MALFORMED=11       # bytes on pick_list that do not decode as a PickList
uint16 ERROR_UNKNOWN_ROBOT=12   # robot_id names no robot of the fleet
uint16 ERROR_NOT_ACTIVE=13      # the picker (a managed node) is not active
uint16 ERROR_TIMEOUT=20         # the robot stopped answering moves
uint16 ERROR_STEP_CAP=21        # step cap reached before completion
uint16 ERROR_DEADLINE=22        # deadline passed
uint16 ERROR_LAYOUT_CHANGED=23  # a different layout arrived while running
uint16 ERROR_POLICY=24          # the policy could not produce a move
uint16 ERROR_SHUTDOWN=25        # the picker shut down with this pick-list open
uint16 ERROR_CANCELLED=26       # cancelled by a client (state CANCELLED)
uint16 ERROR_HARDWARE=27        # the robot driver reported the move failed
uint16 error_code

# Human-readable explanation (empty when there is nothing to explain).
string reason

# Moves sent for this pick-list, and the optimal route length (steps) for it
# from the cell where it started (0 until known).
uint32 steps
uint32 optimal_steps

# Moves the twin refused (into a shelf, a wall or another robot).
uint32 collisions

# SKUs picked so far, and how many the pick-list has.
uint32 picks_done
uint32 picks_total

# Time since the pick-list was accepted.
builtin_interfaces/Duration elapsed
