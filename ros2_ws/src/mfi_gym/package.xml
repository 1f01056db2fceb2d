<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>mfi_gym</name>
  <version>0.1.0</version>
  <description>MFI learning environments (ROS-free): Gymnasium single and vectorised environments over the batch plant and the sensor suite, with the LQR and random baselines.</description>
  <maintainer email="mfi.maintainers@example.org">MFI flight stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>mfi_common</exec_depend>
  <exec_depend>mfi_sim</exec_depend>
  <exec_depend>mfi_sensors</exec_depend>
  <exec_depend>mfi_control</exec_depend>
  <exec_depend>python3-gymnasium-pip</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
