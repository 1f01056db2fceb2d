# Position setpoint of the position controller (hold a point or follow a trajectory sample).
# Frames (REP 103): fixed frame x north, y west, z up.

std_msgs/Header header              # stamp: sim time from which the setpoint holds [s]; frame_id: fixed frame name
geometry_msgs/Point position        # CoM position setpoint [m, fixed frame]
geometry_msgs/Vector3 velocity      # feed-forward CoM velocity [m/s, fixed frame]; zero to hold a point
geometry_msgs/Vector3 acceleration  # feed-forward CoM acceleration [m/s^2, fixed frame]; zero to hold a point
float64 yaw                         # heading setpoint, Z-Y-X Euler yaw [rad]
