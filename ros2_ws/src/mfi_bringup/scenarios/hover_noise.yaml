# Hover hold under sensor noise (issue 7, item 3): start level on the hover orbit, setpoint level,
# the sensors' default noise (ocelli 0.01 of full scale, compass 1 deg, halteres 2 deg/s, physics
# notes; docs/sensors.md). Scored by RMS and peak attitude deviation (no step).
run:
  name: hover_noise
  num_wingbeats: 150
  mode: lockstep
  composition: separate
  seed: 11
initial: {roll: 0.0, pitch: 0.0, yaw: 0.0, angular_velocity: [0.0, 0.0, 0.0], thorax: steady}
setpoint: {roll: 0.0, pitch: 0.0, yaw: 0.0}
record: {storage: mcap}
maneuver: {axis: null}
nodes:
  plant: {package: mfi_sim, executable: plant_node}
  ocelli: {package: mfi_sensors, executable: ocelli_node}
  compass: {package: mfi_sensors, executable: compass_node}
  halteres: {package: mfi_sensors, executable: halteres_node}
  controller:
    package: mfi_control
    executable: controller_node
    parameters: {large_angle: none}
