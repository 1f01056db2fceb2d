"""The LQR loop flown in-process on the real plant: ``mfi_sim.plant.BatchPlant`` with one
``mfi_sensors.suite.SensorSuite`` per insect (no ROS), for closed-loop checks over noise seeds.

It is the loop of the node graph (docs/interfaces.md), written once more without messages: the
plant starts on the hover orbit with the steady thorax (initial.thorax: steady); the sensors
measure the pre-flight hold (wingbeat -1), whose readings give command 0; wingbeat k is flown with
command k, its readings y(k) give command k + 1 = sat(-K (y(k) - y_ref)), with the ocelli receptor
intensities for 'tilt_recovery', as controller_node passes them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

from .errors import ControlConfigError
from .lqr import LqrController
from .model_file import N_INPUTS, N_STATES

__all__ = ['ClosedLoopResult', 'fly_closed_loop']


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


def fly_closed_loop(
    controllers: Sequence[LqrController],
    euler0_rad: Sequence[float],
    n_wingbeats: int,
    sensor_seeds: Sequence[int],
    omega0_rad_s: Sequence[float] = (0.0, 0.0, 0.0),
    noiseless: bool = False,
    frequency_hz: float = WINGBEAT_FREQUENCY_HZ,
) -> ClosedLoopResult:
    """Fly one insect per controller from the same initial state, each with its own sensor seed.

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
    from mfi_common.rotation import matrix_from_euler
    from mfi_sensors.suite import SensorSuite, SensorSuiteConfig
    from mfi_sim.params import PlantConfig
    from mfi_sim.plant import BatchPlant
    from mfi_sim.trim import hover_rate_offset

    N, K = len(controllers), int(n_wingbeats)
    if K < 1:
        raise ControlConfigError(f'n_wingbeats: must be >= 1, found {n_wingbeats}')
    if N < 1 or len(sensor_seeds) != N:
        raise ControlConfigError(
            f'sensor_seeds: expected one per controller ({N}), found {len(sensor_seeds)}')
    config = PlantConfig()
    n = config.numerics.steps_per_wingbeat
    R0 = matrix_from_euler(*euler0_rad)
    w0 = np.asarray(omega0_rad_s, dtype=float) + hover_rate_offset()
    suites = []
    for s in sensor_seeds:
        base = SensorSuiteConfig(seed=int(s))
        suites.append(SensorSuite(base.noiseless() if noiseless else base))
    plant = BatchPlant(config, N)
    plant.reset(np.broadcast_to(R0, (N, 3, 3)), np.broadcast_to(w0, (N, 3)), thorax='steady')
    y = np.empty((N, K, N_STATES))
    truth = np.empty((N, K, N_STATES))
    u = np.empty((N, K, N_INPUTS))
    thorax = np.empty((N, K, n, 2, 2))

    def command(R: np.ndarray, omega: np.ndarray) -> tuple[np.ndarray, list]:
        readings = [s.measure(R[i], omega[i]) for i, s in enumerate(suites)]
        return np.stack([c.step(r.y, ocelli_intensity=r.ocelli_receptors)
                         for c, r in zip(controllers, readings, strict=True)]), readings

    u_next, _ = command(np.broadcast_to(R0, (N, n, 3, 3)), np.broadcast_to(w0, (N, n, 3)))
    wb = None
    for k in range(K):
        u[:, k] = u_next
        wb = plant.step_wingbeat(u_next, frequency_hz, out=wb)  # consumed at once: reuse
        u_next, readings = command(wb.R, wb.omega_rad_s)
        y[:, k] = [r.y for r in readings]
        truth[:, k, :3] = wb.mean_euler_rad
        truth[:, k, 3:] = wb.mean_omega_rad_s
        thorax[:, k] = wb.thorax_input_uNm
    return ClosedLoopResult(y=y, truth=truth, u=u, thorax_input_uNm=thorax)
