"""Plot each sensor's output against truth over a run (the middle rows of the paper's Figs. 9, 10).

``plot_sensors`` takes the plant's per-wingbeat fine-step samples; ``run`` produces an open-loop
run with ``mfi_sim.plant.Plant`` when it is importable (``source='auto'`` or ``'plant'``), else a
synthetic manoeuvre with flapping pitch-rate harmonics (``mfi_sensors.synthetic``), and plots it.

    python scripts/sensor_figures.py --outdir /tmp/figs [--wingbeats 60] [--source synthetic]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use('Agg')

import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import ArrayLike

_ROOT = Path(__file__).resolve().parents[1]
for _pkg in ('mfi_sensors', 'mfi_sim'):
    _p = str(_ROOT / 'ros2_ws' / 'src' / _pkg)
    if _p not in sys.path:
        sys.path.insert(0, _p)

from mfi_common.rotation import (  # noqa: E402
    euler_from_matrix,
    matrix_from_euler,
    mean_euler_angles,
)
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ  # noqa: E402
from mfi_sensors.suite import SensorSuite, SensorSuiteConfig  # noqa: E402
from mfi_sensors.synthetic import flapping_maneuver  # noqa: E402

# Initial attitude of the open-loop plant run [rad]: a small tilt so roll and pitch move.
PLANT_INITIAL_EULER_RAD = (np.deg2rad(5.0), np.deg2rad(-3.0), 0.0)
# Wingbeat frequency of the runs [Hz]: the nominal one.
FREQUENCY_HZ = WINGBEAT_FREQUENCY_HZ


def plot_sensors(
    R_samples_per_wingbeat: ArrayLike,
    omega_samples_per_wingbeat: ArrayLike,
    outdir: str | Path,
    suite: SensorSuite | None = None,
    name: str = 'sensors.png',
    title: str = 'Sensor outputs against truth',
) -> Path:
    """Plot angles and rates (truth per sample, wingbeat mean, sensor output per wingbeat).

    Parameters
    ----------
    R_samples_per_wingbeat : array_like, shape (K, n, 3, 3)
        Body-to-fixed rotations at the fine-step samples of K wingbeats.
    omega_samples_per_wingbeat : array_like, shape (K, n, 3)
        Body rates at the same samples [rad/s; body].
    outdir : str or Path
        Folder to write into (created if missing).
    suite : SensorSuite, optional
        Sensors to use (default: default suite, seed 0, with noise).

    Returns
    -------
    Path
        The written PNG.
    """
    R = np.asarray(R_samples_per_wingbeat, dtype=float)
    om = np.asarray(omega_samples_per_wingbeat, dtype=float)
    suite = suite if suite is not None else SensorSuite()
    K, n = om.shape[:2]
    y = np.stack([suite.measure(R[k], om[k]).y for k in range(K)])
    euler = euler_from_matrix(R.reshape(-1, 3, 3))
    euler[:, 2] = np.unwrap(euler[:, 2])
    t_fine = (np.arange(K * n) + 1.0) / n  # [wingbeats]
    t_beat = np.arange(1, K + 1)  # each reading is available at the end of its wingbeat
    mean_euler = mean_euler_angles(R)
    mean_euler[:, 2] = np.unwrap(mean_euler[:, 2])  # drawn over the unwrapped samples
    mean_om = om.mean(axis=1)
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    labels = (('roll', 'pitch', 'yaw'), ('$\\omega_x$', '$\\omega_y$', '$\\omega_z$'))
    sensors = (('ocelli', 'ocelli', 'compass'), ('halteres',) * 3)
    for row, (truth_fine, truth_mean, units) in enumerate(
        ((euler, mean_euler, 'deg'), (om.reshape(-1, 3), mean_om, 'deg/s'))
    ):
        for col in range(3):
            ax = axes[row, col]
            ax.plot(t_fine, np.rad2deg(truth_fine[:, col]), color='0.7', lw=0.6, label='true')
            ax.plot(
                t_beat, np.rad2deg(truth_mean[:, col]), 'k-', lw=1.2, label='true, wingbeat mean'
            )
            ax.step(
                t_beat,
                np.rad2deg(y[:, 3 * row + col]),
                'r-',
                where='post',
                lw=1.0,
                label=sensors[row][col],
            )
            ax.set_ylabel(f'{labels[row][col]} [{units}]')
            ax.grid(alpha=0.3)
            if row == 1:
                ax.set_xlabel('time [wingbeats]')
            ax.legend(fontsize=7, loc='best')
    fig.suptitle(title)
    fig.tight_layout()
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / name
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _plant_run(n_wingbeats: int) -> tuple[np.ndarray, np.ndarray]:
    """Open-loop plant run with zero steering commands from a small tilt."""
    from mfi_sim.plant import KinematicCommand, Plant, PlantConfig

    plant = Plant(PlantConfig())
    plant.reset(R0=matrix_from_euler(*PLANT_INITIAL_EULER_RAD), omega0_rad_s=np.zeros(3))
    cmd = KinematicCommand(gamma=0.0, alpha_l=0.0, alpha_r=0.0, frequency_hz=FREQUENCY_HZ)
    Rs, oms = [], []
    for _ in range(n_wingbeats):
        wb = plant.step_wingbeat(cmd)
        Rs.append(wb.R)
        oms.append(wb.omega_rad_s)
    return np.stack(Rs), np.stack(oms)


def run(
    outdir: str | Path,
    n_wingbeats: int = 60,
    source: str = 'auto',
    seed: int = 0,
) -> dict[str, object]:
    """Produce a run and plot it.

    Parameters
    ----------
    outdir : folder for the figure
    n_wingbeats : number of wingbeats
    source : ``'auto'`` (plant if ``mfi_sim.plant`` imports, else synthetic), ``'plant'`` or
        ``'synthetic'``
    seed : noise seed of the sensor suite

    Returns
    -------
    dict with ``'path'`` (the PNG) and ``'source'`` (what was used)
    """
    if source not in ('auto', 'plant', 'synthetic'):
        raise ValueError(f"source must be one of ('auto', 'plant', 'synthetic'), got {source!r}")
    used = source
    if source == 'auto':
        try:
            import mfi_sim.plant  # noqa: F401
        except ImportError:
            used = 'synthetic'
        else:
            used = 'plant'
    if used == 'plant':
        R, om = _plant_run(n_wingbeats)
        title = 'Sensors over an open-loop plant run'
    else:
        R, om, _ = flapping_maneuver(n_wingbeats=n_wingbeats, frequency_hz=FREQUENCY_HZ)
        title = 'Sensors over a synthetic manoeuvre (flapping pitch-rate harmonics)'
    suite = SensorSuite(SensorSuiteConfig(seed=seed))
    path = plot_sensors(R, om, outdir, suite=suite, name=f'sensors_{used}.png', title=title)
    return {'path': path, 'source': used}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description='Plot sensor outputs against truth.')
    parser.add_argument('--outdir', default='figures')
    parser.add_argument('--wingbeats', type=int, default=60)
    parser.add_argument('--source', choices=('auto', 'plant', 'synthetic'), default='auto')
    parser.add_argument('--seed', type=int, default=0)
    args = parser.parse_args(argv)
    res = run(args.outdir, args.wingbeats, args.source, args.seed)
    print(f'wrote {res["path"]} ({res["source"]} run)')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
