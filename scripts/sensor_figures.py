"""Plot each sensor's output against truth over a run (the middle rows of the paper's Figs. 9, 10).

``mfi_sensors.figures.plot_sensors`` plots the plant's per-wingbeat fine-step samples; ``run``
produces an open-loop run with ``mfi_sim.plant.Plant`` when it is importable (``source='auto'`` or
``'plant'``), else a synthetic manoeuvre with flapping pitch-rate harmonics
(``mfi_sensors.synthetic``), and plots it.

    python scripts/sensor_figures.py --outdir /tmp/figs [--wingbeats 60] [--source synthetic]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)
import numpy as np

from mfi_common.rotation import matrix_from_euler
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ
from mfi_sensors.figures import plot_sensors
from mfi_sensors.suite import SensorSuite, SensorSuiteConfig
from mfi_sensors.synthetic import flapping_maneuver

# Initial attitude of the open-loop plant run [rad]: a small tilt so roll and pitch move.
PLANT_INITIAL_EULER_RAD = (np.deg2rad(5.0), np.deg2rad(-3.0), 0.0)
# Wingbeat frequency of the runs [Hz]: the nominal one.
FREQUENCY_HZ = WINGBEAT_FREQUENCY_HZ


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
