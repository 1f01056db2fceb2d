#!/usr/bin/env python3
"""The README's main job: fly the paper's 90 deg yaw maneuver through the ROS 2 graph, report it.

    ./scripts/demo [--out runs/demo] [--model MODEL.yaml] [--wingbeats 150]

(./scripts/demo bootstraps, then runs this.) Uses the shipped identified model
ros2_ws/src/mfi_control/config/identified_model.yaml, or, if it is missing, identifies one first
(the batch path of scripts/identify.py) into the run folder; then flies scenarios/yaw_90.yaml
(plant, ocelli, compass, halteres, LQR controller, recorder) with mfi_bringup.maneuver_flight and
writes the bag, the Fig. 9 PNG and metrics.json into the run folder. Prints where they are and the
headline metrics (settling vs the paper's ~50 wingbeats, overshoot, peak thorax input, limit and
continuity checks). Exit status 0; 1 if the graph failed; 2 on bad input.
"""

from __future__ import annotations

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)

from mfi_bringup.maneuver_flight import FlightError, demo
from mfi_control.cli import OneLineParser, guarded, say


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(prog='demo', description=__doc__.splitlines()[0])
    p.add_argument('--out', help='run folder (default runs/demo-<time>)')
    p.add_argument('--model', help='model file (default: the shipped one, else identify)')
    p.add_argument('--wingbeats', type=int, help='wingbeats to fly (default: the scenario, 150)')
    args = p.parse_args(argv)

    def body() -> int:
        demo(args.out, args.model, args.wingbeats, log=say)
        return 0

    return guarded('demo', body, failures=(FlightError,))


if __name__ == '__main__':
    raise SystemExit(main())
