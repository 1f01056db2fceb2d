#!/usr/bin/env python3
"""Bag tools without ros2cli: a `ros2 bag info`-like summary, topic export to CSV or NPZ, repair.

    bag.py info <bag>
    bag.py export <bag> --topic T (--csv out.csv | --npz out.npz)
    bag.py reindex <bag> <out>

Export flattens each message into columns ('timestamp_ns' = bag time, then 'header.stamp.sec',
..., arrays expanded as 'intensity.0' .. 'intensity.3'); see docs/bags.md. A damaged bag (no
metadata.yaml, an .mcap cut mid-file) is read as far as it goes, with one warning line on stderr
naming each damaged file; `reindex` writes a repaired copy into the new folder <out> (as
`ros2 bag reindex` and `mcap recover` would).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import _stack_env  # noqa: F401 (first: runs this script inside scripts/env.sh)

try:
    from mfi_common import bag_repair, bags
except ImportError:  # running from a source checkout without the built workspace
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'ros2_ws' / 'src' / 'mfi_common'))
    from mfi_common import bag_repair, bags

#: Exit status for a bag that cannot be read or a bad request (like a usage error).
EXIT_ERROR = 2


def info(bag: str | Path) -> str:
    """The summary text of `bag`."""
    return bags.format_summary(bags.bag_summary(bag))


def export(bag: str | Path, topic: str, csv: str | Path | None = None,
           npz: str | Path | None = None) -> dict:
    """Export `topic` to `csv` and/or `npz`; return the columns {name: array}."""
    columns = bags.export_columns(bag, topic)
    if csv is not None:
        bags.write_csv(columns, csv)
    if npz is not None:
        bags.write_npz(columns, npz)
    return columns


def reindex(bag: str | Path, out: str | Path) -> list[str]:
    """Write a repaired copy of `bag` into the new folder `out`; return what was repaired."""
    if Path(out).exists():
        raise bags.BagError(f'{out} exists already: choose a new folder for the repaired copy')
    return bag_repair.repair(bag, out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='bag.py', description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest='command', required=True)
    p_info = sub.add_parser('info', help='print a ros2 bag info-like summary')
    p_info.add_argument('bag')
    p_exp = sub.add_parser('export', help='export one topic to CSV or NPZ')
    p_exp.add_argument('bag')
    p_exp.add_argument('--topic', required=True)
    out = p_exp.add_mutually_exclusive_group(required=True)
    out.add_argument('--csv')
    out.add_argument('--npz')
    p_fix = sub.add_parser('reindex', help='write a repaired copy (metadata rebuilt, cut .mcap '
                           'segments read up to their last complete chunk)')
    p_fix.add_argument('bag')
    p_fix.add_argument('out', help='new folder for the repaired copy')
    args = parser.parse_args(argv)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always', bags.BagRecoveryWarning)
        code = _run(args)
    for w in caught:
        print(f'bag.py: warning: {w.message}', file=sys.stderr)
    return code


def _run(args: argparse.Namespace) -> int:
    try:
        if args.command == 'info':
            print(info(args.bag))
        elif args.command == 'reindex':
            notes = reindex(args.bag, args.out)
            print(f'{args.out}: repaired copy of {args.bag}' + (
                ''.join(f'\n  {note}' for note in notes) if notes else ' (nothing to repair)'))
        else:
            columns = export(args.bag, args.topic, csv=args.csv, npz=args.npz)
            rows = len(next(iter(columns.values()))) if columns else 0
            print(f'{args.topic}: {rows} messages, {len(columns)} columns -> '
                  f'{args.csv or args.npz}')
    except (bags.BagError, FileNotFoundError) as err:
        print(f'bag.py: {err}', file=sys.stderr)
        return EXIT_ERROR
    return 0


if __name__ == '__main__':
    sys.exit(main())
