cmake_minimum_required(VERSION 3.16)
project(mfi_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/KinematicCommand.msg"
  "msg/PlantWingbeat.msg"
  "msg/ThoraxWingbeat.msg"
  "msg/TruthState.msg"
  "msg/OcelliReading.msg"
  "msg/CompassReading.msg"
  "msg/HalteresReading.msg"
  "msg/AttitudeSetpoint.msg"
  "msg/Heartbeat.msg"
  "msg/MocapWingbeat.msg"
  "msg/PositionSetpoint.msg"
  "srv/ResetPlant.srv"
  DEPENDENCIES std_msgs geometry_msgs
)

# The PyPI wheels of ROS 2 Jazzy export *__rosidl_generator_py targets whose include directories name
# the wheel build host's Python (/opt/python/...), which does not exist here and stops CMake's generate
# step. Drop the entries that do not exist from every imported target (done last, once all
# find_package calls, including those inside rosidl_generate_interfaces, have run). On a normal ROS
# install every entry exists and nothing changes.
get_property(_imported DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(_target IN LISTS _imported)
  get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
  if(_dirs)
    set(_kept "")
    foreach(_dir IN LISTS _dirs)
      if(EXISTS "${_dir}" OR _dir MATCHES "^\\$<")
        list(APPEND _kept "${_dir}")
      endif()
    endforeach()
    set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
  endif()
endforeach()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
