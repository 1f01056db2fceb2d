# Template of one identification experiment (issue 6): plant, three sensors, excitation, recorder.
# scripts/identify.py fills in per experiment: run.name, run.num_wingbeats, run.seed (the sensor
# nodes' noise seed), initial.* (random near hover) and the excitation node's inputs (its random
# mode with the experiment's seed, or a schedule for the torque basis). The recorder keeps only what
# the fit and the validation need (sensor readings, commands, truth), not the 100-sample plant
# wingbeats, so bags stay small.
run:
  name: identify
  num_wingbeats: 20
  mode: lockstep
  composition: composed   # one process for the whole graph: start-up ~5x faster than separate
  seed: 0
  wall_timeout_s: 300
initial: {roll: 0.0, pitch: 0.0, yaw: 0.0, angular_velocity: [0.0, 0.0, 0.0], thorax: steady}
record: false   # the recorder below is configured explicitly (topic list)
nodes:
  plant: {package: mfi_sim, executable: plant_node, parameters: {publish_thorax: false}}
  ocelli: {package: mfi_sensors, executable: ocelli_node}
  compass: {package: mfi_sensors, executable: compass_node}
  halteres: {package: mfi_sensors, executable: halteres_node}
  excitation:
    package: mfi_control
    executable: excitation_node
    parameters: {kind: random, distribution: uniform, amplitude: [0.02, 0.02, 0.02], hold_wingbeats: 3}
  recorder:
    package: mfi_bringup
    executable: recorder_node
    parameters:
      topics: [mfi/sensors/ocelli, mfi/sensors/compass, mfi/sensors/halteres, mfi/command,
               mfi/truth/state]
      optional_topics: ['']
