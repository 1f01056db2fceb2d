"""Why the plain LQR does not recover from upside down (issue 11, item 5), measured.

Three measurements, each against an independent expectation:

* :func:`proposition1_check`: the ocelli signals over random attitudes on the whole sphere,
  including below the horizon (r33 < 0), against the bounds of the paper's Proposition 1,
  k_min r32 <= y1 <= k_max r32 and k_min r31 <= y2 <= k_max r31 (the sensor model's own
  k_min, k_max of :func:`mfi_sensors.ocelli.proposition1_constants`); and what the calibrated
  roll reads at a true roll near 180 deg (Prop. 1 forces |y1| <= k_max |r32| = k_max sin(delta)).
* :func:`compass_when_inverted`: the compass yaw estimate against the true yaw at roll 0 and at
  roll 180 deg (r12 = -cos(roll) sin(yaw) ... flips with cos(roll)).
* :func:`inverted_linearisation`: the plain LQR loop linearised about the inverted hover: the
  angle kinematics there are roll' = w_x, pitch' = -w_y, yaw' = -w_z, and the sensors read
  (-delta roll, pitch, -yaw) (ocelli: sin(pi + d) = -sin d; compass: the sign flip), so the loop
  is x+ = A_inv x - B K S x. Its eigenvalues outside the unit circle say how fast the insect
  leaves the inverted equilibrium: with the LQR's strong rate damping the escape is slow, the
  time to leave a 1 deg offset about ln(90 / 1) / ln |z_max| wingbeats.
* :func:`recovery_times`: the plain (and tilt_recovery) loop flown on the batch plant from a
  range of initial rolls, against that prediction.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .lqr import ControllerConfig, LqrController, design_lqr
from .model_file import IdentifiedModel

#: Scales of the LQR's rate gains compared in :func:`inverted_linearisation`.
RATE_GAIN_SCALES = (1.0, 0.5, 0.25)

__all__ = ['RATE_GAIN_SCALES', 'compass_when_inverted', 'inverted_linearisation',
           'plot_proposition1', 'plot_recovery', 'proposition1_check', 'recovery_times']


def _random_rotations(n: int, rng: np.random.Generator) -> np.ndarray:
    """n rotations uniform on SO(3) (unit quaternions from normals)."""
    q = rng.standard_normal((n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], axis=1)


def proposition1_check(n: int = 3000, seed: int = 0) -> dict:
    """Ocelli signals against Prop. 1 over the sphere (noise-free). Returns the ratios y/r, the
    fraction of attitudes inside the bounds above and below the horizon, and the calibrated roll
    at roll 180 - d deg."""
    from mfi_common.rotation import matrix_from_euler
    from mfi_sensors.ocelli import Ocelli, proposition1_constants

    oc = Ocelli()
    k = proposition1_constants()
    R = _random_rotations(n, np.random.default_rng(seed))
    y = oc.signals(R)
    r31, r32, r33 = R[:, 2, 0], R[:, 2, 1], R[:, 2, 2]
    tol = 1e-9

    def inside(sig: np.ndarray, r: np.ndarray) -> np.ndarray:
        lo, hi = np.minimum(k.k_min * r, k.k_max * r), np.maximum(k.k_min * r, k.k_max * r)
        return (sig >= lo - tol) & (sig <= hi + tol)

    ok = inside(y[:, 0], r32) & inside(y[:, 1], r31)
    below = r33 < 0
    deltas = np.array([1.0, 5.0, 10.0, 30.0, 60.0, 90.0])
    roll_read = [float(np.degrees(oc.estimate(oc.signals(matrix_from_euler(np.radians(180 - d),
                                                                           0.0, 0.0)))[0]))
                 for d in deltas]
    return {'k_min': float(k.k_min), 'k_o': float(k.k_o), 'k_max': float(k.k_max),
            'n': int(n), 'inside_above_horizon': float(np.mean(ok[~below])),
            'inside_below_horizon': float(np.mean(ok[below])),
            'R': R, 'y': y,
            'true_roll_deg': (180 - deltas).tolist(), 'ocelli_roll_deg': roll_read}


def compass_when_inverted(yaws_deg: Sequence[float] = (-60, -30, -10, 10, 30, 60)) -> dict:
    """Compass yaw estimate at roll 0 and at roll 180 deg for the given true yaws."""
    from mfi_common.rotation import matrix_from_euler
    from mfi_sensors.compass import Compass

    c = Compass()
    out = {'true_yaw_deg': list(map(float, yaws_deg))}
    for roll in (0.0, 180.0):
        R = np.stack([matrix_from_euler(np.radians(roll), 0.0, np.radians(y)) for y in yaws_deg])
        out[f'roll_{roll:.0f}_yaw_read_deg'] = np.degrees(c.estimate(c.signal(R))).tolist()
    return out


def inverted_linearisation(model: IdentifiedModel, Q=None, R=None) -> dict:
    """Eigenvalues of the plain LQR loop about the upright and the inverted hover."""
    d = design_lqr(model.A, model.B, Q, R)
    T = model.wingbeat_period_s
    S = np.diag([-1.0, 1.0, -1.0, 1.0, 1.0, 1.0])  # what the sensors read when inverted
    A_inv = model.A.copy()
    A_inv[:3, 3:] = T * np.diag([1.0, -1.0, -1.0])  # roll' = w_x, pitch' = -w_y, yaw' = -w_z
    up = np.linalg.eigvals(model.A - model.B @ d.K)
    inv, vec = np.linalg.eig(A_inv - model.B @ d.K @ S)
    zmax = float(np.max(np.abs(inv)))
    unstable = [{'z': float(abs(z)), 'angle': ('roll', 'pitch', 'yaw')[int(np.argmax(
        np.abs(vec[:3, i])))]} for i, z in enumerate(inv) if abs(z) > 1]

    def escape(z: float) -> float | None:
        return float(np.log(90.0) / np.log(z)) if z > 1 else None

    # The rate feedback sets the escape speed: the loop leaves the inverted point at about
    # k_angle / k_rate per wingbeat; scaling the rate columns of K shows it.
    by_rate_gain = {}
    for f in RATE_GAIN_SCALES:
        Kf = d.K.copy()
        Kf[:, 3:] *= f
        z = float(np.max(np.abs(np.linalg.eigvals(A_inv - model.B @ Kf @ S))))
        by_rate_gain[f] = {'max_abs_z': z, 'escape_wingbeats_1deg_to_90deg': escape(z),
                           'upright_max_abs_z': float(np.max(np.abs(np.linalg.eigvals(
                               model.A - model.B @ Kf))))}
    return {'K': d.K, 'upright_poles': up, 'inverted_poles': inv, 'inverted_max_abs': zmax,
            'unstable_modes': unstable, 'escape_wingbeats_1deg_to_90deg': escape(zmax),
            'by_rate_gain_scale': by_rate_gain}


def recovery_times(model: IdentifiedModel, initial_roll_deg: Sequence[float], n_wingbeats: int,
                   large_angle: str = 'none', seed: int = 7, rate_gain_scale: float = 1.0) -> dict:
    """Fly the loop from each initial roll (pitch, yaw 0) on the batch plant with the default
    sensors (seed ``seed``), the LQR's rate gains times ``rate_gain_scale``; per roll the roll
    series and the first wingbeat with |roll| < 90 deg and the settling time (5% band)."""
    from mfi_sensors.suite import SensorSuiteConfig

    from .closed_loop import fly_insects
    from .metrics import step_metrics

    out = {'initial_roll_deg': list(map(float, initial_roll_deg)), 'roll_deg': [],
           'below_90_wingbeat': [], 'settling_wingbeats': []}
    ctrls = []
    K = design_lqr(model.A, model.B).K.copy()
    K[:, 3:] *= rate_gain_scale
    for _ in initial_roll_deg:
        c = LqrController(K, ControllerConfig(large_angle=large_angle))
        c.set_setpoint([0.0] * 6)
        ctrls.append(c)
    e0 = np.array([[np.radians(r), 0.0, 0.0] for r in initial_roll_deg])
    res = fly_insects(ctrls, e0, n_wingbeats,
                      [SensorSuiteConfig(seed=seed) for _ in initial_roll_deg], keep_thorax=False)
    for i in range(len(initial_roll_deg)):
        roll = np.unwrap(res.truth[i, :, 0])
        roll = roll - 2 * np.pi * np.round(roll[-1] / (2 * np.pi))
        out['roll_deg'].append(np.degrees(roll).tolist())
        below = np.flatnonzero(np.abs(roll) < np.pi / 2)
        out['below_90_wingbeat'].append(int(below[0]) if below.size else None)
        m = step_metrics(res.truth[i, :, 0], 0.0)
        out['settling_wingbeats'].append(m['settling_time_wingbeats'])
    return out


def plot_proposition1(check: dict, path) -> None:
    """y1 against r32 and y2 against r31 over the sphere, above and below the horizon, with the
    Prop. 1 bounds; and the calibrated roll against the true roll near 180 deg."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    R, y = check['R'], check['y']
    below = R[:, 2, 2] < 0
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    r = np.linspace(-1, 1, 3)
    for ax, j, col, name in ((axes[0], 0, 1, 'y1 vs r32'), (axes[1], 1, 0, 'y2 vs r31')):
        ax.plot(R[~below, 2, col], y[~below, j], '.', ms=2, label='r33 > 0 (above horizon)')
        ax.plot(R[below, 2, col], y[below, j], '.', ms=2, label='r33 < 0 (below horizon)')
        for kk, ls in (('k_min', ':'), ('k_o', '-'), ('k_max', '--')):
            ax.plot(r, check[kk] * r, 'k' + ls, lw=0.8, label=f'{kk} r')
        f_up, f_down = check['inside_above_horizon'], check['inside_below_horizon']
        ax.set_title(f'{name}: inside the Prop. 1 bounds\n{100 * f_up:.1f}% above, '
                     f'{100 * f_down:.1f}% below the horizon',
                     fontsize=10)
        ax.set_xlabel(name.split(' vs ')[1])
        ax.set_ylabel(name.split(' vs ')[0] + ' [relative radiance]')
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    ax = axes[2]
    ax.plot(check['true_roll_deg'], check['ocelli_roll_deg'], 'o-', label='ocelli roll estimate')
    ax.plot(check['true_roll_deg'], [180 - t for t in check['true_roll_deg']], 'k:',
            label='180 - roll (what asin(r32) gives)')
    ax.set_xlabel('true roll [deg] (pitch, yaw 0)')
    ax.set_ylabel('calibrated roll [deg]')
    ax.set_title('near upside down the ocelli read 180 - roll', fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_recovery(times: dict, inverted: dict, path, title: str) -> None:
    """Roll against wingbeats from each initial roll, with the linearised escape prediction
    (``inverted``: max_abs_z and escape_wingbeats_1deg_to_90deg of the loop flown)."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.8))
    for r0, roll, b90 in zip(times['initial_roll_deg'], times['roll_deg'],
                             times['below_90_wingbeat'], strict=True):
        ax.plot(roll, label=f'roll(0) = {r0:.0f} deg: |roll| < 90 at {b90}')
    ax.axhline(90, color='k', ls=':', lw=0.8)
    ax.axhline(-90, color='k', ls=':', lw=0.8)
    esc = inverted['escape_wingbeats_1deg_to_90deg']
    lin = (f"\nlinearised about upside down: |z|max {inverted['max_abs_z']:.4f}, 1 -> 90 deg in "
           f"~{esc:.0f} wingbeats") if esc else ''
    ax.set_title(title + lin, fontsize=10)
    ax.set_xlabel('wingbeat')
    ax.set_ylabel('roll [deg] (truth)')
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
