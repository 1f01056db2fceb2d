# Translational identification through the graph (issue 10, item 4): the position controller holds
# (0, 0, 0.3) m with a seeded dither on its lift input (+-3 Hz) and tilt setpoints (+-3 deg), held
# 10 wingbeats, 5 s (610 wingbeats). Fly it with several seeds and fit the bags:
#   scripts/fly.py scenarios/identify_translation.yaml --set run.seed=S --out runs/ident_S
#   scripts/identify_position.py fit runs/ident_*/bag --attitude-model <hover model> --out M.yaml
run:
  name: identify_translation
  num_wingbeats: 610
  mode: lockstep
  composition: separate
  seed: 0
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
    parameters: {trajectory.kind: point, trajectory.position: [0.0, 0.0, 0.3],
                 dither.frequency_hz: 3.0, dither.tilt_rad: 0.05236, dither.hold_wingbeats: 10}
