"""QoS profiles of the graph, chosen per stream and named once (docs/interfaces.md lists them).

Measured on these wheels (shared/reference/ros_toolchain_notes.md): reliable keep-last drops
messages under bursts, keep-all loses nothing; lockstep keeps one message in flight per topic
anyway.
"""

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

#: Per-wingbeat data (plant output, sensor readings, commands, truth): nothing may be lost in
#: lockstep and the recorder must see every message, so reliable and keep-all.
WINGBEAT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

#: /clock: the plant publishes one message per wingbeat. Subscribers choose the latest only
#: (rclpy's time source reads best effort, depth 1), but the writer keeps every sample until each
#: reliable reader (the recorder) has it: with a depth-1 writer a recorder that lagged by one
#: wingbeat under load lost clocks from the bag.
CLOCK_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

#: Setpoints: rare; a controller that starts late must still get the last one (latched).
SETPOINT_QOS = QoSProfile(
    depth=1,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

#: Start-up barrier (/mfi/ready): every node's readiness, latched for late joiners. The topic has
#: no key, so a reader's history is shared by all writers: the depth must hold a burst of reports
#: from every node at once, or a report is overwritten before it is read.
READY_QOS = QoSProfile(
    depth=100,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)

#: Standard geometry_msgs views of the truth, for external tools (which read as they like); the
#: writer keeps every sample for reliable readers, so the bag misses none (as CLOCK_QOS).
VIEW_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

#: Motion-capture samples (mfi/mocap/pose, mfi/mocap/twist), from the mocap node: reliable and
#: keep-all, so the recorder and a lockstep reader see every sample (as VIEW_QOS). A hardware
#: driver (Vicon/OptiTrack bridge) may offer best effort instead; readers that only need the
#: latest pose subscribe with MOCAP_LATEST_QOS, which matches either.
MOCAP_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_ALL,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

#: Reader side of the pose stream for a controller in paced or hardware mode: the latest sample
#: only (an older one is stale once a newer one arrived), best effort so that it matches a
#: reliable (mocap node) and a best-effort (hardware driver) publisher alike.
MOCAP_LATEST_QOS = QoSProfile(
    depth=1,
    history=HistoryPolicy.KEEP_LAST,
    reliability=ReliabilityPolicy.BEST_EFFORT,
    durability=DurabilityPolicy.VOLATILE,
)
