"""Robustness Monte Carlo of the nominal controller (issue 11, item 4), ROS-free.

Each maneuver (a scenario file: initial state, setpoint, length, the controller's large-angle mode)
is flown with the nominal LQR design procedure on many perturbed insects, all in one
:func:`mfi_control.closed_loop.fly_insects` call (one BatchPlant call per wingbeat, each insect its
own PlantConfig). Perturbed insect ``s`` is drawn from ``numpy.random.default_rng(s)``
(:func:`draw_perturbation`), so a seed names it completely:

* plant (:func:`plant_config`): body mass and each principal inertia x U(0.8, 1.2); wing length
  and mean chord x U(0.9, 1.1); thorax M0, B0, K0 each x U(0.85, 1.15); the centre of mass moved
  by U(-0.1, 0.1) mm along body x and z (the hinges relative to the CoM move the other way; a y
  offset would break the left/right mirror the plant's hinges are built with);
* sensors (:func:`sensor_config`): each sensor's gain x (1 + U(-0.1, 0.1)) (the nodes'
  ``noise.scale_error``), white noise x 2, the sensor seed = ``s``;
* model: A and B drawn entry by entry from normals with the nominal model's bootstrap standard
  errors (``fit_statistics.uncertainty``, item 3); the LQR is designed on the drawn model with the
  paper's Q and R, as the controller node does with a model file.

A run succeeds when the stepped axis settles in the 5% band (hover: every angle stays within
:data:`HOVER_BAND_RAD` of the setpoint from some wingbeat on) and no thorax input exceeds the
+-10 uNm limit. :func:`perturbed_scenario` writes the files that re-fly one insect through the node
graph (`scripts/fly.py <scenario> --model <model>`).
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import yaml

from .errors import ControlConfigError
from .lqr import ControllerConfig, LqrController
from .metrics import THORAX_LIMIT_UNM, step_metrics
from .model_file import IdentifiedModel, load_model, save_model

__all__ = [
    'HOVER_BAND_RAD',
    'Maneuver',
    'Perturbation',
    'PerturbationRanges',
    'campaign',
    'draw_perturbation',
    'fly_maneuver',
    'perturbed_model',
    'perturbed_scenario',
    'plant_config',
    'plot_campaign',
    'run_maneuver',
    'score_run',
    'sensor_config',
    'summarise',
    'table_lines',
]

#: Hover-hold band [rad]: the 5% settling band of the 90 deg steps (4.5 deg), so a hover hold
#: passes by the same angular margin as a step maneuver.
HOVER_BAND_RAD = 0.05 * np.pi / 2
#: Thorax inputs within this much of the limit count as saturated [uNm] (float round-off of the
#: plant's clip at the limit).
_SATURATION_TOL_UNM = 1e-6
_AXES = ('roll', 'pitch', 'yaw')
#: Controller parameters of a scenario the batch path applies (ControllerConfig fields).
_BATCH_PARAMS = ('large_angle', 'integral_q_diag', 'integral_zone_rad',
                 'command_period_wingbeats', 'period_estimate')
_SENSORS = ('ocelli', 'compass', 'halteres')


@dataclass(frozen=True)
class PerturbationRanges:
    """Half-widths of the uniform perturbations (fractions unless a unit is named) (issue 11).

    mass, inertia : body mass and each principal inertia (0.2: +-20%)
    wing_size : wing length and mean chord, drawn separately (0.1)
    thorax : M0, B0, K0, each matrix scaled as a whole (0.15)
    com_offset_m : CoM offset along body x and z [m] (1e-4: 0.1 mm, about 1% of the 11 mm body;
        at the hover lift of ~1 mN it is a 0.1 uNm pitch torque, ~15% of the pitch authority)
    sensor_gain : each sensor's scale-factor error (0.1)
    noise_factor : multiplier of every sensor's white-noise level (2: "sensor noise x2")
    model : draw A and B from the nominal model's intervals (False: the nominal model)
    """

    mass: float = 0.2
    inertia: float = 0.2
    wing_size: float = 0.1
    thorax: float = 0.15
    com_offset_m: float = 1e-4
    sensor_gain: float = 0.1
    noise_factor: float = 2.0
    model: bool = True

    def __post_init__(self) -> None:
        for k in ('mass', 'inertia', 'wing_size', 'thorax', 'sensor_gain'):
            v = getattr(self, k)
            if not (0.0 <= v < 1.0):
                raise ControlConfigError(f'{k}: expected a fraction in [0, 1), found {v!r}')
        if not (0.0 <= self.com_offset_m < 1e-3):
            raise ControlConfigError(
                f'com_offset_m: expected [0, 1e-3) m, found {self.com_offset_m!r}')
        if not (self.noise_factor >= 0.0 and np.isfinite(self.noise_factor)):
            raise ControlConfigError(f'noise_factor: expected >= 0, found {self.noise_factor!r}')


@dataclass(frozen=True)
class Perturbation:
    """One perturbed insect (every factor multiplies the nominal value).

    seed : names the draw (and is the sensor seed)
    mass, inertia (3,), wing_length, chord, M0, B0, K0 : scale factors
    com_offset_m : (3,) CoM offset in body axes [m] (y = 0)
    sensor_scale_error : {sensor: scale-factor error}
    noise_factor : white-noise multiplier
    model_z : (A (6, 6), B (6, 3)) standard normals of the model draw, or None (nominal model)
    """

    seed: int
    mass: float
    inertia: tuple[float, float, float]
    wing_length: float
    chord: float
    M0: float
    B0: float
    K0: float
    com_offset_m: tuple[float, float, float]
    sensor_scale_error: dict
    noise_factor: float
    model_z: tuple[np.ndarray, np.ndarray] | None

    def as_dict(self) -> dict:
        """JSON-safe (the model draw as its standard normals)."""
        d = asdict(self)
        d['model_z'] = None if self.model_z is None else [z.tolist() for z in self.model_z]
        return d


def draw_perturbation(seed: int, ranges: PerturbationRanges | None = None) -> Perturbation:
    """The perturbed insect of ``seed`` (pure in seed and ranges)."""
    if isinstance(seed, bool) or int(seed) != seed or seed < 0:
        raise ControlConfigError(f'seed: expected an integer >= 0, found {seed!r}')
    r = ranges or PerturbationRanges()
    rng = np.random.default_rng(int(seed))

    def scale(half: float, n: int | None = None):
        return rng.uniform(1.0 - half, 1.0 + half, n)

    mass, inertia = float(scale(r.mass)), tuple(float(v) for v in scale(r.inertia, 3))
    wing_length, chord = float(scale(r.wing_size)), float(scale(r.wing_size))
    M0, B0, K0 = (float(v) for v in scale(r.thorax, 3))
    dx, dz = rng.uniform(-r.com_offset_m, r.com_offset_m, 2)
    gains = {s: float(v) for s, v in zip(_SENSORS, rng.uniform(-r.sensor_gain, r.sensor_gain, 3),
                                         strict=True)}
    z = (rng.standard_normal((6, 6)), rng.standard_normal((6, 3))) if r.model else None
    return Perturbation(seed=int(seed), mass=mass, inertia=inertia, wing_length=wing_length,
                        chord=chord, M0=M0, B0=B0, K0=K0,
                        com_offset_m=(float(dx), 0.0, float(dz)), sensor_scale_error=gains,
                        noise_factor=float(r.noise_factor), model_z=z)


def plant_config(p: Perturbation):
    """The perturbed mfi_sim.params.PlantConfig."""
    from mfi_sim.params import PlantConfig

    c = PlantConfig()
    s = np.sqrt(np.asarray(p.inertia))
    J = s[:, None] * np.asarray(c.body.inertia_kg_m2) * s[None, :]  # stays SPD
    hinge = np.asarray(c.body.hinge_left_m) - np.asarray(p.com_offset_m)

    def mat(m, f):
        return tuple(tuple(float(f * x) for x in row) for row in m)

    return replace(
        c,
        body=replace(c.body, mass_kg=c.body.mass_kg * p.mass,
                     inertia_kg_m2=tuple(tuple(float(x) for x in row) for row in J),
                     hinge_left_m=tuple(float(v) for v in hinge)),
        aero=replace(c.aero, wing_length_m=c.aero.wing_length_m * p.wing_length,
                     mean_chord_m=c.aero.mean_chord_m * p.chord),
        thorax=replace(c.thorax, M0_mg_mm2=mat(c.thorax.M0_mg_mm2, p.M0),
                       B0_mg_mm2_ms=mat(c.thorax.B0_mg_mm2_ms, p.B0),
                       K0_uNm_rad=mat(c.thorax.K0_uNm_rad, p.K0)))


def _noise_std(default) -> float:
    """The scalar noise level a sensor node declares for the core's default (its mean)."""
    return float(np.mean(default.std))


def sensor_config(p: Perturbation):
    """The perturbed mfi_sensors.suite.SensorSuiteConfig (seed ``p.seed``)."""
    from mfi_sensors.noise import NoiseModel
    from mfi_sensors.suite import SensorSuiteConfig

    base = SensorSuiteConfig(seed=int(p.seed))
    out = {}
    for name in _SENSORS:
        cfg = getattr(base, name)
        out[name] = replace(cfg, noise=NoiseModel(
            std=p.noise_factor * _noise_std(cfg.noise), bias=float(np.mean(cfg.noise.bias)),
            scale_error=p.sensor_scale_error[name]))
    return replace(base, **out)


def perturbed_model(p: Perturbation, nominal: IdentifiedModel) -> IdentifiedModel:
    """The nominal model, or A and B drawn from its intervals (bootstrap standard errors)."""
    if p.model_z is None:
        return nominal
    unc = (nominal.fit_statistics or {}).get('uncertainty')
    if not unc:
        raise ControlConfigError(
            'model: the nominal model file has no fit_statistics.uncertainty (re-identify it '
            'with scripts/identify.py, or fly with the model draw off)')
    A = nominal.A + np.asarray(unc['A_se_bootstrap']) * p.model_z[0]
    B = nominal.B + np.asarray(unc['B_se_bootstrap']) * p.model_z[1]
    prov = {'source': 'robustness draw', 'seed': int(p.seed),
            'nominal': (nominal.provenance or {}).get('command', ''),
            'method': 'A + se_bootstrap * z, B + se_bootstrap * z, z ~ N(0, 1) per entry '
                      '(mfi_control.robustness)'}
    return IdentifiedModel(A=A, B=B, wingbeat_period_s=nominal.wingbeat_period_s,
                           provenance=prov, fit_statistics={})


@dataclass(frozen=True)
class Maneuver:
    """What a scenario file asks of a flight (the keys scripts/fly.py reads).

    name, initial (roll, pitch, yaw) [rad], omega0 [rad/s], setpoint (3,) [rad], n_wingbeats,
    axis ('roll' | 'pitch' | 'yaw' | None: hover), large_angle (controller mode), path, config
    (the scenario mapping), integral_q_diag and integral_zone_rad (the controller's integral
    action, mfi_control.lqr; off unless the scenario sets it), command_period_wingbeats and
    period_estimate (the reduced-rate law, mfi_control.reduced_rate; default every wingbeat).
    """

    name: str
    initial: tuple[float, float, float]
    omega0: tuple[float, float, float]
    setpoint: tuple[float, float, float]
    n_wingbeats: int
    axis: str | None
    large_angle: str
    path: Path
    config: dict
    integral_q_diag: tuple[float, float, float] = ControllerConfig().integral_q_diag
    integral_zone_rad: float = ControllerConfig().integral_zone_rad
    command_period_wingbeats: int = 1
    period_estimate: str = ControllerConfig().period_estimate

    def controller_config(self) -> ControllerConfig:
        """The controller options the scenario sets (the batch path applies these only)."""
        return ControllerConfig(large_angle=self.large_angle,
                                integral_q_diag=self.integral_q_diag,
                                integral_zone_rad=self.integral_zone_rad,
                                command_period_wingbeats=self.command_period_wingbeats,
                                period_estimate=self.period_estimate)

    def with_integral(self, q_diag: Sequence[float]) -> Maneuver:
        """The maneuver flown with integral action of weights ``q_diag`` (also in its scenario
        mapping, so a re-fly through the graph uses it)."""
        cfg = copy.deepcopy(self.config)
        params = cfg['nodes']['controller'].setdefault('parameters', {}) or {}
        params['integral_q_diag'] = [float(v) for v in q_diag]
        cfg['nodes']['controller']['parameters'] = params
        return replace(self, integral_q_diag=tuple(float(v) for v in q_diag), config=cfg)

    def with_command_period(self, n_wingbeats: int, estimate: str | None = None) -> Maneuver:
        """The maneuver flown with a command every ``n_wingbeats`` (and that period estimate;
        None: the maneuver's), in its scenario mapping too (a re-fly uses it)."""
        cfg = copy.deepcopy(self.config)
        params = cfg['nodes']['controller'].setdefault('parameters', {}) or {}
        params['command_period_wingbeats'] = int(n_wingbeats)
        est = self.period_estimate if estimate is None else estimate
        params['period_estimate'] = est
        cfg['nodes']['controller']['parameters'] = params
        out = replace(self, command_period_wingbeats=int(n_wingbeats), period_estimate=est,
                      config=cfg)
        out.controller_config()
        return out

    @classmethod
    def from_scenario(cls, path: str | Path) -> Maneuver:
        """Read a scenario; a controller parameter other than those of :data:`_BATCH_PARAMS` is
        refused (the batch path would not apply it)."""
        path = Path(path)
        cfg = yaml.safe_load(path.read_text())
        try:
            init, sp, run = cfg['initial'], cfg.get('setpoint') or {}, cfg['run']
            params = dict(cfg['nodes']['controller'].get('parameters') or {})
        except (KeyError, TypeError) as err:
            raise ControlConfigError(f'{path}: missing scenario key {err}') from err
        extra = sorted(set(params) - set(_BATCH_PARAMS))
        if extra:
            raise ControlConfigError(f'{path}: controller parameters {extra} are not applied by '
                                     f'the batch path (allowed: {", ".join(_BATCH_PARAMS)})')
        d = ControllerConfig()
        axis = (cfg.get('maneuver') or {}).get('axis')
        if axis is not None and axis not in _AXES:
            raise ControlConfigError(f'{path}: maneuver.axis {axis!r}; allowed {_AXES} or null')
        m = cls(name=str(run.get('name', path.stem)),
                initial=tuple(float(init.get(k, 0.0)) for k in _AXES),
                omega0=tuple(float(v) for v in init.get('angular_velocity', (0, 0, 0))),
                setpoint=tuple(float(sp.get(k, 0.0)) for k in _AXES),
                n_wingbeats=int(run['num_wingbeats']), axis=axis,
                large_angle=str(params.get('large_angle', d.large_angle)),
                path=path, config=cfg,
                integral_q_diag=tuple(float(v) for v in params.get('integral_q_diag',
                                                                   d.integral_q_diag)),
                integral_zone_rad=float(params.get('integral_zone_rad',
                                                   d.integral_zone_rad)),
                command_period_wingbeats=params.get('command_period_wingbeats',
                                                    d.command_period_wingbeats),
                period_estimate=str(params.get('period_estimate', d.period_estimate)))
        try:
            m.controller_config()  # the values checked here, before anything flies
        except ControlConfigError as err:
            raise ControlConfigError(f'{path}: controller parameters: {err}') from err
        return m


def score_run(truth: np.ndarray, peak_thorax_uNm: np.ndarray,
              maneuver: Maneuver) -> dict:
    """Success, settling time [wingbeats] and peak thorax input [uNm] of one flight.

    truth : (K, 6) wingbeat-mean state; peak_thorax_uNm : (K,) per-wingbeat peak |input|.
    Steps are scored as scripts/fly.py scores them (mfi_control.metrics.step_metrics on the
    stepped axis, 5% band); a hover hold settles when every angle stays within HOVER_BAND_RAD.
    """
    from mfi_common.rotation import wrap_angle

    target = np.asarray(maneuver.setpoint)
    if maneuver.axis is None:
        dev = np.max(np.abs(wrap_angle(truth[:, :3] - target)), axis=1)
        outside = np.flatnonzero(dev > HOVER_BAND_RAD)
        settled = not (outside.size and outside[-1] == dev.size - 1)
        settling = (int(outside[-1] + 1) if outside.size else 0) if settled else None
        overshoot = None
    else:
        i = _AXES.index(maneuver.axis)
        m = step_metrics(truth[:, i], float(target[i]))
        settled, settling = m['settled'], m['settling_time_wingbeats']
        overshoot = m['overshoot_percent']
    peak = float(np.max(peak_thorax_uNm))
    within = bool(peak <= THORAX_LIMIT_UNM + _SATURATION_TOL_UNM)
    return {'success': bool(settled and within), 'settled': bool(settled),
            'settling_time_wingbeats': settling, 'overshoot_percent': overshoot,
            'peak_thorax_input_uNm': peak, 'within_limit': within,
            'saturated': bool(peak >= THORAX_LIMIT_UNM - _SATURATION_TOL_UNM)}


def fly_maneuver(maneuver: Maneuver, seeds: Sequence[int], nominal: IdentifiedModel,
                 ranges: PerturbationRanges | None = None,
                 progress: Callable[[int], None] | None = None):
    """Fly ``maneuver`` on the perturbed insect of every seed in one batch; returns the
    perturbations and the :class:`mfi_control.closed_loop.InsectsResult` (thorax peaks only)."""
    from .closed_loop import fly_insects

    perts = [draw_perturbation(s, ranges) for s in seeds]
    controllers = []
    for p in perts:
        c, _ = LqrController.from_model(perturbed_model(p, nominal),
                                        config=maneuver.controller_config())
        c.set_setpoint([*maneuver.setpoint, 0.0, 0.0, 0.0])
        controllers.append(c)
    res = fly_insects(controllers, maneuver.initial, maneuver.n_wingbeats,
                      [sensor_config(p) for p in perts], maneuver.omega0,
                      [plant_config(p) for p in perts], keep_thorax=False, progress=progress)
    return perts, res


def run_maneuver(maneuver: Maneuver, seeds: Sequence[int], nominal: IdentifiedModel,
                 ranges: PerturbationRanges | None = None,
                 progress: Callable[[int], None] | None = None) -> list[dict]:
    """Fly ``maneuver`` on the perturbed insect of every seed (one batch); one score each."""
    perts, res = fly_maneuver(maneuver, seeds, nominal, ranges, progress)
    return [{'seed': p.seed, **score_run(res.truth[i], res.peak_thorax_uNm[i], maneuver),
             'final_truth': res.truth[i, -1].tolist()} for i, p in enumerate(perts)]


def summarise(scores: Sequence[dict], n_worst: int = 5) -> dict:
    """Success rate, distributions (median, 10/90th percentiles, max) and the worst cases:
    failures first, then the slowest to settle, then the largest peak input."""
    n = len(scores)
    ts = np.array([s['settling_time_wingbeats'] for s in scores if s['settled']], dtype=float)
    peaks = np.array([s['peak_thorax_input_uNm'] for s in scores])

    def dist(v: np.ndarray) -> dict | None:
        if not v.size:
            return None
        return {'median': float(np.median(v)), 'p10': float(np.percentile(v, 10)),
                'p90': float(np.percentile(v, 90)), 'min': float(v.min()), 'max': float(v.max())}

    order = sorted(scores, key=lambda s: (s['success'], -(s['settling_time_wingbeats'] or 1e9),
                                          -s['peak_thorax_input_uNm']))
    return {'n_plants': n, 'success_rate': float(np.mean([s['success'] for s in scores])),
            'settled_rate': float(np.mean([s['settled'] for s in scores])),
            'saturated_rate': float(np.mean([s['saturated'] for s in scores])),
            'settling_time_wingbeats': dist(ts), 'peak_thorax_input_uNm': dist(peaks),
            'worst': [{k: s[k] for k in ('seed', 'success', 'settling_time_wingbeats',
                                         'peak_thorax_input_uNm')} for s in order[:n_worst]]}


def perturbed_scenario(maneuver: Maneuver, seed: int, nominal_path: str | Path,
                       out_dir: str | Path, ranges: PerturbationRanges | None = None
                       ) -> tuple[Path, Path]:
    """Write the files that re-fly insect ``seed`` through the graph: the plant overrides, the
    drawn model and the scenario (plant_config, sensor seed, noise and gains). Returns
    (scenario, model): fly it with ``scripts/fly.py SCENARIO --model MODEL``."""
    from mfi_sim.params import plant_config_as_mapping

    p = draw_perturbation(seed, ranges)
    out = Path(out_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    plant_file = out / 'plant.yaml'
    pc = plant_config_as_mapping(plant_config(p))
    pc.pop('numerics')  # the node's own steps_per_wingbeat parameter
    plant_file.write_text(yaml.safe_dump(pc, sort_keys=False))
    model_file = save_model(out / 'model.yaml', perturbed_model(p, load_model(nominal_path)))
    cfg = copy.deepcopy(maneuver.config)
    cfg['run']['seed'] = int(p.seed)
    cfg['run']['name'] = f'{maneuver.name}_plant{p.seed}'
    nodes = cfg['nodes']
    nodes['plant']['parameters'] = {**(nodes['plant'].get('parameters') or {}),
                                    'plant_config': str(plant_file)}
    sc = sensor_config(p)
    for name in _SENSORS:
        noise = getattr(sc, name).noise
        nodes[name]['parameters'] = {**(nodes[name].get('parameters') or {}),
                                     'noise.std': float(noise.std),
                                     'noise.scale_error': float(noise.scale_error)}
    scenario = out / f'{maneuver.name}.yaml'
    scenario.write_text(yaml.safe_dump(cfg, sort_keys=False))
    (out / 'perturbation.json').write_text(json.dumps(p.as_dict(), indent=1))
    return scenario, model_file


def campaign(maneuver_paths: Sequence[str | Path], seeds: Sequence[int],
             nominal_path: str | Path, out_dir: str | Path,
             ranges: PerturbationRanges | None = None, n_worst: int = 5,
             progress: bool = True, command: str = '',
             integral_q_diag: Sequence[float] | None = None) -> dict:
    """Every maneuver on every seed's insect; writes robustness.json, robustness.png,
    robustness.md and, per maneuver, the worst case's re-fly files (worst/<maneuver>/).
    ``integral_q_diag``: fly every maneuver with that integral action (None: as the scenarios
    say)."""
    from .fit_report import progress_bar

    nominal = load_model(nominal_path)
    maneuvers = [Maneuver.from_scenario(p) for p in maneuver_paths]  # all checked first
    if integral_q_diag is not None:
        ControllerConfig(integral_q_diag=tuple(integral_q_diag))  # checked before flying
        maneuvers = [m.with_integral(integral_q_diag) for m in maneuvers]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result: dict = {'command': command, 'nominal_model': str(nominal_path),
                    'seeds': [int(s) for s in seeds], 'ranges': asdict(ranges or
                                                                      PerturbationRanges()),
                    'integral_q_diag': {m.name: list(m.integral_q_diag) for m in maneuvers},
                    'maneuvers': {}}
    total = sum(m.n_wingbeats for m in maneuvers)
    with progress_bar(total, f'{len(seeds)} insects x {len(maneuvers)} maneuvers [wingbeats]',
                      progress) as bar:
        for m in maneuvers:
            scores = run_maneuver(m, seeds, nominal, ranges, bar.update)
            summary = summarise(scores, n_worst)
            worst = summary['worst'][0]['seed']
            scenario, model = perturbed_scenario(m, worst, nominal_path,
                                                 out / 'worst' / f'{m.name}_plant{worst}', ranges)
            summary['refly'] = {'seed': worst, 'scenario': str(scenario), 'model': str(model),
                                'command': f'scripts/fly.py {scenario} --model {model} '
                                           f'--out {scenario.parent / "graph"}'}
            result['maneuvers'][m.name] = {'scenario': str(m.path), 'summary': summary,
                                           'runs': scores}
    (out / 'robustness.json').write_text(json.dumps(result, indent=1))
    (out / 'robustness.md').write_text('\n'.join(table_lines(result)) + '\n')
    plot_campaign(result, out / 'robustness.png')
    return result


def table_lines(result: dict) -> list[str]:
    """The Markdown table of a campaign (one row per maneuver)."""
    lines = ['| maneuver | insects | success | settled | saturated | settling [wingbeats] median '
             '(p10-p90, max) | peak input [uNm] median (p10-p90, max) | worst seeds |',
             '|---|---|---|---|---|---|---|---|']
    for name, m in result['maneuvers'].items():
        s = m['summary']
        t, p = s['settling_time_wingbeats'], s['peak_thorax_input_uNm']
        ts = '-' if t is None else (f"{t['median']:.0f} ({t['p10']:.0f}-{t['p90']:.0f}, "
                                    f"{t['max']:.0f})")
        worst = ', '.join(f"{w['seed']}{'' if w['success'] else ' (fail)'}" for w in s['worst'])
        lines.append(f"| {name} | {s['n_plants']} | {100 * s['success_rate']:.1f}% | "
                     f"{100 * s['settled_rate']:.1f}% | {100 * s['saturated_rate']:.1f}% | {ts} | "
                     f"{p['median']:.2f} ({p['p10']:.2f}-{p['p90']:.2f}, {p['max']:.2f}) | "
                     f'{worst} |')
    return lines


def plot_campaign(result: dict, path: str | Path) -> Path:
    """Histograms of the settling times and the peak inputs, per maneuver."""
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    names = list(result['maneuvers'])
    fig, axes = plt.subplots(2, len(names), figsize=(4.5 * len(names), 6.5), squeeze=False)
    for j, name in enumerate(names):
        runs = result['maneuvers'][name]['runs']
        s = result['maneuvers'][name]['summary']
        ts = [r['settling_time_wingbeats'] for r in runs if r['settled']]
        ax = axes[0, j]
        ax.hist(ts, bins=30, color='tab:blue')
        ax.set_title(f"{name}: {100 * s['success_rate']:.1f}% of {s['n_plants']} succeed")
        ax.set_xlabel('settling time [wingbeats] (5% band; hover: 4.5 deg)')
        ax.set_ylabel('insects')
        ax = axes[1, j]
        ax.hist([r['peak_thorax_input_uNm'] for r in runs], bins=30, color='tab:orange')
        ax.axvline(THORAX_LIMIT_UNM, color='r', ls=':', label='limit')
        ax.set_xlabel('peak thorax input [uNm]')
        ax.set_ylabel('insects')
        ax.legend(fontsize=8)
    fig.suptitle('Nominal LQR on perturbed insects (mfi_control.robustness)')
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
