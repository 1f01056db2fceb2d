# Hover hold in free flight (issue 10, item 5): start at rest at (0, 0, 0.3) m on the hover trim,
# hold the point 10 s (1,500 wingbeats at the hover frequency, 123.1 Hz) with the sensors' and the
# motion capture's default noise (mocap 500 Hz, 0.1 mm, 4 ms latency). Scored on the truth: RMS and
# peak 3-D position error after the first second. Plant in 6-DOF (plant.dof: 6dof).
run:
  name: hover_hold
  num_wingbeats: 1500
  mode: lockstep
  composition: separate
  seed: 3
initial: {position: [0.0, 0.0, 0.3], thorax: steady}
plant: {dof: 6dof}
record: {storage: mcap}
nodes:
  plant:
    package: mfi_sim
    executable: plant_node
    parameters: {frequency_hz: 123.11070135413674}  # the pre-flight hold at the hover trim
  ocelli: {package: mfi_sensors, executable: ocelli_node}
  compass: {package: mfi_sensors, executable: compass_node}
  halteres: {package: mfi_sensors, executable: halteres_node}
  mocap: {package: mfi_sensors, executable: mocap_node}
  position_controller:
    package: mfi_control
    executable: position_controller_node
    parameters: {trajectory.kind: point, trajectory.position: [0.0, 0.0, 0.3]}
