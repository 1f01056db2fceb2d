"""The LQR loop flown in-process on the real plant: ``mfi_sim.plant.BatchPlant`` with one
``mfi_sensors.suite.SensorSuite`` per insect (no ROS), for closed-loop checks over noise seeds
(:func:`fly_closed_loop`) and over perturbed plants, sensors and models (:func:`fly_insects`,
mfi_control.robustness): every insect may have its own plant configuration, still stepped by one
BatchPlant call per wingbeat.

It is the loop of the node graph (docs/interfaces.md), written once more without messages: the
plant starts on the hover orbit with the steady thorax (initial.thorax: steady); the sensors
measure the pre-flight hold (wingbeat -1), whose readings give command 0; wingbeat k is flown with
command k, its readings y(k) give command k + 1 = sat(-K (y(k) - y_ref)), with the ocelli receptor
intensities for 'tilt_recovery', as controller_node passes them. The hold is measured at the
planned mean rate, as plant_node publishes it (not the orbit's start-of-wingbeat rate: that made
command 0 a saturated pitch command the graph never sent), so both paths fly the same commands
(tests/graph/test_robustness_graph.py).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

from .errors import ControlConfigError
from .lqr import LqrController
from .model_file import N_INPUTS, N_STATES

__all__ = ['ClosedLoopResult', 'InsectsResult', 'fly_closed_loop', 'fly_insects']


@dataclass(frozen=True)
class ClosedLoopResult:
    """Per-wingbeat record of N insects, k = 0 .. K-1.

    Attributes
    ----------
    y : (N, K, 6) sensor measurement of wingbeat k [rad, rad/s]
    truth : (N, K, 6) wingbeat-mean state [mean Euler, mean rate]
    u : (N, K, 3) command flown in wingbeat k
    thorax_input_uNm : (N, K, n, 2, 2) fine-step thorax inputs [uNm]
    """

    y: np.ndarray
    truth: np.ndarray
    u: np.ndarray
    thorax_input_uNm: np.ndarray  # noqa: N815 (unit suffix)


@dataclass(frozen=True)
class InsectsResult:
    """Per-wingbeat record of N (possibly different) insects, k = 0 .. K-1.

    Attributes
    ----------
    y : (N, K, 6) sensor measurement of wingbeat k [rad, rad/s]
    truth : (N, K, 6) wingbeat-mean state [mean Euler, mean rate]
    u : (N, K, 3) command flown in wingbeat k
    peak_thorax_uNm : (N, K) largest |thorax input| of wingbeat k [uNm]
    thorax_input_uNm : (N, K, n, 2, 2) fine-step thorax inputs [uNm], or None (not kept)
    """

    y: np.ndarray
    truth: np.ndarray
    u: np.ndarray
    peak_thorax_uNm: np.ndarray  # noqa: N815 (unit suffix)
    thorax_input_uNm: np.ndarray | None  # noqa: N815 (unit suffix)


def fly_insects(
    controllers: Sequence[LqrController],
    euler0_rad: np.ndarray,
    n_wingbeats: int,
    sensor_configs: Sequence[object],
    omega0_rad_s: np.ndarray | None = None,
    plant_configs: Sequence[object] | None = None,
    frequency_hz: float = WINGBEAT_FREQUENCY_HZ,
    keep_thorax: bool = True,
    progress: Callable[[int], None] | None = None,
) -> InsectsResult:
    """Fly N insects, each with its controller, initial state, sensors and (optionally) plant.

    Parameters
    ----------
    controllers : one LqrController per insect (each holds its setpoint and state)
    euler0_rad : (N, 3) or (3,) initial (roll, pitch, yaw) [rad], Z-Y-X
    n_wingbeats : wingbeats flown (>= 1)
    sensor_configs : one mfi_sensors.suite.SensorSuiteConfig per insect (its seed, noise, gains)
    omega0_rad_s : (N, 3) or (3,) initial wingbeat-mean body rate [rad/s; body] (default 0)
    plant_configs : one mfi_sim.params.PlantConfig per insect (default: all the default plant);
        all of them are stepped by one BatchPlant call per wingbeat
    frequency_hz : wingbeat frequency [Hz]
    keep_thorax : keep the fine-step thorax inputs (N x K x n x 4 floats) or only their peaks
    progress : called with 1 after each wingbeat
    """
    from mfi_common.rotation import matrix_from_euler
    from mfi_sensors.suite import SensorSuite
    from mfi_sim.params import PlantConfig
    from mfi_sim.plant import BatchPlant
    from mfi_sim.trim import hover_rate_offset

    N, K = len(controllers), int(n_wingbeats)
    if K < 1:
        raise ControlConfigError(f'n_wingbeats: must be >= 1, found {n_wingbeats}')
    if N < 1 or len(sensor_configs) != N:
        raise ControlConfigError(
            f'sensor_configs: expected one per controller ({N}), found {len(sensor_configs)}')
    if plant_configs is not None and len(plant_configs) != N:
        raise ControlConfigError(
            f'plant_configs: expected one per controller ({N}), found {len(plant_configs)}')
    configs = list(plant_configs) if plant_configs is not None else [PlantConfig()] * N
    plant = BatchPlant(configs[0], N, insect_configs=configs)
    n = plant.steps_per_wingbeat
    e0 = np.broadcast_to(np.asarray(euler0_rad, dtype=float), (N, 3))
    R0 = np.stack([matrix_from_euler(*e) for e in e0])
    mean_w0 = np.broadcast_to(np.zeros(3) if omega0_rad_s is None else
                              np.asarray(omega0_rad_s, dtype=float), (N, 3))
    # Start on each insect's own hover orbit (the offset depends on the wings and the thorax),
    # as the plant node does with its configuration.
    offsets: dict = {}
    for c in configs:
        if c not in offsets:
            offsets[c] = hover_rate_offset(c)
    w0 = mean_w0 + np.stack([offsets[c] for c in configs])
    suites = [SensorSuite(c) for c in sensor_configs]
    plant.reset(R0, w0, thorax='steady')
    y = np.empty((N, K, N_STATES))
    truth = np.empty((N, K, N_STATES))
    u = np.empty((N, K, N_INPUTS))
    peak = np.empty((N, K))
    thorax = np.empty((N, K, n, 2, 2)) if keep_thorax else None

    def command(R: np.ndarray, omega: np.ndarray) -> tuple[np.ndarray, list]:
        readings = [s.measure(R[i], omega[i]) for i, s in enumerate(suites)]
        return np.stack([c.step(r.y, ocelli_intensity=r.ocelli_receptors)
                         for c, r in zip(controllers, readings, strict=True)]), readings

    # The pre-flight hold: the initial state held still at the planned mean rate (what the plant
    # node publishes as wingbeat -1, without the orbit's start-of-wingbeat offset).
    u_next, _ = command(np.broadcast_to(R0[:, None], (N, n, 3, 3)),
                        np.broadcast_to(mean_w0[:, None], (N, n, 3)))
    wb = None
    for k in range(K):
        u[:, k] = u_next
        wb = plant.step_wingbeat(u_next, frequency_hz, out=wb)  # consumed at once: reuse
        u_next, readings = command(wb.R, wb.omega_rad_s)
        y[:, k] = [r.y for r in readings]
        truth[:, k, :3] = wb.mean_euler_rad
        truth[:, k, 3:] = wb.mean_omega_rad_s
        peak[:, k] = np.max(np.abs(wb.thorax_input_uNm), axis=(1, 2, 3))
        if thorax is not None:
            thorax[:, k] = wb.thorax_input_uNm
        if progress is not None:
            progress(1)
    return InsectsResult(y=y, truth=truth, u=u, peak_thorax_uNm=peak, thorax_input_uNm=thorax)


def fly_closed_loop(
    controllers: Sequence[LqrController],
    euler0_rad: Sequence[float],
    n_wingbeats: int,
    sensor_seeds: Sequence[int],
    omega0_rad_s: Sequence[float] = (0.0, 0.0, 0.0),
    noiseless: bool = False,
    frequency_hz: float = WINGBEAT_FREQUENCY_HZ,
) -> ClosedLoopResult:
    """Fly one default insect per controller from the same initial state, each with its own
    sensor seed (:func:`fly_insects` with the default plant and sensors).

    Parameters
    ----------
    controllers : one LqrController per insect (each holds its setpoint and state)
    euler0_rad : initial (roll, pitch, yaw) [rad], Z-Y-X (the plant node's initial.*)
    n_wingbeats : wingbeats flown (>= 1)
    sensor_seeds : seed of each insect's sensors (run.seed of a graph)
    omega0_rad_s : initial wingbeat-mean body rate [rad/s; body]
    noiseless : zero sensor noise
    frequency_hz : wingbeat frequency [Hz]
    """
    from mfi_sensors.suite import SensorSuiteConfig

    if len(sensor_seeds) != len(controllers):
        raise ControlConfigError(
            f'sensor_seeds: expected one per controller ({len(controllers)}), found '
            f'{len(sensor_seeds)}')
    configs = []
    for s in sensor_seeds:
        base = SensorSuiteConfig(seed=int(s))
        configs.append(base.noiseless() if noiseless else base)
    r = fly_insects(controllers, euler0_rad, n_wingbeats, configs, omega0_rad_s,
                    frequency_hz=frequency_hz)
    return ClosedLoopResult(y=r.y, truth=r.truth, u=r.u, thorax_input_uNm=r.thorax_input_uNm)
