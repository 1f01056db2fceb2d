"""The bottom layer every MFI package stands on.

ROS-free definitions (importable without rclpy): ``timing`` (the wingbeat frequency, sim time in
integer ns), ``topics`` (topic names and their message types), ``node_spec`` (how a package
declares its node executables to graph tools), ``bags`` (rosbag2 reading and writing through
rosbags), ``errors``. The ROS layer in ``mfi_common.ros``: the node runner, parameter declaration,
QoS profiles, message conversions and the start-up barrier. This file stays light: it imports
nothing.
"""
