"""Sensor cores of the MFI, ROS-free: the biomimetic ocelli, magnetic compass and halteres, and
the arena's motion capture.

See docs/sensors.md for the models, geometry and calibration.
"""

import importlib

#: Where each name lives. Imported on first use (PEP 562), so a node imports only its own sensor:
#: the compass and halteres nodes never load the ocelli's scipy and numba (start-up, issue 12).
_WHERE = {
    'Compass': 'compass', 'CompassConfig': 'compass', 'CompassReading': 'compass',
    'SensorConfigError': 'errors', 'SensorInputError': 'errors',
    'CoriolisHalteres': 'halteres', 'CoriolisHalteresConfig': 'halteres', 'Halteres': 'halteres',
    'HalteresConfig': 'halteres', 'HalteresReading': 'halteres', 'coriolis_leakage': 'halteres',
    'NoiseModel': 'noise', 'sensor_generator': 'noise',
    'Ocelli': 'ocelli', 'OcelliConfig': 'ocelli', 'OcelliReading': 'ocelli',
    'Proposition1Constants': 'ocelli', 'proposition1_constants': 'ocelli',
    'Mocap': 'mocap', 'MocapConfig': 'mocap', 'MocapRelease': 'mocap',
    'VelocityEstimator': 'mocap',
    'MEASUREMENT_NAMES': 'suite', 'SensorReading': 'suite', 'SensorSuite': 'suite',
    'SensorSuiteConfig': 'suite',
}


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(f'.{_WHERE[name]}', __name__), name)
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')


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
