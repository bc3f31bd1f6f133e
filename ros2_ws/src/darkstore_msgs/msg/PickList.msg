# A pick-list: the SKUs one order needs picked, sent to a robot's picker.
# Published on the relative topic `pick_list` (a namespace per robot).

# Stamp of creation; frame_id is unused.
std_msgs/Header header

# Caller-chosen id, unique among the pick-lists still open on this robot.
string id

# Robot to run it (its name, as in `robots` of the sim node); empty lets the
# dispatcher choose. A name the fleet does not have is REJECTED (ERROR_UNKNOWN_ROBOT).
string robot_id

# Product ids (Instacart product_id) to pick; each must be stored in the layout.
int64[] skus

# Units per SKU, same length as `skus`, or empty for one unit each.
# The twin picks all units of a SKU at one visit of its pick face.
uint32[] quantities

# Larger runs sooner among queued pick-lists; PRIORITY_NORMAL by default.
uint8 PRIORITY_LOW=0
uint8 PRIORITY_NORMAL=1
uint8 PRIORITY_HIGH=2
uint8 priority 1

# Optional deadline on the picker's clock; a zero time means none. A pick-list
# still queued or running at its deadline ends FAILED with ERROR_DEADLINE.
builtin_interfaces/Time deadline
