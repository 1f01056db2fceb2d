"""The cores are ROS-free: every module of our packages except the nodes and the ROS glue
imports in a fresh interpreter in which rclpy, the rosidl-generated messages and the ament index
cannot be imported."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.core

SRC = Path(__file__).resolve().parents[2] / 'ros2_ws' / 'src'
PACKAGES = ('mfi_common', 'mfi_sim', 'mfi_sensors', 'mfi_control', 'mfi_bringup', 'mfi_gym')
#: Modules that are ROS by design: the nodes, their shared glue, and the ROS helper package.
ROS_MODULES = ('command_source', 'sensor_sync', 'compose', 'sensor_watch')
BLOCKED = ('rclpy', 'rosidl_runtime_py', 'mfi_msgs', 'std_msgs', 'geometry_msgs',
           'builtin_interfaces', 'rosgraph_msgs', 'rcl_interfaces', 'ament_index_python')

PROBE = '''
import importlib, importlib.abc, sys
BLOCKED = {blocked!r}
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in BLOCKED:
            raise ImportError(f'{{name}} is blocked: core modules must not need ROS')
        return None
sys.meta_path.insert(0, Block())
for name in {modules!r}:
    importlib.import_module(name)
print('imported', len({modules!r}))
'''


def core_modules() -> list[str]:
    out = []
    for pkg in PACKAGES:
        for path in sorted((SRC / pkg / pkg).glob('*.py')):
            stem = path.stem
            if stem == '__init__' or stem.endswith('_node') or stem in ROS_MODULES:
                continue
            out.append(f'{pkg}.{stem}')
    return out


def test_every_core_module_imports_with_ros_blocked() -> None:
    modules = core_modules()
    assert len(modules) > 20  # the cores really are here
    env_path = ':'.join(str(SRC / p) for p in PACKAGES)
    proc = subprocess.run(
        [sys.executable, '-c', PROBE.format(blocked=BLOCKED, modules=modules)],
        capture_output=True, text=True, timeout=300,
        env={'PYTHONPATH': env_path, 'PATH': '/usr/bin:/bin', 'NUMBA_CACHE_DIR': '/tmp/numba'},
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert f'imported {len(modules)}' in proc.stdout


def test_the_probe_really_blocks_ros() -> None:
    """Control: the same probe on a node module fails on the block."""
    env_path = ':'.join(str(SRC / p) for p in PACKAGES)
    proc = subprocess.run(
        [sys.executable, '-c', PROBE.format(blocked=BLOCKED, modules=['mfi_sim.plant_node'])],
        capture_output=True, text=True, timeout=300,
        env={'PYTHONPATH': env_path, 'PATH': '/usr/bin:/bin', 'NUMBA_CACHE_DIR': '/tmp/numba'},
    )
    assert proc.returncode != 0 and 'is blocked' in proc.stderr
