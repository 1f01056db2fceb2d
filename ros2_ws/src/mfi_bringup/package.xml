<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>mfi_bringup</name>
  <version>0.1.0</version>
  <description>MFI graph tooling: the YAML launcher, composition, the bag recorder and bag-replay driver nodes, Fast DDS shared-memory cleanup, the scenarios.</description>
  <maintainer email="mfi.maintainers@example.org">MFI flight stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>domain_coordinator</exec_depend>
  <exec_depend>mfi_msgs</exec_depend>
  <exec_depend>mfi_common</exec_depend>
  <exec_depend>mfi_sim</exec_depend>
  <exec_depend>mfi_sensors</exec_depend>
  <exec_depend>mfi_control</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>iproute2</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
