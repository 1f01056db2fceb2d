"""What the command-line shells (scripts/identify.py, fly.py, demo.py) share: a mistake is one
line on stderr naming the key, the value and what is allowed, with a non-zero exit and no
traceback; printing survives a closed pipe (``fly.py ... | head``)."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable

import yaml

__all__ = ['EXIT_BAD_INPUT', 'EXIT_FAILED', 'OneLineParser', 'guarded', 'say']

#: Exit status of a run that failed (a graph, a node) and of a mistake in the input.
EXIT_FAILED = 1
EXIT_BAD_INPUT = 2
#: Exit status after Ctrl-C (128 + SIGINT), as a shell reports it.
EXIT_INTERRUPTED = 130


class OneLineParser(argparse.ArgumentParser):
    """argparse with its error as one line (the usage stays behind --help)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f'{self.prog}: {message} (see --help)\n')


def _one_line(err: BaseException) -> str:
    return ' '.join(str(err).split()) or type(err).__name__


def guarded(prog: str, body: Callable[[], int],
            failures: tuple[type[BaseException], ...] = ()) -> int:
    """Run ``body``; a ``failures`` error exits :data:`EXIT_FAILED`, bad input (ValueError, which
    every package's root error is, OSError, YAML) :data:`EXIT_BAD_INPUT`, each as one line."""
    try:
        return body()
    except failures as err:
        print(f'{prog}: {_one_line(err)}', file=sys.stderr)
        return EXIT_FAILED
    except (ValueError, OSError, yaml.YAMLError) as err:
        print(f'{prog}: {_one_line(err)}', file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f'{prog}: interrupted', file=sys.stderr)
        return EXIT_INTERRUPTED


def say(*parts: object) -> None:
    """print() to stdout that stops quietly once the reader has gone (a closed pipe): the rest of
    the output is dropped, the run and its files are unaffected."""
    try:
        print(*parts, flush=True)
    except BrokenPipeError:
        # Point stdout at /dev/null: later prints and the interpreter's final flush go nowhere.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
