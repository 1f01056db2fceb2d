<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>mfi_control</name>
  <version>0.1.0</version>
  <description>MFI identification and control: excitation node, least-squares identification of the wingbeat-averaged LTI model (Eq. 12) and the discrete LQR output-feedback controller (Eq. 13).</description>
  <maintainer email="mfi.maintainers@example.org">MFI flight stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>mfi_msgs</exec_depend>
  <exec_depend>mfi_common</exec_depend>
  <exec_depend>mfi_sim</exec_depend>
  <exec_depend>mfi_sensors</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
