"""The node executables of mfi_control and their roles in a graph (read by mfi_bringup)."""

from mfi_common import topics
from mfi_common.node_spec import NodeSpec

NODES = (
    NodeSpec('mfi_control', 'excitation_node', 'mfi_control.excitation_node:ExcitationNode',
             subscribes=topics.SENSOR_TOPICS, seeded=True),
    NodeSpec('mfi_control', 'controller_node', 'mfi_control.controller_node:ControllerNode',
             subscribes=(*topics.SENSOR_TOPICS, topics.SETPOINT), setpoint=True),
)
