#!/usr/bin/env python3
"""Identify the position controller's models (issue 10, item 4): attitude at the hover trim and
the translational model; write them into one model file (the shipped config/hover_model.yaml).

    scripts/identify_position.py campaign --out hover_model.yaml [--seed 0] [--flights 8]
    scripts/identify_position.py fit runs/ident_*/bag ... --attitude-model M.yaml --out OUT.yaml
                                 [--validation-bag BAG]

`campaign` (batch path, in-process): 128 x 20-wingbeat attitude experiments at the hover
frequency about the hover trim (CoM held: mfi_control.position_identify), then dithered point
holds on the batch position loop for the translational least squares, validated on held-out
flights. `fit` fits the translational model to recorded position-controller flights (bags of
scenarios/identify_translation.yaml flown by scripts/fly.py) and adds it to the attitude model
file given. The report (JSON, figures) goes to --report-dir
(runs/identify_position). Needs `source scripts/env.sh`.
Exit status 0; 2 on bad input (one line names the problem).
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)

from mfi_control.cli import OneLineParser, guarded, say
from mfi_control.experiments import PlanConfig
from mfi_control.fit_report import FitRequest
from mfi_control.position_identify import (
    SHIPPED_HOVER_MODEL,
    TranslationPlan,
    attitude_at_hover,
    identify_translational,
    load_translation_bag,
    write_hover_model,
)

#: Attitude experiments of the hover campaign: 128, the campaign of the shipped hover model
#: (config/hover_model.yaml), so the default command reproduces it; the attitude
#: identification's own default is 256 since issue 11 (docs/identification.md).
HOVER_ATTITUDE_EXPERIMENTS = 128


def parser() -> OneLineParser:
    p = OneLineParser(prog='identify_position', description=' '.join(__doc__.splitlines()[:2]))
    sub = p.add_subparsers(dest='mode', required=True)
    for name in ('campaign', 'fit'):
        s = sub.add_parser(name, prog=f'identify_position {name}')
        s.add_argument('--out', default=str(SHIPPED_HOVER_MODEL), help='model YAML to write')
        s.add_argument('--report-dir', default='runs/identify_position',
                       help='figures and JSON of the fits')
        s.add_argument('--truth-attitude', default=True, action='store_true',
                       help='attitude regressors from the truth (default; on hardware: mocap)')
        s.add_argument('--sensor-attitude', dest='truth_attitude', action='store_false',
                       help='attitude regressors from the calibrated sensors')
        if name == 'campaign':
            s.add_argument('--seed', type=int, default=0)
            s.add_argument('--experiments', type=int, default=HOVER_ATTITUDE_EXPERIMENTS,
                           help='attitude experiments (20 wingbeats each)')
            s.add_argument('--flights', type=int, default=TranslationPlan().n_flights)
            s.add_argument('--wingbeats', type=int, default=TranslationPlan().n_wingbeats,
                           help='wingbeats per translational flight')
        else:
            s.add_argument('bags', nargs='+', help='position-controller flight bags (dithered)')
            s.add_argument('--attitude-model', required=True, help='model YAML (attitude part)')
            s.add_argument('--validation-bag', action='append', default=[])
    return p


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    a = parser().parse_args(argv)
    command = 'scripts/identify_position.py ' + shlex.join(argv)
    out = Path(a.out)
    report = Path(a.report_dir)

    def body() -> int:
        if a.mode == 'campaign':
            attitude_path = report / 'attitude_model.yaml'
            s = attitude_at_hover(FitRequest(out=attitude_path, report_dir=report / 'attitude',
                                             command=command),
                                  PlanConfig(n_experiments=a.experiments, seed=a.seed))
            say(f"attitude model at the hover trim: {attitude_path} (validation median nRMSE "
                f"vs truth {s['validation']['truth']['median']})")
            plan = TranslationPlan(n_flights=a.flights, n_wingbeats=a.wingbeats, seed=a.seed,
                                   use_truth_attitude=a.truth_attitude)
            model = identify_translational(attitude_path, plan, report, command=command)
        else:
            attitude_path = a.attitude_model
            plan = TranslationPlan(use_truth_attitude=a.truth_attitude)
            recs = [load_translation_bag(b, a.truth_attitude) for b in a.bags]
            vrecs = [load_translation_bag(b, a.truth_attitude) for b in a.validation_bag]
            model = identify_translational(attitude_path, plan, report, recs, vrecs or None,
                                           command=command)
        write_hover_model(out, attitude_path, model)
        st = model.fit_statistics
        tilt, drag = model.tilt_gain.round(3).tolist(), model.drag_per_s.diagonal().round(3)
        say(f'translational model: hover {model.hover_frequency_hz:.3f} Hz, lift slope '
            f'{model.lift_slope_m_s2_per_hz:.4f} m/s^2/Hz, tilt map {tilt} m/s^2/rad, drag '
            f'diagonal {drag.tolist()} 1/s')
        say(f"fit R^2 {st['r_squared']}; held-out "
            f"{(st.get('validation') or {}).get('r_squared', 'none')}")
        say(f'model file: {out}; report: {report}')
        return 0

    return guarded('identify_position', body)


if __name__ == '__main__':
    sys.exit(main())
