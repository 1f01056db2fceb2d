"""The sensor nodes' parameter tables (ROS-free): what the ocelli, compass, halteres and mocap
nodes declare and the launcher checks a scenario against (mfi_common.param_spec). Defaults come
from the cores' configurations."""

from __future__ import annotations

import numpy as np

from mfi_common.param_spec import ParamSpec
from mfi_sensors import mocap
from mfi_sensors.compass import CompassConfig
from mfi_sensors.halteres import HalteresConfig
from mfi_sensors.noise import NoiseModel
from mfi_sensors.ocelli import OcelliConfig

#: Largest seed (numpy SeedSequence takes any, ROS integers are int64; 31 bits as everywhere).
MAX_SEED = 2**31 - 1

SEED = ParamSpec('seed', 0, 'Seed of the noise generator (repeatable runs).', low=0,
                 high=MAX_SEED)


def noise_params(default: NoiseModel, unit: str) -> tuple[ParamSpec, ...]:
    """noise.std, noise.bias, noise.scale_error (scalars) with the core's defaults."""

    def scalar(v) -> float:
        return float(np.mean(v))

    return (
        ParamSpec('noise.std', scalar(default.std),
                  f'White noise standard deviation per wingbeat [{unit}], >= 0.'),
        ParamSpec('noise.bias', scalar(default.bias), f'Constant bias [{unit}].'),
        ParamSpec('noise.scale_error', scalar(default.scale_error),
                  'Fractional scale-factor error [-], in (-1, 1].'),
    )


_OCELLI = OcelliConfig()
OCELLI_PARAMS = (
    SEED,
    ParamSpec('elevation_rad', _OCELLI.elevation_rad,
              'Receptor elevation above the body x-y plane [rad].'),
    ParamSpec('acceptance_half_angle_rad', _OCELLI.acceptance_half_angle_rad,
              'Acceptance cone half-angle [rad].'),
    ParamSpec('sky_model', _OCELLI.sky_model, 'Sky radiance model.',
              choices=('horizon', 'cosine')),
    *noise_params(_OCELLI.noise, 'fraction of full scale'),
)

_COMPASS = CompassConfig()
COMPASS_PARAMS = (
    SEED,
    ParamSpec('field_T', _COMPASS.field_T, 'Earth field magnitude [T].'),
    ParamSpec('current_A', _COMPASS.current_A, 'Cantilever current [A].'),
    ParamSpec('length_m', _COMPASS.length_m, 'Cantilever side length [m].'),
    *noise_params(_COMPASS.noise, 'rad of heading'),
)

_HALTERES = HalteresConfig()
HALTERES_PARAMS = (
    SEED,
    ParamSpec('model', _HALTERES.model, 'Haltere model.', choices=('smoothed', 'coriolis')),
    ParamSpec('gain', [float(g) for g in _HALTERES.gain],
              'Eq. 7 gains k_o1..k_o3 [raw units per rad/s].', length=3),
    *noise_params(_HALTERES.noise, 'rad/s'),
)

_MOCAP = mocap.MocapConfig()
MOCAP_PARAMS = (
    SEED,
    ParamSpec('rate_hz', _MOCAP.rate_hz, 'Measurement rate [Hz of sim time].',
              low=mocap.MIN_RATE_HZ, high=mocap.MAX_RATE_HZ),
    ParamSpec('latency_s', _MOCAP.latency_s, 'Measurement-to-release delay [s].', low=0.0,
              high=mocap.MAX_LATENCY_S),
    ParamSpec('position_noise_m', _MOCAP.position_noise_m,
              'Position noise [m rms per axis, fixed frame].', low=0.0,
              high=mocap.MAX_POSITION_NOISE_M),
    ParamSpec('orientation_noise_rad', _MOCAP.orientation_noise_rad,
              'Orientation noise [rad rms per body axis, a small rotation].', low=0.0,
              high=mocap.MAX_ORIENTATION_NOISE_RAD),
    ParamSpec('dropout.probability', _MOCAP.dropout_probability,
              'Probability that a sample outside a burst starts a dropout burst [-].', low=0.0,
              high=mocap.MAX_DROPOUT_PROBABILITY),
    ParamSpec('dropout.burst_length', _MOCAP.dropout_burst,
              'Samples lost per dropout burst [-].', low=1, high=mocap.MAX_DROPOUT_BURST),
    ParamSpec('velocity_cutoff_hz', _MOCAP.velocity_cutoff_hz,
              'Cutoff of the velocity estimate\'s first-order low-pass [Hz].',
              low=mocap.MIN_VELOCITY_CUTOFF_HZ, high=mocap.MAX_VELOCITY_CUTOFF_HZ),
)
