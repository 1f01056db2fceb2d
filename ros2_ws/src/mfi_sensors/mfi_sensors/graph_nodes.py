"""The node executables of mfi_sensors and their roles in a graph (read by mfi_bringup)."""

from mfi_common import topics
from mfi_common.node_spec import NodeSpec

NODES = (
    NodeSpec('mfi_sensors', 'ocelli_node', 'mfi_sensors.ocelli_node:OcelliNode',
             subscribes=(topics.PLANT_WINGBEAT,), seeded=True),
    NodeSpec('mfi_sensors', 'compass_node', 'mfi_sensors.compass_node:CompassNode',
             subscribes=(topics.PLANT_WINGBEAT,), seeded=True),
    NodeSpec('mfi_sensors', 'halteres_node', 'mfi_sensors.halteres_node:HalteresNode',
             subscribes=(topics.PLANT_WINGBEAT,), seeded=True),
)
