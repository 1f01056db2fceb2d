"""Each sensor's output against truth over a run (the middle rows of the paper's Figs. 9, 10).

ROS-free (matplotlib, Agg backend): ``plot_sensors`` takes the plant's per-wingbeat fine-step
samples and writes one PNG. scripts/sensor_figures.py is its command line.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')

import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import ArrayLike

from mfi_common.rotation import euler_from_matrix, mean_euler_angles

from .suite import SensorSuite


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
