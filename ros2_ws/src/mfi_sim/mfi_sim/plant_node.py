"""The plant node: owns sim time and flies the simulated MFI one wingbeat at a time.

Per wingbeat k it applies the KinematicCommand with wingbeat_index k, integrates the plant core
(mfi_sim.plant), then publishes the PlantWingbeat samples the sensors need, and then the rest:
/clock (end of wingbeat k), the ThoraxWingbeat inputs and wing angles, and the truth (TruthState,
pose, twist). In paced mode the rest waits until command k + 1 is in (the round trip first:
docs/interfaces.md, timing contract 7). When to fly which wingbeat (lockstep or paced, the
pre-flight hold, liveness) is mfi_sim.stepping's call.
See docs/interfaces.md for the whole contract.
"""

from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np
import rclpy
from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg

from mfi_common import command, latency, topics
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_common.ros.barrier import ReadyBarrier, steady_clock
from mfi_common.ros.params import ParameterError, declare_all
from mfi_common.ros.runner import main_for
from mfi_common.ros.sensor_watch import SensorWatch
from mfi_common.rotation import euler_from_matrix, matrix_from_euler
from mfi_msgs.msg import KinematicCommand, PlantWingbeat, ThoraxWingbeat, TruthState
from mfi_msgs.srv import ResetPlant
from mfi_sim import stepping
from mfi_sim.errors import PlantConfigError
from mfi_sim.kinematics import desired_angles, g_basis
from mfi_sim.node_params import PLANT_PARAMS, WIND_PARAMS
from mfi_sim.params import FlightParams, NumericsParams, PlantConfig, load_plant_config
from mfi_sim.plant import Plant, WingbeatResult
from mfi_sim.stepping import Stepper, SteppingConfig
from mfi_sim.trim import hover_orbit, hover_rate_offset

#: Exit status when the run ends because the graph went silent (liveness) or never became ready.
EXIT_LIVENESS = 3
#: How often the stepper's checks (barrier, hold retries, liveness) run [s, steady clock].
WATCH_PERIOD_S = 0.05
#: Bound on waiting for the last messages to be acknowledged before exiting [s].
FINAL_ACK_TIMEOUT_S = 5.0
#: The same at a stop [s]: the launcher stops the recorder last, so it is there; a subscriber
#: that is gone already must not hold the stop up (its target: 0.5 s in all, issue 12 item 2).
STOP_ACK_TIMEOUT_S = 0.2
#: The hover orbit's start rate per plant configuration: a few wingbeats simulated, once.
orbit_rate_offset = functools.cache(hover_rate_offset)
#: 6-DOF: the hover orbit's start rate and velocity (mfi_sim.trim.hover_orbit), once.
orbit_offsets = functools.cache(hover_orbit)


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
        self.initial_position = np.asarray(p['initial.position'], dtype=float)
        self.initial_velocity = np.asarray(p['initial.velocity'], dtype=float)
        self.wait_for = p['wait_for']
        self.watch_topics = tuple(dict.fromkeys(p['watch_topics']))
        self.liveness_timeout_s = p['liveness_timeout_s']
        self.startup_timeout_s = p['startup_timeout_s']
        self.publish_truth = p['publish_truth']
        self.publish_thorax = p['publish_thorax']

        config_file = p['plant_config']
        try:
            base = load_plant_config(config_file) if config_file else PlantConfig()
        except PlantConfigError as err:
            raise ParameterError(f"parameter 'plant_config': {err}") from err
        flight = flight_from_parameters(p, base.flight)
        if flight.dof == 'attitude' and np.any(self.initial_velocity != 0.0):
            raise ParameterError(
                f"parameter 'initial.velocity' = {self.initial_velocity.tolist()}: must be zero "
                "with dof 'attitude' (the CoM does not move); set dof to '6dof'")
        self.plant = Plant(replace(base, numerics=NumericsParams(steps_per_wingbeat=steps),
                                   flight=flight))
        # Load (or compile) the numba kernel now, not in the first wingbeat: one throwaway step.
        Plant(self.plant.config).step_wingbeat(command.KinematicCommand())
        # Eq. 11 targets at the sample phases 2 pi (i + 1) / n: the (cos, sin, g) basis is the
        # same every wingbeat, so only the per-wingbeat coefficients are computed in _fly.
        self._basis = g_basis(2.0 * np.pi * np.arange(1, steps + 1) / steps)
        self._sample_phase = np.arange(1, steps + 1) / steps  # sample times in wingbeat periods
        self.done_code: int | None = None
        self.steady = steady_clock()
        self.stepper: Stepper[command.KinematicCommand] = Stepper(SteppingConfig(
            self.watch_topics, topics.COMMAND, self.mode, self.num_wingbeats,
            p['num_flights'], self.liveness_timeout_s, self.startup_timeout_s), self._now(),
            command.KinematicCommand(frequency_hz=self.hold_frequency_hz))  # late, none came
        self.stats = self.stepper.stats  # counters, for the final log and the tests

        self.clock_pub = self.create_publisher(ClockMsg, topics.CLOCK, qos.CLOCK_QOS)
        self.wingbeat_pub = self.create_publisher(
            PlantWingbeat, topics.PLANT_WINGBEAT, qos.WINGBEAT_QOS)
        self.thorax_pub = self.create_publisher(ThoraxWingbeat, topics.THORAX, qos.WINGBEAT_QOS)
        self.truth_pub = self.create_publisher(TruthState, topics.TRUTH, qos.WINGBEAT_QOS)
        self.pose_pub = self.create_publisher(PoseStamped, topics.TRUTH_POSE, qos.VIEW_QOS)
        self.twist_pub = self.create_publisher(TwistStamped, topics.TRUTH_TWIST, qos.VIEW_QOS)
        self._truth_pubs = (self.truth_pub, self.pose_pub, self.twist_pub)
        self.create_subscription(
            KinematicCommand, topics.COMMAND, self._on_command, qos.WINGBEAT_QOS)
        self.watch = SensorWatch(self, self.stepper.reading, self.watch_topics)
        self._last_wingbeat_msg: PlantWingbeat | None = None  # what a repeat publishes
        # Paced: the outputs of the last wingbeat other than the sensors' input, held back until
        # its command is in (docs/interfaces.md, timing contract 7); lockstep: published at once.
        self._rest: functools.partial | None = None
        # One message per stream, filled in place every wingbeat (publish serializes at once):
        # building them was a sixth of the plant's Python time (docs/performance.md).
        self._wingbeat_out, self._thorax_out = PlantWingbeat(), ThoraxWingbeat()
        self._truth_out = (TruthState(), PoseStamped(), TwistStamped())
        self._clock_out = ClockMsg()
        self.create_service(ResetPlant, topics.RESET, self._on_reset)
        # Before the hold: the sensors' input needs a subscriber, the others what is expected.
        self.barrier = ReadyBarrier(self, self.wait_for, [(self.wingbeat_pub, 1)] + [
            (p, 0) for p, on in ((self.thorax_pub, self.publish_thorax),
                                 (self.truth_pub, self.publish_truth)) if on])
        self.end_ns = -round(conv.NS_PER_S / self.hold_frequency_hz)  # the first hold ends at 0
        self._reset_state(self.initial_euler, self.initial_omega, thorax=self.initial_thorax)
        self.create_timer(WATCH_PERIOD_S, self._tick, clock=self.steady)
        if self.mode == 'paced':
            period_s = 1.0 / (self.hold_frequency_hz * self.rtf)
            self.create_timer(period_s, lambda: self._do(self.stepper.pace()), clock=self.steady)
        self.get_logger().info(f'plant ready: mode={self.mode}, steps/wingbeat={steps}, '
                               f'num_wingbeats={self.num_wingbeats or "unbounded"}, waiting for '
                               f'{sorted(self.barrier.required) or "nobody"}')

    def _now(self) -> float:
        return self.steady.now().nanoseconds / conv.NS_PER_S

    def _reset_state(self, euler, omega, thorax: str) -> None:
        R0 = matrix_from_euler(*euler)
        start = np.asarray(omega, dtype=float)
        x0, v0 = self.initial_position, self.initial_velocity
        v_start = v0
        if thorax == 'steady':  # flapping already: start on the orbit with these mean rates
            if self.plant.config.flight.dof == '6dof':
                w_off, v_off = orbit_offsets(self.plant.config)
                start, v_start = start + w_off, v0 + v_off
            else:
                start = start + orbit_rate_offset(self.plant.config)
        self.plant.reset(R0=R0, omega0_rad_s=start, thorax=thorax, position_m=x0,
                         velocity_m_s=v_start)
        # Sim time never goes back: a reset's hold takes the wingbeat after the last one, so
        # every topic's stamps keep increasing across flights (the bags' flight boundary).
        self.end_ns += round(conv.NS_PER_S / self.hold_frequency_hz)
        om0, n = np.asarray(omega, dtype=float), self._sample_phase.size
        self.hold = (np.broadcast_to(R0, (n, 3, 3)).copy(), np.broadcast_to(om0, (n, 3)).copy(),
                     euler_from_matrix(R0), om0, np.broadcast_to(x0, (n, 3)).copy(),
                     np.broadcast_to(v0, (n, 3)).copy())  # the pre-flight hold's samples

    def _on_reset(self, request: ResetPlant.Request, response: ResetPlant.Response):
        av = request.angular_velocity
        euler, omega = (request.roll, request.pitch, request.yaw), (av.x, av.y, av.z)
        if not np.all(np.isfinite([*euler, *omega])):
            response.success, response.message = False, 'non-finite reset state'
            return response
        self._reset_state(euler, omega, self.initial_thorax if request.reset_thorax else 'keep')
        self._do(self.stepper.reset(self._now()))
        response.success, response.wingbeat_index = True, -1
        return response

    def _tick(self) -> None:
        waiting = () if self.stepper.started else tuple(self.barrier.missing())
        self._do(self.stepper.tick(self._now(), waiting, self.watch.matched))

    def _on_command(self, msg: KinematicCommand) -> None:
        try:
            cmd = conv.command_from_msg(msg)
        except conv.MessageError as err:
            self.stepper.rejected()
            self.get_logger().warn(f'rejected command ({self.stats["rejected"]} so far): {err}')
            return
        self._do(self.stepper.command(cmd.index, cmd, self._now()))
        if self._rest is not None and cmd.index > self._rest.args[0]:
            self._flush_rest()  # paced: command k + 1 is in, the rest of wingbeat k goes out

    def _do(self, decisions: list) -> None:
        for d in decisions:
            match d:
                case stepping.Fly():
                    self._fly(d.index, d.command)
                case stepping.PublishHold():  # wingbeat -1: the initial state held still
                    f = self.hold_frequency_hz
                    self._samples(-1, f, self.end_ns / conv.NS_PER_S - 1 / f, *self.hold)
                    if not d.retry:
                        self.get_logger().info('published the pre-flight hold (wingbeat -1)')
                case stepping.Republish():
                    self.wingbeat_pub.publish(self._last_wingbeat_msg)
                case stepping.Watch():
                    self.watch.set(d.on)
                case stepping.Dropped():
                    self.get_logger().warn(str(d))
                case stepping.Finish():
                    self._finish(d.wingbeats)
                case stepping.Silent():
                    self._fail(f'{d} (published by {self.watch.publishers(d.topics)})')
                case stepping.NotReady() | stepping.NoReset():
                    self._fail(str(d))
                case stepping.FlightDone():  # wait for the reset of the next flight
                    self.get_logger().debug(f'flight {d.flight} done ({d.wingbeats} wingbeats)')

    def _fail(self, reason: str) -> None:
        self.get_logger().error(reason)
        self.done_code = EXIT_LIVENESS

    def _fly(self, k: int, cmd: command.KinematicCommand) -> None:
        """Wingbeat k with cmd's parameters (in paced mode it may be meant for an earlier one)."""
        self._flush_rest()  # a late command: before the core moves on
        wb = self.plant.step_wingbeat(cmd)  # the core flies what it is given; k is the index
        # The loop moved now, before publishing: a publish that blocks (a stopped subscriber's
        # shared-memory port) must count as silence, not shorten the liveness window.
        flown_s = self._now()
        start_s = self.end_ns / conv.NS_PER_S
        self.end_ns += round(conv.NS_PER_S / cmd.frequency_hz)
        t_s = self._samples(k, cmd.frequency_hz, start_s, wb.R, wb.omega_rad_s,
                            wb.mean_euler_rad, wb.mean_omega_rad_s, wb.position_m,
                            wb.velocity_m_s)
        self.stepper.published(k, flown_s)
        if k == 0:
            self.get_logger().info('flying: command 0 answered the hold (the loop is closed)')
        if self.mode == 'paced':  # held back until command k + 1 is in (_on_command)
            self._rest = functools.partial(self._publish_rest, k, self.end_ns, t_s, wb, cmd)
        else:
            self._publish_rest(k, self.end_ns, t_s, wb, cmd)

    def _publish_rest(self, k: int, end_ns: int, t_s: np.ndarray, wb: WingbeatResult,
                      cmd: command.KinematicCommand) -> None:
        """Wingbeat k's outputs after the sensors' input: /clock, thorax, truth."""
        conv.set_time(self._clock_out.clock, end_ns)
        self.clock_pub.publish(self._clock_out)
        if self.publish_thorax:
            self.thorax_pub.publish(conv.thorax_msg(
                k, end_ns, t_s, wb.thorax_input_uNm, wb.wing_angle_rad, self._desired(cmd),
                out=self._thorax_out))
        if self.publish_truth:
            msgs = conv.truth_msgs(
                k, end_ns, np.concatenate([wb.mean_euler_rad, wb.mean_omega_rad_s]), wb.R[-1],
                euler_from_matrix(wb.R[-1]), wb.omega_rad_s[-1], wb.mean_torque_body_Nm,
                wb.mean_force_body_N, wb.position_m[-1], wb.velocity_m_s[-1],
                wb.mean_position_m, wb.mean_velocity_m_s, out=self._truth_out)
            for pub, msg in zip(self._truth_pubs, msgs, strict=True):
                pub.publish(msg)

    def _flush_rest(self) -> None:
        """Publish the last wingbeat's held-back outputs, if any (once)."""
        rest, self._rest = self._rest, None
        if rest is not None:
            rest()

    def close(self) -> None:
        """At the teardown (mfi_common.ros.runner): a paced run stopped before the last command
        came still publishes that wingbeat's held-back outputs, and waits (bounded) for them to
        be acknowledged, as at the end of a run."""
        if self._rest is None:
            return
        self._flush_rest()
        for pub in (self.clock_pub, self.thorax_pub, self.truth_pub):
            pub.wait_for_all_acked(rclpy.duration.Duration(seconds=STOP_ACK_TIMEOUT_S))

    def _desired(self, cmd: command.KinematicCommand) -> np.ndarray:
        """Eq. 11 target angles at the samples (n, wing, (phi, varphi)) [rad]."""
        k = self.plant.config.kinematics
        return desired_angles(self._basis, cmd.params, k.stroke_amplitude_rad,
                              k.rotation_amplitude_rad)

    def _samples(self, k: int, f: float, start_s: float, R, omega, mean_euler, mean_omega,
                 position, velocity):
        """Publish PlantWingbeat k (the sensors' input), after what is still held back of the
        wingbeat before (every topic in order), and for the hold (k = -1) /clock; the sample
        times [s]."""
        self._flush_rest()
        t_s = start_s + self._sample_phase / f
        self._last_wingbeat_msg = conv.plant_wingbeat_msg(
            k, self.end_ns, f, start_s, t_s, R, omega, mean_euler, mean_omega, position,
            velocity, out=self._wingbeat_out)
        self.wingbeat_pub.publish(self._last_wingbeat_msg)
        if k < 0:  # a flown wingbeat's /clock goes with the rest of its outputs (_publish_rest)
            conv.set_time(self._clock_out.clock, self.end_ns)
            self.clock_pub.publish(self._clock_out)
        return t_s

    def _finish(self, wingbeats: int) -> None:
        self._flush_rest()
        for pub in (self.wingbeat_pub, self.thorax_pub, self.truth_pub):
            pub.wait_for_all_acked(rclpy.duration.Duration(seconds=FINAL_ACK_TIMEOUT_S))
        self.get_logger().info(f'flew {wingbeats} wingbeats; {self.stats}')
        if (speed := self.stepper.speed()) is not None:  # scripts/bench_graph.py reads this
            self.get_logger().info(f'speed: {speed[0]:.1f} wingbeats/s from wingbeat 0, '
                                   f'{speed[1]:.1f} wingbeats/s steady (second half)')
        if (lat := self.stepper.latency()) is not None:  # paced; bench_graph reads this too
            self.get_logger().info(latency.line(lat, self.stats['late']))
        self.done_code = 0


def flight_from_parameters(p: dict, base: FlightParams) -> FlightParams:
    """The plant's flight section: dof and wind from the node parameters, the rest (gravity,
    blade strips) from the plant_config file, which must not set dof or wind otherwise."""
    values = {'dof': p['dof'], **{f: _tuple(p[name]) for name, f in WIND_PARAMS.items()}}
    default = FlightParams()
    for name, field in (('dof', 'dof'), *WIND_PARAMS.items()):
        mine = getattr(base, field)
        if mine != getattr(default, field) and mine != values[field]:
            raise ParameterError(
                f"parameter 'plant_config': flight.{field} = {mine!r} conflicts with the node "
                f"parameter '{name}' = {values[field]!r}; set it through '{name}'")
    try:
        return replace(base, **values)
    except PlantConfigError as err:
        raise ParameterError(f'parameters dof/wind.*: {err}') from err


def _tuple(v):
    return tuple(float(x) for x in v) if isinstance(v, list | tuple) else v


def warm_up() -> None:
    """Load the numba kernel from its cache (one throwaway wingbeat of the default plant, the
    argument types of every plant's): the zygote runs it once for every plant it forks
    (NodeSpec.warm_up), which then finds the kernel loaded at its own throwaway step."""
    Plant(PlantConfig()).step_wingbeat(command.KinematicCommand())


def main(args: list[str] | None = None) -> int:
    return main_for(PlantNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
