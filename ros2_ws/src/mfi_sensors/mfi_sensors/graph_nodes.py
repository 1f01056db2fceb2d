"""The node executables of mfi_sensors and their roles in a graph (read by mfi_bringup)."""

from mfi_common import topics
from mfi_common.node_spec import NodeSpec
from mfi_common.param_spec import EXPECTED_SUBSCRIBERS

from .node_params import COMPASS_PARAMS, HALTERES_PARAMS, MOCAP_PARAMS, OCELLI_PARAMS

NODES = (
    NodeSpec('mfi_sensors', 'ocelli_node', 'mfi_sensors.ocelli_node:OcelliNode',
             subscribes=(topics.PLANT_WINGBEAT,), answers=(topics.OCELLI,), seeded=True,
             warm_up='mfi_sensors.ocelli_node:warm_up',
             params=(*OCELLI_PARAMS, EXPECTED_SUBSCRIBERS)),
    NodeSpec('mfi_sensors', 'compass_node', 'mfi_sensors.compass_node:CompassNode',
             subscribes=(topics.PLANT_WINGBEAT,), answers=(topics.COMPASS,), seeded=True,
             params=(*COMPASS_PARAMS, EXPECTED_SUBSCRIBERS)),
    NodeSpec('mfi_sensors', 'halteres_node', 'mfi_sensors.halteres_node:HalteresNode',
             subscribes=(topics.PLANT_WINGBEAT,), answers=(topics.HALTERES,), seeded=True,
             params=(*HALTERES_PARAMS, EXPECTED_SUBSCRIBERS)),
    NodeSpec('mfi_sensors', 'mocap_node', 'mfi_sensors.mocap_node:MocapNode',
             subscribes=(topics.PLANT_WINGBEAT,), answers=(topics.MOCAP_WINGBEAT,), seeded=True,
             params=(*MOCAP_PARAMS, EXPECTED_SUBSCRIBERS)),
)
