<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>darkstore_console</name>
  <version>0.1.0</version>
  <description>The operator's web console of the darkstore graph (live store, pick-list queue, charts, roles, uploads and re-slotting, bag replay in the browser) and a Foxglove WebSocket server for its topics.</description>
  <maintainer email="dev@darkstore.invalid">darkstore developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>darkstore_msgs</exec_depend>
  <exec_depend>darkstore_sim</exec_depend>
  <exec_depend>darkstore_picker</exec_depend>
  <exec_depend>darkstore_slotting</exec_depend>
  <exec_depend>darkstore_bag</exec_depend>
  <exec_depend>python3-aiohttp</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
