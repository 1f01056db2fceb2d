# Ground truth of one wingbeat, for logging, plots and identification checks. Controllers must not
# subscribe to it: they read sensor topics only. The same state is also published as standard
# geometry_msgs/PoseStamped and TwistStamped (orientation and body rates at the wingbeat's end).

std_msgs/Header header                      # stamp: sim time at the wingbeat's end [s]; frame_id: fixed frame name
int64 wingbeat_index                        # index k of the wingbeat [-]
float64[6] mean_state                       # Eq. 12 x(k): mean (roll, pitch, yaw [rad], w_x, w_y, w_z [rad/s, body])
geometry_msgs/Quaternion orientation_end    # orientation of the body frame in the fixed frame at the wingbeat's end [-, body to fixed]
float64[3] euler_end                        # (roll, pitch, yaw) at the wingbeat's end, Z-Y-X [rad]
float64[3] angular_velocity_end             # body rates at the wingbeat's end [rad/s, body frame]
float64[3] mean_torque                      # wingbeat-mean aerodynamic torque about the CoM [N m, body frame]
float64[3] mean_force                       # wingbeat-mean aerodynamic force [N, body frame]
float64[3] position_end                     # CoM position at the wingbeat's end [m, fixed frame]
float64[3] velocity_end                     # CoM velocity at the wingbeat's end [m/s, fixed frame]
float64[3] mean_position                    # wingbeat-mean CoM position [m, fixed frame]
float64[3] mean_velocity                    # wingbeat-mean CoM velocity [m/s, fixed frame]
