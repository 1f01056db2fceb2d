"""The position loop flown in-process (no ROS): ``mfi_sim.plant.BatchPlant`` in 6-DOF, one
``mfi_sensors.suite.SensorSuite`` and one ``mfi_sensors.mocap.Mocap`` per insect, one
:class:`~mfi_control.position.PositionController` and :class:`~mfi_control.position.PositionFilter`
each, as position_controller_node runs them in lockstep: the pre-flight hold (wingbeat -1, the
initial state held still at the hold frequency) is measured by the sensors and the mocap and gives
command 0; wingbeat k flown with command k (its frequency the lift input), its readings and the
mocap samples released in it give command k + 1. For fast iteration over seeds and for the
translational identification's batch path (:func:`identification_flights`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from mfi_common.timing import NS_PER_S

from .errors import ControlConfigError
from .position import PositionController, PositionFilter
from .position_model import TranslationRecord

__all__ = ['PositionFlight', 'fly_position', 'six_dof_config']


def six_dof_config(**flight) -> object:
    """The default plant in 6-DOF, as plant_node builds it (its thorax steady state and hover
    orbit those of the nominal 150 Hz); ``flight`` goes to FlightParams (wind)."""
    from mfi_sim.params import FlightParams, PlantConfig

    return PlantConfig(flight=FlightParams(dof='6dof', **flight))


@dataclass(frozen=True)
class PositionFlight:
    """Per-wingbeat record of N insects, k = 0 .. K-1 (fixed frame, SI).

    t_end_s (N, K): sim time at the end of wingbeat k; frequency_hz (N, K): flown;
    position_m, velocity_m_s (N, K, 3): at the end of wingbeat k; mean_position_m,
    mean_velocity_m_s (N, K, 3): wingbeat means; euler_rad (N, K, 3): mean attitude (truth);
    y (N, K, 6): sensors; u (N, K, 3): inputs flown; attitude_setpoint_rad (N, K, 3): the
    setpoint the command of wingbeat k was computed with; reference_m (N, K, 3): the reference
    at the end of wingbeat k; peak_thorax_uNm (N, K).
    """

    t_end_s: np.ndarray
    frequency_hz: np.ndarray
    position_m: np.ndarray
    velocity_m_s: np.ndarray
    mean_position_m: np.ndarray
    mean_velocity_m_s: np.ndarray
    euler_rad: np.ndarray
    y: np.ndarray
    u: np.ndarray
    attitude_setpoint_rad: np.ndarray
    reference_m: np.ndarray
    peak_thorax_uNm: np.ndarray  # noqa: N815 (unit suffix)

    def records(self, use_truth: bool = False) -> list[TranslationRecord]:
        """The flights as translational identification data (attitude: sensors or truth)."""
        att = self.euler_rad if use_truth else self.y[..., :3]
        return [TranslationRecord(f'batch {i}', self.frequency_hz[i], att[i],
                                  self.velocity_m_s[i], self.mean_velocity_m_s[i], self.u[i])
                for i in range(self.t_end_s.shape[0])]


def fly_position(
    controllers: Sequence[PositionController],
    filters: Sequence[PositionFilter],
    n_wingbeats: int,
    sensor_configs: Sequence[object],
    mocap_configs: Sequence[object],
    plant_configs: Sequence[object],
    position0_m: np.ndarray,
    euler0_rad: np.ndarray | None = None,
    hold_frequency_hz: float | None = None,
    progress: Callable[[int], None] | None = None,
) -> PositionFlight:
    """Fly N insects (one of each argument per insect; see the module docstring).

    Parameters
    ----------
    position0_m : (N, 3) or (3,) initial CoM position [m]
    euler0_rad : (N, 3) or (3,) initial attitude [rad] (default level)
    hold_frequency_hz : frequency of the pre-flight hold [Hz] (default: the first plant's
        nominal frequency, its hover orbit)
    sensor_configs, mocap_configs : SensorSuiteConfig / (MocapConfig, seed) pairs per insect
    """
    from mfi_common.rotation import matrix_from_euler
    from mfi_sensors.mocap import Mocap
    from mfi_sensors.suite import SensorSuite, sensor_generator
    from mfi_sim.plant import BatchPlant
    from mfi_sim.trim import hover_orbit, hover_rate_offset

    N, K = len(controllers), int(n_wingbeats)
    if K < 1 or N < 1:
        raise ControlConfigError(f'need >= 1 insect and wingbeat, found {N}, {K}')
    for name, seq in (('filters', filters), ('sensor_configs', sensor_configs),
                      ('mocap_configs', mocap_configs), ('plant_configs', plant_configs)):
        if len(seq) != N:
            raise ControlConfigError(f'{name}: expected {N}, found {len(seq)}')
    configs = list(plant_configs)
    plant = BatchPlant(configs[0], N, insect_configs=configs)
    n = plant.steps_per_wingbeat
    f_hold = float(hold_frequency_hz or configs[0].kinematics.nominal_frequency_hz)
    p0 = np.broadcast_to(np.asarray(position0_m, float), (N, 3)).copy()
    e0 = np.broadcast_to(np.zeros(3) if euler0_rad is None else np.asarray(euler0_rad, float),
                         (N, 3))
    R0 = np.stack([matrix_from_euler(*e) for e in e0])
    # Start on each insect's hover orbit, as plant_node does (6-DOF: rate and velocity).
    offsets = {}
    for c in configs:
        if c not in offsets:
            offsets[c] = (hover_orbit(c) if c.flight.dof == '6dof'
                          else (hover_rate_offset(c), np.zeros(3)))
    plant.reset(R0, np.stack([offsets[c][0] for c in configs]), thorax='steady', position_m=p0,
                velocity_m_s=np.stack([offsets[c][1] for c in configs]))
    suites = [SensorSuite(c) for c in sensor_configs]
    mocaps = [Mocap(c, sensor_generator(seed, 'mocap')) for c, seed in mocap_configs]
    out = {k: np.empty((N, K, *s)) for k, s in (
        ('t_end_s', ()), ('frequency_hz', ()), ('position_m', (3,)), ('velocity_m_s', (3,)),
        ('mean_position_m', (3,)), ('mean_velocity_m_s', (3,)), ('euler_rad', (3,)),
        ('y', (6,)), ('u', (3,)), ('attitude_setpoint_rad', (3,)), ('reference_m', (3,)),
        ('peak_thorax_uNm', ()))}
    end_ns = np.zeros(N, dtype=np.int64)
    u_next, f_next = np.empty((N, 3)), np.empty(N)

    def command(i: int, t_ns: int, R, omega, t_s, pos, period_s: float) -> tuple:
        reading = suites[i].measure(R, omega)
        rel = mocaps[i].step(int(t_ns - round(period_s * NS_PER_S)), int(t_ns), t_s, pos, R)
        flt = filters[i]
        if rel.t_ns.size:
            flt.add(rel.t_ns / NS_PER_S, rel.position)
        t = t_ns / NS_PER_S
        ctrl = controllers[i]
        if not flt.valid:
            cmd = ctrl.hold_level(t, reading.y, reading.ocelli_receptors)
            return (cmd.inputs, cmd.frequency_hz, cmd.attitude_setpoint_rad,
                    cmd.reference.position_m, reading.y)
        p_hat, v_hat = flt.predict(t)
        cmd = ctrl.step(t, reading.y, p_hat, v_hat, period_s,
                        ocelli_intensity=reading.ocelli_receptors)
        flt.set_acceleration(ctrl.acceleration(reading.y[:3], cmd.frequency_hz, v_hat,
                                               cmd.inputs))
        return (cmd.inputs, cmd.frequency_hz, cmd.attitude_setpoint_rad,
                cmd.reference.position_m, reading.y)

    # Pre-flight hold: wingbeat -1, (-1/f, 0], the initial state held still.
    frac = np.arange(1, n + 1) / n
    t_hold = (frac - 1.0) / f_hold
    sp_prev = np.empty((N, 3))
    for i in range(N):
        u, f, sp, _, _ = command(i, 0, np.broadcast_to(R0[i], (n, 3, 3)), np.zeros((n, 3)), t_hold,
                                 np.broadcast_to(p0[i], (n, 3)), 1.0 / f_hold)
        u_next[i], f_next[i], sp_prev[i] = u, f, sp
    for k in range(K):
        u_k, f_k = u_next.copy(), f_next.copy()
        wb = plant.step_wingbeat(u_k, f_k)
        end_ns = end_ns + np.round(NS_PER_S / f_k).astype(np.int64)
        out['u'][:, k], out['frequency_hz'][:, k] = u_k, f_k
        out['attitude_setpoint_rad'][:, k] = sp_prev
        for i in range(N):
            # Sample times as the plant node stamps them: from the integer-ns wingbeat start.
            t_s = (end_ns[i] - np.round(NS_PER_S / f_k[i])) / NS_PER_S + frac / f_k[i]
            u, f, sp, ref, y = command(i, int(end_ns[i]), wb.R[i], wb.omega_rad_s[i], t_s,
                                       wb.position_m[i], 1.0 / f_k[i])
            u_next[i], f_next[i], sp_prev[i] = u, f, sp
            out['reference_m'][i, k], out['y'][i, k] = ref, y
        out['t_end_s'][:, k] = end_ns / NS_PER_S
        out['position_m'][:, k] = wb.position_m[:, -1]
        out['velocity_m_s'][:, k] = wb.velocity_m_s[:, -1]
        out['mean_position_m'][:, k] = wb.mean_position_m
        out['mean_velocity_m_s'][:, k] = wb.mean_velocity_m_s
        out['euler_rad'][:, k] = wb.mean_euler_rad
        out['peak_thorax_uNm'][:, k] = np.max(np.abs(wb.thorax_input_uNm), axis=(1, 2, 3))
        if progress is not None:
            progress(1)
    return PositionFlight(**out)
