<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>darkstore_bringup</name>
  <version>0.1.0</version>
  <description>Bring-up of the darkstore graph: the launch file and the parameter file of every node.</description>
  <maintainer email="dev@darkstore.invalid">darkstore developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>

  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>darkstore_slotting</exec_depend>
  <exec_depend>darkstore_sim</exec_depend>
  <exec_depend>darkstore_picker</exec_depend>
  <exec_depend>darkstore_bag</exec_depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
