"""The node executables of mfi_bringup and their roles in a graph."""

from mfi_common import topics
from mfi_common.node_spec import NodeSpec

NODES = (
    NodeSpec('mfi_bringup', 'recorder_node', 'mfi_bringup.recorder_node:RecorderNode',
             records=True),
    NodeSpec('mfi_bringup', 'bag_replay_node', 'mfi_bringup.bag_replay_node:BagReplayNode',
             subscribes=(topics.COMMAND,), owns_time=True),
)
