#!/usr/bin/env python3
"""Start a graph described in YAML (scenarios/*.yaml) and stop it cleanly.

    scripts/launch.py scenarios/yaw_90.yaml [--run-dir runs/yaw_90] [--set run.num_wingbeats=50]

Exit status 0 if every node ran and stopped cleanly; 1 if a node failed (it is named, with the
error line of its log); 2 if the scenario or a --set is refused before anything starts (one line
naming the key, the value and what is allowed; nothing is created); 130 on Ctrl-C.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)

from mfi_bringup.launcher import LaunchError, LaunchResult, apply_overrides, load_config, run

#: Exit status of a refused configuration (as a command-line usage error).
EXIT_CONFIG_ERROR = 2
#: Exit status of an interrupted run (128 + SIGINT, as shells report it).
EXIT_INTERRUPTED = 130


def launch(scenario: str | Path, run_dir: str | Path | None = None,
           overrides: list[str] | None = None, host: str | None = None) -> LaunchResult:
    config = apply_overrides(load_config(scenario), overrides or [])
    name = (config.get('run') or {}).get('name', Path(scenario).stem)
    if run_dir is None:
        run_dir = Path('runs') / f'{name}-{time.strftime("%Y%m%d-%H%M%S")}'
    return run(config, run_dir, only_host=host)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('scenario', help='graph YAML')
    parser.add_argument('--run-dir', help='output folder (default runs/<name>-<time>)')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='override a YAML entry, e.g. run.num_wingbeats=50')
    parser.add_argument('--host', help='start only the nodes of this host (one launcher per '
                        'machine; see docs/distributed.md)')
    args = parser.parse_args(argv)
    try:
        result = launch(args.scenario, args.run_dir, args.set, args.host)
    except LaunchError as err:
        print(f'launch.py: {err}', file=sys.stderr)
        return EXIT_CONFIG_ERROR
    if result.ok:
        return 0
    return EXIT_INTERRUPTED if result.failed == ['launcher'] else 1


if __name__ == '__main__':
    sys.exit(main())
