"""Removal of Fast DDS shared-memory zombies: only files whose lock nobody holds, only old ones."""

from __future__ import annotations

import fcntl
import os

import pytest

from mfi_bringup import fastdds_shm

pytestmark = pytest.mark.core

OLD_S = 3600.0  # an hour old: a leftover of an earlier run


def _files(d, names, age_s):
    for name in names:
        (d / name).write_bytes(b'')
        t = os.path.getmtime(d / name) - age_s
        os.utime(d / name, (t, t))


def test_zombies_go_live_and_young_files_stay(tmp_path):
    zombie_seg = ['fastrtps_0123456789abcdef', 'fastrtps_0123456789abcdef_el']
    zombie_port = ['fastrtps_port7411', 'fastrtps_port7411_el', 'sem.fastrtps_port7411_mutex']
    live_port = ['fastrtps_port7413', 'fastrtps_port7413_el', 'sem.fastrtps_port7413_mutex']
    young_seg = ['fastrtps_fedcba9876543210', 'fastrtps_fedcba9876543210_el']
    other = ['lttng-ust-wait-6', 'fastrtps_portal']  # not Fast DDS's
    # A port without lock file: no listener; a later one would reuse its settings.
    orphan_port = ['fastrtps_port7415', 'sem.fastrtps_port7415_mutex']
    young_orphan = ['fastrtps_port7419']  # maybe being created right now: stays
    # A port whose owner (_el) is dead but a writer (_sl) still has it open: not a zombie.
    shared_port = ['fastrtps_port7417', 'fastrtps_port7417_el', 'fastrtps_port7417_sl']
    _files(tmp_path, zombie_seg + zombie_port + live_port + other + shared_port + orphan_port,
           OLD_S)
    _files(tmp_path, young_seg + young_orphan, 0.0)
    with (open(tmp_path / 'fastrtps_port7413_el', 'ab') as owner,
          open(tmp_path / 'fastrtps_port7417_sl', 'ab') as writer):
        fcntl.flock(owner, fcntl.LOCK_EX | fcntl.LOCK_NB)  # its owner is alive
        fcntl.flock(writer, fcntl.LOCK_SH | fcntl.LOCK_NB)  # a live process has it open
        assert fastdds_shm.clean_zombies(tmp_path) == 3
        left = sorted(p.name for p in tmp_path.iterdir())
        assert left == sorted(live_port + young_seg + young_orphan + other + shared_port)
    assert fastdds_shm.clean_zombies(tmp_path) == 2  # both holders have gone now
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(young_seg + young_orphan + other)
    assert fastdds_shm.clean_zombies(tmp_path / 'missing') == 0
