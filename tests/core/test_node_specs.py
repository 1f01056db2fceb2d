"""Each package's NodeSpecs (graph_nodes.NODES, read by the launcher) match what it installs: one
spec per console script of its setup.py, each naming a class its node module defines, and only
the launcher's own package reads them."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import pytest

pytestmark = pytest.mark.core

SRC = Path(__file__).resolve().parents[2] / 'ros2_ws' / 'src'
NODE_PACKAGES = ('mfi_sim', 'mfi_sensors', 'mfi_control', 'mfi_bringup')


def _console_scripts(pkg: str) -> dict[str, str]:
    text = (SRC / pkg / 'setup.py').read_text()
    return dict(re.findall(r"'(\w+) = ([\w.]+):main'", text))


@pytest.mark.parametrize('pkg', NODE_PACKAGES)
def test_every_console_script_has_exactly_one_spec(pkg: str) -> None:
    specs = importlib.import_module(f'{pkg}.graph_nodes').NODES
    assert sorted(s.executable for s in specs) == sorted(_console_scripts(pkg))
    assert all(s.package == pkg for s in specs)


@pytest.mark.parametrize('pkg', NODE_PACKAGES)
def test_every_factory_names_a_class_of_the_entry_module(pkg: str) -> None:
    scripts = _console_scripts(pkg)
    for spec in importlib.import_module(f'{pkg}.graph_nodes').NODES:
        module, cls = spec.factory.split(':')
        assert module == scripts[spec.executable]  # the class lives beside its main()
        path = SRC / pkg / Path(*module.split('.')).with_suffix('.py')
        tree = ast.parse(path.read_text())
        assert cls in {n.name for n in tree.body if isinstance(n, ast.ClassDef)}, spec


def test_one_time_owner_per_plant_or_driver() -> None:
    owners = [s for pkg in NODE_PACKAGES
              for s in importlib.import_module(f'{pkg}.graph_nodes').NODES if s.owns_time]
    assert {s.executable for s in owners} == {'plant_node', 'bag_replay_node'}
