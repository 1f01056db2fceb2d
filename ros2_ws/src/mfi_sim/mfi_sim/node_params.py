"""The plant node's parameter table (ROS-free): what mfi_sim.plant_node declares and the launcher
checks a scenario against (mfi_common.param_spec)."""

from __future__ import annotations

import math

from mfi_common import topics
from mfi_common.param_spec import ParamSpec
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ
from mfi_sim.params import DOF_MODES, NumericsParams
from mfi_sim.stepping import MODES  # the time modes of the plant

#: Default bound on the start-up barrier [s, wall]: long enough to start the other nodes by hand
#: in other shells (`ros2 run ...`); the launcher's graphs are ready within seconds.
STARTUP_TIMEOUT_S = 300.0
#: Upper bound of `num_wingbeats`: 10 million wingbeats, 18 hours of flight at 150 Hz.
MAX_WINGBEATS = 10_000_000
#: Bound on wind and initial velocity components [m/s]: a 100 mg insect flies at < 1 m/s; 20 m/s
#: is a gale, far beyond any flight scenario yet well inside the quasi-steady model's arithmetic.
MAX_SPEED_M_S = 20.0
#: Bound on initial position components [m]: an arena is a few metres.
MAX_POSITION_M = 1000.0
#: Bound on wind profile times [s]: a week of sim time.
MAX_TIME_S = 7 * 24 * 3600.0
#: Plant parameter -> FlightParams field, for the wind profile (docs/plant.md, 6-DOF).
WIND_PARAMS = {'wind.velocity': 'wind_m_s', 'wind.step': 'wind_step_m_s',
               'wind.step_time_s': 'wind_step_time_s', 'wind.gust': 'gust_m_s',
               'wind.gust_start_s': 'gust_start_s', 'wind.gust_duration_s': 'gust_duration_s'}

PLANT_PARAMS = (
    ParamSpec('mode', 'lockstep', 'Time mode.', choices=MODES),
    ParamSpec('real_time_factor', 1.0, 'Paced mode: sim seconds per wall second.',
              low=1e-3, high=1e3),
    ParamSpec('num_wingbeats', 0, 'Wingbeats to fly, then exit 0 (0: until stopped).',
              low=0, high=MAX_WINGBEATS),
    ParamSpec('steps_per_wingbeat', NumericsParams().steps_per_wingbeat,
              'Fine integration steps per wingbeat.', low=100, high=100_000),
    ParamSpec('frequency_hz', WINGBEAT_FREQUENCY_HZ,
              'Wingbeat frequency of the pre-flight hold [Hz].', low=1.0, high=1000.0),
    ParamSpec('initial.roll', 0.0, 'Initial roll [rad], Z-Y-X.', low=-math.pi, high=math.pi),
    ParamSpec('initial.pitch', 0.0, 'Initial pitch [rad], Z-Y-X.',
              low=-math.pi / 2, high=math.pi / 2),
    ParamSpec('initial.yaw', 0.0, 'Initial yaw [rad], Z-Y-X.', low=-math.pi, high=math.pi),
    ParamSpec('initial.angular_velocity', [0.0, 0.0, 0.0],
              'Initial wingbeat-mean body rates [rad/s, body frame]. With initial.thorax steady '
              'the plant starts on the hover orbit (mfi_sim.trim.hover_rate_offset added), so '
              'this is the mean rate of the first wingbeat; with rest it is the rate at t = 0.',
              low=-100.0, high=100.0, length=3),
    ParamSpec('initial.thorax', 'steady',
              "Wings at the start: 'steady' (already flapping the symmetric Eq. 11 motion, as in "
              "flight) or 'rest' (the thorax start-up transient kicks the body).",
              choices=('steady', 'rest')),
    ParamSpec('initial.position', [0.0, 0.0, 0.0],
              'Initial CoM position [m, fixed frame world, z up]; attitude mode holds it.',
              low=-MAX_POSITION_M, high=MAX_POSITION_M, length=3),
    ParamSpec('initial.velocity', [0.0, 0.0, 0.0],
              'Initial CoM velocity [m/s, fixed frame]; must be zero with dof attitude. With '
              'initial.thorax steady in 6dof the plant starts on the hover orbit '
              '(mfi_sim.trim.hover_orbit added), so this is the first wingbeat\'s mean.',
              low=-MAX_SPEED_M_S, high=MAX_SPEED_M_S, length=3),
    ParamSpec('dof', 'attitude',
              "Degrees of freedom: 'attitude' (the paper's plant, CoM fixed) or '6dof' (free "
              'flight: gravity, translation, the body motion in the aerodynamics).',
              choices=DOF_MODES),
    ParamSpec('wind.velocity', [0.0, 0.0, 0.0], 'Constant wind [m/s, fixed frame]; 6dof.',
              low=-MAX_SPEED_M_S, high=MAX_SPEED_M_S, length=3),
    ParamSpec('wind.step', [0.0, 0.0, 0.0],
              'Wind step added from wind.step_time_s on [m/s, fixed frame]; 6dof.',
              low=-MAX_SPEED_M_S, high=MAX_SPEED_M_S, length=3),
    ParamSpec('wind.step_time_s', 0.0, 'Sim time of the wind step [s].', low=0.0,
              high=MAX_TIME_S),
    ParamSpec('wind.gust', [0.0, 0.0, 0.0],
              'Peak of a 1-cosine gust [m/s, fixed frame]; 6dof.',
              low=-MAX_SPEED_M_S, high=MAX_SPEED_M_S, length=3),
    ParamSpec('wind.gust_start_s', 0.0, 'Sim time the gust starts [s].', low=0.0,
              high=MAX_TIME_S),
    ParamSpec('wind.gust_duration_s', 1.0, 'Duration of the gust [s].', low=1e-3,
              high=MAX_TIME_S),
    ParamSpec('wait_for', [''], 'Nodes that must report ready before wingbeat -1.'),
    ParamSpec('watch_topics', list(topics.SENSOR_TOPICS),
              'Answer topics the liveness watch listens to (the launcher: those of the graph).',
              choices=topics.ANSWER_TOPICS),
    ParamSpec('liveness_timeout_s', 5.0,
              'Lockstep: end the run if no command for this long [s, wall].',
              low=0.05, high=3600.0),
    ParamSpec('startup_timeout_s', STARTUP_TIMEOUT_S,
              'End the run if the graph is not ready by then [s, wall].', low=0.1, high=3600.0),
    ParamSpec('publish_truth', True, 'Publish TruthState, pose and twist.'),
    ParamSpec('publish_thorax', True, 'Publish ThoraxWingbeat.'),
    ParamSpec('plant_config', '',
              'YAML file of PlantConfig overrides ({section: {field: value}}, e.g. a perturbed '
              'plant of scripts/robustness.py); empty: the defaults. Its flight section may set '
              'gravity_m_s2 and blade_strips; dof and the wind are the parameters above (a '
              'file that sets them otherwise is refused).'),
)
