# Motion-capture samples released during one wingbeat, for a lockstep controller: the mocap node
# publishes every sample on mfi/mocap/pose (geometry_msgs/PoseStamped, the hardware contract) and, once
# per wingbeat after the plant's wingbeat k, this bundle of the samples whose release time (measurement
# time + latency) fell in wingbeat k, so a controller can wait for exactly wingbeat k's data.
# Frames (REP 103): fixed frame x north, z up; body frame FLU at the centre of mass.

std_msgs/Header header              # stamp: sim time at the end of wingbeat k [s]; frame_id: fixed frame name
int64 wingbeat_index                # index k of the wingbeat whose samples these are [-]
uint32 num_samples                  # number m of samples released in this wingbeat (dropouts excluded) [-]
float64[] sample_time_s             # m measurement times [s, sim time] (release time = measurement time + latency)
float64[] position                  # 3 m entries: measured CoM position (x, y, z) [m, fixed frame]
float64[] orientation               # 4 m entries: measured orientation quaternion (x, y, z, w) [-, body to fixed]
float64[3] velocity_estimate        # velocity estimate at the last released sample [m/s, fixed frame]
bool velocity_valid                 # false until the estimator has two samples [-]
uint32 dropped                      # samples of this wingbeat lost to dropouts [-]
