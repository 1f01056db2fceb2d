# The plant's output for one wingbeat: what the sensors need. Published once per wingbeat by the plant
# node (or a hardware driver) after it has integrated wingbeat wingbeat_index.
#
# Samples are the body state after each fine step i = 0 .. num_samples-1, at times
# sample_time_s[i] = t_start + (i + 1) dt, so the last sample is the state at the wingbeat's end.
# Frames (REP 103): body frame FLU (x forward, y left, z up) at the centre of mass; fixed frame x along
# the Earth magnetic field (north), z up. rotation maps body to fixed coordinates (v_fixed = R v_body).
# wingbeat_index -1 is the pre-flight hold: the initial state repeated, published once at start so the
# first command (index 0) can be computed.

std_msgs/Header header              # stamp: sim time at the wingbeat's end [s]; frame_id: fixed frame name
int64 wingbeat_index                # index k of the wingbeat these samples cover [-]; -1 = pre-flight hold
float64 frequency_hz                # wingbeat frequency applied in this wingbeat [Hz]
float64 wingbeat_start_s            # sim time at which the wingbeat started [s]
uint32 num_samples                  # number of fine-step samples n [-]
float64[] sample_time_s             # n sample times [s, sim time]
float64[] rotation                  # 9 n entries: R at each sample, row-major [-, body to fixed]
float64[] angular_velocity          # 3 n entries: (w_x, w_y, w_z) at each sample [rad/s, body frame]
float64[] position                  # 3 n entries: CoM position (x, y, z) at each sample [m, fixed frame]; plant.dof attitude: the held initial position
float64[] velocity                  # 3 n entries: CoM velocity at each sample [m/s, fixed frame]; plant.dof attitude: zero
float64[3] mean_euler               # wingbeat mean (roll, pitch, yaw), Z-Y-X Euler [rad]
float64[3] mean_angular_velocity    # wingbeat mean (w_x, w_y, w_z) [rad/s, body frame]
