"""ROS isolation for tests: a ROS_DOMAIN_ID nobody else on this machine uses, and localhost-only
discovery, so parallel test runs (and CI next to a developer) never hear each other.

The id is reserved with ros-jazzy-domain-coordinator's scheme (a bound port 32768 + id); each
call reserves a new one, held until the test module that took it ends (tests/conftest.py): the
scheme has only 100 ids, fewer than the suite's tests, so holding them for the whole run ran out.
And signals: a node process a test stops with SIGINT starts with SIGINT at its default, whatever
the test run inherited.
"""

from __future__ import annotations

import contextlib
import os
import signal

from domain_coordinator import domain_id

_held: list[contextlib.ExitStack] = []


def unique_domain_id() -> int:
    """Reserve and return a free ROS_DOMAIN_ID (1-100), held until :func:`release_since` frees
    it (at the end of the test module that took it)."""
    stack = contextlib.ExitStack()
    value = stack.enter_context(domain_id())
    _held.append(stack)
    return int(value)


def held_count() -> int:
    """How many ids this process holds now (a mark for :func:`release_since`)."""
    return len(_held)


def release_since(mark: int) -> None:
    """Free the ids reserved after `mark` (their nodes and processes are gone by then)."""
    while len(_held) > mark:
        _held.pop().close()


def isolated_env(domain: int | None = None) -> dict[str, str]:
    """A copy of os.environ for a child process on its own domain, localhost discovery only."""
    domain = unique_domain_id() if domain is None else domain
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    return env


def default_sigint() -> None:
    """preexec_fn of a node process that a test stops with SIGINT. A test run started as a
    background job without job control (`scripts/test ... &` in a script) has SIGINT ignored, its
    children inherit that, and the node runner keeps an inherited-ignored SIGINT ignored (as
    Python does), so the node would not stop: give it SIGINT's default back before exec."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
