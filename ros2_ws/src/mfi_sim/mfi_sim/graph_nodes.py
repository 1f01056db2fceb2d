"""The node executables of mfi_sim and their roles in a graph (read by mfi_bringup)."""

from mfi_common import topics
from mfi_common.node_spec import NodeSpec

NODES = (
    NodeSpec('mfi_sim', 'plant_node', 'mfi_sim.plant_node:PlantNode',
             subscribes=(topics.COMMAND,), owns_time=True, plant=True),
)
