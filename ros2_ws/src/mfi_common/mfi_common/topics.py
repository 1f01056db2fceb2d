"""Topic and service names of the graph (relative, so namespaces and remaps work) and the message
type of each topic.

docs/interfaces.md is the contract; this module is its single definition in code (ROS-free).
"""

from collections.abc import Mapping

CLOCK = '/clock'  # rosgraph_msgs/Clock is global by ROS convention
READY = '/mfi/ready'
COMMAND = 'mfi/command'  # mfi_msgs/KinematicCommand, controller or excitation -> plant
PLANT_WINGBEAT = 'mfi/plant/wingbeat'  # mfi_msgs/PlantWingbeat, plant -> sensors
THORAX = 'mfi/plant/thorax'  # mfi_msgs/ThoraxWingbeat, plant -> recorder
TRUTH = 'mfi/truth/state'  # mfi_msgs/TruthState, plant -> recorder (never the controller)
TRUTH_POSE = 'mfi/truth/pose'  # geometry_msgs/PoseStamped
TRUTH_TWIST = 'mfi/truth/twist'  # geometry_msgs/TwistStamped (body rates in the body frame)
OCELLI = 'mfi/sensors/ocelli'  # mfi_msgs/OcelliReading
COMPASS = 'mfi/sensors/compass'  # mfi_msgs/CompassReading
HALTERES = 'mfi/sensors/halteres'  # mfi_msgs/HalteresReading
SETPOINT = 'mfi/setpoint'  # mfi_msgs/AttitudeSetpoint -> controller
POSITION_SETPOINT = 'mfi/position_setpoint'  # mfi_msgs/PositionSetpoint -> position controller
MOCAP_POSE = 'mfi/mocap/pose'  # geometry_msgs/PoseStamped, mocap (or a real arena) -> controller
MOCAP_TWIST = 'mfi/mocap/twist'  # geometry_msgs/TwistStamped, velocity estimate (fixed frame)
MOCAP_WINGBEAT = 'mfi/mocap/wingbeat'  # mfi_msgs/MocapWingbeat, one wingbeat's samples (lockstep)
#: mfi_msgs/AttitudeSetpoint, position controller -> recorder: the setpoint it gives its inner loop
POSITION_ATTITUDE_SETPOINT = 'mfi/position_control/attitude_setpoint'
RESET = 'mfi/plant/reset'  # mfi_msgs/srv/ResetPlant

SENSOR_TOPICS = (OCELLI, COMPASS, HALTERES)
#: Every topic published once per plant wingbeat in answer to it, which the time owner's
#: liveness watch can listen to (the sensors; the mocap's bundle when the graph has the mocap).
ANSWER_TOPICS = (*SENSOR_TOPICS, MOCAP_WINGBEAT)

#: Message type of every topic above (the names are relative; lookups strip '/').
TOPIC_TYPES: Mapping[str, str] = {
    CLOCK: 'rosgraph_msgs/msg/Clock',
    READY: 'mfi_msgs/msg/Heartbeat',
    COMMAND: 'mfi_msgs/msg/KinematicCommand',
    PLANT_WINGBEAT: 'mfi_msgs/msg/PlantWingbeat',
    THORAX: 'mfi_msgs/msg/ThoraxWingbeat',
    TRUTH: 'mfi_msgs/msg/TruthState',
    TRUTH_POSE: 'geometry_msgs/msg/PoseStamped',
    TRUTH_TWIST: 'geometry_msgs/msg/TwistStamped',
    OCELLI: 'mfi_msgs/msg/OcelliReading',
    COMPASS: 'mfi_msgs/msg/CompassReading',
    HALTERES: 'mfi_msgs/msg/HalteresReading',
    SETPOINT: 'mfi_msgs/msg/AttitudeSetpoint',
    POSITION_SETPOINT: 'mfi_msgs/msg/PositionSetpoint',
    MOCAP_POSE: 'geometry_msgs/msg/PoseStamped',
    MOCAP_TWIST: 'geometry_msgs/msg/TwistStamped',
    MOCAP_WINGBEAT: 'mfi_msgs/msg/MocapWingbeat',
    POSITION_ATTITUDE_SETPOINT: 'mfi_msgs/msg/AttitudeSetpoint',
}
