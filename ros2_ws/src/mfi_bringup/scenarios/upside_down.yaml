# Recovery from upside down (paper Sec. VII, Fig. 10: 180 deg roll, "approximately 75 wingbeats"),
# through the full graph with the sensors in the loop. Initial roll 179 deg: the plant accepts
# [-pi, pi], but at exactly 180 deg the ocelli signal is zero by symmetry (an unstable equilibrium of
# any ocelli loop, docs/sensors.md); 1 deg off gives the sign the recovery starts from.
# large_angle: tilt_recovery (docs/control.md) replaces the collapsed ocelli roll/pitch magnitude by
# the tilt from the receptor intensities while upside down; 'none' is the plain saturated LQR.
run:
  name: upside_down
  num_wingbeats: 200
  mode: lockstep
  composition: separate
  seed: 7
# angular_velocity: the wingbeat-mean rate; the plant starts on the hover orbit (scenarios/yaw_90.yaml).
initial: {roll: 3.12413936106985, pitch: 0.0, yaw: 0.0, angular_velocity: [0.0, 0.0, 0.0],
          thorax: steady}
setpoint: {roll: 0.0, pitch: 0.0, yaw: 0.0}
record: {storage: mcap}
maneuver: {axis: roll}
nodes:
  plant: {package: mfi_sim, executable: plant_node}
  ocelli: {package: mfi_sensors, executable: ocelli_node}
  compass: {package: mfi_sensors, executable: compass_node}
  halteres: {package: mfi_sensors, executable: halteres_node}
  controller:
    package: mfi_control
    executable: controller_node
    parameters: {large_angle: tilt_recovery}
