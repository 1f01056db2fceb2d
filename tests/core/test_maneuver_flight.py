"""What mfi_bringup.maneuver_flight reads besides the maneuver metrics, ROS-free: the late commands
of a paced run (the plant's counters, the wingbeats flown on an older command) and the scenario
keys it checks before anything flies."""

from __future__ import annotations

import numpy as np
import pytest

from mfi_bringup.launcher import LaunchError, load_config
from mfi_bringup.maneuver_flight import (
    SCENARIOS,
    check_report_keys,
    late_wingbeats,
    pacing_report,
    plant_stats,
)
from mfi_common import bags

pytestmark = pytest.mark.core

N_SAMPLES = 40
PERIOD_NS = round(1e9 / 150.0)
#: Eq. 11 (paper Sec. V) written out: amplitudes pi/3 (stroke) and pi/4 (rotation), phase shape
#: g(theta) = 0.3 sin(theta/2) - 0.1 sin(3 theta/2), sampled at theta = 2 pi (i + 1) / n.
STROKE_RAD, ROTATION_RAD = np.pi / 3, np.pi / 4
#: The plant's last line of a flight, as it logs it (mfi_sim.plant_node).
STATS_LINE = ("[INFO] [1734300000.123456789] [plant]: flew 12 wingbeats; {'commands': 11, "
              "'rejected': 0, 'out_of_order': 0, 'late': 3, 'hold_retries': 1}\n")


def eq11_targets(gamma: float, alpha_l: float, alpha_r: float) -> np.ndarray:
    th = 2 * np.pi * np.arange(1, N_SAMPLES + 1) / N_SAMPLES
    g = 0.3 * np.sin(th / 2) - 0.1 * np.sin(1.5 * th)
    left = (STROKE_RAD * (np.cos(th) + gamma / 2 * g), ROTATION_RAD * (np.sin(th) + alpha_l * g))
    right = (STROKE_RAD * (np.cos(th) - gamma / 2 * g), ROTATION_RAD * (np.sin(th) + alpha_r * g))
    return np.stack([np.stack(left, -1), np.stack(right, -1)], axis=1)  # (n, wing, angle)


def paced_bag(path, commands: np.ndarray, flown_from: list[int]):
    """Commands 0 .. K-1 recorded; wingbeat k flown with command flown_from[k]'s targets."""
    store = bags.make_typestore()
    T = store.types
    writer = bags.BagWriter(path, 'mcap')
    for topic in ('/mfi/command', '/mfi/plant/thorax'):
        writer.add_topic(topic, bags.type_for_topic(topic))
    for k, j in enumerate(flown_from):
        ns = k * PERIOD_NS
        header = T['std_msgs/msg/Header'](
            stamp=T['builtin_interfaces/msg/Time'](sec=0, nanosec=ns), frame_id='')
        g, al, ar = commands[k]
        cmd = T['mfi_msgs/msg/KinematicCommand'](header=header, wingbeat_index=k, gamma=g,
                                                 alpha_l=al, alpha_r=ar, frequency_hz=150.0)
        th = T['mfi_msgs/msg/ThoraxWingbeat'](
            header=header, wingbeat_index=k, num_samples=N_SAMPLES,
            sample_time_s=np.zeros(N_SAMPLES), thorax_input=np.zeros(4 * N_SAMPLES),
            wing_angle=np.zeros(4 * N_SAMPLES),
            desired_wing_angle=eq11_targets(*commands[j]).ravel(), saturated=False)
        for topic, msg in (('/mfi/command', cmd), ('/mfi/plant/thorax', th)):
            writer.write(topic, ns, store.serialize_cdr(msg, msg.__msgtype__))
    writer.close()
    return path


def test_wingbeats_flown_on_an_older_command_are_found_from_the_bag(tmp_path):
    cmds = np.random.default_rng(5).uniform(-1, 1, size=(12, 3))
    flown_from = [0, 1, 2, 2, 2, 5, 6, 6, 8, 9, 10, 11]  # 3, 4 on command 2; 7 on command 6
    late = late_wingbeats(paced_bag(tmp_path / 'bag', cmds, flown_from))
    np.testing.assert_array_equal(np.flatnonzero(late), [3, 4, 7])


def test_pacing_report_counts_the_plants_late_commands_and_the_longest_run(tmp_path):
    cmds = np.random.default_rng(6).uniform(-1, 1, size=(12, 3))
    bag = paced_bag(tmp_path / 'bag', cmds, [0, 1, 2, 2, 2, 5, 6, 6, 8, 9, 10, 11])
    (tmp_path / 'logs').mkdir()
    (tmp_path / 'logs' / 'plant.log').write_text('[INFO] [0.1] [plant]: ready\n' + STATS_LINE)
    assert plant_stats(tmp_path / 'logs') == {'wingbeats': 12, 'commands': 11, 'rejected': 0,
                                              'out_of_order': 0, 'late': 3, 'hold_retries': 1}
    config = load_config(SCENARIOS / 'yaw_90.yaml')
    assert pacing_report(config, tmp_path, bag) is None  # lockstep: nothing can be late
    config['run'].update(mode='paced', real_time_factor=0.5)
    r = pacing_report(config, tmp_path, bag, allowed_late=2)
    assert r['late_commands'] == 3 and r['late_commands_source'] == 'plant log'
    assert r['longest_late_streak_wingbeats'] == 2 and r['degraded']
    assert r['longest_late_streak_wall_s'] == pytest.approx(2 / (150.0 * 0.5))
    assert not pacing_report(config, tmp_path, bag, allowed_late=3)['degraded']


@pytest.mark.parametrize(('section', 'entry', 'needle'), [
    ('setpoint', {'rol': 0.1}, 'setpoint.rol: unknown key'),
    ('setpoint', {'yaw': 'north'}, "setpoint.yaw: 'north' is not a finite angle"),
    ('maneuver', {'axis': 'heave'}, "maneuver.axis: 'heave'; allowed"),
    ('maneuver', {'axes': 'yaw'}, 'maneuver.axes: unknown key'),
])
def test_report_keys_are_checked_before_flying(section, entry, needle):
    config = load_config(SCENARIOS / 'yaw_90.yaml')
    check_report_keys(config)
    config[section] = entry
    with pytest.raises(LaunchError, match=needle):
        check_report_keys(config)
