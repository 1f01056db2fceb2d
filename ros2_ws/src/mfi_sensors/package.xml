<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>mfi_sensors</name>
  <version>0.1.0</version>
  <description>MFI sensors: the biomimetic ocelli, magnetic compass and halteres, and the arena's motion capture; models and one node per sensor.</description>
  <maintainer email="mfi.maintainers@example.org">MFI flight stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>mfi_msgs</exec_depend>
  <exec_depend>mfi_common</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
