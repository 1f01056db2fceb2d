"""Each package's package.xml lists exactly what its Python modules import (issue 13: "each
package.xml lists exactly what it uses"): every imported non-stdlib top-level module maps to one
exec_depend, and every exec_depend is imported (or is a declared non-Python tool)."""

from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

pytestmark = pytest.mark.core

SRC = Path(__file__).resolve().parents[2] / 'ros2_ws' / 'src'
PACKAGES = ('mfi_common', 'mfi_sim', 'mfi_sensors', 'mfi_control', 'mfi_bringup', 'mfi_gym')
#: rosdep keys of the Python distributions we import (ROS packages are their own key).
ROSDEP_KEYS = {
    'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
    'ruamel': 'python3-ruamel.yaml', 'rosbags': 'python3-rosbags-pip', 'numba': 'python3-numba',
    'matplotlib': 'python3-matplotlib', 'control': 'python3-control-pip', 'tqdm': 'python3-tqdm',
    'gymnasium': 'python3-gymnasium-pip',
}
#: Dependencies that are not Python imports: the tools and node packages a package runs.
TOOLS = {'mfi_bringup': {'iproute2',  # `ip netns exec` for runs across hosts
                         'mfi_sim', 'mfi_sensors', 'mfi_control'}}  # its scenarios' nodes
#: The modules of mfi_control that fly the plant itself (batch campaign, closed loop, perturbed
#: plants of the robustness Monte Carlo, the position loop and its identification campaign).
CONTROL_USES_PLANT = {'experiments.py', 'closed_loop.py', 'robustness.py', 'position_loop.py',
                      'position_identify.py'}


def _imports(pkg: str) -> set[str]:
    out: set[str] = set()
    for path in (SRC / pkg / pkg).rglob('*.py'):
        out |= _file_imports(path)
    return {m for m in out if m not in sys.stdlib_module_names and m != pkg}


def _file_imports(path: Path) -> set[str]:
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name.split('.')[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split('.')[0])
    return out


def _exec_depends(pkg: str) -> set[str]:
    root = ET.parse(SRC / pkg / 'package.xml').getroot()
    return {e.text.strip() for e in root.iter() if e.tag in ('exec_depend', 'depend')}


@pytest.mark.parametrize('pkg', PACKAGES)
def test_package_xml_lists_exactly_what_the_package_imports(pkg: str) -> None:
    used = {ROSDEP_KEYS.get(m, m) for m in _imports(pkg)}
    assert _exec_depends(pkg) == used | TOOLS.get(pkg, set())


def test_the_layers_point_down() -> None:
    """mfi_common imports none of ours; mfi_sensors nothing of mfi_sim/mfi_control/mfi_bringup;
    only mfi_bringup depends on mfi_bringup; mfi_control uses mfi_sim only for the batch plant;
    mfi_gym (the learning environments, a top layer beside mfi_bringup) is ROS-free: the cores
    and numpy/gymnasium only, and nothing imports it."""
    ours = set(PACKAGES)
    assert _imports('mfi_common') & ours == set()
    assert _imports('mfi_sensors') & ours == {'mfi_common'}
    assert 'mfi_bringup' not in _imports('mfi_sim') | _imports('mfi_control')
    assert _imports('mfi_sim') & ours == {'mfi_common'}
    plant_users = {p.name for p in (SRC / 'mfi_control' / 'mfi_control').glob('*.py')
                   if 'mfi_sim' in _file_imports(p)}
    assert plant_users <= CONTROL_USES_PLANT
    assert _imports('mfi_gym') == {'mfi_common', 'mfi_sim', 'mfi_sensors', 'mfi_control', 'numpy',
                                   'gymnasium'}
    assert all('mfi_gym' not in _imports(p) for p in PACKAGES if p != 'mfi_gym')
