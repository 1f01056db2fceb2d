#!/usr/bin/env python3
"""Fly a position scenario on the batch path (no ROS) over several seeds: median and spread.

    scripts/fly_position_batch.py scenarios/hover_hold.yaml --seeds 0,1,2,3,4 [--out F.json]
                                  [--model MODEL.yaml] [--wingbeats N]

The scenario's position controller parameters (trajectory, gains) and the plant's wind are
flown by mfi_control.position_loop (BatchPlant in 6-DOF, the sensor suite and the mocap core,
one insect per seed; the seed plays run.seed), scored like scripts/fly.py scores a graph run
(mfi_bringup.position_flight). Prints the per-seed figures and the median [min, max]; writes the
JSON with --out. Exit status 0; 2 on bad input (one line names it).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)

from mfi_bringup import launcher
from mfi_bringup.position_flight import fly_batch_scenario, position_node
from mfi_control.cli import OneLineParser, guarded, say
from mfi_control.fit_report import progress_bar


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(prog='fly_position_batch', description=__doc__.splitlines()[0])
    p.add_argument('scenario')
    p.add_argument('--seeds', default='0,1,2,3,4',
                   type=lambda t: [int(x) for x in t.split(',')], help='comma-separated seeds')
    p.add_argument('--model', help='model file (default: the controller parameter / shipped)')
    p.add_argument('--wingbeats', type=int, help='override run.num_wingbeats')
    p.add_argument('--set', action='append', default=[], metavar='KEY=VALUE')
    p.add_argument('--out', help='write the results JSON here')
    a = p.parse_args(argv)

    def body() -> int:
        config = launcher.apply_overrides(launcher.load_config(a.scenario), a.set)
        if position_node(config) is None:
            raise launcher.LaunchError(f'{a.scenario}: no position_controller_node in its nodes')
        K = a.wingbeats or int((config.get('run') or {}).get('num_wingbeats', 1500))
        with progress_bar(K, 'batch wingbeats', True) as bar:
            res = fly_batch_scenario(config, a.seeds, K, a.model, bar.update)
        res['scenario'] = str(a.scenario)
        for s, m in res['per_seed'].items():
            line = (f"seed {s}: RMS {m['rms_error_m'] * 1e3:.3f} mm, peak "
                    f"{m['max_error_m'] * 1e3:.3f} mm")
            if 'step' in m:
                line += (f", settling {m['step']['settling_time_wingbeats']} wingbeats, "
                         f"overshoot {m['step']['overshoot_percent']:.1f}%")
            if 'disturbance' in m:
                d = m['disturbance']
                line += (f", gust peak {d['peak_deviation_m'] * 1e3:.2f} mm, recovery "
                         f"{d['recovery_time_wingbeats']} wingbeats")
            say(line + f", thorax peak {m['peak_thorax_input_uNm']:.2f} uNm")
        for k, v in res['over_seeds'].items():
            say(f"{k}: median {v['median']:.6g} [{v['min']:.6g}, {v['max']:.6g}]"
                + (f" ({v['missing']} seeds none)" if v['missing'] else ''))
        if a.out:
            Path(a.out).write_text(json.dumps(res, indent=2))
        return 0

    return guarded('fly_position_batch', body)


if __name__ == '__main__':
    sys.exit(main())
