"""Position controller node: the cascade of mfi_control.position (outer LQR on the identified
translational model around the attitude LQR) closing the loop on the motion capture.

Per wingbeat k it takes the three sensor readings of wingbeat k and the motion-capture samples
released in wingbeat k, and publishes the KinematicCommand of wingbeat k + 1 (with its frequency:
the lift input) on mfi/command and, for the record, the attitude setpoint it gave its inner loop
on mfi/position_control/attitude_setpoint. ``sync: lockstep`` waits for wingbeat k's
MocapWingbeat bundle (mfi/mocap/wingbeat) as the sync point; ``sync: latest`` fuses every pose of
mfi/mocap/pose as it arrives and acts on the readings alone (paced mode, or a real arena's
tracker in place of mocap_node). The reference is the trajectory of the ``trajectory.*``
parameters (sim time), replaced from the first valid mfi/position_setpoint message on. A
malformed or non-finite reading, bundle, pose or setpoint is rejected, logged and counted.

The model file must hold an attitude model identified near the hover frequency (within
``attitude_frequency_rtol``) and, normally, a translational model; without one the nominal
first-principles map is flown (logged), which is how the first translational identification
campaign runs.
"""

from __future__ import annotations

import os

import numpy as np
from geometry_msgs.msg import PoseStamped

from mfi_common import topics
from mfi_common.ros import conversions as conv
from mfi_common.ros import qos
from mfi_common.ros.runner import main_for
from mfi_common.timing import NS_PER_S
from mfi_control.command_source import CommandSource
from mfi_control.controller_node import default_model_path
from mfi_control.errors import MfiControlError
from mfi_control.lqr import ControllerConfig, LqrController
from mfi_control.model_file import load_model
from mfi_control.node_params import POSITION_CONTROLLER_PARAMS, outer_config_from, trajectory_from
from mfi_control.position import PositionController, PositionFilter
from mfi_control.position_model import nominal_model
from mfi_control.sensor_sync import MAX_PENDING_WINGBEATS, Readings
from mfi_msgs.msg import AttitudeSetpoint, MocapWingbeat, PositionSetpoint

#: The shipped model for position control (config/): attitude at hover + translational.
HOVER_MODEL = 'hover_model.yaml'


class PositionControllerNode(CommandSource):
    params = POSITION_CONTROLLER_PARAMS

    def __init__(self, **kwargs) -> None:
        super().__init__('position_controller', **kwargs)
        p = self.p
        path = p['model_file'] or os.path.join(os.path.dirname(default_model_path()), HOVER_MODEL)
        model = load_model(path)
        log = self.get_logger()
        translational = model.translational
        if translational is None:
            translational = nominal_model()
            log.warn(f'{path} has no translational model: flying the nominal map (hover '
                     f'{translational.hover_frequency_hz:.2f} Hz)')
        f_att = 1.0 / model.wingbeat_period_s
        attitude, _ = LqrController.from_model(model, np.diag(p['q_diag']), np.diag(p['r_diag']),
                                               ControllerConfig(frequency_hz=f_att))
        try:
            self.controller = PositionController(translational, model, attitude,
                                                 trajectory_from(p), outer_config_from(p))
        except MfiControlError as err:  # the one line the user sees (exit 2)
            raise type(err)(f'{path}: {err}') from err
        self.filter = PositionFilter(p['filter.position_noise_m'], p['filter.accel_noise_m_s2'])
        self.lockstep = p['sync'] == 'lockstep'
        self.hover_hz = translational.hover_frequency_hz
        self._flown_hz: dict[int, float] = {}
        self._readings: dict[int, tuple] = {}
        self._bundles: dict[int, object] = {}
        self.rejected_mocap = 0
        self.rejected_setpoints = 0
        self.sp_pub = self.create_publisher(AttitudeSetpoint, topics.POSITION_ATTITUDE_SETPOINT,
                                            qos.WINGBEAT_QOS)
        if self.lockstep:
            mocap = self.create_subscription(MocapWingbeat, topics.MOCAP_WINGBEAT,
                                             self._on_bundle, qos.WINGBEAT_QOS)
        else:
            mocap = self.create_subscription(PoseStamped, topics.MOCAP_POSE, self._on_pose,
                                             qos.MOCAP_LATEST_QOS)
        self.ready.watch([self.sp_pub], [mocap])
        self.create_subscription(PositionSetpoint, topics.POSITION_SETPOINT, self._on_setpoint,
                                 qos.SETPOINT_QOS)
        np.set_printoptions(precision=4, suppress=True)
        log.info(f'model {path}; hover {self.hover_hz:.3f} Hz, attitude model at {f_att:.3f} Hz; '
                 f'outer gain K =\n{self.controller.K}\ncascade poles |z| max '
                 f'{np.max(np.abs(self.controller.design.poles)):.4f}; sync {p["sync"]}')

    # --- inputs -----------------------------------------------------------------------------
    def _on_measurement(self, index: int, end_ns: int, y: np.ndarray,
                        readings: Readings) -> None:
        if not self.lockstep:
            self._act(index, end_ns, y, readings)
            return
        self._readings[index] = (end_ns, y, readings)
        self._try(index)

    def _on_bundle(self, msg: MocapWingbeat) -> None:
        try:
            samples = conv.mocap_samples_from_msg(msg)
        except conv.MessageError as err:
            self._reject_mocap(f'bundle of wingbeat {msg.wingbeat_index}: {err}')
            samples = None  # the wingbeat still acts: on the prediction alone
        self._bundles[int(msg.wingbeat_index)] = samples
        self._try(int(msg.wingbeat_index))

    def _on_pose(self, msg: PoseStamped) -> None:
        try:
            t_ns, pos, _ = conv.pose_from_msg(msg)
        except conv.MessageError as err:
            self._reject_mocap(f'pose: {err}')
            return
        self.filter.add([t_ns / NS_PER_S], [pos])

    def _on_setpoint(self, msg: PositionSetpoint) -> None:
        try:
            self.controller.set_reference(*conv.position_setpoint_from_msg(msg))
        except (conv.MessageError, MfiControlError) as err:
            self.rejected_setpoints += 1
            self.get_logger().warn(f'rejected position setpoint ({self.rejected_setpoints} so '
                                   f'far): {err}')
            return
        self.get_logger().info('position setpoint taken: '
                               f'{self.controller.reference(0.0).position_m.tolist()}')

    def _reject_mocap(self, why: str) -> None:
        self.rejected_mocap += 1
        self.get_logger().warn(f'rejected mocap ({self.rejected_mocap} so far): {why}')

    # --- the law ----------------------------------------------------------------------------
    def _try(self, index: int) -> None:
        if index not in self._readings or index not in self._bundles:
            for pending in (self._readings, self._bundles):
                while len(pending) > MAX_PENDING_WINGBEATS:
                    del pending[min(pending)]
            return
        samples = self._bundles.pop(index)
        end_ns, y, readings = self._readings.pop(index)
        if samples is not None and samples.t_s.size:
            before = self.filter.rejected
            self.filter.add(samples.t_s, samples.position)
            if self.filter.rejected > before:
                self._reject_mocap(f'{self.filter.rejected - before} sample(s) of wingbeat '
                                   f'{index} out of order')
        self._act(index, end_ns, y, readings)

    def _act(self, index: int, end_ns: int, y: np.ndarray, readings: Readings) -> None:
        intensity = np.asarray(readings['ocelli'].intensity, dtype=float)
        flown = self._flown_hz.pop(index, self.hover_hz)
        t_s = end_ns / NS_PER_S
        if not self.filter.valid:  # no mocap yet: hold level at hover
            cmd = self.controller.hold_level(t_s, y, intensity)
            u, f, sp = cmd.inputs, cmd.frequency_hz, cmd.attitude_setpoint_rad
        else:
            pos, vel = self.filter.predict(t_s)
            cmd = self.controller.step(t_s, y, pos, vel, 1.0 / flown, ocelli_intensity=intensity)
            u, f, sp = cmd.inputs, cmd.frequency_hz, cmd.attitude_setpoint_rad
            self.filter.set_acceleration(self.controller.acceleration(y[:3], f, vel, u))
        self._flown_hz[index + 1] = f
        self.publish_command(index + 1, tuple(u), f, end_ns)
        self.sp_pub.publish(conv.attitude_setpoint_msg(end_ns, *sp))


def main(args: list[str] | None = None) -> int:
    return main_for(PositionControllerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
