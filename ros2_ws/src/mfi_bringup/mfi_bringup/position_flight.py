"""Position scenarios (scenarios/hover_hold.yaml, altitude_step, lateral_step, circle, gust):
the report of a graph run (scripts/fly.py) and the same scenario on the batch path over seeds
(scripts/fly_position_batch.py), ROS-free.

A scenario is a position scenario when one of its nodes is mfi_control's
``position_controller_node``; its reference is that node's ``trajectory.*`` parameters
(mfi_control.node_params.trajectory_from: the code the node runs), its disturbance time the
plant's wind step (``plant.wind_step_time_s``, when ``plant.wind_step`` is not zero). The batch
path builds the plant as plant_node does from the same parameters (dof, wind.*, initial.position,
the hold frequency ``frequency_hz``).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from mfi_control.node_params import POSITION_CONTROLLER_PARAMS, outer_config_from, trajectory_from

from . import launcher

__all__ = ['EXECUTABLE', 'controller_parameters', 'disturbance_time_s', 'fly_batch_scenario',
           'headline', 'plant_parameters', 'position_node', 'report_graph_run']

EXECUTABLE = 'position_controller_node'


def position_node(config: dict) -> str | None:
    """Name of the scenario's position controller node (None: not a position scenario)."""
    for name, node in (config.get('nodes') or {}).items():
        if isinstance(node, dict) and node.get('executable') == EXECUTABLE:
            return name
    return None


def controller_parameters(config: dict) -> dict:
    """The position controller's parameters: its table's defaults, the scenario's values, the
    run seed (as the launcher gives it)."""
    name = position_node(config)
    p = {s.name: s.default for s in POSITION_CONTROLLER_PARAMS}
    p['seed'] = int((config.get('run') or {}).get('seed', 0))
    p.update((config['nodes'][name].get('parameters') or {}) if name else {})
    return p


def plant_parameters(config: dict) -> dict:
    """The plant node's parameters as the launcher gives them (the scenario's initial and plant
    sections included), over its table's defaults."""
    from mfi_sim.node_params import PLANT_PARAMS

    params = launcher.node_parameters(copy.deepcopy(config), None)
    owner = next(n for n, nd in config['nodes'].items() if nd.get('executable') == 'plant_node')
    return {**{s.name: s.default for s in PLANT_PARAMS}, **params[owner]}


def disturbance_time_s(config: dict) -> float | None:
    """The plant's wind step time [s] when it has a nonzero, finite step (None otherwise)."""
    p = plant_parameters(config)
    t = float(p['wind.step_time_s'])
    if not math.isfinite(t) or not any(float(v) for v in p['wind.step']):
        return None
    return t


def report_graph_run(config: dict, bag: Path, out_dir: Path, name: str,
                     extra: dict | None = None) -> dict:
    """metrics.json and the figure of a graph run of a position scenario."""
    from mfi_control.position_report import report_position_run

    params = controller_parameters(config)
    return report_position_run(bag, out_dir, trajectory_from(params), name,
                               disturbance_time_s(config), extra)


def headline(metrics: dict) -> str:
    """The figures that matter, against the issue's targets."""
    pos = metrics['position']
    lines = [f"position flight {metrics['name']} ({metrics['n_wingbeats']} wingbeats, "
             f"{pos['trajectory']}): RMS 3-D error {pos['rms_error_m'] * 1e3:.2f} mm, peak "
             f"{pos['max_error_m'] * 1e3:.2f} mm (after {pos['skip_s']:g} s)"]
    step = pos.get('step')
    if step:
        lines.append(f"  step: settling (5%) {step['settling_time_wingbeats']} wingbeats, "
                     f"overshoot {step['overshoot_percent']:.1f}%")
    dist = pos.get('disturbance')
    if dist:
        lines.append(f"  gust: peak deviation {dist['peak_deviation_m'] * 1e3:.2f} mm, "
                     f"recovery into {dist['band_m'] * 1e3:g} mm: "
                     f"{dist['recovery_time_wingbeats']} wingbeats")
    lim = metrics.get('thorax_limits')
    if lim:
        lines.append(f"  peak thorax input {lim['peak_thorax_input_uNm']:.2f} uNm (limit 10: "
                     f"{'ok' if lim['within_limit'] else 'EXCEEDED'}); continuous: "
                     f"{metrics['thorax_continuity']['continuous']}")
    return '\n'.join(lines)


def _plant_config(p: dict):
    """PlantConfig of plant parameters ``p`` (as mfi_sim.plant_node.flight_from_parameters)."""
    from mfi_sim.node_params import WIND_PARAMS
    from mfi_sim.params import FlightParams, PlantConfig

    flight = {f: tuple(p[n]) if isinstance(p[n], list | tuple) else float(p[n])
              for n, f in WIND_PARAMS.items()}
    return PlantConfig(flight=FlightParams(dof=p['dof'], **flight))


def fly_batch_scenario(config: dict, seeds: Sequence[int], n_wingbeats: int | None = None,
                       model_file: str | Path | None = None,
                       progress: Callable[[int], None] | None = None) -> dict:
    """The scenario on the batch position loop, one insect per seed (sensor and mocap noise
    seeded as the graph's run.seed): per-seed position metrics and, per figure, the median and
    range over the seeds."""
    from mfi_control.lqr import ControllerConfig, LqrController
    from mfi_control.model_file import load_model
    from mfi_control.position import PositionController, PositionFilter
    from mfi_control.position_identify import SHIPPED_HOVER_MODEL
    from mfi_control.position_loop import fly_position
    from mfi_control.position_report import position_metrics, record_from_flight
    from mfi_sensors.mocap import MocapConfig
    from mfi_sensors.suite import SensorSuiteConfig

    p = controller_parameters(config)
    path = model_file or p['model_file'] or SHIPPED_HOVER_MODEL
    model = load_model(path)
    if model.translational is None:
        raise launcher.LaunchError(f'{path}: no translational model '
                                   '(scripts/identify_position.py)')
    traj, outer = trajectory_from(p), outer_config_from(p)
    K = int(n_wingbeats or (config.get('run') or {}).get('num_wingbeats', 1500))
    plant = plant_parameters(config)
    ctrls, filters = [], []
    for _ in seeds:
        f_att = 1 / model.wingbeat_period_s
        att, _ = LqrController.from_model(model, np.diag(p['q_diag']), np.diag(p['r_diag']),
                                          ControllerConfig(frequency_hz=f_att))
        ctrls.append(PositionController(model.translational, model, att, traj, outer))
        filters.append(PositionFilter(p['filter.position_noise_m'], p['filter.accel_noise_m_s2']))
    flight = fly_position(ctrls, filters, K, [SensorSuiteConfig(seed=int(s)) for s in seeds],
                          [(MocapConfig(), int(s)) for s in seeds],
                          [_plant_config(plant)] * len(seeds), np.array(plant['initial.position']),
                          np.array([plant[f'initial.{a}'] for a in ('roll', 'pitch', 'yaw')]),
                          hold_frequency_hz=plant['frequency_hz'], progress=progress)
    dist = disturbance_time_s(config)
    per_seed = {}
    for i, s in enumerate(seeds):
        m = position_metrics(record_from_flight(flight, i), traj, dist)
        m['peak_thorax_input_uNm'] = float(flight.peak_thorax_uNm[i].max())
        per_seed[int(s)] = m
    keys = [('rms_error_m',), ('max_error_m',), ('step', 'settling_time_wingbeats'),
            ('step', 'overshoot_percent'), ('disturbance', 'peak_deviation_m'),
            ('disturbance', 'recovery_time_wingbeats'), ('peak_thorax_input_uNm',)]
    summary = {}
    for key in keys:
        vals = []
        for m in per_seed.values():
            v = m
            for part in key:
                v = v.get(part) if isinstance(v, dict) else None
            vals.append(v)
        if any(v is not None for v in vals):
            finite = [float(v) for v in vals if v is not None]
            summary['.'.join(key)] = {'median': float(np.median(finite)), 'min': min(finite),
                                      'max': max(finite), 'missing': len(vals) - len(finite)}
    return {'seeds': [int(s) for s in seeds], 'n_wingbeats': K, 'model_file': str(path),
            'per_seed': per_seed, 'over_seeds': summary}
