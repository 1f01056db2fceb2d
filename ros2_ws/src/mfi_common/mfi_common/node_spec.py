"""What a graph tool needs to know of a node executable, declared by the package that owns it.

Each package that ships nodes lists them in its ROS-free module ``<package>.graph_nodes`` as
``NODES``; the launcher (mfi_bringup) reads those lists and so names no other package's classes,
seeds or subscriptions itself. ROS-free: strings and flags only.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class NodeSpec:
    """One node executable (`ros2 run <package> <executable>`) and its role in a graph."""

    package: str
    executable: str
    #: 'module:Class' of the node class (composition builds it in one process).
    factory: str
    #: Topics it subscribes to (relative names, mfi_common.topics): the start-up barrier's counts.
    subscribes: tuple[str, ...] = ()
    #: Takes the run's `seed` parameter (noise or excitation streams).
    seeded: bool = False
    #: Publishes /clock and ends the run when done: no use_sim_time, waits for every other node.
    owns_time: bool = False
    #: The simulated plant: takes the run's mode, length and initial condition.
    plant: bool = False
    #: Takes the scenario's attitude setpoint (`setpoint.roll|pitch|yaw`).
    setpoint: bool = False
    #: Subscribes to the topics of its `topics` parameter (default: every topic), as a recorder.
    records: bool = False

    @property
    def key(self) -> tuple[str, str]:
        return (self.package, self.executable)
