# Every robot of one store's fleet, published on `fleet_state` by the sim node
# (Open-RMF's rmf_fleet_msgs/FleetState is the model).

std_msgs/Header header

# Fleet name (the sim node's namespace, '' for the root).
string name

# Synchronous ticks the twin has resolved.
uint64 tick

FleetRobotState[] robots
