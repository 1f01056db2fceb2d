"""Shared helpers of the graph tests: a small open-loop graph, and bag comparison."""

from __future__ import annotations

import copy
from pathlib import Path

from mfi_bringup.launcher import LaunchResult, load_config, run
from mfi_common import bags

ROOT = Path(__file__).resolve().parents[2]
#: Topics whose recorded data must repeat bit for bit (every per-wingbeat stream of the run).
DATA_TOPICS = ('/clock', '/mfi/command', '/mfi/plant/wingbeat', '/mfi/plant/thorax',
               '/mfi/truth/state', '/mfi/truth/pose', '/mfi/truth/twist',
               '/mfi/sensors/ocelli', '/mfi/sensors/compass', '/mfi/sensors/halteres')
#: Wingbeats of the test runs: long enough to cross many excitation holds and noise draws.
TEST_WINGBEATS = 30


def small_graph(**run_overrides) -> dict:
    """scenarios/open_loop.yaml, shortened, with the sensors' default noise on (seeded)."""
    config = copy.deepcopy(load_config(ROOT / 'scenarios' / 'open_loop.yaml'))
    config['run'].update({'num_wingbeats': TEST_WINGBEATS, 'seed': 7, 'wall_timeout_s': 240.0},
                         **run_overrides)
    return config


def fly(config: dict, run_dir: Path, **kwargs) -> LaunchResult:
    return run(config, run_dir, log=lambda *a: None, **kwargs)


def recorded(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    """Every data topic's (stamp, canonical CDR bytes), with exact repeats of a message dropped.

    Canonical: deserialized and serialized again, which zeroes the alignment padding at the end
    of a message (Fast DDS leaves it as it finds it, and intra- and inter-process delivery
    differ there); every field's bytes are kept. Repeats: the plant's start-up hello may repeat
    the pre-flight hold, and every node repeats its cached reply.
    """
    store = bags.make_typestore()
    out = {}
    for topic, items in bags.read_raw(bag, DATA_TOPICS).items():
        msgtype = bags.type_for_topic(topic)
        kept: list[tuple[int, bytes]] = []
        seen: set[tuple[int, bytes]] = set()
        for stamp, raw in items:
            item = (stamp, bytes(store.serialize_cdr(store.deserialize_cdr(raw, msgtype),
                                                     msgtype)))
            if item not in seen:  # same stamp and same bytes: a repeat of the same message
                seen.add(item)
                kept.append(item)
        out[topic] = kept
    return out
