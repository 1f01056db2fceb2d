"""The zygote spawner (run.spawn: zygote, mfi_bringup.zygote): what it holds when it forks, what a
forked child can do, and that a graph started by it flies the same flight as one exec'd.

The fault and stop cases with the zygote are test_faults.py's (a node failing at start, both
modes) and test_graph_runs.py's (Ctrl-C and a killed launcher leave no process: pids.json names
the zygote too), run with the default spawn mode.
"""

from __future__ import annotations

import copy
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from graph_runs import DATA_TOPICS, ROOT, fly, recorded
from ros_isolation import isolated_env

from mfi_bringup.launcher import error_line, load_config
from mfi_bringup.spawn import Zygote

pytestmark = pytest.mark.graph

#: Wingbeats of the maneuver flown in each mode (long enough for the controller to act).
MANEUVER_WINGBEATS = 40
#: Bound on the fork-safety script [s]: a hang guard.
SCRIPT_TIMEOUT_S = 120.0

#: Run in a fresh interpreter: the zygote's preloads and warm-ups, then checks before and after a
#: fork made as the zygote makes it. Exit status 0 when every check holds.
FORK_SAFETY = textwrap.dedent('''
    import os, sys, threading
    import numpy as np
    from mfi_bringup import zygote
    zygote.preload_common()
    import mfi_sim.plant_node as plant_node, mfi_sensors.ocelli_node as ocelli_node
    plant_node.warm_up()
    ocelli_node.warm_up()
    import rclpy
    from numba.np.ufunc import parallel
    from mfi_msgs.msg import Heartbeat  # its type support loaded by preload_common
    from mfi_common import command
    from mfi_sim.plant import Plant
    from mfi_sim.params import PlantConfig

    def step():
        return Plant(PlantConfig()).step_wingbeat(command.KinematicCommand()).mean_euler_rad

    # Nothing that cannot cross a fork: no rclpy context, no Python thread, no numba pool.
    assert not rclpy.ok(), 'rclpy context in the zygote'
    assert threading.active_count() == 1, threading.enumerate()
    assert not parallel._is_initialized, 'numba threading layer started'
    hooks = zygote.LttngForkHooks()
    assert hooks.active, 'LTTng-UST fork hooks not found (the middleware links LTTng-UST)'
    assert Heartbeat._TYPE_SUPPORT is not None, 'type support not preloaded'
    expected, a = step(), np.random.default_rng(1).standard_normal((400, 400))
    product = a @ a.T  # OpenBLAS threads in use before the fork
    pid = zygote.fork(hooks)
    if pid == 0:
        ok = np.array_equal(a @ a.T, product)  # OpenBLAS after the fork
        ok &= np.array_equal(step(), expected)  # the numba kernel, loaded in the zygote
        rclpy.init()
        node = rclpy.create_node('forked_child')
        got = []
        sub = node.create_subscription(Heartbeat, 'spawn_probe', got.append, 10)
        pub = node.create_publisher(Heartbeat, 'spawn_probe', 10)
        deadline = node.get_clock().now().nanoseconds + 20 * 10**9
        while not got and node.get_clock().now().nanoseconds < deadline:
            pub.publish(Heartbeat(node_name='hello'))
            rclpy.spin_once(node, timeout_sec=0.1)
        ok &= bool(got) and got[0].node_name == 'hello'
        node.destroy_subscription(sub)
        node.destroy_node()
        rclpy.shutdown()
        os._exit(0 if ok else 3)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0, f'child: {status}'
    assert not rclpy.ok() and threading.active_count() == 1  # the zygote unchanged
''')


def test_the_zygote_forks_safely() -> None:
    """After the zygote's preloads and warm-ups: no rclpy context, no Python thread and no numba
    threading layer; in a child forked as it forks: OpenBLAS and the preloaded numba kernel give
    the zygote's results bit for bit, and rclpy.init, a publisher and a subscription of a type
    whose type support the zygote loaded work."""
    proc = subprocess.run([sys.executable, '-c', FORK_SAFETY], env=isolated_env(),
                          capture_output=True, text=True, timeout=SCRIPT_TIMEOUT_S)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def _maneuver(spawn: str) -> dict:
    config = copy.deepcopy(load_config(ROOT / 'scenarios' / 'yaw_90.yaml'))
    config['run'].update(num_wingbeats=MANEUVER_WINGBEATS, seed=11, spawn=spawn,
                         wall_timeout_s=240.0)
    return config


def test_zygote_and_exec_fly_the_same_maneuver(tmp_path) -> None:
    """The 90 deg yaw maneuver (plant, three sensors, controller, recorder) started by the
    zygote and by exec: every recorded stream is the same, message for message and bit for bit,
    the closed loop included; every process ended with status 0."""
    zygote = fly(_maneuver('zygote'), tmp_path / 'zygote')
    execd = fly(_maneuver('exec'), tmp_path / 'exec')
    assert zygote.ok, zygote.reason
    assert execd.ok, execd.reason
    assert (tmp_path / 'zygote' / 'logs' / 'zygote.log').is_file()
    assert not (tmp_path / 'exec' / 'logs' / 'zygote.log').exists()
    assert set(zygote.exit_codes.values()) == {0} == set(execd.exit_codes.values())
    a, b = recorded(zygote.bag), recorded(execd.bag)
    flown = [t for t in DATA_TOPICS if a.get(t)]
    assert {'/mfi/command', '/mfi/plant/wingbeat', '/mfi/sensors/ocelli'} <= set(flown)
    for topic in DATA_TOPICS:
        assert a.get(topic) == b.get(topic), topic
    assert len(a['/mfi/command']) >= MANEUVER_WINGBEATS


def _exec_run(args: list[str], log: Path, env: dict[str, str]) -> int:
    with open(log, 'w') as f:
        return subprocess.run([str(ROOT / 'scripts' / 'ros2'), 'run', *args], env=env, stdout=f,
                              stderr=subprocess.STDOUT, timeout=SCRIPT_TIMEOUT_S).returncode


def test_a_zygote_child_ends_as_ros2_run_would(tmp_path) -> None:
    """Through the launcher's handles (mfi_bringup.spawn): a node refusing a parameter, and an
    executable that does not exist, end with `ros2 run`'s status and error line; a running node
    stops on SIGINT with 0 and dies on SIGKILL with -9, as Popen reports them; the zygote exits
    once its children are gone."""
    env = dict(isolated_env(), PYTHONUNBUFFERED='1')
    bad = ['--ros-args', '-p', 'storage:=zip', '-p', f'output:={tmp_path / "bag"}']
    cases = {'bad_param': ('mfi_bringup', 'recorder_node', bad),
             'no_exe': ('mfi_bringup', 'no_such_node', [])}
    with open(tmp_path / 'zygote.log', 'w') as log:
        zygote = Zygote([], env, tmp_path, log)
        try:
            for name, (package, executable, args) in cases.items():
                child = zygote.spawn(name, package, executable, args, tmp_path / f'{name}.log')
                code = child.wait(timeout=SCRIPT_TIMEOUT_S)
                execd = _exec_run([package, executable, *args], tmp_path / f'{name}.exec', env)
                assert code == execd != 0, name
                assert error_line(tmp_path / f'{name}.log') == error_line(
                    tmp_path / f'{name}.exec'), name
            running = [zygote.spawn(f'compass{i}', 'mfi_sensors', 'compass_node',
                                    ['--ros-args', '-r', f'__node:=compass{i}'],
                                    tmp_path / f'compass{i}.log') for i in range(2)]
            for child in running:
                with pytest.raises(subprocess.TimeoutExpired):
                    child.wait(timeout=1.0)
                assert child.poll() is None and child.returncode is None
            running[0].send_signal(signal.SIGINT)
            running[1].kill()
            assert [c.wait(timeout=SCRIPT_TIMEOUT_S) for c in running] == [0, -signal.SIGKILL]
        finally:
            zygote.close()
    assert zygote.proc.returncode == 0
