"""The plant node: owns sim time and flies the simulated MFI one wingbeat at a time.

Per wingbeat k it applies the KinematicCommand with wingbeat_index k, integrates the plant core
(mfi_sim.plant: SO(3) dynamics, thorax, Eq. 11 kinematics, blade-element aerodynamics) at its fine
step, then publishes /clock (end of wingbeat k), the PlantWingbeat samples the sensors need, the
ThoraxWingbeat inputs and wing angles, and the truth (TruthState, PoseStamped, TwistStamped).

Time modes (parameter `mode`):
- lockstep (default): wingbeat k starts only when command k has arrived; nothing is dropped and the
  run goes as fast as the graph allows. A silent graph ends the run after `liveness_timeout_s` with
  an error naming the silent topic(s).
- paced: one wingbeat every T / real_time_factor of wall time with the latest command, as hardware
  would; a command that has not arrived in time is counted as late and never waited for. Pacing
  starts once command 0 has answered the pre-flight hold (the loop is closed).

Before wingbeat 0 the node waits (start-up barrier) for every node in `wait_for` to report ready,
then publishes the pre-flight hold (wingbeat -1: the initial state held still), whose readings
yield command 0. See docs/interfaces.md for the whole contract.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg

from mfi_common import command, topics
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_common.ros.barrier import (
    ReadyBarrier,
    declare_expected_subscribers,
    steady_clock,
    subscribers_needed,
)
from mfi_common.ros.params import ParameterError, declare_all
from mfi_common.ros.runner import main_for
from mfi_common.rotation import euler_from_matrix, matrix_from_euler
from mfi_msgs.msg import (
    CompassReading,
    HalteresReading,
    KinematicCommand,
    OcelliReading,
    PlantWingbeat,
    ThoraxWingbeat,
    TruthState,
)
from mfi_msgs.srv import ResetPlant
from mfi_sim.errors import PlantConfigError
from mfi_sim.kinematics import desired_angles, g_basis
from mfi_sim.node_params import PLANT_PARAMS
from mfi_sim.params import NumericsParams, PlantConfig, load_plant_config
from mfi_sim.plant import Plant
from mfi_sim.trim import hover_rate_offset

#: Exit status when the run ends because the graph went silent (liveness) or never became ready.
EXIT_LIVENESS = 3
#: How often the liveness and barrier checks run [s, steady clock].
WATCH_PERIOD_S = 0.05
#: Share of the liveness timeout after which the plant starts watching the sensor topics.
WATCH_START_FRACTION = 0.25
#: Re-publish the pre-flight hold this often until command 0 arrives (hello round trip) [s, wall].
HOLD_RETRY_S = 0.5
#: Bound on waiting for the last messages to be acknowledged before exiting [s].
FINAL_ACK_TIMEOUT_S = 5.0
SENSOR_TYPES = {
    topics.OCELLI: OcelliReading,
    topics.COMPASS: CompassReading,
    topics.HALTERES: HalteresReading,
}


class PlantNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__('plant', **kwargs)
        p = declare_all(self, PLANT_PARAMS)
        self.mode = p['mode']
        self.rtf = p['real_time_factor']
        self.num_wingbeats = p['num_wingbeats']
        steps = p['steps_per_wingbeat']
        self.hold_frequency_hz = p['frequency_hz']
        self.initial_euler = [p[f'initial.{axis}'] for axis in ('roll', 'pitch', 'yaw')]
        self.initial_omega = p['initial.angular_velocity']
        self.initial_thorax = p['initial.thorax']
        self.wait_for = p['wait_for']
        self.liveness_timeout_s = p['liveness_timeout_s']
        self.startup_timeout_s = p['startup_timeout_s']
        self.publish_truth = p['publish_truth']
        self.publish_thorax = p['publish_thorax']

        config_file = p['plant_config']
        try:
            base = load_plant_config(config_file) if config_file else PlantConfig()
        except PlantConfigError as err:
            raise ParameterError(f"parameter 'plant_config': {err}") from err
        self.plant = Plant(replace(base, numerics=NumericsParams(steps_per_wingbeat=steps)))
        # Load (or compile) the numba kernel now, not in the first wingbeat: one throwaway step.
        Plant(self.plant.config).step_wingbeat(command.KinematicCommand())
        # Eq. 11 targets at the sample phases 2 pi (i + 1) / n: the (cos, sin, g) basis is the
        # same every wingbeat, so only the per-wingbeat coefficients are computed in _fly.
        self._basis = g_basis(2.0 * np.pi * np.arange(1, steps + 1) / steps)
        self._sample_phase = np.arange(1, steps + 1) / steps  # sample times in wingbeat periods
        self.done_code: int | None = None
        self.stats = {'commands': 0, 'rejected': 0, 'out_of_order': 0, 'late': 0,
                      'hold_retries': 0}

        self.clock_pub = self.create_publisher(ClockMsg, topics.CLOCK, qos.CLOCK_QOS)
        self.wingbeat_pub = self.create_publisher(
            PlantWingbeat, topics.PLANT_WINGBEAT, qos.WINGBEAT_QOS
        )
        self.thorax_pub = self.create_publisher(ThoraxWingbeat, topics.THORAX, qos.WINGBEAT_QOS)
        self.truth_pub = self.create_publisher(TruthState, topics.TRUTH, qos.WINGBEAT_QOS)
        self.pose_pub = self.create_publisher(PoseStamped, topics.TRUTH_POSE, qos.VIEW_QOS)
        self.twist_pub = self.create_publisher(TwistStamped, topics.TRUTH_TWIST, qos.VIEW_QOS)
        self.create_subscription(
            KinematicCommand, topics.COMMAND, self._on_command, qos.WINGBEAT_QOS
        )
        # Liveness watch, made only when a command is late (three subscriptions fewer on the
        # per-wingbeat path): the latest wingbeat index each sensor reported, to name a silent one.
        self.upstream: dict[str, int] = {}
        self._watch_subs: list = []
        self._watch_asked = False
        self._last_wingbeat_msg: PlantWingbeat | None = None
        self.create_service(ResetPlant, topics.RESET, self._on_reset)
        self.barrier = ReadyBarrier(self, self.wait_for)
        self.expected_subscribers = declare_expected_subscribers(self)
        self.steady = steady_clock()

        self.pending: dict[int, command.KinematicCommand] = {}
        self._rate_offset: np.ndarray | None = None
        self.last_command: command.KinematicCommand | None = None
        self.started = False
        self._reset_state(self.initial_euler, self.initial_omega, thorax=self.initial_thorax)
        self.t_start_wall = self.steady.now()
        self.create_timer(WATCH_PERIOD_S, self._watch, clock=self.steady)
        if self.mode == 'paced':
            period_s = 1.0 / (self.hold_frequency_hz * self.rtf)
            self.create_timer(period_s, self._paced_tick, clock=self.steady)
        self.get_logger().info(
            f'plant ready: mode={self.mode}, steps/wingbeat={steps}, '
            f'num_wingbeats={self.num_wingbeats or "unbounded"}, waiting for '
            f'{sorted(self.barrier.required) or "nobody"}'
        )

    # --- state ----------------------------------------------------------------------------

    def _reset_state(self, euler, omega, thorax: str) -> None:
        R0 = matrix_from_euler(*euler)
        start = np.asarray(omega, dtype=float)
        if thorax == 'steady':  # flapping already: start on the orbit with this mean rate
            if self._rate_offset is None:
                self._rate_offset = hover_rate_offset(self.plant.config)
            start = start + self._rate_offset
        self.plant.reset(R0=R0, omega0_rad_s=start, thorax=thorax)
        self.index = -1  # the next wingbeat to publish is the hold
        self.end_ns = 0
        self.expected = 0
        self.hold = (R0, np.asarray(omega, dtype=float))
        # Wall-clock marks [ns, steady] at wingbeat 0 and halfway, for the speed log at the end
        # (the second half is steady state: no start-up, discovery or JIT).
        half = self.num_wingbeats // 2
        self._marks: dict[int, int | None] = {0: None, half: None}
        self.pending.clear()

    def _on_reset(self, request: ResetPlant.Request, response: ResetPlant.Response):
        euler = (request.roll, request.pitch, request.yaw)
        av = request.angular_velocity
        omega = (av.x, av.y, av.z)
        if not np.all(np.isfinite([*euler, *omega])):
            response.success, response.message = False, 'non-finite reset state'
            return response
        self._reset_state(euler, omega, self.initial_thorax if request.reset_thorax else 'keep')
        if self.started:
            self._publish_hold()
        response.success, response.wingbeat_index = True, -1
        return response

    # --- start-up and liveness ------------------------------------------------------------

    def _outputs_matched(self) -> bool:
        pubs = [self.wingbeat_pub]
        if self.publish_thorax:
            pubs.append(self.thorax_pub)
        if self.publish_truth:
            pubs.append(self.truth_pub)
        # The sensors' input needs at least one subscriber; the others only what is expected.
        return all(p.get_subscription_count()
                   >= subscribers_needed(self, p, self.expected_subscribers, 1 if i == 0 else 0)
                   for i, p in enumerate(pubs))

    def _watch(self) -> None:
        now = self.steady.now()
        if not self.started:
            if self.barrier.passed and self._outputs_matched():
                self.started = True
                self.last_progress = now
                self._publish_hold()
            elif (now - self.t_start_wall).nanoseconds * 1e-9 > self.startup_timeout_s:
                self._fail(
                    EXIT_LIVENESS,
                    'graph not ready after '
                    f'{self.startup_timeout_s:g} s; not ready: {self.barrier.missing()}'
                    f'; {topics.PLANT_WINGBEAT} subscribers: '
                    f'{self.wingbeat_pub.get_subscription_count()}',
                )
            return
        if self.done_code is not None:
            return
        if self.expected == 0 and (
                now - self.hold_published_at).nanoseconds * 1e-9 > HOLD_RETRY_S:
            self.stats['hold_retries'] += 1
            self._publish_hold(retry=True)
        if self.mode != 'lockstep':
            return
        silent_s = (now - self.last_progress).nanoseconds * 1e-9
        if silent_s > WATCH_START_FRACTION * self.liveness_timeout_s:
            self._watch_upstream()
        if silent_s > self.liveness_timeout_s:
            last = self.expected - 1  # the wingbeat whose readings should have come back
            silent = [t for t in SENSOR_TYPES if self.upstream.get(t, -2) < last]
            names = silent or [topics.COMMAND]
            self._fail(
                EXIT_LIVENESS,
                f'no {topics.COMMAND} for wingbeat {self.expected} within '
                f'{self.liveness_timeout_s:g} s; silent topic(s): {", ".join(names)}',
            )

    def _watch_upstream(self) -> None:
        """A command is late: subscribe to the sensors, then (once matched) publish the last
        wingbeat again. Live sensors answer a repeat from their cache, so the one that stays
        silent can be named; a reply that was merely lost also gets the run going again."""
        if not self._watch_subs:
            for name, cls in SENSOR_TYPES.items():
                self._watch_subs.append(self.create_subscription(
                    cls, name,
                    lambda msg, name=name: self.upstream.__setitem__(
                        name, max(self.upstream.get(name, -2), int(msg.wingbeat_index))),
                    qos.WINGBEAT_QOS))
            return
        if not self._watch_asked and all(
                sub.get_publisher_count() > 0 for sub in self._watch_subs):
            self._watch_asked = True
            if self._last_wingbeat_msg is not None:
                self.wingbeat_pub.publish(self._last_wingbeat_msg)

    def _end_watch(self) -> None:
        for sub in self._watch_subs:
            self.destroy_subscription(sub)
        self._watch_subs.clear()
        self._watch_asked = False
        self.upstream.clear()

    def _fail(self, code: int, reason: str) -> None:
        self.get_logger().error(reason)
        self.done_code = code

    # --- commands -------------------------------------------------------------------------

    def _on_command(self, msg: KinematicCommand) -> None:
        try:
            cmd = conv.command_from_msg(msg)
        except conv.MessageError as err:
            self.stats['rejected'] += 1
            self.get_logger().warn(f'rejected command ({self.stats["rejected"]} so far): {err}')
            return
        self.stats['commands'] += 1
        if self.mode == 'paced':
            self.pending[cmd.index] = cmd
            return
        if not self.started or cmd.index != self.expected:
            if cmd.index < self.expected:  # a repeated answer to a repeated wingbeat: harmless
                return
            self.stats['out_of_order'] += 1
            self.get_logger().warn(
                f'dropped command for wingbeat {cmd.index}; expecting {self.expected}'
            )
            return
        if self.num_wingbeats and cmd.index >= self.num_wingbeats:
            # The controller has answered the last wingbeat's readings: every message of the
            # flight is out, and the run ends the same way in one process or many.
            self._finish()
            return
        self._fly(cmd)

    def _paced_tick(self) -> None:
        if not self.started or self.done_code is not None:
            return
        if self.expected == 0 and 0 not in self.pending:
            return  # the clock starts with the loop closed: command 0 answered the hold
        cmd = self.pending.pop(self.expected, None)
        if cmd is None:
            # Late: fly the latest command received (as hardware holds its last input), which
            # may be one meant for an earlier wingbeat, else the last one flown.
            self.stats['late'] += 1
            older = [k for k in self.pending if k < self.expected]
            prev = self.pending[max(older)] if older else self.last_command
            params = prev.params if prev else (0.0, 0.0, 0.0)
            freq = prev.frequency_hz if prev else self.hold_frequency_hz
            cmd = command.KinematicCommand(*params, freq, index=self.expected)
        for k in [k for k in self.pending if k < self.expected]:
            del self.pending[k]
        self._fly(cmd)

    # --- flying and publishing ------------------------------------------------------------

    def _fly(self, cmd: command.KinematicCommand) -> None:
        wb = self.plant.step_wingbeat(cmd)
        start_ns = self.end_ns
        self.end_ns = start_ns + round(conv.NS_PER_S / cmd.frequency_hz)
        self.index = cmd.index
        self.expected = cmd.index + 1
        self.last_command = cmd
        self.last_progress = self.steady.now()
        if self._watch_subs:
            self._end_watch()
        if cmd.index in self._marks:
            self._marks[cmd.index] = self.last_progress.nanoseconds
        start_s = start_ns / conv.NS_PER_S
        t_s = start_s + self._sample_phase / cmd.frequency_hz
        # The sensors' input first: it is on the critical path of the lockstep loop.
        self._last_wingbeat_msg = conv.plant_wingbeat_msg(
            cmd.index, self.end_ns, cmd.frequency_hz, start_s, t_s, wb.R, wb.omega_rad_s,
            wb.mean_euler_rad, wb.mean_omega_rad_s)
        self.wingbeat_pub.publish(self._last_wingbeat_msg)
        self._publish_clock()
        if self.publish_thorax:
            self.thorax_pub.publish(
                conv.thorax_msg(
                    cmd.index, self.end_ns, t_s, wb.thorax_input_uNm, wb.wing_angle_rad,
                    self._desired(cmd),
                )
            )
        if self.publish_truth:
            mean_state = np.concatenate([wb.mean_euler_rad, wb.mean_omega_rad_s])
            truth, pose, twist = conv.truth_msgs(
                cmd.index,
                self.end_ns,
                mean_state,
                wb.R[-1],
                euler_from_matrix(wb.R[-1]),
                wb.omega_rad_s[-1],
                wb.mean_torque_body_Nm,
                wb.mean_force_body_N,
            )
            self.truth_pub.publish(truth)
            self.pose_pub.publish(pose)
            self.twist_pub.publish(twist)
        if self.num_wingbeats and self.expected >= self.num_wingbeats and self.mode == 'paced':
            self._finish()  # paced never waits for a command

    def _desired(self, cmd: command.KinematicCommand) -> np.ndarray:
        """Eq. 11 target angles at the samples (n, wing, (phi, varphi)) [rad]."""
        k = self.plant.config.kinematics
        return desired_angles(self._basis, cmd.params, k.stroke_amplitude_rad,
                              k.rotation_amplitude_rad)

    def _publish_clock(self) -> None:
        self.clock_pub.publish(ClockMsg(clock=conv.time_msg(self.end_ns)))

    def _publish_hold(self, retry: bool = False) -> None:
        """Wingbeat -1: the initial state held still over one wingbeat."""
        R0, om0 = self.hold
        n = self.plant.config.numerics.steps_per_wingbeat
        T = 1.0 / self.hold_frequency_hz
        t_s = -T + T * np.arange(1, n + 1) / n
        self._publish_clock()
        self.wingbeat_pub.publish(
            conv.plant_wingbeat_msg(
                -1,
                0,
                self.hold_frequency_hz,
                -T,
                t_s,
                np.broadcast_to(R0, (n, 3, 3)).copy(),
                np.broadcast_to(om0, (n, 3)).copy(),
                euler_from_matrix(R0),
                om0,
            )
        )
        self.hold_published_at = self.steady.now()
        if not retry:
            self.last_progress = self.hold_published_at
            self.get_logger().info('published the pre-flight hold (wingbeat -1)')

    def _finish(self) -> None:
        for pub in (self.wingbeat_pub, self.thorax_pub, self.truth_pub):
            pub.wait_for_all_acked(rclpy.duration.Duration(seconds=FINAL_ACK_TIMEOUT_S))
        self.get_logger().info(f'flew {self.expected} wingbeats; {self.stats}')
        self._log_speed()
        self.done_code = 0

    def _log_speed(self) -> None:
        """Log the lockstep speed: wingbeats per wall second over the whole flight and over its
        second half (steady state; scripts/bench_graph.py reads this line)."""
        end_ns = self.last_progress.nanoseconds
        half = self.num_wingbeats // 2
        t0, th = self._marks.get(0), self._marks.get(half)
        if t0 is None or th is None or end_ns <= th:
            return
        whole = (self.expected - 1) / ((end_ns - t0) / conv.NS_PER_S)
        steady = (self.expected - 1 - half) / ((end_ns - th) / conv.NS_PER_S)
        self.get_logger().info(f'speed: {whole:.1f} wingbeats/s from wingbeat 0, '
                               f'{steady:.1f} wingbeats/s steady (second half)')


def main(args: list[str] | None = None) -> int:
    return main_for(PlantNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
