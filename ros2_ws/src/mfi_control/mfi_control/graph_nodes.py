"""The node executables of mfi_control and their roles in a graph (read by mfi_bringup)."""

from mfi_common import topics
from mfi_common.node_spec import NodeSpec
from mfi_common.param_spec import EXPECTED_SUBSCRIBERS

from .node_params import CONTROLLER_PARAMS, EXCITATION_PARAMS, POSITION_CONTROLLER_PARAMS

NODES = (
    NodeSpec('mfi_control', 'excitation_node', 'mfi_control.excitation_node:ExcitationNode',
             subscribes=topics.SENSOR_TOPICS, seeded=True,
             params=(*EXCITATION_PARAMS, EXPECTED_SUBSCRIBERS)),
    NodeSpec('mfi_control', 'controller_node', 'mfi_control.controller_node:ControllerNode',
             subscribes=(*topics.SENSOR_TOPICS, topics.SETPOINT), setpoint=True,
             params=(*CONTROLLER_PARAMS, EXPECTED_SUBSCRIBERS)),
    NodeSpec('mfi_control', 'position_controller_node',
             'mfi_control.position_controller_node:PositionControllerNode',
             subscribes=(*topics.SENSOR_TOPICS, topics.MOCAP_WINGBEAT, topics.POSITION_SETPOINT),
             seeded=True, params=(*POSITION_CONTROLLER_PARAMS, EXPECTED_SUBSCRIBERS)),
)
