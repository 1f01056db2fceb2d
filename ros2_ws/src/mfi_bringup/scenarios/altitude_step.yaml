# Altitude step (issue 10, item 5): hover at (0, 0, 0.3) m, then +5 cm at t = 0.5 s: settling into
# 5% of the step (2.5 mm) and overshoot, from the truth. 600 wingbeats (4.9 s). Plant in 6-DOF.
run:
  name: altitude_step
  num_wingbeats: 600
  mode: lockstep
  composition: separate
  seed: 5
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
    parameters: {trajectory.kind: step, trajectory.position: [0.0, 0.0, 0.3],
                 trajectory.step: [0.0, 0.0, 0.05], trajectory.start_s: 0.5}
