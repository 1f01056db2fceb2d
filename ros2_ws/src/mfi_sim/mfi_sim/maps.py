"""Emergent maps of the paper's Figs. 6 and 7, computed by simulation.

Random Eq. 11 parameters (and, for the lift map, random frequencies) are held for a few wingbeats
from the steady wing motion, and the wingbeat-mean body torque and force of the last wingbeat are
fitted by least squares with an intercept:

* Fig. 6 left: tau_roll against gamma;   Fig. 6 right: mean lift f_z against frequency;
* Fig. 7: tau_pitch and tau_yaw against alpha_l and alpha_r.

Every torque axis is fitted against all three parameters, so the cross-coupling is reported too.
The aerodynamic loads do not depend on the body's attitude or rate (aero.py), so the body's motion
during these few wingbeats does not change the maps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

from .params import PlantConfig
from .plant import BatchPlant

# Wingbeats held per sample; the calibrated thorax settles to 5% within 1.4 wingbeats from rest
# (thorax.py) and starts here on the symmetric steady motion, so the third wingbeat is steady.
SETTLE_WINGBEATS = 3
# Frequency span of the lift map [Hz]: +-20% around the paper's 150 Hz would saturate the corner
# inputs above ~152 Hz (inputs grow like f^2, corner peak 9.7 uNm at 150 Hz), so the span ends at
# the design frequency: 120-160 Hz keeps nearly all random commands inside the limit.
LIFT_FREQUENCY_RANGE_HZ = (120.0, 160.0)
# Weight of the 100 mg insect [N] (paper: 100 mg; g = 9.80665 m/s^2).
STANDARD_GRAVITY_M_S2 = 9.80665
AXES = ('roll', 'pitch', 'yaw')
PARAMS = ('gamma', 'alpha_l', 'alpha_r')


@dataclass(frozen=True)
class LinearFit:
    """``y ~ intercept + coef @ x`` by least squares; ``r2`` the coefficient of determination."""

    intercept: float
    coef: NDArray[np.float64]
    r2: float


def fit_linear(X: NDArray, y: NDArray) -> LinearFit:
    """Least-squares fit with intercept; X shape (m, p), y shape (m,)."""
    A = np.column_stack([np.ones(len(y)), X])
    sol, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = y - A @ sol
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res**2)) / ss_tot if ss_tot > 0 else 1.0
    return LinearFit(float(sol[0]), sol[1:], r2)


def simulate_means(
    params: NDArray,
    frequency_hz: NDArray | float = WINGBEAT_FREQUENCY_HZ,
    config: PlantConfig | None = None,
    settle_wingbeats: int = SETTLE_WINGBEATS,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Wingbeat-mean body torque [N m] and force [N] (body frame) of the last held wingbeat.

    params shape (m, 3) (gamma, alpha_l, alpha_r); returns two arrays of shape (m, 3).
    """
    params = np.atleast_2d(np.asarray(params, dtype=float))
    plant = BatchPlant(config or PlantConfig(), params.shape[0])
    plant.reset(thorax='steady')
    for _ in range(settle_wingbeats):
        wb = plant.step_wingbeat(params, frequency_hz, record=False)
    return wb.mean_torque_body_Nm, wb.mean_force_body_N


@dataclass(frozen=True)
class TorqueMap:
    """Fig. 6 (left) and Fig. 7 maps: each torque axis fitted on (gamma, alpha_l, alpha_r)."""

    params: NDArray[np.float64]
    torque_Nm: NDArray[np.float64]  # noqa: N815 (unit suffix, docs/architecture.md)
    fits: dict[str, LinearFit]
    roll_on_gamma: LinearFit
    pitch_on_alphas: LinearFit
    yaw_on_alphas: LinearFit

    def coupling(self) -> dict[str, float]:
        """Cross terms relative to the main term of the same axis (dimensionless)."""
        f = self.fits
        pitch_main = 0.5 * (abs(f['pitch'].coef[1]) + abs(f['pitch'].coef[2]))
        yaw_main = 0.5 * (abs(f['yaw'].coef[1]) + abs(f['yaw'].coef[2]))
        return {
            'roll_alpha_l/roll_gamma': abs(f['roll'].coef[1] / f['roll'].coef[0]),
            'roll_alpha_r/roll_gamma': abs(f['roll'].coef[2] / f['roll'].coef[0]),
            'pitch_gamma/pitch_alpha': abs(f['pitch'].coef[0]) / pitch_main,
            'yaw_gamma/yaw_alpha': abs(f['yaw'].coef[0]) / yaw_main,
        }


def torque_map(
    n_samples: int = 200,
    rng: np.random.Generator | None = None,
    config: PlantConfig | None = None,
    frequency_hz: float = WINGBEAT_FREQUENCY_HZ,
) -> TorqueMap:
    """Mean torques for uniformly random (gamma, alpha_l, alpha_r) in [-1, 1]^3 and their fits."""
    rng = rng if rng is not None else np.random.default_rng(0)
    P = rng.uniform(-1.0, 1.0, size=(n_samples, 3))
    tau, _ = simulate_means(P, frequency_hz, config)
    fits = {ax: fit_linear(P, tau[:, i]) for i, ax in enumerate(AXES)}
    return TorqueMap(
        params=P,
        torque_Nm=tau,
        fits=fits,
        roll_on_gamma=fit_linear(P[:, :1], tau[:, 0]),
        pitch_on_alphas=fit_linear(P[:, 1:], tau[:, 1]),
        yaw_on_alphas=fit_linear(P[:, 1:], tau[:, 2]),
    )


@dataclass(frozen=True)
class LiftMap:
    """Fig. 6 (right): mean lift against frequency for random Eq. 11 parameters."""

    frequency_hz: NDArray[np.float64]
    params: NDArray[np.float64]
    lift_N: NDArray[np.float64]  # noqa: N815 (unit suffix, docs/architecture.md)
    fit: LinearFit
    lift_150hz_symmetric_N: float  # noqa: N815 (unit suffix, docs/architecture.md)
    weight_N: float  # noqa: N815 (unit suffix, docs/architecture.md)


def lift_map(
    n_samples: int = 200,
    rng: np.random.Generator | None = None,
    config: PlantConfig | None = None,
    frequency_range_hz: tuple[float, float] = LIFT_FREQUENCY_RANGE_HZ,
) -> LiftMap:
    """Mean body-z force for random frequency and parameters; linear fit in frequency."""
    config = config or PlantConfig()
    rng = rng if rng is not None else np.random.default_rng(1)
    f = rng.uniform(*frequency_range_hz, size=n_samples)
    P = rng.uniform(-1.0, 1.0, size=(n_samples, 3))
    _, F = simulate_means(P, f, config)
    _, F0 = simulate_means(np.zeros((1, 3)), WINGBEAT_FREQUENCY_HZ, config)
    return LiftMap(
        frequency_hz=f,
        params=P,
        lift_N=F[:, 2],
        fit=fit_linear(f[:, None], F[:, 2]),
        lift_150hz_symmetric_N=float(F0[0, 2]),
        weight_N=config.body.mass_kg * STANDARD_GRAVITY_M_S2,
    )


def summary(tm: TorqueMap, lm: LiftMap) -> str:
    """Human-readable report of both maps (torques in uNm, forces in mN)."""
    lines = ['torque fits [uNm per unit parameter], tau = c0 + c_gamma g + c_al al + c_ar ar:']
    for ax in AXES:
        f = tm.fits[ax]
        c = 1e6 * f.coef
        lines.append(
            f'  {ax:5s}: c0 {1e6 * f.intercept:+.3f}  c_gamma {c[0]:+.3f}  c_al {c[1]:+.3f}  '
            f'c_ar {c[2]:+.3f}  R2 {f.r2:.4f}'
        )
    lines.append(f'  roll on gamma only: R2 {tm.roll_on_gamma.r2:.4f}')
    lines.append(f'  pitch on alphas only: R2 {tm.pitch_on_alphas.r2:.4f}')
    lines.append(f'  yaw on alphas only: R2 {tm.yaw_on_alphas.r2:.4f}')
    for k, v in tm.coupling().items():
        lines.append(f'  coupling {k}: {v:.3f}')
    lines.append(
        f'lift fit: f_z = {1e3 * lm.fit.intercept:+.4f} mN '
        f'+ {1e6 * lm.fit.coef[0]:.4f} uN/Hz * f, '
        f'R2 {lm.fit.r2:.4f} over {lm.frequency_hz.min():.0f}-{lm.frequency_hz.max():.0f} Hz'
    )
    lines.append(
        f'lift at 150 Hz (symmetric): {1e3 * lm.lift_150hz_symmetric_N:.4f} mN = '
        f'{lm.lift_150hz_symmetric_N / lm.weight_N:.3f} x weight ({1e3 * lm.weight_N:.4f} mN)'
    )
    return '\n'.join(lines)
