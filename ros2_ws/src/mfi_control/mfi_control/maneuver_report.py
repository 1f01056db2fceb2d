"""Maneuver report from a recorded run (issue 7, items 3, 4): metrics JSON and the Figs. 9/10 PNGs.

ROS-free: the bag is read with ``mfi_common.bags`` (rosbags, no rclpy). A run is turned into a
:class:`ManeuverRecord` of per-wingbeat arrays indexed by the plant's wingbeat index k >= 0 (the
pre-flight hold, k = -1, is dropped):

* truth: the wingbeat-mean state x(k) (``mfi/truth/state``) and the fine-step body rates
  (``mfi/plant/wingbeat``), used for scoring and plotting only (the controller never sees them);
* sensors: the calibrated y(k) (ocelli roll/pitch, compass yaw, halteres rates);
* thorax: the fine-step inputs (left u1, u2, right u1, u2) [uNm] of every wingbeat;
* commands: the (gamma, alpha_l, alpha_r) flown in wingbeat k (``mfi/command``, wingbeat_index k).

:func:`maneuver_metrics` scores it (settling within 5% of the step, overshoot, peak thorax input,
+-10 uNm limit, continuity at wingbeat boundaries; hover hold: RMS and peak deviation) against the
paper's figures; :func:`plot_maneuver` draws the Fig. 9/10 layout.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mfi_common.rotation import wrap_angle

from .errors import ControlConfigError, ShapeError
from .metrics import maneuver_report, thorax_continuity, thorax_limits

__all__ = [
    'AXES',
    'PAPER_SETTLING_WINGBEATS',
    'ManeuverRecord',
    'load_record',
    'maneuver_metrics',
    'plot_maneuver',
    'report_run',
]

AXES = ('roll', 'pitch', 'yaw')
#: The paper's settling times [wingbeats] (Sec. VII): 90 deg yaw "approximately 50 wingbeats"
#: (Fig. 9), upside-down recovery "approximately 75 wingbeats" (Fig. 10).
PAPER_SETTLING_WINGBEATS = {'yaw_90': 50, 'upside_down': 75}
#: Wingbeats shown in the zoom of the left u1 input (the paper's Fig. 9 bottom right: "the first 10
#: wingbeats").
ZOOM_WINGBEATS = 10

_TOPICS = {
    'truth': '/mfi/truth/state',
    'plant': '/mfi/plant/wingbeat',
    'thorax': '/mfi/plant/thorax',
    'ocelli': '/mfi/sensors/ocelli',
    'compass': '/mfi/sensors/compass',
    'halteres': '/mfi/sensors/halteres',
    'command': '/mfi/command',
}
_SETPOINT_TOPIC = '/mfi/setpoint'


@dataclass(frozen=True)
class ManeuverRecord:
    """Per-wingbeat record of one run, k = 0 .. K-1 (wingbeat index ``index[k]``).

    Attributes
    ----------
    index : (K,) int, consecutive wingbeat indices
    truth : (K, 6) wingbeat-mean state [rad, rad/s]
    y : (K, 6) sensor outputs [rad, rad/s]
    t_s : (K, n) fine-sample times [s]
    omega_samples : (K, n, 3) fine-sample body rates [rad/s] (truth)
    thorax_uNm : (K, n, 2, 2) thorax inputs [wing (left, right), actuator (u1, u2)] [uNm]
    command : (K, 3) (gamma, alpha_l, alpha_r) flown in wingbeat k (NaN where none was recorded)
    period_s : float, wingbeat period [s]
    """

    index: np.ndarray
    truth: np.ndarray
    y: np.ndarray
    t_s: np.ndarray
    omega_samples: np.ndarray
    thorax_uNm: np.ndarray  # noqa: N815 (unit suffix)
    command: np.ndarray
    period_s: float

    @property
    def n_wingbeats(self) -> int:
        return int(self.index.size)


def _by_index(items) -> dict[int, object]:
    return {int(m.wingbeat_index): m for _, m in items if int(m.wingbeat_index) >= 0}


def load_record(bag: str | Path) -> ManeuverRecord:
    """Read a run's bag into a :class:`ManeuverRecord` (wingbeats with every topic present).

    Raises
    ------
    mfi_common.bags.BagError
        A topic is missing from the bag.
    ShapeError
        No wingbeat has truth, sensors and thorax samples, or the indices are not consecutive.
    """
    from mfi_common import bags

    data = bags.read_messages(bag, list(_TOPICS.values()))
    t = {key: _by_index(data[topic]) for key, topic in _TOPICS.items()}
    common = sorted(
        set(t['truth']) & set(t['plant']) & set(t['thorax']) & set(t['ocelli'])
        & set(t['compass']) & set(t['halteres'])
    )
    if not common:
        raise ShapeError(f'{bag}: no wingbeat with truth, plant, thorax and all three sensors')
    index = np.asarray(common, dtype=int)
    if np.any(np.diff(index) != 1):
        gaps = index[np.flatnonzero(np.diff(index) != 1)]
        raise ShapeError(f'{bag}: wingbeat indices not consecutive (gap after {gaps.tolist()})')
    truth = np.array([t['truth'][k].mean_state for k in common], dtype=float)
    y = np.array(
        [
            [
                t['ocelli'][k].roll,
                t['ocelli'][k].pitch,
                t['compass'][k].yaw,
                t['halteres'][k].angular_velocity.x,
                t['halteres'][k].angular_velocity.y,
                t['halteres'][k].angular_velocity.z,
            ]
            for k in common
        ],
        dtype=float,
    )
    n = int(t['thorax'][common[0]].num_samples)
    # ThoraxWingbeat.thorax_input is (n, wing, actuator) row-major (mfi_common.ros.conversions).
    thorax = np.array(
        [np.asarray(t['thorax'][k].thorax_input, float).reshape(n, 2, 2) for k in common]
    )
    t_s = np.array([np.asarray(t['plant'][k].sample_time_s, float) for k in common])
    omega = np.array(
        [np.asarray(t['plant'][k].angular_velocity, float).reshape(-1, 3) for k in common]
    )
    cmd = np.full((index.size, 3), np.nan)
    for j, k in enumerate(common):
        c = t['command'].get(k)
        if c is not None:
            cmd[j] = (c.gamma, c.alpha_l, c.alpha_r)
    freq = float(t['plant'][common[0]].frequency_hz)
    return ManeuverRecord(
        index=index,
        truth=truth,
        y=y,
        t_s=t_s,
        omega_samples=omega,
        thorax_uNm=thorax,
        command=cmd,
        period_s=1.0 / freq,
    )


def _thorax_layout_check(record: ManeuverRecord) -> None:
    if record.thorax_uNm.shape[1] != record.t_s.shape[1]:
        raise ShapeError(
            f'thorax samples per wingbeat {record.thorax_uNm.shape[1]} != plant samples '
            f'{record.t_s.shape[1]}'
        )


def maneuver_metrics(
    record: ManeuverRecord,
    target_rad: Sequence[float],
    axis: str | None,
    name: str = 'maneuver',
) -> dict:
    """Metrics JSON of a run (truth angles scored).

    Parameters
    ----------
    record : ManeuverRecord
    target_rad : sequence of 3 float
        Setpoint (roll, pitch, yaw) [rad].
    axis : {'roll', 'pitch', 'yaw'} or None
        The stepped axis; None for a hover hold (no step: RMS and peak deviation instead).
    name : str
        Maneuver name; the paper's settling time is attached for 'yaw_90' and 'upside_down'.

    Returns
    -------
    dict
        ``step`` (settling_time_wingbeats, overshoot_percent, ...), ``thorax_limits``
        (peak_thorax_input_uNm, within_limit), ``thorax_continuity`` (continuous, max jump),
        ``sensor_error`` (RMS and peak of y - truth per channel), ``peak_command``, ``paper``.
    """
    target = np.asarray(target_rad, dtype=float)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise ControlConfigError(
            f'target_rad: expected 3 finite angles [rad], found {target_rad!r}')
    if axis is not None and axis not in AXES:
        raise ControlConfigError(f'axis: expected one of {AXES} or None, found {axis!r}')
    _thorax_layout_check(record)
    angles = record.truth[:, :3]
    if axis is None:
        dev = wrap_angle(angles - target)
        report: dict = {
            'name': name,
            'n_wingbeats': record.n_wingbeats,
            'axis': None,
            'hover': {
                'rms_angle_deviation_rad': dict(zip(AXES, np.sqrt(np.mean(dev**2, 0)).tolist(),
                                                    strict=True)),
                'peak_angle_deviation_rad': dict(zip(AXES, np.max(np.abs(dev), 0).tolist(),
                                                     strict=True)),
                'rms_rate_rad_s': dict(zip(('w_x', 'w_y', 'w_z'),
                                           np.sqrt(np.mean(record.truth[:, 3:] ** 2, 0)).tolist(),
                                           strict=True)),
            },
            'thorax_limits': thorax_limits(record.thorax_uNm),
            'thorax_continuity': thorax_continuity(record.thorax_uNm),
        }
    else:
        report = maneuver_report(angles, target, AXES.index(axis), record.thorax_uNm, name=name,
                                 wingbeat_period_s=record.period_s)
    err = record.y - record.truth
    err[:, :3] = wrap_angle(err[:, :3])
    names = ('roll', 'pitch', 'yaw', 'w_x', 'w_y', 'w_z')
    report['sensor_error'] = {
        'rms': dict(zip(names, np.sqrt(np.mean(err**2, 0)).tolist(), strict=True)),
        'peak': dict(zip(names, np.max(np.abs(err), 0).tolist(), strict=True)),
    }
    cmd = record.command[np.all(np.isfinite(record.command), axis=1)]
    report['peak_command'] = (
        dict(zip(('gamma', 'alpha_l', 'alpha_r'), np.max(np.abs(cmd), 0).tolist(), strict=True))
        if cmd.size else None
    )
    report['command_saturated_fraction'] = (
        float(np.mean(np.any(np.abs(cmd) >= 1.0 - 1e-9, axis=1))) if cmd.size else None
    )
    report['target_rad'] = target.tolist()
    paper = PAPER_SETTLING_WINGBEATS.get(name)
    if paper is not None:
        report['paper'] = {'settling_time_wingbeats': paper,
                           'inputs_within_limit': True, 'inputs_continuous': True}
    return report


def plot_maneuver(record: ManeuverRecord, out_png: str | Path, title: str = '') -> Path:
    """Draw the Figs. 9/10 layout into ``out_png``.

    Rows: angles (truth wingbeat mean, sensor output), body rates (fine-step truth, wingbeat mean,
    haltere output), thorax inputs (left u1/u2, right u1/u2, zoom of left u1 over the first
    :data:`ZOOM_WINGBEATS` wingbeats), kinematic parameters (gamma, alpha_l, alpha_r).
    Time in wingbeats (1 wingbeat = T).
    """
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    _thorax_layout_check(record)
    T = record.period_s
    k = record.index.astype(float) + 1.0  # wingbeat means plotted at the wingbeat's end
    t0 = record.t_s[0, 0] - (record.t_s[0, 1] - record.t_s[0, 0])
    tw = (record.t_s - t0) / T  # fine samples in wingbeats
    fig, ax = plt.subplots(4, 3, figsize=(14, 13))
    for i, nm in enumerate(AXES):
        a = ax[0, i]
        a.plot(k, np.degrees(np.unwrap(record.truth[:, i])), 'k-', label='truth (wingbeat mean)')
        a.plot(k, np.degrees(record.y[:, i]), 'r.', ms=3, label='sensor output')
        a.set_title(f'{nm} [deg]')
        a.grid(alpha=0.3)
    ax[0, 0].legend(fontsize=8)
    rates = ('w_x', 'w_y', 'w_z')
    for i, nm in enumerate(rates):
        a = ax[1, i]
        a.plot(tw.ravel(), record.omega_samples[:, :, i].ravel(), color='0.7', lw=0.5,
               label='truth (fine steps)')
        a.plot(k, record.truth[:, 3 + i], 'k-', label='truth (wingbeat mean)')
        a.plot(k, record.y[:, 3 + i], 'r.', ms=3, label='halteres')
        a.set_title(f'{nm} [rad/s]')
        a.grid(alpha=0.3)
    ax[1, 0].legend(fontsize=8)
    for w, wing in enumerate(('left', 'right')):
        a = ax[2, w]
        for j, style in ((0, 'b-'), (1, 'g-')):
            a.plot(tw.ravel(), record.thorax_uNm[:, :, w, j].ravel(), style, lw=0.6,
                   label=f'u{j + 1}')
        a.axhline(10.0, color='r', ls='--', lw=0.8)
        a.axhline(-10.0, color='r', ls='--', lw=0.8, label='+-10 uNm limit')
        a.set_title(f'{wing} wing thorax inputs [uNm]')
        a.legend(fontsize=8, loc='upper right')
        a.grid(alpha=0.3)
    a = ax[2, 2]
    nz = min(ZOOM_WINGBEATS, record.n_wingbeats)
    a.plot(tw[:nz].ravel(), record.thorax_uNm[:nz, :, 0, 0].ravel(), 'b.-', ms=1.5, lw=0.6)
    for b in range(nz + 1):
        a.axvline(b, color='0.8', lw=0.5)
    a.set_title(f'left u1, first {nz} wingbeats [uNm]')
    a.grid(alpha=0.3)
    for i, nm in enumerate(('gamma', 'alpha_l', 'alpha_r')):
        a = ax[3, i]
        a.step(record.index + 0.0, record.command[:, i], where='post', color='k')
        a.set_ylim(-1.1, 1.1)
        a.set_title(f'{nm} [-]')
        a.set_xlabel('wingbeats')
        a.grid(alpha=0.3)
    for a in ax[:3].ravel():
        a.set_xlabel('wingbeats')
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_png, dpi=110)
    plt.close(fig)
    return out_png


def report_run(
    bag: str | Path,
    out_dir: str | Path,
    target_rad: Sequence[float],
    axis: str | None,
    name: str = 'maneuver',
    extra: dict | None = None,
) -> dict:
    """Read a bag, write ``metrics.json`` and ``<name>.png`` into ``out_dir``; return them."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    record = load_record(bag)
    metrics = maneuver_metrics(record, target_rad, axis, name)
    if extra:
        metrics.update(extra)
    png = plot_maneuver(record, out_dir / f'{name}.png', title=f'{name} ({bag})')
    metrics['figure'] = str(png)
    metrics['bag'] = str(bag)
    (out_dir / 'metrics.json').write_text(json.dumps(metrics, indent=2))
    return metrics
