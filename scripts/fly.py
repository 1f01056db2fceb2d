#!/usr/bin/env python3
"""Fly a maneuver scenario through the node graph and report it: bag, figure, metrics.json.

    scripts/fly.py scenarios/yaw_90.yaml [--out runs/yaw_90] [--model MODEL.yaml]
                   [--set nodes.controller.parameters.large_angle=none] [--allow-late N]

Runs the graph (mfi_bringup.maneuver_flight: plant, sensors, controller, recorder), then scores the
bag: settling time (5% band), overshoot, peak thorax input, +-10 uNm and continuity checks, the
Fig. 9/10 PNG. The scenario's ``maneuver.axis`` names the stepped axis (absent or null: hover).
metrics.json is written before anything is printed, so `fly.py ... | head` keeps it.
In paced mode (run.mode: paced) a command that misses its wingbeat is late: the count and the
longest run of wingbeats flown on an older command go into metrics.json (``pacing``), and a run
with more than --allow-late late commands (default 0) is degraded: it is reported loudly and the
exit status is 3.
Exit status 0; 1 if the graph failed; 2 on bad input (one line names it); 3 if degraded.
"""

from __future__ import annotations

import json
import sys

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)

from mfi_bringup.maneuver_flight import FlightError, fly
from mfi_control.cli import OneLineParser, guarded, say

#: Exit status of a paced run degraded by late commands (its results are written).
EXIT_DEGRADED = 3


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(prog='fly', description=__doc__.splitlines()[0])
    p.add_argument('scenario', help='scenario YAML (scenarios/*.yaml)')
    p.add_argument('--out', help='run folder (default runs/<name>-<time>)')
    p.add_argument('--model', help='model file for the controller (default: the shipped one)')
    p.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                   help='override a YAML entry, e.g. run.num_wingbeats=80')
    p.add_argument('--allow-late', type=int, default=0, metavar='N',
                   help='paced mode: late commands tolerated before the run counts as degraded')
    p.add_argument('--json', action='store_true', help='also print the metrics JSON')
    args = p.parse_args(argv)
    if args.allow_late < 0:
        p.error(f'--allow-late: {args.allow_late}; allowed: an integer >= 0')

    def body() -> int:
        metrics = fly(args.scenario, args.out, args.model, args.set, args.allow_late, log=say)
        if args.json:
            say(json.dumps(metrics, indent=2))
        pacing = metrics.get('pacing') or {}
        if pacing.get('degraded'):
            print(f"fly: DEGRADED paced run: {pacing['late_commands']} late command(s) (allowed "
                  f"{pacing['allowed_late_commands']}), up to "
                  f"{pacing['longest_late_streak_wingbeats']} wingbeat(s) in a row on an older "
                  f"command; see {metrics['bag']}", file=sys.stderr)
            return EXIT_DEGRADED
        return 0

    return guarded('fly', body, failures=(FlightError,))


if __name__ == '__main__':
    raise SystemExit(main())
