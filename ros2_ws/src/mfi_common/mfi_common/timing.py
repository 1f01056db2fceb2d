"""The stack's clock: nominal wingbeat frequency, sim time in integer nanoseconds (ROS-free).

One wingbeat is the control period (docs/architecture.md, "Time"). Sim time is kept in integer
nanoseconds so wingbeat boundaries never drift: the end of wingbeat k is round((k + 1) * 1e9 / f).
"""

from __future__ import annotations

#: Nominal wingbeat frequency [Hz] (paper Secs. I and IV: the MFI flaps at 150 Hz). The one
#: definition: every default frequency of the stack refers to it.
WINGBEAT_FREQUENCY_HZ = 150.0
#: Nanoseconds per second (sim time is integer ns).
NS_PER_S = 1_000_000_000


def wingbeat_period_s(frequency_hz: float = WINGBEAT_FREQUENCY_HZ) -> float:
    """Length of one wingbeat [s] at `frequency_hz`."""
    return 1.0 / float(frequency_hz)


def wingbeat_end_ns(index: int, frequency_hz: float = WINGBEAT_FREQUENCY_HZ) -> int:
    """Sim time [ns] at the end of wingbeat `index` (wingbeat 0 spans [0, T))."""
    return round((int(index) + 1) * NS_PER_S / float(frequency_hz))
