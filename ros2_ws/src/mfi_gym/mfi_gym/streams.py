"""Per-environment noise streams for the batched sensor suite.

``SensorSuite.measure_batch`` draws a sensor's noise for all N insects from one generator, so the
first insect of a batch would not see what a single insect with the same seed sees. Here every
environment owns its generators (those ``SensorSuite(SensorSuiteConfig(seed=s))`` would use,
``mfi_sensors.noise.sensor_generator``), and a call for N environments returns the next row of
each one's stream. The rows come from blocks drawn ahead per environment: numpy's Generator gives
the same numbers for one draw of (C, c) as for C draws of (1, c), so environment i reads exactly
the single-insect noise of its seed (tests/core/test_gym_vector.py), with one fancy-index per
step instead of a Python call per environment.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mfi_sensors.noise import sensor_generators

#: Wingbeats of noise drawn ahead per environment and sensor: a refill (one generator call per
#: environment) then comes every 64 wingbeats, under 1% of a step's time at 1000 environments.
BLOCK_WINGBEATS = 64


class EnvStreams:
    """Standard normals of one sensor (c channels) for N environments, each from its own seed."""

    def __init__(self, sensor: str, n_envs: int, n_channels: int,
                 block: int = BLOCK_WINGBEATS) -> None:
        self.sensor = sensor
        self.n_channels = n_channels
        self._gens: list[np.random.Generator | None] = [None] * n_envs
        self._buf = np.zeros((n_envs, block, n_channels))
        self._pos = np.zeros(n_envs, dtype=np.intp)
        self._rows = np.arange(n_envs)
        self._block = block

    def seed(self, env: int, g: np.random.Generator) -> None:
        """Restart environment ``env``'s stream from the generator ``g``."""
        self._gens[env] = g
        self._buf[env] = g.standard_normal((self._block, self.n_channels))
        self._pos[env] = 0

    def standard_normal(self, shape: tuple[int, ...]) -> NDArray[np.float64]:
        """The next (N, c) normals: row i from environment i's stream (the Generator method the
        noise models call)."""
        n = self._rows.size
        if tuple(shape) != (n, self.n_channels):
            raise ValueError(f'{self.sensor} noise: expected shape ({n}, {self.n_channels}), '
                             f'found {tuple(shape)}')
        out = self._buf[self._rows, self._pos]
        self._pos += 1
        for i in np.flatnonzero(self._pos == self._block):  # every BLOCK_WINGBEATS wingbeats
            g = self._gens[i]
            if g is None:
                raise ValueError(f'{self.sensor} noise: environment {i} was never seeded')
            self._buf[i] = g.standard_normal((self._block, self.n_channels))
            self._pos[i] = 0
        return out


def seed_streams(streams: dict[str, EnvStreams], env: int, sensor_seed: int) -> None:
    """Restart environment ``env``'s stream of every sensor from the suite seed
    ``sensor_seed`` (``mfi_sensors.noise.sensor_generator``'s generators)."""
    gens = sensor_generators(sensor_seed, tuple(streams))
    for name, stream in streams.items():
        stream.seed(env, gens[name])
