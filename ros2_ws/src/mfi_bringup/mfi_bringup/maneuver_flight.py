"""Fly a maneuver scenario through the node graph and report it (scripts/fly.py, scripts/demo.py).

:func:`fly` checks the scenario's report keys, runs the graph with the launcher (plant, sensors,
controller, recorder), then scores the bag with mfi_control.maneuver_report: settling (5% band),
overshoot, peak thorax input, +-10 uNm and continuity checks, the Fig. 9/10 PNG, metrics.json.

Paced runs (run.mode: paced) also report their late commands, as ``metrics['pacing']``: the plant
flies each wingbeat on the wall clock with the latest command it has, and counts a command that
was not there in time (its final log line, ``flew N wingbeats; {..., 'late': L, ...}``); the bag
shows which wingbeats flew an older command than their own (the thorax's Eq. 11 targets against
those of the recorded command), and the longest run of them bounds the worst lateness. A run with
more late commands than allowed is ``degraded`` (scripts/fly.py exits 3).
"""

from __future__ import annotations

import ast
import re
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from mfi_common import bags, topics
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ
from mfi_control.maneuver_report import AXES, report_run

from . import launcher, position_flight

__all__ = ['CONTROLLER', 'SCENARIOS', 'FlightError', 'check_report_keys', 'demo', 'fly',
           'headline', 'late_wingbeats', 'pacing_report', 'plant_stats']

CONTROLLER = 'controller'
SCENARIOS = Path(__file__).resolve().parents[1] / 'scenarios'
#: The plant's final log line (mfi_sim.plant_node._finish) and its counters.
_STATS_RE = re.compile(r'\[plant\]: flew (\d+) wingbeats; (\{.*\})')
_SETPOINT_KEYS = ('roll', 'pitch', 'yaw')
_MANEUVER_KEYS = ('axis',)
#: Agreement of recorded and recomputed Eq. 11 targets [rad] (both double precision, same
#: formula: round-off only).
_TARGET_ATOL_RAD = 1e-9


class FlightError(launcher.MfiBringupError):
    """The graph of a maneuver did not run cleanly (the failed nodes are named)."""


def check_report_keys(config: dict) -> None:
    """The keys this report reads (setpoint, maneuver), before anything flies: unknown keys and
    bad values raise LaunchError naming them."""
    for section, allowed in (('setpoint', _SETPOINT_KEYS), ('maneuver', _MANEUVER_KEYS)):
        entries = config.get(section) or {}
        unknown = sorted(set(entries) - set(allowed))
        if unknown:
            raise launcher.LaunchError(f'{section}.{unknown[0]}: unknown key; allowed: {allowed}')
    for key, value in (config.get('setpoint') or {}).items():
        if not isinstance(value, int | float) or not np.isfinite(value):
            raise launcher.LaunchError(f'setpoint.{key}: {value!r} is not a finite angle [rad]')
    axis = (config.get('maneuver') or {}).get('axis')
    if axis is not None and axis not in AXES:
        raise launcher.LaunchError(f'maneuver.axis: {axis!r}; allowed: {AXES} or null (hover)')


def plant_stats(log_dir: Path) -> dict | None:
    """The plant's final counters from its log (None if it did not finish a flight)."""
    for log in sorted(Path(log_dir).glob('*.log')):  # plant.log, or composed.log
        m = _STATS_RE.search(log.read_text(errors='replace'))
        if m:
            return {'wingbeats': int(m.group(1)), **ast.literal_eval(m.group(2))}
    return None


def late_wingbeats(bag: Path) -> np.ndarray:
    """Per wingbeat of the bag, True where the plant flew other Eq. 11 targets than those of the
    recorded command for that wingbeat (or none was recorded): a late command."""
    from mfi_sim.kinematics import desired_angles, g_basis
    from mfi_sim.params import PlantConfig

    thorax_topic, command_topic = '/' + topics.THORAX, '/' + topics.COMMAND  # bag names
    data = bags.read_messages(bag, [thorax_topic, command_topic])
    cmds = {int(m.wingbeat_index): m for _, m in data[command_topic]}
    kin = PlantConfig().kinematics
    late = []
    for _, th in sorted(data[thorax_topic], key=lambda item: item[1].wingbeat_index):
        n = int(th.num_samples)
        flown = np.asarray(th.desired_wing_angle, dtype=float).reshape(n, 2, 2)
        c = cmds.get(int(th.wingbeat_index))
        own = None if c is None else desired_angles(
            g_basis(2.0 * np.pi * np.arange(1, n + 1) / n),
            (c.gamma, c.alpha_l, c.alpha_r),
            kin.stroke_amplitude_rad, kin.rotation_amplitude_rad)
        late.append(own is None or not np.allclose(flown, own, rtol=0, atol=_TARGET_ATOL_RAD))
    return np.asarray(late, dtype=bool)


def pacing_report(config: dict, run_dir: Path, bag: Path, allowed_late: int = 0) -> dict | None:
    """Late commands of a paced run (None for lockstep, where the plant waits for each)."""
    params = launcher.node_parameters(config, None)
    plant = next((p for p in params.values() if 'real_time_factor' in p), {})
    if plant.get('mode', 'lockstep') != 'paced':
        return None
    rtf = float(plant['real_time_factor'])
    tick_s = 1.0 / (float(plant.get('frequency_hz', WINGBEAT_FREQUENCY_HZ)) * rtf)  # wall/wingbeat
    stats = plant_stats(run_dir / 'logs') or {}
    try:
        late = late_wingbeats(bag)
    except bags.BagError:  # the thorax was not recorded (publish_thorax: false)
        late = None
    streak = None
    if late is not None:
        edges = np.diff(np.concatenate([[0], late.astype(int), [0]]))
        streak = int(np.max(np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1), initial=0))
    if 'late' in stats:
        count, source = int(stats['late']), 'plant log'
    elif late is not None:
        count, source = int(late.sum()), 'bag'
    else:
        raise FlightError(f'paced run: no late-command count in {run_dir / "logs"} and no '
                          f'thorax in {bag}')
    return {
        'real_time_factor': rtf,
        'late_commands': count,
        'late_commands_source': source,
        'wingbeats_flown_on_an_older_command': None if late is None else int(late.sum()),
        'longest_late_streak_wingbeats': streak,
        'longest_late_streak_wall_s': None if streak is None else streak * tick_s,
        'allowed_late_commands': int(allowed_late),
        'degraded': count > allowed_late,
    }


def fly(scenario: str | Path, out_dir: str | Path | None = None,
        model_file: str | Path | None = None, overrides: Sequence[str] = (),
        allowed_late: int = 0, log: Callable[[str], None] = print) -> dict:
    """Fly ``scenario`` into ``out_dir`` (default runs/<name>-<time>); return the metrics (also
    in out_dir/metrics.json, written before anything is printed).

    Raises LaunchError on a bad scenario, override or model path, FlightError if the graph did not
    run cleanly.
    """
    config = launcher.apply_overrides(launcher.load_config(scenario), list(overrides))
    check_report_keys(config)
    name = (config.get('run') or {}).get('name', Path(scenario).stem)
    out_dir = Path(out_dir or Path('runs') / f'{name}-{time.strftime("%Y%m%d-%H%M%S")}')
    position = position_flight.position_node(config)
    if model_file is not None:
        if not Path(model_file).is_file():
            raise launcher.LaunchError(f'--model {model_file}: no such file')
        ctrl = config['nodes'].setdefault(position or CONTROLLER, {})
        ctrl.setdefault('parameters', {})['model_file'] = str(Path(model_file).resolve())
    result = launcher.run(config, out_dir, log=log)
    if not result.ok:
        raise FlightError(f'graph failed: {result.reason}; logs in {out_dir / "logs"}')
    if position is not None:  # a position scenario: the position report
        metrics = position_flight.report_graph_run(
            config, result.bag, out_dir, name,
            extra={'scenario': str(scenario), 'graph_wall_s': result.wall_s,
                   'controller_parameters': position_flight.controller_parameters(config),
                   'pacing': pacing_report(config, out_dir, result.bag, allowed_late)})
        for line in (f'[fly] run folder: {out_dir}', f'[fly]   bag:     {result.bag}',
                     f"[fly]   figure:  {metrics['figure']}",
                     f"[fly]   metrics: {out_dir / 'metrics.json'}",
                     position_flight.headline(metrics)):
            log(line)
        return metrics
    sp = config.get('setpoint') or {}
    params = (config['nodes'].get(CONTROLLER) or {}).get('parameters') or {}
    metrics = report_run(
        result.bag, out_dir, [float(sp.get(k, 0.0)) for k in _SETPOINT_KEYS],
        (config.get('maneuver') or {}).get('axis'), name,
        extra={'scenario': str(scenario), 'controller_parameters': params,
               'graph_wall_s': result.wall_s,
               'pacing': pacing_report(config, out_dir, result.bag, allowed_late)})
    for line in (f'[fly] run folder: {out_dir}', f'[fly]   bag:     {result.bag}',
                 f"[fly]   figure:  {metrics['figure']}",
                 f"[fly]   metrics: {out_dir / 'metrics.json'}", headline(metrics)):
        log(line)
    return metrics


def headline(metrics: dict) -> str:
    """One paragraph of the numbers that matter, against the paper where it has one."""
    lines = [f"maneuver {metrics['name']} ({metrics['n_wingbeats']} wingbeats)"]
    step = metrics.get('step')
    if step is not None:
        paper = (metrics.get('paper') or {}).get('settling_time_wingbeats')
        lines.append(f"  settling (5% band): {step['settling_time_wingbeats']} wingbeats"
                     + (f' (paper ~{paper})' if paper else '')
                     + f"; overshoot {step['overshoot_percent']:.1f}%")
    hover = metrics.get('hover')
    if hover is not None:
        lines.append('  hover RMS deviation [deg]: ' + ', '.join(
            f'{k} {np.degrees(v):.2f}' for k, v in hover['rms_angle_deviation_rad'].items()))
    lim, cont = metrics['thorax_limits'], metrics['thorax_continuity']
    lines.append(
        f"  peak thorax input {lim['peak_thorax_input_uNm']:.2f} uNm (limit 10: "
        f"{'ok' if lim['within_limit'] else 'EXCEEDED'}); continuous at boundaries: "
        f"{cont['continuous']} (max jump {cont['max_boundary_jump_uNm']:.3f} uNm)")
    pacing = metrics.get('pacing')
    if pacing is not None:
        lines.append(
            f"  paced x{pacing['real_time_factor']:g}: {pacing['late_commands']} late command(s), "
            f"longest run {pacing['longest_late_streak_wingbeats']} wingbeat(s) on an older "
            'command'
            + (' -- DEGRADED' if pacing['degraded'] else ''))
    return '\n'.join(lines)


def demo(out_dir: str | Path | None = None, model_file: str | Path | None = None,
         num_wingbeats: int | None = None, log: Callable[[str], None] = print) -> dict:
    """The README's main job: the 90 deg yaw maneuver (scenarios/yaw_90.yaml) with the shipped
    model, or, if it is missing, one identified first on the batch path into the run folder."""
    from mfi_control.fit_report import SHIPPED_MODEL, FitRequest, campaign_batch

    out_dir = Path(out_dir or Path('runs') / f'demo-{time.strftime("%Y%m%d-%H%M%S")}')
    if model_file is None and SHIPPED_MODEL.is_file():
        model_file = SHIPPED_MODEL
    elif model_file is None:
        model_file = out_dir / 'identified_model.yaml'
        log(f'[demo] no model given or shipped: identifying one (batch path) -> {model_file}')
        campaign_batch(FitRequest(out=model_file, report_dir=out_dir / 'identification'))
    log(f'[demo] model: {model_file}')
    overrides = [] if num_wingbeats is None else [f'run.num_wingbeats={int(num_wingbeats)}']
    metrics = fly(SCENARIOS / 'yaw_90.yaml', out_dir / 'yaw_90', model_file, overrides, log=log)
    metrics['model_file'] = str(model_file)
    return metrics
