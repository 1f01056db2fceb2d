"""The node executables of mfi_sim and their roles in a graph (read by mfi_bringup)."""

from mfi_common import topics
from mfi_common.node_spec import NodeSpec
from mfi_common.param_spec import EXPECTED_SUBSCRIBERS

from .node_params import PLANT_PARAMS

NODES = (
    NodeSpec('mfi_sim', 'plant_node', 'mfi_sim.plant_node:PlantNode',
             subscribes=(topics.COMMAND,), owns_time=True, plant=True,
             warm_up='mfi_sim.plant_node:warm_up',
             params=(*PLANT_PARAMS, EXPECTED_SUBSCRIBERS)),
)
