"""Motion-capture node: the external pose tracking of an arena, from the plant's fine-step samples.

Per PlantWingbeat k it runs the core (mfi_sensors.mocap) and publishes every sample released in
wingbeat k on mfi/mocap/pose (PoseStamped, stamp = measurement time, fixed frame) and its velocity
estimate on mfi/mocap/twist (TwistStamped, linear = velocity in the fixed frame, angular zero: not
estimated; from the second sample of a flight on), then once mfi/mocap/wingbeat (MocapWingbeat k,
the bundle a lockstep controller waits on; published even when no sample was released).

Bad input: a malformed or non-finite plant message is rejected, counted (`rejected`) and logged
(at most once a second), never a crash; a message without position samples (the attitude-only
plant) is such a rejection too, counted also in `no_position`, so nothing is published for it.
A repeated plant message (the hello and liveness re-asks) gets the same bundle again, without a
new draw and without publishing its samples twice; a new wingbeat -1 (the pre-flight hold, also
after the plant's reset service) starts a new flight: the grid, buffer and estimator restart.
The subscription is raw (conversions.pose_samples_from_cdr reads the serialized fields, as the
sensor nodes do). Noise comes from the seed's fourth stream
(mfi_sensors.suite.sensor_generator(seed, 'mocap')).
"""

from __future__ import annotations

from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.node import Node

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_common.ros.barrier import ReadyReporter
from mfi_common.ros.params import ParameterError, declare_all
from mfi_common.ros.runner import main_for
from mfi_msgs.msg import MocapWingbeat, PlantWingbeat
from mfi_sensors.errors import SensorConfigError, SensorInputError
from mfi_sensors.mocap import Mocap, MocapConfig
from mfi_sensors.node_params import MOCAP_PARAMS
from mfi_sensors.suite import sensor_generator

#: Shortest interval between two rejection warnings [s, steady clock]: a plant without position
#: is rejected every wingbeat, and one line a second (with the count) says it.
REJECT_LOG_PERIOD_S = 1.0


class MocapNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('mocap', **kwargs)
        p = declare_all(self, MOCAP_PARAMS)
        try:
            config = MocapConfig(
                rate_hz=p['rate_hz'], latency_s=p['latency_s'],
                position_noise_m=p['position_noise_m'],
                orientation_noise_rad=p['orientation_noise_rad'],
                dropout_probability=p['dropout.probability'],
                dropout_burst=p['dropout.burst_length'],
                velocity_cutoff_hz=p['velocity_cutoff_hz'])
        except SensorConfigError as err:
            raise ParameterError(str(err)) from None
        self.seed = p['seed']
        self.core = Mocap(config, sensor_generator(self.seed, 'mocap'))
        self.rejected = 0
        self.no_position = 0
        self.published = 0  # bundles
        self.samples = 0  # poses
        self.dropped = 0
        self._last_key: tuple[int, int, bytes, bytes] | None = None
        self._last_out: MocapWingbeat | None = None
        self.pose_pub = self.create_publisher(PoseStamped, topics.MOCAP_POSE, qos.MOCAP_QOS)
        self.twist_pub = self.create_publisher(TwistStamped, topics.MOCAP_TWIST, qos.MOCAP_QOS)
        self.wingbeat_pub = self.create_publisher(MocapWingbeat, topics.MOCAP_WINGBEAT,
                                                  qos.WINGBEAT_QOS)
        self.sub = self.create_subscription(
            PlantWingbeat, topics.PLANT_WINGBEAT, self._on_wingbeat, qos.WINGBEAT_QOS, raw=True)
        # Minimum 0: a graph may read none of the three (no position controller, no recorder);
        # the expected_subscribers the launcher gives still hold the start until they match.
        self.ready = ReadyReporter(
            self, [(self.pose_pub, 0), (self.twist_pub, 0), (self.wingbeat_pub, 0)], [self.sub])
        self.get_logger().info(
            f'mocap: {config.rate_hz:g} Hz, latency {config.latency_s * 1e3:g} ms, noise '
            f'{config.position_noise_m * 1e3:g} mm / {config.orientation_noise_rad:g} rad, '
            f'lost fraction {config.lost_fraction:.3g}, velocity lag '
            f'{config.ramp_lag_s() * 1e3:.3g} ms and noise {config.velocity_noise_std():.3g} m/s')

    def _on_wingbeat(self, data: bytes) -> None:
        """One serialized PlantWingbeat (the raw subscription's bytes)."""
        try:
            s = conv.pose_samples_from_cdr(data)
        except conv.MessageError as err:
            self._reject(conv.wingbeat_index_from_cdr(data), err)
            return
        # Not the bytes themselves: a republished message may differ in its padding bytes.
        key = (s.index, s.end_ns, s.R.tobytes(), s.position.tobytes())
        if key == self._last_key:
            self.wingbeat_pub.publish(self._last_out)
            return
        try:
            if s.index < 0:  # the pre-flight hold: a new flight
                self.core.reset()
            r = self.core.step(s.start_ns, s.end_ns, s.t_s, s.position, s.R)
        except SensorInputError as err:
            self._reject(s.index, err)
            return
        for j, t_ns in enumerate(r.t_ns.tolist()):
            self.pose_pub.publish(conv.mocap_pose_msg(t_ns, r.position[j], r.R[j]))
            if r.velocity_valid[j]:
                self.twist_pub.publish(conv.mocap_twist_msg(t_ns, r.velocity[j]))
        out = conv.mocap_wingbeat_msg(s.index, s.end_ns, r.t_ns, r.position, r.R,
                                      r.last_velocity, r.last_valid, r.dropped)
        self.wingbeat_pub.publish(out)
        self.published += 1
        self.samples += len(r.t_ns)
        self.dropped += r.dropped
        self._last_key, self._last_out = key, out

    def destroy_node(self) -> None:
        self.get_logger().info(
            f'mocap: {self.published} wingbeats, {self.samples} samples released, '
            f'{self.dropped} dropped; {self.rejected} plant messages rejected '
            f'({self.no_position} without position)')
        super().destroy_node()

    def _reject(self, index: int | None, err: Exception) -> None:
        self.rejected += 1
        shown = '?' if index is None else index
        text = (f'rejected plant message {shown} ({self.rejected} so far, '
                f'{self.no_position + isinstance(err, conv.NoPositionError)} without position): '
                f'{err}')
        # Two call sites, two throttles: a plant without position is said apart from other faults.
        if isinstance(err, conv.NoPositionError):
            self.no_position += 1
            self.get_logger().warn(text, throttle_duration_sec=REJECT_LOG_PERIOD_S)
        else:
            self.get_logger().warn(text, throttle_duration_sec=REJECT_LOG_PERIOD_S)


def main(args: list[str] | None = None) -> int:
    return main_for(MocapNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
