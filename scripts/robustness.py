#!/usr/bin/env python3
"""Robustness Monte Carlo (issue 11, item 4): the nominal LQR on perturbed insects, batch path.

    scripts/robustness.py --plants 200 --out runs/robustness     # the three maneuvers
    scripts/robustness.py scenarios/yaw_90.yaml --plants 20 --no-model-draw
    scripts/robustness.py --plants 200 --integral --out runs/robustness-integral

Every maneuver (scenario file; default yaw_90, upside_down, hover_noise) is flown in-process
(mfi_control.robustness, one BatchPlant call per wingbeat for all insects) on the insects of seeds
FIRST .. FIRST + PLANTS - 1: body mass and inertia +-20%, wing length and chord +-10%, thorax
M0/B0/K0 +-15%, CoM offset +-0.1 mm (x, z), sensor gains +-10%, sensor noise x2, the model drawn
from the nominal model's 95% intervals. Writes robustness.json (every run), robustness.md (the
table), robustness.png and, per maneuver, the worst insect's files with the command that re-flies
it through the node graph (scripts/fly.py). `--integral` flies every maneuver with the
controller's integral action (mfi_control.lqr.INTEGRAL_ON_Q_DIAG, or the weights given).
A progress bar goes to stderr.
Exit status 0, 2 on bad input (one line names it).
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)

from mfi_control.cli import OneLineParser, guarded, say
from mfi_control.fit_report import SHIPPED_MODEL
from mfi_control.lqr import INTEGRAL_ON_Q_DIAG
from mfi_control.robustness import PerturbationRanges, campaign, table_lines

SCENARIOS = Path(__file__).resolve().parents[1] / 'scenarios'
DEFAULT_MANEUVERS = [str(SCENARIOS / f'{n}.yaml') for n in ('yaw_90', 'upside_down',
                                                            'hover_noise')]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    p = OneLineParser(prog='robustness', description=__doc__.splitlines()[1])
    p.add_argument('scenarios', nargs='*', default=DEFAULT_MANEUVERS, help='maneuver scenarios')
    p.add_argument('--plants', type=int, default=200, help='perturbed insects per maneuver')
    p.add_argument('--first-seed', type=int, default=0, help='seed of the first insect')
    p.add_argument('--model', default=str(SHIPPED_MODEL), help='nominal model file')
    p.add_argument('--out', default='runs/robustness', help='output folder')
    p.add_argument('--no-model-draw', action='store_true', help='fly the nominal model')
    p.add_argument('--worst', type=int, default=5, help='worst cases listed per maneuver')
    p.add_argument('--com-offset-mm', type=float, default=1e3 * PerturbationRanges().com_offset_m,
                   help='half-width of the CoM offset along body x and z [mm]')
    p.add_argument('--integral', nargs='?', const=','.join(str(v) for v in INTEGRAL_ON_Q_DIAG),
                   help='integral action on every maneuver: weights roll,pitch,yaw '
                        f'[1/(rad s)^2] (default {INTEGRAL_ON_Q_DIAG})')
    a = p.parse_args(argv)
    try:
        integral = None if a.integral is None else [float(v) for v in a.integral.split(',')]
    except ValueError:
        p.error(f'--integral {a.integral!r}; allowed: three comma-separated numbers >= 0')
    if a.plants < 1 or a.first_seed < 0:
        p.error(f'--plants {a.plants} / --first-seed {a.first_seed}; allowed: >= 1 / >= 0')

    def body() -> int:
        ranges = PerturbationRanges(model=not a.no_model_draw,
                                    com_offset_m=1e-3 * a.com_offset_mm)
        result = campaign(a.scenarios or DEFAULT_MANEUVERS,
                          range(a.first_seed, a.first_seed + a.plants), a.model, a.out, ranges,
                          a.worst, command='scripts/robustness.py ' + shlex.join(argv),
                          integral_q_diag=integral)
        for line in table_lines(result):
            say(line)
        for name, m in result['maneuvers'].items():
            refly = m['summary']['refly']['command']
            say(f're-fly the worst {name} insect through the graph: {refly}')
        say(f'written: {Path(a.out) / "robustness.json"}, robustness.md, robustness.png')
        return 0

    return guarded('robustness', body)


if __name__ == '__main__':
    sys.exit(main())
