"""Position flight report from a recorded run (issue 10, items 5 and 6): metrics.json's
``position`` key and the trajectory figure, ROS-free (``mfi_common.bags`` over rosbags).

A run becomes a :class:`PositionRecord` of per-wingbeat arrays indexed by the plant's wingbeat
index k >= 0 (the pre-flight hold is dropped): truth (mfi/truth/state: attitude mean, CoM
position and velocity at the end and as wingbeat means), sensors, the command flown in k (its
frequency: the lift input), the inner loop's attitude setpoint (mfi/position_control/
attitude_setpoint, stamped at the start of the wingbeat it was used for), the thorax inputs
(limit and continuity checks). The reference comes from the trajectory the controller was given
(mfi_control.trajectory, the same code), replaced by recorded mfi/position_setpoint messages
from their stamps on.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mfi_common import topics

from .errors import ShapeError
from .metrics import thorax_continuity, thorax_limits
from .position_metrics import disturbance_metrics, step_metrics_3d, tracking_metrics
from .trajectory import Trajectory

__all__ = ['PositionRecord', 'load_position_record', 'plot_position', 'position_metrics',
           'record_from_flight', 'reference', 'report_position_run']

_T = {k: '/' + v for k, v in (
    ('truth', topics.TRUTH), ('thorax', topics.THORAX), ('ocelli', topics.OCELLI),
    ('compass', topics.COMPASS), ('halteres', topics.HALTERES), ('command', topics.COMMAND))}
_SETPOINT = '/' + topics.POSITION_ATTITUDE_SETPOINT
_POSITION_SETPOINT = '/' + topics.POSITION_SETPOINT


@dataclass(frozen=True)
class PositionRecord:
    """Per-wingbeat record, k = 0 .. K-1 (SI, fixed frame).

    index (K,); t_end_s (K,) end of wingbeat k; frequency_hz (K,) flown (NaN: no command
    recorded); position_m, velocity_m_s (K, 3) at the end; mean_position_m, mean_velocity_m_s
    (K, 3); euler_rad (K, 3) mean attitude; y (K, 6) sensors; command (K, 3); attitude_setpoint_rad
    (K, 3) used for the command of wingbeat k (NaN where none); thorax_uNm (K, n, 2, 2);
    setpoints: [(t_s, position (3,), yaw)] recorded position setpoints.
    """

    index: np.ndarray
    t_end_s: np.ndarray
    frequency_hz: np.ndarray
    position_m: np.ndarray
    velocity_m_s: np.ndarray
    mean_position_m: np.ndarray
    mean_velocity_m_s: np.ndarray
    euler_rad: np.ndarray
    y: np.ndarray
    command: np.ndarray
    attitude_setpoint_rad: np.ndarray
    thorax_uNm: np.ndarray  # noqa: N815 (unit suffix)
    setpoints: list


def load_position_record(bag: str | Path) -> PositionRecord:
    """Read a position flight's bag (wingbeats with truth, thorax and the three sensors)."""
    from mfi_common import bags

    have = {t.name for t in bags.bag_summary(bag).topics}
    optional = [t for t in (_SETPOINT, _POSITION_SETPOINT) if t in have]
    data = bags.read_messages(bag, [*_T.values(), *optional])
    by = {k: {int(m.wingbeat_index): m for _, m in data[t] if int(m.wingbeat_index) >= 0}
          for k, t in _T.items()}
    common = sorted(set(by['truth']) & set(by['thorax']) & set(by['ocelli'])
                    & set(by['compass']) & set(by['halteres']))
    if not common:
        raise ShapeError(f'{bag}: no wingbeat with truth, thorax and the three sensors')
    index = np.asarray(common)
    if np.any(np.diff(index) != 1):
        raise ShapeError(f'{bag}: wingbeat indices not consecutive')
    tr = [by['truth'][k] for k in common]

    def vec(name: str) -> np.ndarray:
        return np.array([np.asarray(getattr(m, name), float) for m in tr])

    y = np.array([[by['ocelli'][k].roll, by['ocelli'][k].pitch, by['compass'][k].yaw,
                   by['halteres'][k].angular_velocity.x, by['halteres'][k].angular_velocity.y,
                   by['halteres'][k].angular_velocity.z] for k in common])
    cmd = np.full((index.size, 3), np.nan)
    freq = np.full(index.size, np.nan)
    for j, k in enumerate(common):
        c = by['command'].get(k)
        if c is not None:
            cmd[j], freq[j] = (c.gamma, c.alpha_l, c.alpha_r), c.frequency_hz
    t_end = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in tr])
    sp = np.full((index.size, 3), np.nan)
    if _SETPOINT in data:  # stamped at the start of the wingbeat it was used for
        starts = {round(t * 1e9): j for j, t in enumerate(np.concatenate([[0.0], t_end[:-1]]))}
        for _, m in data[_SETPOINT]:
            j = starts.get(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec)
            if j is not None:
                sp[j] = (m.roll, m.pitch, m.yaw)
    setpoints = [(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9,
                  np.array([m.position.x, m.position.y, m.position.z]), float(m.yaw))
                 for _, m in data.get(_POSITION_SETPOINT, [])]
    n = int(by['thorax'][common[0]].num_samples)
    thorax = np.array([np.asarray(by['thorax'][k].thorax_input, float).reshape(n, 2, 2)
                       for k in common])
    return PositionRecord(index, t_end, freq, vec('position_end'), vec('velocity_end'),
                          vec('mean_position'), vec('mean_velocity'),
                          np.array([m.mean_state[:3] for m in tr], dtype=float), y, cmd, sp,
                          thorax, setpoints)


def record_from_flight(flight, i: int) -> PositionRecord:
    """Insect i of a batch flight (mfi_control.position_loop.PositionFlight) as a record
    (no thorax samples: its peaks are in the flight)."""
    return PositionRecord(np.arange(flight.t_end_s.shape[1]), flight.t_end_s[i],
                          flight.frequency_hz[i], flight.position_m[i], flight.velocity_m_s[i],
                          flight.mean_position_m[i], flight.mean_velocity_m_s[i],
                          flight.euler_rad[i], flight.y[i], flight.u[i],
                          flight.attitude_setpoint_rad[i], np.empty((0, 0, 2, 2)), [])


def reference(record: PositionRecord, trajectory: Trajectory) -> np.ndarray:
    """(K, 3) reference at each wingbeat's end: the trajectory, then the recorded setpoints."""
    ref = trajectory.sample(record.t_end_s)
    for t, pos, _ in record.setpoints:
        ref[record.t_end_s >= t] = pos
    return ref


def position_metrics(record: PositionRecord, trajectory: Trajectory,
                     disturbance_s: float | None = None) -> dict:
    """The ``position`` key: tracking (all kinds), step (kind 'step'), disturbance (a wind
    step at ``disturbance_s``)."""
    ref = reference(record, trajectory)
    out = {'trajectory': trajectory.kind, **tracking_metrics(record.t_end_s, record.position_m,
                                                             ref)}
    if trajectory.kind == 'step':
        out['step'] = step_metrics_3d(record.t_end_s, record.position_m, trajectory.position_m,
                                      trajectory.step_m, trajectory.start_s)
    if disturbance_s is not None:
        out['disturbance'] = disturbance_metrics(record.t_end_s, record.position_m, ref,
                                                 disturbance_s)
    out['frequency_range_hz'] = [float(np.nanmin(record.frequency_hz)),
                                 float(np.nanmax(record.frequency_hz))]
    out['peak_tilt_setpoint_rad'] = float(np.nanmax(np.hypot(
        record.attitude_setpoint_rad[:, 0], record.attitude_setpoint_rad[:, 1]), initial=0.0))
    return out


def plot_position(record: PositionRecord, trajectory: Trajectory, out_png: str | Path,
                  title: str = '') -> Path:
    """3-D trajectory (truth and reference), position and velocity against time, the lift
    frequency and the tilt setpoints."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    ref = reference(record, trajectory)
    t, p, v = record.t_end_s, record.position_m * 1e3, record.velocity_m_s
    fig = plt.figure(figsize=(13, 8))
    ax3 = fig.add_subplot(2, 3, 1, projection='3d')
    ax3.plot(*p.T, 'k', lw=0.8, label='truth')
    ax3.plot(*(ref * 1e3).T, 'r--', lw=0.8, label='reference')
    ax3.set_xlabel('x [mm]')
    ax3.set_ylabel('y [mm]')
    ax3.set_zlabel('z [mm]')
    ax3.legend(fontsize=8)
    panels = [(2, 'position [mm]', p, ref * 1e3), (3, 'velocity [m/s]', v, None)]
    for pos, label, val, r in panels:
        a = fig.add_subplot(2, 3, pos)
        for i, c in enumerate('rgb'):
            a.plot(t, val[:, i], c, lw=0.8, label='xyz'[i])
            if r is not None:
                a.plot(t, r[:, i], c + ':', lw=0.8)
        a.set_title(label)
        a.set_xlabel('t [s]')
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    a = fig.add_subplot(2, 3, 4)
    a.plot(t, np.linalg.norm(record.position_m - ref, axis=1) * 1e3, 'k', lw=0.8)
    a.set_title('3-D error [mm]')
    a.set_xlabel('t [s]')
    a.grid(alpha=0.3)
    a = fig.add_subplot(2, 3, 5)
    a.plot(t, record.frequency_hz, 'k', lw=0.8)
    a.set_title('lift input: frequency [Hz]')
    a.set_xlabel('t [s]')
    a.grid(alpha=0.3)
    a = fig.add_subplot(2, 3, 6)
    for i, (nm, c) in enumerate((('roll', 'r'), ('pitch', 'g'))):
        a.plot(t, np.degrees(record.attitude_setpoint_rad[:, i]), c + ':', lw=0.8,
               label=f'{nm} setpoint')
        a.plot(t, np.degrees(record.euler_rad[:, i]), c, lw=0.8, label=f'{nm} (truth)')
    a.set_title('attitude [deg]')
    a.set_xlabel('t [s]')
    a.grid(alpha=0.3)
    a.legend(fontsize=7)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png, dpi=100)
    plt.close(fig)
    return out_png


def report_position_run(bag: str | Path, out_dir: str | Path, trajectory: Trajectory,
                        name: str = 'position', disturbance_s: float | None = None,
                        extra: dict | None = None) -> dict:
    """Read a bag, write ``metrics.json`` and ``<name>.png`` into ``out_dir``; return them."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    record = load_position_record(bag)
    metrics = {'name': name, 'n_wingbeats': int(record.index.size),
               'position': position_metrics(record, trajectory, disturbance_s),
               'thorax_limits': thorax_limits(record.thorax_uNm),
               'thorax_continuity': thorax_continuity(record.thorax_uNm)}
    if extra:
        metrics.update(extra)
    metrics['figure'] = str(plot_position(record, trajectory, out_dir / f'{name}.png',
                                          title=f'{name} ({bag})'))
    metrics['bag'] = str(bag)
    (out_dir / 'metrics.json').write_text(json.dumps(metrics, indent=2, default=float))
    return metrics
