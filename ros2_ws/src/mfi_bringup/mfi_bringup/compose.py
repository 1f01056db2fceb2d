"""Run several of our node classes in one process on one executor (composition, for speed).

    python -m mfi_bringup.compose name=module:Class [name=module:Class ...] --ros-args ...

The same classes as the separate processes, the same parameters file (each node reads its own
block by name), the same topics: only the transport changes (intra-process delivery still goes
through the middleware, but without process switches). The process exits with the status of the
first node that finishes (the plant, when it has flown its wingbeats).
"""

from __future__ import annotations

import importlib
import sys

from mfi_common.ros.runner import run_nodes


def _factory(spec: str):
    """A builder of the node `name=module:Class` that checks the node's name."""
    name, target = spec.split('=', 1)
    module, cls = target.split(':', 1)
    node_class = getattr(importlib.import_module(module), cls)

    def build():
        node = node_class()
        if node.get_name() != name:
            raise ValueError(f'composed node {spec}: class names itself {node.get_name()!r}')
        return node

    return build


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    split = argv.index('--ros-args') if '--ros-args' in argv else len(argv)
    specs, ros_args = argv[:split], argv[split:]
    return run_nodes([_factory(spec) for spec in specs], ['compose', *ros_args], 'compose',
                     exit_process=True)


if __name__ == '__main__':
    raise SystemExit(main())
