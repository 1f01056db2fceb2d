#!/usr/bin/env python3
"""System identification of Eq. 12 (issue 6): fly experiments, record bags, fit A and B.

    scripts/identify.py campaign --experiments 256 --wingbeats 20 --jobs 2 --out model.yaml
    scripts/identify.py campaign --batch --out model.yaml    # in-process path, same defaults
    scripts/identify.py fit runs/identify-*/exp_*/bag --out model.yaml         # existing bags
    scripts/identify.py seeds --seeds 0,11,22 --report-dir /tmp/seeds  # batch, over seeds
    scripts/identify.py validate --model model.yaml    # a model file's validation distribution

`campaign` flies N open-loop experiments THROUGH THE NODE GRAPH (mfi_bringup.campaign_graph:
scenarios/identify.yaml, `--jobs` graphs each on its own ROS domain, each flying its share of the
experiments as flights with a plant reset between, a bag per graph), then 100 held-out
50-wingbeat validation experiments (Fig. 8 as a distribution, issue 11), then the fit with its
parameter intervals. `--batch` flies the same plan in-process (mfi_control.experiments.fly_batch:
same seeds, initial conditions, inputs). `fit` fits bags you have (each once). `seeds` runs
batch campaigns over seeds (validation statistics and the 95% intervals' containment); `validate`
validates a model file on the batch path. A progress bar goes to stderr. Needs scripts/env.sh.

Writes the model YAML and, in the report folder (default <out>.report/), validation_fig8.png,
validation_fig8_truth.png and identify.json; nothing when the fit is refused.
Exit status 0, 1 on a failed graph run, 2 on bad input (one line names the problem).
"""

from __future__ import annotations

import shlex
import sys

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)
import numpy as np

from mfi_bringup.campaign_graph import CampaignError, campaign_graph
from mfi_control import validation as val
from mfi_control.cli import OneLineParser, guarded, say
from mfi_control.excitation import DISTRIBUTIONS, ExcitationConfig, InitialConditionConfig
from mfi_control.experiments import PlanConfig
from mfi_control.fit_report import (
    FIT_KINDS,
    SHIPPED_MODEL,
    FitRequest,
    campaign_batch,
    fit_bags,
    seed_sweep,
    seeds_lines,
    summary_lines,
    validate_model,
    validation_lines,
)


def _floats3(text: str) -> tuple[float, float, float]:
    vals = [float(v) for v in text.split(',')]
    if len(vals) not in (1, 3):
        raise ValueError(f'expected 1 or 3 comma-separated numbers, got {text!r}')
    return tuple(vals * 3 if len(vals) == 1 else vals)


def parser() -> OneLineParser:
    p = OneLineParser(prog='identify', description=__doc__.splitlines()[1])
    sub = p.add_subparsers(dest='mode', required=True)
    d = PlanConfig()
    for name in ('campaign', 'fit', 'seeds', 'validate'):
        s = sub.add_parser(name, prog=f'identify {name}')
        s.add_argument('--out', default=str(SHIPPED_MODEL), help='model YAML to write')
        s.add_argument('--report-dir', help='figures and JSON (default <out>.report)')
        s.add_argument('--fit', default='structured', choices=FIT_KINDS,
                       help='which fit becomes the model')
        s.add_argument('--no-input-lag', action='store_true', help='plain one-step regression')
        s.add_argument('--max-angle-deg', type=float, default=float(np.degrees(d.max_angle_rad)),
                       help='near-hover gate')
        s.add_argument('--wingbeats', type=int, default=d.n_wingbeats)
        s.add_argument('--seed', type=int, default=d.seed)
        s.add_argument('--experiments', type=int, default=d.n_experiments)
        s.add_argument('--distribution', default=d.excitation.distribution,
                       choices=DISTRIBUTIONS)
        s.add_argument('--basis', default=d.excitation.basis, choices=['inputs', 'torque'])
        s.add_argument('--amplitude', type=_floats3, default=d.excitation.amplitude,
                       help='a or a0,a1,a2 (per input, or per roll,pitch,yaw in the torque basis)')
        s.add_argument('--hold', type=int, default=d.excitation.hold_wingbeats)
        s.add_argument('--angle-deg', type=float,
                       default=float(np.degrees(d.initial.angle_amplitude_rad)),
                       help='initial angle half-width')
        s.add_argument('--rate', type=float, default=d.initial.rate_amplitude_rad_s,
                       help='initial mean-rate half-width [rad/s]')
        s.add_argument('--validation-amplitude', type=_floats3, default=val.VALIDATION_AMPLITUDE)
        s.add_argument('--validation-distribution', default=val.VALIDATION_DISTRIBUTION,
                       choices=DISTRIBUTIONS, help='held-out inputs (uniform: before issue 11)')
        s.add_argument('--validation-experiments', type=int, default=val.VALIDATION_EXPERIMENTS,
                       help="held-out validation experiments (seeds after the fit's)")
        if name == 'validate':
            s.add_argument('--model', default=str(SHIPPED_MODEL), help='model YAML to validate')
        elif name == 'seeds':
            s.add_argument('--seeds', type=lambda t: [int(x) for x in t.split(',')],
                           required=True, help='comma-separated campaign seeds (batch path)')
        elif name == 'campaign':
            s.add_argument('--batch', action='store_true', help='in-process batch path, no ROS')
            s.add_argument('--jobs', type=int, default=1, help='graphs flown in parallel')
            s.add_argument('--run-dir', help='bags go here (default runs/identify-*)')
        if name != 'fit':
            s.add_argument('--noiseless', action='store_true', help='zero sensor noise')
        else:
            s.add_argument('bags', nargs='+', help='experiment bags (each once)')
            s.add_argument('--validation-bag', action='append', default=[],
                           help='held-out experiment bag (repeat: a validation distribution)')
    return p


def plan_from(a) -> PlanConfig:
    """The plan the arguments describe (the fit gates of `fit`, the experiments of `campaign`)."""
    return PlanConfig(
        n_experiments=a.experiments, n_wingbeats=a.wingbeats, seed=a.seed,
        excitation=ExcitationConfig(distribution=a.distribution, amplitude=a.amplitude,
                                    hold_wingbeats=a.hold, seed=a.seed, basis=a.basis),
        initial=InitialConditionConfig(angle_amplitude_rad=float(np.radians(a.angle_deg)),
                                       rate_amplitude_rad_s=a.rate),
        max_angle_rad=float(np.radians(a.max_angle_deg)))


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    a = parser().parse_args(argv)

    def body() -> int:
        request = FitRequest(out=a.out, report_dir=a.report_dir, fit=a.fit,
                             input_lag=not a.no_input_lag,
                             validation_amplitude=a.validation_amplitude,
                             validation_distribution=a.validation_distribution,
                             validation_experiments=a.validation_experiments,
                             command='scripts/identify.py ' + shlex.join(argv),
                             noiseless=getattr(a, 'noiseless', False))
        plan = plan_from(a)
        if a.mode == 'validate':
            lines = validation_lines(validate_model(a.model, request, plan))
        elif a.mode == 'seeds':
            lines = seeds_lines(seed_sweep(a.seeds, a.report_dir or 'runs/identify-seeds',
                                           request, plan))
        elif a.mode == 'fit':
            lines = summary_lines(fit_bags(a.bags, request, plan, a.validation_bag))
        elif a.batch:
            lines = summary_lines(campaign_batch(request, plan))
        else:
            lines = summary_lines(campaign_graph(request, plan, a.jobs, a.run_dir))
        for line in lines:
            say(line)
        return 0

    return guarded('identify', body, failures=(CampaignError,))


if __name__ == '__main__':
    sys.exit(main())
