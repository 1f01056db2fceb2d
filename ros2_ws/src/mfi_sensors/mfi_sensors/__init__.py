"""Sensor cores of the MFI, ROS-free: the biomimetic ocelli, magnetic compass and halteres, and
the arena's motion capture.

See docs/sensors.md for the models, geometry and calibration.
"""

from .compass import Compass, CompassConfig, CompassReading
from .errors import SensorConfigError, SensorInputError
from .halteres import (
    CoriolisHalteres,
    CoriolisHalteresConfig,
    Halteres,
    HalteresConfig,
    HalteresReading,
    coriolis_leakage,
)
from .mocap import Mocap, MocapConfig, MocapRelease, VelocityEstimator
from .noise import NoiseModel
from .ocelli import (
    Ocelli,
    OcelliConfig,
    OcelliReading,
    Proposition1Constants,
    proposition1_constants,
)
from .suite import (
    MEASUREMENT_NAMES,
    SensorReading,
    SensorSuite,
    SensorSuiteConfig,
    sensor_generator,
)

__all__ = [
    'MEASUREMENT_NAMES',
    'Compass',
    'CompassConfig',
    'CompassReading',
    'CoriolisHalteres',
    'CoriolisHalteresConfig',
    'Halteres',
    'HalteresConfig',
    'HalteresReading',
    'Mocap',
    'MocapConfig',
    'MocapRelease',
    'NoiseModel',
    'Ocelli',
    'OcelliConfig',
    'OcelliReading',
    'Proposition1Constants',
    'SensorConfigError',
    'SensorInputError',
    'SensorReading',
    'SensorSuite',
    'SensorSuiteConfig',
    'VelocityEstimator',
    'coriolis_leakage',
    'proposition1_constants',
    'sensor_generator',
]
