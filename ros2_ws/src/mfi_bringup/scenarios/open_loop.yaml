# Open-loop excitation through the full graph: plant, three sensors, excitation node, recorder.
run:
  name: open_loop
  num_wingbeats: 60
  mode: lockstep
  composition: separate
  seed: 1
initial: {roll: 0.0, pitch: 0.0, yaw: 0.0, angular_velocity: [0.0, 0.0, 0.0]}
record: {storage: mcap}
nodes:
  plant: {package: mfi_sim, executable: plant_node}
  ocelli: {package: mfi_sensors, executable: ocelli_node}
  compass: {package: mfi_sensors, executable: compass_node}
  halteres: {package: mfi_sensors, executable: halteres_node}
  excitation:
    package: mfi_control
    executable: excitation_node
    parameters: {kind: random, distribution: uniform, amplitude: [0.2, 0.2, 0.2], hold_wingbeats: 3}
