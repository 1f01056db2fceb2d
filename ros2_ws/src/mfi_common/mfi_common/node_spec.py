"""What a graph tool needs to know of a node executable, declared by the package that owns it.

Each package that ships nodes lists them in its ROS-free module ``<package>.graph_nodes`` as
``NODES``; the launcher (mfi_bringup) reads those lists and so names no other package's classes,
seeds, subscriptions or parameters itself. ROS-free: strings, flags and parameter tables.
"""

from __future__ import annotations

from dataclasses import dataclass

from mfi_common.param_spec import ROS_BUILTIN_PARAMS, ParamSpec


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
    #: Topics it publishes once per plant wingbeat, in answer to it (mfi_common.topics
    #: ANSWER_TOPICS): the launcher has the time owner's liveness watch listen to those of the
    #: graph's nodes.
    answers: tuple[str, ...] = ()
    #: Publishes /clock and ends the run when done: no use_sim_time, waits for every other node.
    owns_time: bool = False
    #: The simulated plant: takes the run's mode, length and initial condition.
    plant: bool = False
    #: Takes the scenario's attitude setpoint (`setpoint.roll|pitch|yaw`).
    setpoint: bool = False
    #: Subscribes to the topics of its `topics` parameter (default: every topic), as a recorder.
    records: bool = False
    #: 'module:function' run once in the launcher's zygote (run.spawn: zygote) before it forks
    #: the node: loads what construction would load anyway (numba kernels from their cache), so
    #: every run pays it once. Empty: importing the node's module is all the zygote does.
    warm_up: str = ''
    #: Every parameter the node declares (its package's ``node_params`` table), which the
    #: launcher checks a scenario against before it starts anything; rclpy's own are added.
    params: tuple[ParamSpec, ...] = ()

    def parameters(self) -> dict[str, ParamSpec]:
        """Every parameter the node has once built, by name (rclpy's own included)."""
        return {p.name: p for p in (*ROS_BUILTIN_PARAMS, *self.params)}

    @property
    def key(self) -> tuple[str, str]:
        return (self.package, self.executable)
