"""When the plant flies which wingbeat: the plant node's scheduling, free of ROS.

The node feeds events in, each with its time [s, steady clock] where time matters: a watch tick
(with what the start-up barrier still waits for and whether the liveness watch has matched), a
paced tick, a command received, a command rejected, a wingbeat published, a reading seen by the
liveness watch, a reset. It carries out the decisions returned, in order: publish the pre-flight
hold, fly wingbeat k with a command, publish wingbeat k again, start or end the liveness watch,
drop a command, finish, fail. Commands are opaque here (only their wingbeat index matters), so the
message type can change without touching this module.

Modes (docs/interfaces.md, timing contract):
- lockstep: wingbeat k flies when command k arrives; an earlier index is a repeated answer
  (ignored), a later one is out of order (dropped). Command K of a K-wingbeat run finishes it.
- paced: `pace()` flies one wingbeat per call with its command if it has arrived, else (late) the
  latest one received, as hardware holds its last input. Pacing starts once command 0 is in.
  Given the arrival time, each command k + 1's latency from wingbeat k's publish (the loop's
  round trip, which hardware needs well inside a wingbeat) is kept: `latency()`.

Flights (lockstep, `num_flights` > 1: a campaign through one graph): a flight ends when its
closing command (index `num_wingbeats`) comes; the stepper then waits for a reset
(`FlightDone`), which starts the next flight from the hold, and finishes after the last flight.
A reset that comes while only the closing command is awaited ends the flight too (whoever called
it has seen that command: it is out), and that command arriving late is counted as `stale`, not
dropped. No reset within the liveness timeout of a flight's end fails the run (`NoReset`).

Before command 0 the hold (wingbeat -1) is published again every `hold_retry_s` (the hello round
trip). Liveness (lockstep): after `watch_start_fraction` of the timeout without progress the node
subscribes to the sensor topics (the watch); once those match, the last wingbeat is published again
every `reask_period_s` until a command comes or the timeout ends the run naming the topics that
did not answer. Live sensors answer a repeat from their cache, so repeats change no data.

Why again and again, not once (issue 14): while a node is stopped (SIGSTOP, a stall), what is sent
to it can be lost in transit (Fast DDS's shared-memory watchdog, with its default 1 s timeout,
drops what was queued for a node silent that long: the launcher's profile raises it), and the
reliable protocol repairs a loss only at the writer's next heartbeat, 3 s later by default. A
single repeat made during the stall can be lost the same way, leaving the resumed loop to wait for
the repair; a repeat made after the resume is a new message and gets through at once.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Generic, TypeVar

from mfi_common import latency

from .errors import PlantConfigError

MODES = ('lockstep', 'paced')
#: Publish the pre-flight hold again this often until command 0 arrives [s, steady clock].
HOLD_RETRY_S = 0.5
#: Share of the liveness timeout without progress after which the liveness watch starts.
WATCH_START_FRACTION = 0.25
#: Share of the liveness timeout between two repeats of the last wingbeat: a stalled node that
#: resumes before the timeout gets a fresh repeat within this share of it.
REASK_FRACTION = 0.05

C = TypeVar('C')  # a command, opaque here


@dataclass(frozen=True)
class PublishHold:
    """Publish the pre-flight hold (wingbeat -1); `retry`: a repeat of the hello."""

    retry: bool


@dataclass(frozen=True)
class Fly(Generic[C]):
    """Fly wingbeat `index` with `command`. `late` (paced): `command` is the latest one received,
    meant for an earlier wingbeat (or the stepper's `initial` command if none came yet)."""

    index: int
    command: C
    late: bool = False


@dataclass(frozen=True)
class Republish:
    """Publish wingbeat `index` (the last one flown) again."""

    index: int


@dataclass(frozen=True)
class Watch:
    """Subscribe to the sensor topics (`on`) or drop those subscriptions."""

    on: bool


@dataclass(frozen=True)
class Dropped:
    """A command for wingbeat `index` arrived out of order while `expected` was awaited."""

    index: int
    expected: int

    def __str__(self) -> str:
        return f'dropped command for wingbeat {self.index}; expecting {self.expected}'


@dataclass(frozen=True)
class Finish:
    """The run is complete after `wingbeats` wingbeats: end it with success."""

    wingbeats: int


@dataclass(frozen=True)
class Silent:
    """Liveness failure: no command (on `command_topic`) for wingbeat `index` within
    `timeout_s`; `topics` did not answer (the command topic when every sensor did)."""

    index: int
    timeout_s: float
    topics: tuple[str, ...]
    command_topic: str

    def __str__(self) -> str:
        return (f'no {self.command_topic} for wingbeat {self.index} within {self.timeout_s:g} s;'
                f' silent topic(s): {", ".join(self.topics)}')


@dataclass(frozen=True)
class NotReady:
    """Start-up failure: the graph was not ready within `timeout_s`; `waiting_for`: what was
    still missing."""

    timeout_s: float
    waiting_for: tuple[str, ...]

    def __str__(self) -> str:
        return (f'graph not ready after {self.timeout_s:g} s; not ready: '
                f'{", ".join(self.waiting_for)}')


@dataclass(frozen=True)
class FlightDone:
    """Flight `flight` (0-based) is complete after `wingbeats` wingbeats; more are to come: wait
    for the reset that starts the next."""

    flight: int
    wingbeats: int


@dataclass(frozen=True)
class NoReset:
    """Flight failure between flights: no reset within `timeout_s` of flight `flight`'s end."""

    flight: int
    timeout_s: float

    def __str__(self) -> str:
        return (f'no reset within {self.timeout_s:g} s of the end of flight {self.flight}; '
                'the flight driver is silent')


Decision = (PublishHold | Fly | Republish | Watch | Dropped | Finish | Silent | NotReady
            | FlightDone | NoReset)


@dataclass(frozen=True)
class SteppingConfig:
    """How the plant steps. Times in seconds of the steady clock."""

    sensor_topics: tuple[str, ...]  # the topics the liveness watch subscribes to
    command_topic: str  # named when every sensor answered but no command came
    mode: str = 'lockstep'
    num_wingbeats: int = 0  # wingbeats to fly, then finish (0: unbounded)
    num_flights: int = 1  # flights of num_wingbeats each, a reset between two (lockstep)
    liveness_timeout_s: float = 5.0
    startup_timeout_s: float = 300.0
    hold_retry_s: float = HOLD_RETRY_S
    watch_start_fraction: float = WATCH_START_FRACTION
    reask_fraction: float = REASK_FRACTION

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise PlantConfigError(f'stepping.mode: {self.mode!r} is not one of {MODES}')
        if self.num_wingbeats < 0:
            raise PlantConfigError(f'stepping.num_wingbeats: {self.num_wingbeats} is < 0')
        if self.num_flights < 1:
            raise PlantConfigError(f'stepping.num_flights: {self.num_flights} is < 1')
        if self.num_flights > 1 and (self.mode != 'lockstep' or not self.num_wingbeats):
            raise PlantConfigError(
                f'stepping.num_flights: {self.num_flights} flights need lockstep mode and '
                f'num_wingbeats > 0 (have {self.mode!r}, {self.num_wingbeats})')
        for name in ('liveness_timeout_s', 'startup_timeout_s', 'hold_retry_s'):
            if not getattr(self, name) > 0.0:
                raise PlantConfigError(f'stepping.{name}: {getattr(self, name)} is not > 0')
        for name in ('watch_start_fraction', 'reask_fraction'):
            if not 0.0 < getattr(self, name) < 1.0:
                raise PlantConfigError(f'stepping.{name}: {getattr(self, name)} is not in (0, 1)')

    @property
    def reask_period_s(self) -> float:
        """Time between two repeats of the last wingbeat, at most the hold's retry period."""
        return min(self.reask_fraction * self.liveness_timeout_s, self.hold_retry_s)


@dataclass
class _Run:
    """The state of one flight (a reset starts a new one)."""

    expected: int = 0  # the next wingbeat to fly
    progress_s: float = 0.0  # when the loop last moved: hold or wingbeat published
    hold_s: float = 0.0  # when the hold was last published
    pending: dict = field(default_factory=dict)  # paced: commands by wingbeat index
    watching: bool = False
    asked_s: float | None = None  # when the last wingbeat was last published again
    upstream: dict[str, int] = field(default_factory=dict)  # latest index seen per sensor topic
    marks: dict[int, float | None] = field(default_factory=dict)  # speed marks [s]
    ended_s: float | None = None  # when the flight ended, waiting for a reset (flights)
    stale: int | None = None  # the previous flight's closing command, if it has not come


class Stepper(Generic[C]):
    """The plant's scheduling state machine (see the module docstring)."""

    def __init__(self, config: SteppingConfig, now_s: float, initial: C) -> None:
        """`initial`: the command a late paced wingbeat flies when none has come yet."""
        self.config = config
        self.created_s = now_s
        self.started = False
        self.done = False
        self.last_command = initial
        self.stats = {'commands': 0, 'rejected': 0, 'out_of_order': 0, 'repeats': 0, 'late': 0,
                      'hold_retries': 0, 'reasks': 0, 'stale': 0, 'watches': 0}
        self.flights_done = 0  # flights complete
        self.latencies = latency.Tracker()  # paced: command k + 1 after wingbeat k's publish
        self.run = self._new_run()

    @property
    def expected(self) -> int:
        """The next wingbeat to fly (0 until command 0 has flown)."""
        return self.run.expected

    def _new_run(self) -> _Run:
        half = self.config.num_wingbeats // 2
        return _Run(marks={0: None, half: None})

    # --- events ---------------------------------------------------------------------------

    def tick(self, now_s: float, waiting_for: tuple[str, ...] = (), watch_matched: bool = False
             ) -> list[Decision]:
        """The periodic check. `waiting_for`: what the start-up barrier still waits for (empty:
        the graph is ready; read until the start); `watch_matched`: every subscription of the
        liveness watch has a publisher."""
        if self.done:
            return []
        run, cfg = self.run, self.config
        if not self.started:
            if not waiting_for:
                self.started = True
                return [self._hold(now_s)]
            if now_s - self.created_s > cfg.startup_timeout_s:
                self.done = True
                return [NotReady(cfg.startup_timeout_s, tuple(waiting_for))]
            return []
        if run.ended_s is not None:  # between flights: only the reset is awaited
            if now_s - run.ended_s > cfg.liveness_timeout_s:
                self.done = True
                return [NoReset(self.flights_done - 1, cfg.liveness_timeout_s)]
            return []
        out: list[Decision] = []
        if run.expected == 0 and now_s - run.hold_s > cfg.hold_retry_s:
            self.stats['hold_retries'] += 1
            run.hold_s = now_s
            out.append(PublishHold(retry=True))
        if cfg.mode != 'lockstep':
            return out
        silent_s = now_s - run.progress_s
        if silent_s > cfg.liveness_timeout_s:
            self.done = True
            last = run.expected - 1  # the wingbeat whose readings should have come back
            quiet = tuple(t for t in cfg.sensor_topics if run.upstream.get(t, -2) < last)
            return [*out, Silent(run.expected, cfg.liveness_timeout_s,
                                 quiet or (cfg.command_topic,), cfg.command_topic)]
        if silent_s > cfg.watch_start_fraction * cfg.liveness_timeout_s:
            if not run.watching:
                run.watching = True
                self.stats['watches'] += 1
                out.append(Watch(on=True))
            elif watch_matched and run.expected > 0 and (
                    run.asked_s is None or now_s - run.asked_s >= cfg.reask_period_s):
                run.asked_s = now_s
                self.stats['reasks'] += 1
                out.append(Republish(run.expected - 1))
        return out

    def pace(self) -> list[Decision]:
        """Paced mode: time for the next wingbeat."""
        run = self.run
        if not self.started or self.done or (run.expected == 0 and 0 not in run.pending):
            return []  # the clock starts with the loop closed: command 0 answered the hold
        command = run.pending.pop(run.expected, None)
        late = command is None
        if late:  # fly the latest received (it may be for an earlier wingbeat), else the last
            self.stats['late'] += 1
            older = [k for k in run.pending if k < run.expected]
            command = run.pending[max(older)] if older else self.last_command
        for k in [k for k in run.pending if k < run.expected]:
            del run.pending[k]
        return self._fly(run.expected, command, late)

    def command(self, index: int, command: C, now_s: float | None = None) -> list[Decision]:
        """A valid command for wingbeat `index` arrived (at `now_s`, for the paced latency)."""
        self.stats['commands'] += 1
        run = self.run
        if self.done:
            return []
        if self.config.mode == 'paced':
            if now_s is not None:
                self.latencies.answered(index, now_s)
            run.pending[index] = command
            return []
        if index < run.expected or run.ended_s is not None:
            self.stats['repeats'] += 1  # a repeated answer to a repeated wingbeat: harmless
            return []
        if run.stale is not None and index == run.stale and run.expected == 0:
            self.stats['stale'] += 1  # the previous flight's closing command, after its reset
            run.stale = None
            return []
        if not self.started or index > run.expected:
            self.stats['out_of_order'] += 1
            return [Dropped(index, run.expected)]
        if self.config.num_wingbeats and index >= self.config.num_wingbeats:
            # The controller has answered the last wingbeat's readings: every message of the
            # flight is out, and the run ends the same way in one process or many.
            self.flights_done += 1
            if self.flights_done < self.config.num_flights:
                run.ended_s = run.progress_s  # the last wingbeat's publish: a round trip ago
                return [FlightDone(self.flights_done - 1, run.expected)]
            self.done = True
            return [Finish(run.expected)]
        return self._fly(index, command, late=False)

    def rejected(self) -> None:
        """A malformed command was rejected (counted only)."""
        self.stats['rejected'] += 1

    def published(self, index: int, now_s: float) -> None:
        """Wingbeat `index` is out: the loop moved at `now_s`."""
        self.run.progress_s = now_s
        if self.config.mode == 'paced':
            self.latencies.sent(index, now_s)
        if index in self.run.marks:
            self.run.marks[index] = now_s

    def reading(self, topic: str, index: int) -> None:
        """The liveness watch saw a reading of wingbeat `index` on `topic`."""
        if self.run.watching:
            self.run.upstream[topic] = max(self.run.upstream.get(topic, -2), index)

    def reset(self, now_s: float) -> list[Decision]:
        """A new flight from the hold (the reset service). A flight whose wingbeats are all
        flown ends here if its closing command has not come yet (see the module docstring)."""
        old = self.run
        out: list[Decision] = [Watch(on=False)] if old.watching else []
        n = self.config.num_wingbeats
        self.run = self._new_run()
        self.latencies.forget()
        if (self.config.num_flights > 1 and old.ended_s is None and n and old.expected == n
                and self.flights_done + 1 < self.config.num_flights):
            self.flights_done += 1
            self.run.stale = n
        if self.started and not self.done:
            out.append(self._hold(now_s))
        return out

    # --- results --------------------------------------------------------------------------

    def latency(self) -> dict[str, float] | None:
        """Paced: the commands' latency from their wingbeat's publish [s]: p50, p99, max, count;
        None before any."""
        return self.latencies.summary()

    def speed(self) -> tuple[float, float] | None:
        """Wingbeats per second from wingbeat 0 to the last one flown, and over the second half
        (steady state: no start-up, discovery or JIT); None if the flight was too short."""
        run = self.run
        half = self.config.num_wingbeats // 2
        t0, th, end = run.marks.get(0), run.marks.get(half), run.progress_s
        if t0 is None or th is None or end <= th:
            return None
        return ((run.expected - 1) / (end - t0), (run.expected - 1 - half) / (end - th))

    # --- internals ------------------------------------------------------------------------

    def _hold(self, now_s: float) -> PublishHold:
        self.run.hold_s = self.run.progress_s = now_s
        return PublishHold(retry=False)

    def _fly(self, index: int, command: C, late: bool) -> list[Decision]:
        run = self.run
        out: list[Decision] = []
        if run.watching:
            out.append(Watch(on=False))
            run.watching, run.asked_s = False, None
            run.upstream.clear()
        run.expected = index + 1
        self.last_command = command
        out.append(Fly(index, command, late))
        n = self.config.num_wingbeats
        if self.config.mode == 'paced' and n and run.expected >= n:
            self.done = True  # paced never waits for a command
            out.append(Finish(run.expected))
        return out
