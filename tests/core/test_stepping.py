"""The plant's scheduling (mfi_sim.stepping), driven by explicit events and times.

Times are multiples of 1/64 s, so every comparison with the configured periods is exact and the
expected tick of each decision follows by arithmetic, independently of the implementation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mfi_sim.errors import PlantConfigError
from mfi_sim.stepping import (
    Dropped,
    Finish,
    FlightDone,
    Fly,
    NoReset,
    NotReady,
    PublishHold,
    Republish,
    Silent,
    Stepper,
    SteppingConfig,
    Watch,
)

pytestmark = pytest.mark.core

SENSORS = ('s/ocelli', 's/compass', 's/halteres')
COMMAND = 'command'
DT = 1 / 64  # tick period [s]: a binary fraction, exact in floating point


def config(**kw) -> SteppingConfig:
    return SteppingConfig(SENSORS, COMMAND, **kw)


def started(cfg: SteppingConfig, now_s: float = 0.0) -> Stepper:
    st = Stepper(cfg, now_s, initial='zero')
    assert st.tick(now_s, waiting_for=()) == [PublishHold(retry=False)]
    return st


def flown(decisions) -> list[int]:
    return [d.index for d in decisions if isinstance(d, Fly)]


# --- lockstep: ordering and duplicates ------------------------------------------------------

def test_lockstep_flies_each_command_when_it_is_the_next() -> None:
    st = started(config())
    out = []
    for k in range(10):
        out += st.command(k, f'c{k}')
    assert out == [Fly(k, f'c{k}') for k in range(10)]
    assert st.expected == 10


def test_out_of_order_is_dropped_and_a_repeat_ignored() -> None:
    st = started(config())
    assert st.command(0, 'c0') == [Fly(0, 'c0')]
    assert st.command(2, 'c2') == [Dropped(2, 1)]  # ahead of the loop: cannot be right
    assert st.command(0, 'c0 again') == []  # the answer to a repeated wingbeat
    assert st.command(1, 'c1') == [Fly(1, 'c1')]
    assert st.command(2, 'c2') == [Fly(2, 'c2')]
    assert st.stats['out_of_order'] == 1 and st.stats['repeats'] == 1


def test_random_arrivals_fly_a_gapless_prefix_once_each() -> None:
    """Property over random arrival orders with duplicates: what flies is 0, 1, ..., m-1 in
    order, each once with its own command, and every arrival is flown, dropped or a repeat."""
    rng = np.random.default_rng(14)
    for _ in range(200):
        arrivals = rng.integers(0, 12, size=int(rng.integers(1, 40))).tolist()
        st = started(config())
        flies, flown_at = [], -1
        for i, k in enumerate(arrivals):
            new = [d for d in st.command(k, f'c{k}') if isinstance(d, Fly)]
            flies += new
            flown_at = i if new else flown_at
        assert [d.index for d in flies] == list(range(len(flies)))
        assert all(d.command == f'c{d.index}' for d in flies)
        s = st.stats
        assert s['commands'] == len(arrivals) == len(flies) + s['out_of_order'] + s['repeats']
        assert (0 in arrivals) == bool(flies)  # command 0 is never out of order
        # The next one came only too early (dropped), or never.
        assert len(flies) not in arrivals[flown_at + 1:]


def test_no_command_flies_before_the_start() -> None:
    st = Stepper(config(), 0.0, initial='zero')
    assert st.command(0, 'c0') == [Dropped(0, 0)]
    assert st.tick(DT, waiting_for=()) == [PublishHold(retry=False)]
    assert st.command(0, 'c0') == [Fly(0, 'c0')]


def test_command_k_of_a_k_wingbeat_run_finishes_it_unflown() -> None:
    st = started(config(num_wingbeats=3))
    out = [d for k in range(4) for d in st.command(k, k)]
    assert out == [Fly(0, 0), Fly(1, 1), Fly(2, 2), Finish(3)]
    assert st.done and st.command(4, 4) == [] and st.tick(100.0) == []


# --- the pre-flight hold --------------------------------------------------------------------

def test_hold_is_retried_until_command_0() -> None:
    """Retries at the first tick more than hold_retry_s after the last hold: with 1/64 s ticks
    and 0.5 s, every 33 ticks (33/64 s)."""
    st = started(config(liveness_timeout_s=3600.0))
    times = []
    for i in range(1, 641):  # 10 s
        if PublishHold(retry=True) in st.tick(i * DT):
            times.append(i * DT)
    period = 33 * DT
    assert times == [period * (j + 1) for j in range(math.floor(10.0 / period))]
    assert st.stats['hold_retries'] == len(times)
    st.command(0, 'c0')
    assert all(PublishHold(retry=True) not in st.tick(10.0 + i * DT) for i in range(1, 100))


def test_not_ready_after_the_startup_timeout_names_what_is_missing() -> None:
    st = Stepper(config(startup_timeout_s=1.0), 0.0, initial='zero')
    out = [(i * DT, st.tick(i * DT, waiting_for=('/compass',))) for i in range(1, 100)]
    fired = [(t, d) for t, ds in out for d in ds]
    assert fired == [(65 * DT, NotReady(1.0, ('/compass',)))]  # first tick after 1 s
    assert '/compass' in str(fired[0][1]) and st.done


# --- paced ----------------------------------------------------------------------------------

def test_paced_waits_for_command_0_then_never_waits() -> None:
    st = started(config(mode='paced'))
    assert st.pace() == [] and st.pace() == []  # the loop is not closed yet
    st.command(0, 'c0')
    assert st.pace() == [Fly(0, 'c0')]
    assert st.pace() == [Fly(1, 'c0', late=True)]  # nothing new: hold the last input
    assert st.stats['late'] == 1


def test_paced_flies_the_latest_command_received_when_late() -> None:
    st = started(config(mode='paced'))
    st.command(0, 'c0')
    st.pace()
    for k in (1, 2, 3):  # three wingbeats without their commands
        assert st.pace() == [Fly(k, 'c0', late=True)]
    st.command(2, 'c2')  # late answers arrive for wingbeats already flown ...
    st.command(3, 'c3')
    assert st.pace() == [Fly(4, 'c3', late=True)]  # ... the latest one is held
    st.command(5, 'c5')  # on time
    assert st.pace() == [Fly(5, 'c5')]
    assert st.stats['late'] == 4


def test_paced_run_of_k_wingbeats_finishes_after_the_last() -> None:
    st = started(config(mode='paced', num_wingbeats=3))
    st.command(0, 'c0')
    out = st.pace() + st.pace() + st.pace()
    assert flown(out) == [0, 1, 2] and out[-1] == Finish(3) and st.pace() == []


def test_paced_mode_has_no_liveness_failure() -> None:
    st = started(config(mode='paced', liveness_timeout_s=1.0))
    assert not any(isinstance(d, Silent | Watch) for i in range(1, 1000)
                   for d in st.tick(i * DT))


# --- liveness -------------------------------------------------------------------------------

def test_liveness_watch_repeat_and_failure_times() -> None:
    """T = 2 s: the watch starts at the first tick after T/4 = 0.5 s; once it has matched the
    last wingbeat is repeated every T/16 = 0.125 s (8 ticks); the run fails at the first tick
    after 2 s, naming the sensors that did not answer."""
    cfg = config(liveness_timeout_s=2.0, reask_fraction=1 / 16)
    st = started(cfg)
    st.command(0, 'c0')
    st.published(0, 0.0)
    events = []
    for i in range(1, 200):
        for d in st.tick(i * DT, watch_matched=i * DT >= 40 * DT):  # matched at 0.625 s
            events.append((i, d))
        if i == 50:  # two sensors answer the repeat; the halteres stay silent
            st.reading(SENSORS[0], 0)
            st.reading(SENSORS[1], 0)
    assert events[0] == (33, Watch(on=True))  # 33/64 s > 0.5 s
    repeats = [i for i, d in events if d == Republish(0)]
    assert repeats == list(range(40, 129, 8))  # from the match, every 8 ticks, until 2 s
    assert events[-1] == (129, Silent(1, 2.0, (SENSORS[2],), COMMAND))
    assert str(events[-1][1]) == ('no command for wingbeat 1 within 2 s; silent topic(s): '
                                  's/halteres')
    assert st.stats['reasks'] == len(repeats)


def test_every_sensor_answering_names_the_command_topic() -> None:
    st = started(config(liveness_timeout_s=1.0))
    st.command(0, 'c0')
    st.published(0, 0.0)
    out = []
    for i in range(1, 100):
        out += st.tick(i * DT, watch_matched=True)
        for s in SENSORS:
            st.reading(s, 0)
    assert [d for d in out if isinstance(d, Silent)] == [Silent(1, 1.0, (COMMAND,), COMMAND)]


def test_progress_ends_the_watch_and_restarts_its_clock() -> None:
    st = started(config(liveness_timeout_s=1.0))
    st.command(0, 'c0')
    st.published(0, 0.0)
    watch = [d for i in range(1, 20) for d in st.tick(i * DT, watch_matched=True)]
    assert watch[0] == Watch(on=True)
    assert st.command(1, 'c1') == [Watch(on=False), Fly(1, 'c1')]
    st.published(1, 20 * DT)
    # A new silence: the watch comes back only a quarter of the timeout after wingbeat 1.
    again = [(i, d) for i in range(21, 60) for d in st.tick(i * DT, watch_matched=True)]
    assert again[0] == (37, Watch(on=True))  # 37/64 - 20/64 = 17/64 s > 0.25 s


def test_slow_wingbeat_integration_is_not_silence() -> None:
    """Silence counts from the publication of a wingbeat, not from its command: a wingbeat
    that takes longer than the timeout to integrate does not end the run."""
    st = started(config(liveness_timeout_s=1.0))
    st.command(0, 'c0')  # the integration takes 5 s ...
    st.published(0, 5.0)
    assert not any(isinstance(d, Silent) for d in st.tick(5.0 + DT))


def test_reset_restarts_from_the_hold() -> None:
    st = started(config(liveness_timeout_s=1.0))
    st.command(0, 'c0')
    st.published(0, 0.0)
    while not st.run.watching:
        st.tick(st.run.progress_s + 0.5)
    assert st.reset(1.0) == [Watch(on=False), PublishHold(retry=False)]
    assert st.expected == 0 and st.command(0, 'c0') == [Fly(0, 'c0')]


def test_speed_at_a_constant_rate() -> None:
    st = started(config(num_wingbeats=64))
    for k in range(64):
        st.command(k, k)
        st.published(k, k / 32)  # 32 wingbeats/s
    assert st.speed() == (32.0, 32.0)


@pytest.mark.parametrize('kw', [dict(mode='free'), dict(liveness_timeout_s=0.0),
                                dict(num_wingbeats=-1), dict(reask_fraction=1.5)])
def test_bad_configuration_names_the_field(kw) -> None:
    with pytest.raises(PlantConfigError, match=next(iter(kw))):
        config(**kw)


# --- issue 14: a short stall of the node that answers ------------------------------------

#: Fast DDS's default heartbeat period [s]: a message lost to a stopped node's shared-memory port
#: comes back (reliable repair) only at the writer's next heartbeat, taken here as the latest.
HEARTBEAT_PERIOD_S = 3.0
#: One way through a live graph [s].
LATENCY_S = 2 * DT


def fly_through_stall(cfg: SteppingConfig, stall_from_s: float, stall_s: float,
                      wingbeats: int = 40, rate_hz: float = 16.0) -> tuple[list, list]:
    """The lockstep loop with the commanding node stopped over [stall_from_s, + stall_s).

    Model of the graph: a wingbeat published at t (flown or repeated) is answered by all three
    sensors at t + LATENCY_S and by the command for the next wingbeat at t + 2 LATENCY_S, unless
    the commanding node is stopped when the readings reach it (at t + LATENCY_S): then that
    exchange is lost and repaired HEARTBEAT_PERIOD_S after the node resumes. The loop runs at
    rate_hz at most (the plant's integration). Returns the decisions (time, decision) and the
    commands delivered (time, index).
    """
    st = Stepper(cfg, 0.0, initial='zero')
    resume = stall_from_s + stall_s
    deliveries: list[tuple[float, str, object]] = []  # (time, kind, payload)
    log, delivered = [], []

    def sent(index: int, t: float) -> None:  # wingbeat `index` went out at t
        for s in SENSORS:
            deliveries.append((t + LATENCY_S, 'reading', (s, index)))
        at = t + LATENCY_S
        if stall_from_s <= at < resume:
            at = resume + HEARTBEAT_PERIOD_S
        deliveries.append((at + LATENCY_S, 'command', index + 1))

    def do(t: float, decisions) -> None:
        for d in decisions:
            log.append((t, d))
            if isinstance(d, Fly):
                st.published(d.index, t)
                sent(d.index, t)
            elif isinstance(d, PublishHold):
                sent(-1, t)
            elif isinstance(d, Republish):
                sent(d.index, t)

    t, next_fly = 0.0, 0.0
    while not st.done and t < 60.0:
        due = sorted(x for x in deliveries if x[0] <= t)
        deliveries = [x for x in deliveries if x[0] > t]
        for _, kind, payload in due:
            if kind == 'reading':
                st.reading(*payload)
            elif t >= next_fly or payload != st.expected:
                delivered.append((t, payload))
                decisions = st.command(payload, f'c{payload}')
                if flown(decisions):
                    next_fly = t + 1 / rate_hz
                do(t, decisions)
            else:  # the plant is still integrating: the command waits in its queue
                deliveries.append((next_fly, kind, payload))
        do(t, st.tick(t, waiting_for=(), watch_matched=st.run.watching))
        if st.expected >= wingbeats:
            break
        t += DT
    return log, delivered


@pytest.mark.parametrize('fraction', [0.3, 0.5, 0.8, 0.9])
@pytest.mark.parametrize('phase', [0.0, 0.3, 0.7])
def test_a_stall_shorter_than_the_timeout_loses_nothing(fraction, phase) -> None:
    """A stall of the commanding node shorter than the liveness timeout: the loop resumes and
    every wingbeat flies once, in order, with its own command; the late repairs that arrive
    afterwards are harmless repeats. (With a single repeat, made during the stall, the loop
    waits for the repair and the run ends with a liveness failure.)"""
    cfg = config(liveness_timeout_s=2.0)
    log, _ = fly_through_stall(cfg, stall_from_s=1.0 + phase * 0.25, stall_s=fraction * 2.0)
    failures = [d for _, d in log if isinstance(d, Silent)]
    assert not failures, failures
    flies = [d for _, d in log if isinstance(d, Fly)]
    assert [d.index for d in flies] == list(range(40))
    assert all(d.command == f'c{d.index}' for d in flies)


def test_a_stall_longer_than_the_timeout_names_the_command_topic() -> None:
    cfg = config(liveness_timeout_s=2.0)
    log, _ = fly_through_stall(cfg, stall_from_s=1.0, stall_s=1.2 * 2.0)
    failures = [(t, d) for t, d in log if isinstance(d, Silent)]
    assert len(failures) == 1
    t, silent = failures[0]
    # The sensors answered every repeat: the silent one is the command topic.
    assert silent.topics == (COMMAND,)
    last_fly = max(tt for tt, d in log if isinstance(d, Fly))
    assert 2.0 < t - last_fly <= 2.0 + DT


# --- flights: a campaign through one graph ---------------------------------------------------

def test_flights_end_at_their_closing_command_and_a_reset_starts_the_next() -> None:
    n = 4
    st = started(config(num_wingbeats=n, num_flights=3))
    for flight in range(3):
        for k in range(n):
            assert flown(st.command(k, k)) == [k]
        out = st.command(n, n)  # the closing command
        if flight < 2:
            assert out == [FlightDone(flight, n)]
            assert st.command(n, n) == []  # a repeat of it changes nothing
            assert st.tick(DT * (flight + 1)) == []  # waiting for the reset: no hold retry
            assert st.reset(DT * (flight + 1)) == [PublishHold(retry=False)]
        else:
            assert out == [Finish(n)]
    assert st.done and st.flights_done == 3


def test_a_reset_before_the_closing_command_ends_the_flight_and_the_late_one_is_stale() -> None:
    n = 3
    st = started(config(num_wingbeats=n, num_flights=2))
    for k in range(n):
        st.command(k, k)
    assert st.reset(0.0) == [PublishHold(retry=False)]  # the driver saw command n first
    assert st.flights_done == 1
    assert st.command(n, n) == []  # the previous flight's closing command, late
    assert st.stats['stale'] == 1 and st.stats['out_of_order'] == 0
    for k in range(n):
        assert flown(st.command(k, k)) == [k]
    assert st.command(n, n) == [Finish(n)]


def test_no_reset_after_a_flight_fails_the_run_after_the_liveness_timeout() -> None:
    n, timeout = 2, 0.5
    st = started(config(num_wingbeats=n, num_flights=2, liveness_timeout_s=timeout))
    for k in range(n):
        st.command(k, k)
        st.published(k, 0.0)
    assert st.command(n, n) == [FlightDone(0, n)]
    assert st.tick(timeout) == []
    assert st.tick(timeout + DT) == [NoReset(0, timeout)]
    assert st.done


@pytest.mark.parametrize('kw', [dict(num_flights=0), dict(num_flights=2),
                                dict(num_flights=2, num_wingbeats=3, mode='paced')])
def test_flights_need_lockstep_and_a_length(kw) -> None:
    with pytest.raises(PlantConfigError, match='num_flights'):
        config(**kw)


def test_paced_latency_is_each_command_after_its_wingbeats_publish() -> None:
    st = started(config(mode='paced'))
    st.command(0, 'c0', now_s=0.0)  # answers the hold: no wingbeat publish to measure from
    delays = [3 * DT, DT, 2 * DT, DT]
    for k, delay in enumerate(delays):
        assert flown(st.pace()) == [k]
        st.published(k, k * 8 * DT)
        st.command(k + 1, f'c{k + 1}', now_s=k * 8 * DT + delay)
        st.command(k + 1, f'c{k + 1}', now_s=k * 8 * DT + 5 * DT)  # a repeat: not counted
    lat = st.latency()
    assert lat == {'p50_s': 2 * DT, 'p99_s': 3 * DT, 'max_s': 3 * DT, 'count': 4.0}
    assert st.stats['late'] == 0
