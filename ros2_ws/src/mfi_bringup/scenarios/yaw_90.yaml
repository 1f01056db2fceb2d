# 90 deg yaw steering (paper Sec. VII, Fig. 9: "approximately 50 wingbeats"), through the full graph:
# plant, three sensors, LQR controller, recorder. The turn starts at yaw 90 deg and steers to north
# (yaw 0): the compass reads -r12 = sin(yaw) (docs/sensors.md), which "initially underestimates the
# yaw angle, but provides the correct error sign, and eventually tracks the yaw correctly when the
# angle becomes small" (paper). The opposite direction (0 -> 90 deg) cannot be flown on that
# read-out: sin(yaw) never reaches the 90 deg setpoint (1 rad at most), so the error never vanishes.
run:
  name: yaw_90
  num_wingbeats: 150          # 3x the paper's settling time: room to see the 5% band held
  mode: lockstep
  composition: separate
  seed: 7
# initial.angular_velocity is the wingbeat-mean rate: with thorax 'steady' the plant node starts on
# the hover orbit (mfi_sim.trim.hover_rate_offset; docs/control.md "Start on the orbit").
initial: {roll: 0.0, pitch: 0.0, yaw: 1.5707963267948966, angular_velocity: [0.0, 0.0, 0.0],
          thorax: steady}
setpoint: {roll: 0.0, pitch: 0.0, yaw: 0.0}
record: {storage: mcap}
maneuver: {axis: yaw}         # read by scripts/fly.py (the stepped axis for the metrics)
nodes:
  plant: {package: mfi_sim, executable: plant_node}
  ocelli: {package: mfi_sensors, executable: ocelli_node}
  compass: {package: mfi_sensors, executable: compass_node}
  halteres: {package: mfi_sensors, executable: halteres_node}
  controller:
    package: mfi_control
    executable: controller_node
    parameters: {large_angle: none}
