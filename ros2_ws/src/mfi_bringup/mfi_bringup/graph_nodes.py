"""The node executables of mfi_bringup and their roles in a graph."""

from mfi_common import topics
from mfi_common.node_spec import NodeSpec
from mfi_common.param_spec import EXPECTED_SUBSCRIBERS

from .node_params import BAG_REPLAY_PARAMS, FLIGHT_DRIVER_PARAMS, RECORDER_PARAMS

NODES = (
    NodeSpec('mfi_bringup', 'recorder_node', 'mfi_bringup.recorder_node:RecorderNode',
             records=True, params=RECORDER_PARAMS),
    NodeSpec('mfi_bringup', 'bag_replay_node', 'mfi_bringup.bag_replay_node:BagReplayNode',
             subscribes=(topics.COMMAND,), owns_time=True, params=BAG_REPLAY_PARAMS),
    NodeSpec('mfi_bringup', 'flight_driver_node',
             'mfi_bringup.flight_driver_node:FlightDriverNode', subscribes=(topics.COMMAND,),
             params=(*FLIGHT_DRIVER_PARAMS, EXPECTED_SUBSCRIBERS)),
)
