#!/usr/bin/env python3
"""Fly a maneuver scenario through the node graph and report it: bag, figure, metrics.json.

    scripts/fly.py scenarios/yaw_90.yaml [--out runs/yaw_90] [--model MODEL.yaml]
                   [--set nodes.controller.parameters.large_angle=none]

Runs the graph with mfi_bringup.launcher (plant, sensors, controller, recorder), then reads the
bag with mfi_control.maneuver_report: settling time (5% band), overshoot, peak thorax input,
+-10 uNm and
continuity checks, the Fig. 9/10 PNG. The scenario's ``maneuver.axis`` names the stepped axis
(absent or null: hover hold). Prints where everything is and the headline metrics; exit 1 if the
graph failed.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from mfi_bringup import launcher
from mfi_control.maneuver_report import report_run

CONTROLLER = 'controller'


def headline(metrics: dict) -> str:
    """One paragraph of the numbers that matter, against the paper where it has one."""
    lines = [f"maneuver {metrics['name']} ({metrics['n_wingbeats']} wingbeats)"]
    step = metrics.get('step')
    if step is not None:
        paper = (metrics.get('paper') or {}).get('settling_time_wingbeats')
        lines.append(
            f"  settling (5% band): {step['settling_time_wingbeats']} wingbeats"
            + (f' (paper ~{paper})' if paper else '')
            + f"; overshoot {step['overshoot_percent']:.1f}%"
        )
    hover = metrics.get('hover')
    if hover is not None:
        rms = hover['rms_angle_deviation_rad']
        lines.append('  hover RMS deviation [deg]: ' + ', '.join(
            f'{k} {v * 57.29577951308232:.2f}' for k, v in rms.items()))
    lim, cont = metrics['thorax_limits'], metrics['thorax_continuity']
    lines.append(
        f"  peak thorax input {lim['peak_thorax_input_uNm']:.2f} uNm (limit 10: "
        f"{'ok' if lim['within_limit'] else 'EXCEEDED'}); continuous at boundaries: "
        f"{cont['continuous']} (max jump {cont['max_boundary_jump_uNm']:.3f} uNm)"
    )
    return '\n'.join(lines)


def run(
    scenario: str | Path,
    out_dir: str | Path | None = None,
    model_file: str | Path | None = None,
    overrides: list[str] | None = None,
    log=print,
) -> dict:
    """Fly ``scenario`` into ``out_dir`` (default runs/<name>-<time>); return the metrics dict.

    Raises RuntimeError if the graph did not run cleanly (the failed nodes are named).
    """
    config = launcher.apply_overrides(launcher.load_config(scenario), list(overrides or []))
    name = (config.get('run') or {}).get('name', Path(scenario).stem)
    if out_dir is None:
        out_dir = Path('runs') / f'{name}-{time.strftime("%Y%m%d-%H%M%S")}'
    out_dir = Path(out_dir)
    if model_file is not None:
        ctrl = config['nodes'].setdefault(CONTROLLER, {})
        ctrl.setdefault('parameters', {})['model_file'] = str(Path(model_file).resolve())
    result = launcher.run(config, out_dir, log=log)
    if not result.ok:
        raise RuntimeError(f'graph failed: {result.reason}; logs in {out_dir / "logs"}')
    sp = config.get('setpoint') or {}
    target = [float(sp.get(k, 0.0)) for k in ('roll', 'pitch', 'yaw')]
    axis = (config.get('maneuver') or {}).get('axis')
    params = (config['nodes'].get(CONTROLLER) or {}).get('parameters') or {}
    metrics = report_run(
        result.bag,
        out_dir,
        target,
        axis,
        name,
        extra={
            'scenario': str(scenario),
            'controller_parameters': params,
            'graph_wall_s': result.wall_s,
        },
    )
    log(f'[fly] run folder: {out_dir}')
    log(f'[fly]   bag:     {result.bag}')
    log(f"[fly]   figure:  {metrics['figure']}")
    log(f"[fly]   metrics: {out_dir / 'metrics.json'}")
    log(headline(metrics))
    return metrics


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument('scenario', help='scenario YAML (scenarios/*.yaml)')
    p.add_argument('--out', help='run folder (default runs/<name>-<time>)')
    p.add_argument('--model', help='model file for the controller (default: the shipped one)')
    p.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                   help='override a YAML entry, e.g. run.num_wingbeats=80')
    p.add_argument('--json', action='store_true', help='also print the metrics JSON')
    args = p.parse_args(argv)
    try:
        metrics = run(args.scenario, args.out, args.model, args.set)
    except (RuntimeError, ValueError, OSError) as err:
        print(f'[fly] {err}', file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(metrics, indent=2))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
