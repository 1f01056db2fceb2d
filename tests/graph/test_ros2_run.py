"""Our `ros2 run` resolves every declared executable the way ros2cli does (ament index, then
lib/<package>/<executable>), starts it, and fails clearly on unknown packages, executables and
verbs. Each node, started with an invalid parameter, stops at once naming the parameter and its
range."""

from __future__ import annotations

import importlib.machinery
import importlib.util
import re
import subprocess
from pathlib import Path

import pytest
from ros_isolation import isolated_env

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
ROS2 = ROOT / 'scripts' / 'ros2'
PACKAGES = ('mfi_sim', 'mfi_sensors', 'mfi_control', 'mfi_bringup')
#: Bound on a node's start-up and refusal [s] (imports and numba's cached JIT).
START_TIMEOUT_S = 60

#: For every executable: an invalid parameter and the words the refusal must contain.
BAD_PARAMETER = {
    ('mfi_sim', 'plant_node'): ('steps_per_wingbeat:=5', ['steps_per_wingbeat', '[100']),
    ('mfi_bringup', 'recorder_node'): ('storage:=zip', ['storage', 'mcap']),
    ('mfi_bringup', 'bag_replay_node'): ('liveness_timeout_s:=-1.0', ['liveness_timeout_s']),
    ('mfi_bringup', 'flight_driver_node'): ('num_wingbeats:=0', ['num_wingbeats', '[1']),
    ('mfi_sensors', 'ocelli_node'): ('elevation_rad:=2.0', ['elevation_rad', '1.5708']),
    ('mfi_sensors', 'compass_node'): ('field_T:=1.0', ['field_T', '0.001']),
    ('mfi_sensors', 'halteres_node'): ('model:=bogus', ['model', 'coriolis']),
    ('mfi_sensors', 'mocap_node'): ('latency_s:=2.0', ['latency_s', '[0, 1]']),
    ('mfi_control', 'excitation_node'): ('hold_wingbeats:=0', ['hold_wingbeats', '[1']),
    ('mfi_control', 'controller_node'): ('r_diag:=[1.0,2.0,0.0]', ['r_diag', '1e-12']),
    ('mfi_control', 'position_controller_node'): ('max_tilt_rad:=2.0', ['max_tilt_rad', '[0.01']),
}


def declared_executables() -> list[tuple[str, str]]:
    """(package, executable) for every console_script in the packages' setup.py."""
    out = []
    for pkg in PACKAGES:
        text = (ROOT / 'ros2_ws' / 'src' / pkg / 'setup.py').read_text()
        out += [(pkg, m) for m in re.findall(r"'(\w+) = [\w.]+:main'", text)]
    return out


def _ros2_module():
    loader = importlib.machinery.SourceFileLoader('ros2_cli', str(ROS2))
    spec = importlib.util.spec_from_loader('ros2_cli', loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


def _ros2(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(ROS2), *args], env=isolated_env(), capture_output=True, text=True,
                          timeout=START_TIMEOUT_S)


def test_every_executable_has_a_refusal_case() -> None:
    assert set(declared_executables()) == set(BAD_PARAMETER)


@pytest.mark.parametrize('pkg,exe', declared_executables())
def test_resolves_like_ros2cli(pkg: str, exe: str) -> None:
    from ament_index_python.packages import get_package_prefix
    path = Path(_ros2_module().resolve(pkg, exe))
    assert path == Path(get_package_prefix(pkg)) / 'lib' / pkg / exe
    assert path.is_file() and path.stat().st_mode & 0o111


@pytest.mark.parametrize('pkg,exe', sorted(BAD_PARAMETER))
def test_invalid_parameter_stops_node_with_name_and_range(pkg: str, exe: str) -> None:
    param, words = BAD_PARAMETER[(pkg, exe)]
    proc = _ros2('run', pkg, exe, '--ros-args', '-p', param)
    text = proc.stdout + proc.stderr
    assert proc.returncode == 2, text
    for word in words:
        assert word in text, f'{word!r} missing from: {text}'
    assert 'Traceback' not in text


def test_unknown_package() -> None:
    proc = _ros2('run', 'no_such_package', 'x')
    assert proc.returncode != 0
    assert "Package 'no_such_package' not found" in proc.stderr


def test_unknown_executable() -> None:
    proc = _ros2('run', 'mfi_sim', 'no_such_node')
    assert proc.returncode != 0
    assert 'No executable found' in proc.stderr


def test_other_verbs_say_not_provided() -> None:
    proc = _ros2('topic', 'list')
    assert proc.returncode == 2
    assert "'topic' verb is not provided here" in proc.stderr


def test_usage_error() -> None:
    proc = _ros2('run', 'mfi_sim')
    assert proc.returncode == 2
    assert 'usage: ros2 run' in proc.stderr
