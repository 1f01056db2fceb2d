"""All three sensors and the calibrated measurement vector y of Eq. 12.

``y = [roll, pitch, yaw, w_x, w_y, w_z]`` in the order of the state x of Eq. 12 (rad, rad/s), so
that near hover ``y = x + v``. Mapping from the paper's ``y = [y2_o, y1_o, y_c, y1_h, y2_h,
y3_h]``:

====  =========  ==============================================================================
y[i]  quantity   from
====  =========  ==============================================================================
0     roll       ocelli y1_o = I(P1) - I(P2) ~ k_o r32, r32 = cos(pitch) sin(roll)
1     pitch      ocelli y2_o = I(P3) - I(P4) ~ k_o r31, r31 = -sin(pitch) (note the sign)
2     yaw        compass y_c = k_c r12, r12 ~ -yaw
3-5   w_x..w_z   halteres y1_h..y3_h = k_o1..3 mean(w) (Eq. 7)
====  =========  ==============================================================================

The paper lists y2_o first because in its convention r31 is the roll entry; with our Z-Y-X Euler
angles and FLU body frame (docs/architecture.md) r32 is roll and r31 is minus pitch, so the two
ocelli signals swap places and y2_o changes sign.

What each sensor measures within the wingbeat
---------------------------------------------
The ocelli and the compass average their raw signal over the wingbeat's fine-step samples (what
a low-pass photodiode / strain-gauge front end does at 150 Hz) and are then calibrated; the
halteres give the Eq. 7 mean rate (or the demodulated Coriolis model). Noise, bias and
scale-factor error are applied once per wingbeat to each raw signal, from one independent numpy
Generator per sensor spawned from ``SensorSuiteConfig.seed``, so a run is repeatable and enabling
noise on one sensor does not change the draws of the others.

The single-insect path is the batch path with N = 1 (one model definition). With noise on, a
batch of N draws (N, channels) normals per sensor per wingbeat, so the first insect of a batch does
not see the same noise as a single-insect run with the same seed; with zero noise they agree
exactly.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .compass import Compass, CompassConfig
from .errors import SensorConfigError, SensorInputError, check_rates, check_rotations
from .halteres import Halteres, HalteresConfig
from .noise import NoiseModel, sensor_generator, sensor_generators  # noqa: F401 (re-export)
from .ocelli import Ocelli, OcelliConfig

# Order of the measurement vector (same as the state x of Eq. 12).
MEASUREMENT_NAMES = ('roll', 'pitch', 'yaw', 'w_x', 'w_y', 'w_z')


@dataclass(frozen=True)
class SensorSuiteConfig:
    """Configuration of the three sensors and the noise seed.

    Attributes
    ----------
    ocelli, compass, halteres : sensor configurations
    seed : int or None
        Seed of the noise generators (None: fresh OS entropy, not repeatable), >= 0.
    """

    ocelli: OcelliConfig = field(default_factory=OcelliConfig)
    compass: CompassConfig = field(default_factory=CompassConfig)
    halteres: HalteresConfig = field(default_factory=HalteresConfig)
    seed: int | None = 0

    def __post_init__(self) -> None:
        if self.seed is not None and (
            isinstance(self.seed, bool)
            or not isinstance(self.seed, int | np.integer)
            or self.seed < 0
        ):
            raise SensorConfigError(f'seed must be None or an integer >= 0, got {self.seed!r}')
        for name, cls in (
            ('ocelli', OcelliConfig),
            ('compass', CompassConfig),
            ('halteres', HalteresConfig),
        ):
            if not isinstance(getattr(self, name), cls):
                raise TypeError(f'{name} must be a {cls.__name__}')

    def noiseless(self) -> SensorSuiteConfig:
        """The same sensors with ideal noise models (no noise, bias or scale error)."""
        zero = NoiseModel.zero()
        return replace(
            self,
            ocelli=replace(self.ocelli, noise=zero),
            compass=replace(self.compass, noise=zero),
            halteres=replace(self.halteres, noise=zero),
        )


class SensorReading(NamedTuple):
    """One wingbeat of every sensor (leading axes: none for one insect, (N,) for a batch).

    Attributes
    ----------
    ocelli_receptors : (..., 4) wingbeat-mean I(P1..P4) [relative radiance], noise-free
    ocelli_raw : (..., 2) Eq. 2 (y1_o, y2_o) [relative radiance]
    compass_raw : (...) strain-gauge force y_c [N]
    halteres_raw : (..., 3) Eq. 7 outputs y1_h..y3_h [raw units]
    y : (..., 6) calibrated [roll, pitch, yaw, w_x, w_y, w_z] [rad, rad/s]
    """

    ocelli_receptors: NDArray[np.float64]
    ocelli_raw: NDArray[np.float64]
    compass_raw: NDArray[np.float64]
    halteres_raw: NDArray[np.float64]
    y: NDArray[np.float64]


class SensorSuite:
    """Ocelli, compass and halteres measuring one wingbeat of fine-step samples.

    Parameters
    ----------
    config : SensorSuiteConfig, optional
    """

    def __init__(self, config: SensorSuiteConfig | None = None) -> None:
        self.config = config if config is not None else SensorSuiteConfig()
        self.ocelli = Ocelli(self.config.ocelli)
        self.compass = Compass(self.config.compass)
        self.halteres = Halteres(self.config.halteres)
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        """Restart the noise streams (from ``seed``, or from the configured seed)."""
        s = self.config.seed if seed is None else seed
        if s is None:  # one fresh entropy draw shared by the three spawned streams
            s = int(np.random.SeedSequence().entropy)
        self._rng = sensor_generators(s)  # one spawn, the streams of sensor_generator

    def measure_batch(self, R: ArrayLike, omega_rad_s: ArrayLike,
                      rngs: Mapping[str, object] | None = None) -> SensorReading:
        """Measure one wingbeat of N insects.

        Parameters
        ----------
        R : array_like, shape (N, n, 3, 3)
            Body-to-fixed rotations at the n fine-step samples of the wingbeat.
        omega_rad_s : array_like, shape (N, n, 3)
            Body angular rates at the same samples [rad/s; body].
        rngs : mapping of 'ocelli', 'compass', 'halteres' to noise sources, optional
            Each with ``standard_normal(shape)`` (a numpy Generator, or per-insect streams such
            as mfi_gym's); default the suite's own generators.

        Returns
        -------
        SensorReading
            Fields with a leading N axis.

        Raises
        ------
        SensorInputError
            On wrong shapes, mismatched sample counts or non-finite samples.
        """
        R = check_rotations(R)
        om = check_rates(omega_rad_s)
        if R.ndim != 4 or om.ndim != 3 or R.shape[:2] != om.shape[:2]:
            raise SensorInputError(
                f'expected R (N, n, 3, 3) and omega (N, n, 3) with the same N and n, '
                f'found {R.shape} and {om.shape}'
            )
        rng = self._rng if rngs is None else rngs
        oc = self.ocelli.measure(R, rng['ocelli'])
        co = self.compass.measure(R, rng['compass'])
        ha = self.halteres.measure(om, rng['halteres'])
        y = np.concatenate([oc.roll_pitch_rad, co.yaw_rad[..., None], ha.rates_rad_s], axis=-1)
        return SensorReading(oc.receptors, oc.raw, co.raw, ha.raw, y)

    def measure(self, R: ArrayLike, omega_rad_s: ArrayLike) -> SensorReading:
        """Measure one wingbeat of one insect: R (n, 3, 3), omega (n, 3); fields without N axis."""
        R = np.asarray(R, dtype=float)
        om = np.asarray(omega_rad_s, dtype=float)
        if R.ndim != 3 or om.ndim != 2:
            raise SensorInputError(
                f'expected R (n, 3, 3) and omega (n, 3), found {R.shape} and {om.shape}'
            )
        batch = self.measure_batch(R[None], om[None])
        return SensorReading(*(np.asarray(f)[0] for f in batch))
