#!/usr/bin/env python3
"""Why the plain LQR does not recover from upside down (issue 11, item 5): measurements, figures.

    scripts/upside_down_study.py [--model MODEL.yaml] [--out docs/figures]

Prints the Proposition 1 check of the ocelli over the sphere (above and below the horizon), the
ocelli roll read near 180 deg, the compass yaw read at roll 0 and 180 deg, the plain LQR's poles
about the upright and the inverted hover, and the recovery times of the plain and the
tilt_recovery loop from several initial rolls on the batch plant (mfi_control.inverted).
Writes ocelli_proposition1.png and upside_down_recovery_{plain,tilt,plain_rate_gains_quarter}.png
to --out.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)
import numpy as np

from mfi_control.cli import OneLineParser, guarded, say
from mfi_control.fit_report import SHIPPED_MODEL
from mfi_control.inverted import (
    compass_when_inverted,
    inverted_linearisation,
    plot_proposition1,
    plot_recovery,
    proposition1_check,
    recovery_times,
)
from mfi_control.model_file import load_model

#: Initial rolls flown [deg] and the flight length [wingbeats] (the scenario's 200 and more).
ROLLS_DEG = (90.0, 120.0, 150.0, 170.0, 179.0)
N_WINGBEATS = 300


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(prog='upside_down_study', description=__doc__.splitlines()[0])
    p.add_argument('--model', default=str(SHIPPED_MODEL))
    p.add_argument('--out', default='docs/figures')
    a = p.parse_args(argv)

    def body() -> int:
        out = Path(a.out)
        out.mkdir(parents=True, exist_ok=True)
        model = load_model(a.model)
        check = proposition1_check()
        plot_proposition1(check, out / 'ocelli_proposition1.png')
        say('Prop. 1 ' + json.dumps({k: check[k] for k in (
            'k_min', 'k_o', 'k_max', 'inside_above_horizon', 'inside_below_horizon',
            'true_roll_deg', 'ocelli_roll_deg')}))
        say('compass ' + json.dumps(compass_when_inverted()))
        lin = inverted_linearisation(model)
        with np.printoptions(precision=4, suppress=True):
            say(f"upright poles |z| {np.sort(np.abs(lin['upright_poles']))}")
            say(f"inverted poles {np.sort_complex(lin['inverted_poles'])}")
        say(f"inverted max |z| {lin['inverted_max_abs']:.5f}; 1 -> 90 deg in "
            f"{lin['escape_wingbeats_1deg_to_90deg']} wingbeats; unstable modes "
            + json.dumps(lin['unstable_modes']))
        say('by rate-gain scale ' + json.dumps(lin['by_rate_gain_scale']))
        for mode, name, scale in (('none', 'plain', 1.0), ('tilt_recovery', 'tilt', 1.0),
                                  ('none', 'plain_rate_gains_quarter', 0.25)):
            t = recovery_times(model, ROLLS_DEG, N_WINGBEATS, mode, rate_gain_scale=scale)
            plot_recovery(t, lin['by_rate_gain_scale'][scale],
                          out / f'upside_down_recovery_{name}.png',
                          f'large_angle {mode}, LQR rate gains x {scale}, batch plant, sensors')
            say(f'{mode}, rate gains x {scale}: ' + json.dumps({k: t[k] for k in (
                'initial_roll_deg', 'below_90_wingbeat', 'settling_wingbeats')}))
        return 0

    return guarded('upside_down_study', body)


if __name__ == '__main__':
    sys.exit(main())
