#!/usr/bin/env python3
"""Controlling every N wingbeats (issue 15, item 1): the paper's maneuvers at N = 1, 2, 4, 8.

    scripts/reduced_rate.py                                   # the table of docs/control.md
    scripts/reduced_rate.py --periods 1,4 --seeds 0,1,2 --estimates last
    scripts/reduced_rate.py scenarios/yaw_90.yaml --json runs/reduced_rate.json
    scripts/reduced_rate.py --q-diag 30,60,60,1,1,1          # the faster design, lifted

Each maneuver (scenario file; default yaw_90, upside_down, hover_noise) is flown on the batch path
(mfi_control.reduced_rate_study: nominal plant, default sensor noise, one flight per sensor seed)
with the LQR designed on the lifted N-wingbeat model and the command held N wingbeats, for each
period N and each way of combining a period's readings (N > 1). Prints a markdown table: median
[min, max] over the seeds of the settling times (5% and 20% bands), overshoot, peak thorax input,
the success rate, and the law's multiply-adds per command and per second.
Exit status 0, 2 on bad input (one line names it).
"""

from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)

from mfi_control.cli import OneLineParser, guarded, say
from mfi_control.fit_report import SHIPPED_MODEL
from mfi_control.reduced_rate import PERIOD_ESTIMATES, check_period

SCENARIOS = Path(__file__).resolve().parents[1] / 'scenarios'
DEFAULT_MANEUVERS = [str(SCENARIOS / f'{n}.yaml') for n in ('yaw_90', 'upside_down',
                                                            'hover_noise')]


def _ints(text: str) -> list[int]:
    return [int(v) for v in text.split(',') if v.strip()]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    p = OneLineParser(prog='reduced_rate', description=__doc__.splitlines()[0])
    p.add_argument('scenarios', nargs='*', default=DEFAULT_MANEUVERS, help='maneuver scenarios')
    p.add_argument('--periods', default='1,2,4,8', help='command periods N [wingbeats]')
    p.add_argument('--estimates', default=','.join(PERIOD_ESTIMATES),
                   help=f'period estimates for N > 1 (of {", ".join(PERIOD_ESTIMATES)})')
    p.add_argument('--seeds', default='0,1,2,3,4,5,6,7', help='sensor seeds')
    p.add_argument('--model', default=str(SHIPPED_MODEL), help='identified model file')
    p.add_argument('--q-diag', help='per-wingbeat state weights, 6 comma-separated numbers >= 0 '
                   '(default the paper\'s)')
    p.add_argument('--json', help='also write every run to this JSON file')
    a = p.parse_args(argv)
    try:
        periods, seeds = _ints(a.periods), _ints(a.seeds)
    except ValueError:
        p.error(f'--periods {a.periods!r} / --seeds {a.seeds!r}; allowed: comma-separated '
                'integers')
    try:
        q_diag = None if a.q_diag is None else [float(v) for v in a.q_diag.split(',')]
    except ValueError:
        q_diag = []
    if q_diag is not None and (len(q_diag) != 6 or min(q_diag) < 0):
        p.error(f'--q-diag {a.q_diag!r}; allowed: 6 comma-separated numbers >= 0')
    estimates = [e.strip() for e in a.estimates.split(',') if e.strip()]
    bad = [e for e in estimates if e not in PERIOD_ESTIMATES]
    if bad or not estimates or not periods or not seeds or min(seeds) < 0:
        p.error(f'--estimates {a.estimates!r} (allowed {", ".join(PERIOD_ESTIMATES)}), '
                f'--periods, --seeds (integers >= 0): one at least each')

    def body() -> int:
        from mfi_control.model_file import load_model
        from mfi_control.reduced_rate_study import study, table_lines
        from mfi_control.robustness import Maneuver

        for n in periods:  # all checked before anything flies
            check_period(n)
        maneuvers = [Maneuver.from_scenario(s) for s in a.scenarios]
        rows = study(maneuvers, periods, estimates, seeds, load_model(a.model), q_diag)
        for line in table_lines(rows):
            say(line)
        say(f'{len(seeds)} sensor seeds {seeds}; command: scripts/reduced_rate.py '
            + shlex.join(argv))
        if a.json:
            Path(a.json).parent.mkdir(parents=True, exist_ok=True)
            Path(a.json).write_text(json.dumps(rows, indent=1))
            say(f'written: {a.json}')
        return 0

    return guarded('reduced_rate', body)


if __name__ == '__main__':
    sys.exit(main())
