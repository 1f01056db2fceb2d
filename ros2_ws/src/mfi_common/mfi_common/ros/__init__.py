"""ROS 2 glue shared by every node of the stack: QoS profiles, parameter declaration, message
conversion and the node runner. Everything here imports rclpy; the physics lives outside this
package.
"""
