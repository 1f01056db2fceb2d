"""The reduced-rate table (issue 15, item 1): the paper's maneuvers flown with a command every N
wingbeats on the batch path (mfi_control.closed_loop.fly_insects: the nominal plant, the default
sensors with their noise, one sensor seed per insect, all seeds in one BatchPlant call per
wingbeat), scored as scripts/robustness.py scores them (mfi_control.robustness.score_run: 5%
band, overshoot, peak thorax input, success = settled within 5% and never over +-10 uNm), plus the
20% band and, for a hover hold, the RMS and peak attitude deviation; the law's arithmetic from
mfi_control.reduced_rate.law_arithmetic.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mfi_common.rotation import wrap_angle

from .metrics import step_metrics
from .model_file import IdentifiedModel
from .reduced_rate import law_arithmetic
from .robustness import Maneuver, score_run

__all__ = ['WIDE_BAND_FRACTION', 'fly_period', 'study', 'table_lines']

#: The wide settling band: within 20% of the step (issue 15: "settling in the 5% and 20% bands").
WIDE_BAND_FRACTION = 0.2
_AXES = ('roll', 'pitch', 'yaw')


def fly_period(maneuver: Maneuver, n_wingbeats: int, estimate: str, seeds: Sequence[int],
               model: IdentifiedModel, q_diag: Sequence[float] | None = None) -> dict:
    """Fly ``maneuver`` with a command every ``n_wingbeats`` on the nominal insect, one flight per
    sensor seed; per-seed scores, their medians and ranges, and the law's arithmetic. ``q_diag``:
    the per-wingbeat state weights (default the paper's), lifted like them."""
    from mfi_sensors.suite import SensorSuiteConfig

    from .closed_loop import fly_insects
    from .lqr import LqrController

    m = maneuver.with_command_period(n_wingbeats, estimate)
    controllers = []
    for _ in seeds:
        c, _design = LqrController.from_model(model, q_diag, config=m.controller_config())
        c.set_setpoint([*m.setpoint, 0.0, 0.0, 0.0])
        controllers.append(c)
    res = fly_insects(controllers, m.initial, m.n_wingbeats,
                      [SensorSuiteConfig(seed=int(s)) for s in seeds], m.omega0,
                      keep_thorax=False)
    runs = []
    for i, s in enumerate(seeds):
        r = {'seed': int(s), **score_run(res.truth[i], res.peak_thorax_uNm[i], m)}
        if m.axis is not None:
            j = _AXES.index(m.axis)
            wide = step_metrics(res.truth[i, :, j], m.setpoint[j],
                                settling_fraction=WIDE_BAND_FRACTION)
            r['settling_20_wingbeats'] = wide['settling_time_wingbeats']
        else:
            dev = wrap_angle(res.truth[i, :, :3] - np.asarray(m.setpoint))
            r['rms_deviation_deg'] = float(np.degrees(np.sqrt(np.mean(dev**2))))
            r['peak_deviation_deg'] = float(np.degrees(np.max(np.abs(dev))))
        d = np.diff(res.u[i], axis=0)
        r['command_changes_at'] = (np.flatnonzero(np.any(d != 0.0, axis=1)) + 1).tolist()
        runs.append(r)
    cfg = controllers[0].config
    return {'maneuver': m.name, 'N': int(n_wingbeats), 'estimate': estimate, 'runs': runs,
            'summary': _summary(runs),
            'arithmetic': law_arithmetic(*controllers[0].K.T.shape, n_wingbeats, estimate,
                                         cfg.frequency_hz)}


def _dist(values: list) -> dict | None:
    v = np.array([x for x in values if x is not None], dtype=float)
    if v.size < len(values) or not v.size:  # a seed that never settled: no median
        return None
    return {'median': float(np.median(v)), 'min': float(v.min()), 'max': float(v.max())}


def _summary(runs: list[dict]) -> dict:
    keys = ('settling_time_wingbeats', 'settling_20_wingbeats', 'overshoot_percent',
            'peak_thorax_input_uNm', 'rms_deviation_deg', 'peak_deviation_deg')
    out = {k: _dist([r[k] for r in runs]) for k in keys if k in runs[0]}
    out['success_rate'] = float(np.mean([r['success'] for r in runs]))
    return out


def study(maneuvers: Sequence[Maneuver], periods: Sequence[int], estimates: Sequence[str],
          seeds: Sequence[int], model: IdentifiedModel,
          q_diag: Sequence[float] | None = None) -> list[dict]:
    """Every maneuver x period x estimate (N = 1 once: no estimate there)."""
    rows = []
    for m in maneuvers:
        for n in periods:
            for est in (estimates[:1] if n == 1 else estimates):
                rows.append(fly_period(m, n, est, seeds, model, q_diag))
    return rows


def _fmt(d: dict | None, digits: int = 0) -> str:
    if d is None:
        return 'not all settled'
    med, lo, hi = (f'{d[k]:.{digits}f}' for k in ('median', 'min', 'max'))
    return med if lo == hi else f'{med} [{lo}, {hi}]'


def table_lines(rows: list[dict]) -> list[str]:
    """Markdown table: median [min, max] over the seeds; MAC / command counts a command's whole
    period (the estimate's work between boundaries included)."""
    out = ['| maneuver | N | estimate | settling 5% [wb] | settling 20% [wb] | overshoot [%] '
           '| peak thorax [uNm] | success | MAC / command | MAC / s |',
           '|---|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        s, a = r['summary'], r['arithmetic']
        est = '-' if r['N'] == 1 else r['estimate']
        if 'rms_deviation_deg' in s:  # hover hold: deviations instead of a step's settling
            cols = (f'hover: RMS {_fmt(s["rms_deviation_deg"], 2)} deg',
                    f'peak {_fmt(s["peak_deviation_deg"], 2)} deg', '-')
        else:
            cols = (_fmt(s['settling_time_wingbeats']), _fmt(s['settling_20_wingbeats']),
                    _fmt(s['overshoot_percent'], 1))
        out.append(f'| {r["maneuver"]} | {r["N"]} | {est} | {" | ".join(cols)} | '
                   f'{_fmt(s["peak_thorax_input_uNm"], 2)} | {100 * s["success_rate"]:.0f}% | '
                   f'{a["per_period"]} | {a["per_s"]:.0f} |')
    return out
