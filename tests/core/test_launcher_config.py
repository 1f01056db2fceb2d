"""The launcher's graph bookkeeping (ROS-free): node parameters filled from the run settings, and
the number of subscriptions every data topic will have (the start-up barrier waits for them)."""

from __future__ import annotations

from pathlib import Path

import pytest

from mfi_bringup.launcher import LaunchError, apply_overrides, load_config, node_parameters

pytestmark = pytest.mark.core

ROOT = Path(__file__).resolve().parents[2]


def _expected(params: dict) -> dict[str, int]:
    entries = params['plant']['expected_subscribers']
    return {e.split('=')[0]: int(e.split('=')[1]) for e in entries}


def test_expected_subscribers_follow_the_graph() -> None:
    config = load_config(ROOT / 'scenarios' / 'yaw_90.yaml')
    params = node_parameters(config, bag=Path('/nonexistent/bag'))
    got = _expected(params)
    # Three sensors and the recorder read the plant's output; the controller and the recorder the
    # sensors; the plant and the recorder the command; only the recorder the truth.
    assert got['mfi/plant/wingbeat'] == 4
    for sensor in ('ocelli', 'compass', 'halteres'):
        assert got[f'mfi/sensors/{sensor}'] == 2
    assert got['mfi/command'] == 2
    assert got['mfi/truth/state'] == 1 and got['mfi/plant/thorax'] == 1
    # Every node that declares it gets the same table (each looks up its own publishers); the
    # recorder publishes no data and declares no such parameter, so it is given none.
    assert 'expected_subscribers' not in params['recorder']
    assert all(p['expected_subscribers'] == params['plant']['expected_subscribers']
               for name, p in params.items() if name != 'recorder')
    # Without a recorder, one subscriber fewer everywhere it recorded.
    bare = _expected(node_parameters(config, bag=None))
    assert bare['mfi/plant/wingbeat'] == 3 and 'mfi/truth/state' not in bare


def test_run_settings_reach_the_nodes() -> None:
    config = apply_overrides(load_config(ROOT / 'scenarios' / 'yaw_90.yaml'),
                             ['run.num_wingbeats=42', 'run.mode=paced', 'initial.roll=0.25'])
    params = node_parameters(config, bag=None)
    plant = params['plant']
    assert plant['num_wingbeats'] == 42 and plant['mode'] == 'paced'
    assert plant['initial.roll'] == 0.25 and plant['use_sim_time'] is False
    assert sorted(plant['wait_for']) == sorted(n for n in params if n != 'plant')
    assert params['controller']['use_sim_time'] is True
    assert params['controller']['setpoint.yaw'] == config['setpoint']['yaw']


@pytest.mark.parametrize(('sets', 'nice'), [
    ([], None),  # the recorder keeps its weight, lockstep or paced
    (['run.mode=paced'], None),
    (['run.mode=paced', 'record.cpu_nice=3'], 3),  # asked for
])
def test_the_recorder_yields_the_cpu_only_when_asked(sets, nice) -> None:
    config = apply_overrides(load_config(ROOT / 'scenarios' / 'yaw_90.yaml'), sets)
    params = node_parameters(config, bag=Path('/nonexistent/bag'))
    assert params['recorder'].get('cpu_nice') == nice


def test_a_lowered_recorder_in_the_composed_process_is_refused() -> None:
    with pytest.raises(LaunchError, match=r'record.cpu_nice = 5: with run.composition: composed'):
        node_parameters(apply_overrides(load_config(ROOT / 'scenarios' / 'yaw_90.yaml'),
                                        ['run.composition=composed', 'record.cpu_nice=5']),
                        bag=Path('/nonexistent/bag'))


def test_the_liveness_watch_listens_to_what_the_graph_answers() -> None:
    """The sensors always; the mocap's bundle only when the mocap node is in the graph."""
    config = load_config(ROOT / 'scenarios' / 'yaw_90.yaml')
    plain = node_parameters(config, bag=None)['plant']['watch_topics']
    assert plain == ['mfi/sensors/ocelli', 'mfi/sensors/compass', 'mfi/sensors/halteres']
    config['nodes']['mocap'] = {'package': 'mfi_sensors', 'executable': 'mocap_node'}
    params = node_parameters(config, bag=Path('/nonexistent/bag'))
    assert params['plant']['watch_topics'] == [*plain, 'mfi/mocap/wingbeat']
    assert 'mocap' in params['plant']['wait_for']
    assert params['mocap']['seed'] == config['run']['seed']  # the run's seed, its own stream
    expected = _expected(params)
    assert expected['mfi/plant/wingbeat'] == 5  # three sensors, the mocap, the recorder
    assert expected['mfi/mocap/pose'] == 1 and expected['mfi/mocap/wingbeat'] == 1  # recorder


def test_bad_override_is_named() -> None:
    with pytest.raises(LaunchError, match='KEY=VALUE'):
        apply_overrides({}, ['run.num_wingbeats'])


def test_plant_section_and_initial_position_reach_the_plant() -> None:
    """plant.dof / wind and initial.position / velocity become the plant's parameters; every
    scenario shipped flies the attitude plant (none sets plant.dof)."""
    config = apply_overrides(load_config(ROOT / 'scenarios' / 'yaw_90.yaml'), [
        'plant.dof=6dof', 'plant.wind=[0.5, 0.0, 0.0]', 'plant.gust_duration_s=0.2',
        'initial.position=[0.0, 0.0, 1.0]', 'initial.velocity=[0.1, 0.0, 0.0]'])
    plant = node_parameters(config, bag=None)['plant']
    assert plant['dof'] == '6dof' and plant['wind.velocity'] == [0.5, 0.0, 0.0]
    assert plant['wind.gust_duration_s'] == 0.2
    assert plant['initial.position'] == [0.0, 0.0, 1.0]
    assert plant['initial.velocity'] == [0.1, 0.0, 0.0]
    # The paper's scenarios fly the attitude plant; the position scenarios (a position
    # controller in the graph) fly 6-DOF.
    for path in sorted((ROOT / 'scenarios').glob('*.yaml')):
        config = load_config(path)
        position = any(n.get('executable') == 'position_controller_node'
                       for n in config['nodes'].values())
        dof = node_parameters(config, bag=None)['plant'].get('dof', 'attitude')
        assert dof == ('6dof' if position else 'attitude'), path.name


@pytest.mark.parametrize('override,words', [
    ('plant.wnd=[0.5, 0, 0]', ['plant.wnd', 'wind']),
    ('plant.dof=3dof', ['plant.dof', '6dof']),
    ('plant.wind=[0.5, 0, 0]', ['plant.wind', 'plant.dof: 6dof']),
    ('initial.positon=[0, 0, 1]', ['initial.positon', 'position']),
])
def test_bad_plant_keys_are_named(override, words) -> None:
    config = apply_overrides(load_config(ROOT / 'scenarios' / 'yaw_90.yaml'), [override])
    with pytest.raises(LaunchError) as err:
        node_parameters(config, bag=None)
    for word in words:
        assert word in str(err.value)


def _forked_names(config: dict) -> list[str]:
    from mfi_bringup.launcher import _commands, _forked

    return _forked(_commands(config, Path('params.yaml'), Path('bag')), config)


def test_the_zygote_forks_the_local_nodes_kernels_last_the_time_owner_last_of_all() -> None:
    """run.spawn: zygote (the default) forks every node process, recorder included, those with
    a warm-up (the plant's kernel, the ocelli spline) last, and the plant, whose hold waits for
    all the others, after them; exec forks none."""
    config = load_config(ROOT / 'scenarios' / 'yaw_90.yaml')
    names = _forked_names(config)
    assert sorted(names) == sorted([*config['nodes'], 'recorder'])
    assert names[-2:] == ['ocelli', 'plant']
    config['run']['spawn'] = 'exec'
    assert _forked_names(config) == []


def test_nodes_in_a_network_namespace_and_the_composed_process_are_execd() -> None:
    """A host with a netns runs its nodes through `ip netns exec` (the zygote cannot enter it);
    a host without one shares this machine's network and is forked; composed is one process."""
    config = load_config(ROOT / 'scenarios' / 'yaw_90.yaml')
    config['hosts'] = {'a': {'address': '10.0.0.1', 'netns': 'mfi_a'},
                       'b': {'address': '10.0.0.2'}}
    for name in config['nodes']:
        config['nodes'][name]['host'] = 'a' if name == 'plant' else 'b'
    config['record'] = {'host': 'b'}
    assert 'plant' not in _forked_names(config) and 'ocelli' in _forked_names(config)
    config.pop('hosts')
    for node in config['nodes'].values():
        node.pop('host')
    config['record'] = {}
    config['run']['composition'] = 'composed'
    assert _forked_names(config) == []


def test_a_node_named_like_the_zygote_is_refused() -> None:
    config = load_config(ROOT / 'scenarios' / 'yaw_90.yaml')
    config['nodes']['zygote'] = config['nodes'].pop('compass')
    with pytest.raises(LaunchError, match=r'nodes\.zygote: the name of the launcher'):
        _forked_names(config)


def test_checking_a_scenario_loads_no_bag_library() -> None:
    """The launcher checks a whole scenario, recorder parameters included, before it starts
    anything, and that check is on the wall time a user waits: it imports no rosbags (~0.1 s)."""
    from fresh_interpreter import packages_loaded

    code = ('from mfi_bringup.launcher import load_config, node_parameters\n'
            f'node_parameters(load_config({str(ROOT / "scenarios" / "yaw_90.yaml")!r}), '
            '"/nonexistent/bag")')
    assert packages_loaded(code, 'rosbags') == []
