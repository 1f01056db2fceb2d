# Gust (issue 10, item 5): hover at (0, 0, 0.3) m heading north; at t = 1 s a 0.5 m/s horizontal
# wind step from the side (the air moves towards +y, west) stays on: the roll axis takes it. Peak
# deviation after the step and the recovery time into 5 mm, from the truth. 750 wingbeats (6.1 s).
# Head-on (along x, the pitch axis) 0.5 m/s is beyond the pitch authority (docs/control.md).
run:
  name: gust
  num_wingbeats: 750
  mode: lockstep
  composition: separate
  seed: 9
initial: {position: [0.0, 0.0, 0.3], thorax: steady}
plant: {dof: 6dof, wind_step: [0.0, 0.5, 0.0], wind_step_time_s: 1.0}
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
