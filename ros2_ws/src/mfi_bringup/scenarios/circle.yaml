# Circle (issue 10, item 5): a horizontal circle of radius 10 cm at 25 cm/s (one lap 2.5 s), from
# (0, 0, 0.3) m at t = 0.5 s, the speed ramped up over 0.5 s; RMS tracking error after the first
# second, from the truth. 1,000 wingbeats (8.1 s: three laps). Plant in 6-DOF.
run:
  name: circle
  num_wingbeats: 1000
  mode: lockstep
  composition: separate
  seed: 8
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
    parameters: {trajectory.kind: circle, trajectory.position: [0.0, 0.0, 0.3],
                 trajectory.radius_m: 0.1, trajectory.speed_m_s: 0.25, trajectory.start_s: 0.5,
                 trajectory.ramp_s: 0.5}
