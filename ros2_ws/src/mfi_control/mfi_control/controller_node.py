"""LQR controller node (paper Sec. VII, Eq. 13): output feedback u = sat(-K (y - y_ref)).

Loads an identified model (Eq. 12, model file YAML), designs the discrete LQR with python-control's
dlqr (Q, R parameters; the paper's weights by default), logs its gains and closed-loop poles, then
per wingbeat k takes the three sensor readings (never ground truth), and publishes the kinematic
command for wingbeat k+1. Setpoints arrive on mfi/setpoint; a non-finite setpoint is rejected,
logged and counted, and the last valid one is kept. Works the same against the plant (lockstep or
paced) and against a hardware or bag-replay driver. A model identified at another wingbeat
period than 1 / `frequency_hz` (the plant's frequency) is refused at start: exit 2 with one line
naming the file, the model's period and the expected one. With `command_period_wingbeats` N > 1
the LQR is designed on the lifted N-wingbeat model (mfi_control.reduced_rate) and the command
changes only at wingbeats whose index is a multiple of N; the node still answers every wingbeat,
repeating the held command.
"""

from __future__ import annotations

import os

import numpy as np
from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

from mfi_common import topics
from mfi_common.ros import qos
from mfi_common.ros.runner import main_for
from mfi_control.command_source import CommandSource
from mfi_control.errors import MfiControlError, ModelPeriodError
from mfi_control.lqr import ControllerConfig, LqrController
from mfi_control.model_file import load_model
from mfi_control.node_params import CONTROLLER_PARAMS
from mfi_control.sensor_sync import Readings
from mfi_msgs.msg import AttitudeSetpoint

DEFAULT_MODEL = 'identified_model.yaml'


def default_model_path() -> str:
    """The identified model shipped with mfi_control (config/identified_model.yaml)."""
    try:
        share = get_package_share_directory('mfi_control')
    except PackageNotFoundError:  # running from the sources
        share = os.path.join(os.path.dirname(__file__), '..')
    return os.path.join(share, 'config', DEFAULT_MODEL)


class ControllerNode(CommandSource):
    params = CONTROLLER_PARAMS

    def __init__(self, **kwargs) -> None:
        super().__init__('controller', **kwargs)
        p = self.p
        path, q, r = p['model_file'], p['q_diag'], p['r_diag']
        config = ControllerConfig(large_angle=p['large_angle'], frequency_hz=self.frequency_hz,
                                  integral_q_diag=tuple(p['integral_q_diag']),
                                  integral_zone_rad=p['integral_zone_rad'],
                                  command_period_wingbeats=p['command_period_wingbeats'],
                                  period_estimate=p['period_estimate'])
        setpoint = [p[f'setpoint.{axis}'] for axis in ('roll', 'pitch', 'yaw')]
        model_path = path or default_model_path()
        model = load_model(model_path)
        try:
            self.controller, design = LqrController.from_model(model, np.diag(q), np.diag(r),
                                                               config)
        except ModelPeriodError as err:  # name the file: the one line the user sees (exit 2)
            raise ModelPeriodError(f'{model_path}: {err}') from err
        self.controller.set_setpoint([*setpoint, 0.0, 0.0, 0.0])
        self.rejected_setpoints = 0
        self.create_subscription(AttitudeSetpoint, topics.SETPOINT, self._on_setpoint,
                                 qos.SETPOINT_QOS)
        np.set_printoptions(precision=4, suppress=True)
        self.get_logger().info(f'model {model_path}; LQR gain K =\n'
                               f'{design.K}\nclosed-loop poles |z| = '
                               f'{np.sort(np.abs(design.poles))}; large_angle '
                               f'{config.large_angle}; integral gain K_i =\n'
                               f'{self.controller.K_i}; command every '
                               f'{config.command_period_wingbeats} wingbeat(s)')

    def command(self, index: int, y: np.ndarray, readings: Readings) -> tuple[float, float, float]:
        # index is the wingbeat the command is for; y holds the readings of wingbeat index - 1.
        # 'tilt_recovery' also uses the ocelli's mean receptor intensity (cos of the tilt).
        # command_period_wingbeats N > 1: a new command at indices that are multiples of N, the
        # held one repeated in between (lockstep: the plant still gets one per wingbeat).
        intensity = np.asarray(readings['ocelli'].intensity, dtype=float)
        return tuple(self.controller.step(y, ocelli_intensity=intensity, wingbeat_index=index))

    def _on_setpoint(self, msg: AttitudeSetpoint) -> None:
        ref = [msg.roll, msg.pitch, msg.yaw, *msg.angular_velocity]
        try:
            self.controller.set_setpoint(ref)
        except MfiControlError as err:
            self.rejected_setpoints += 1
            self.get_logger().warn(f'rejected setpoint ({self.rejected_setpoints} so far): '
                                   f'{err}; keeping {self.controller.setpoint.tolist()}')
            return
        self.get_logger().info(f'setpoint {ref}')


def main(args: list[str] | None = None) -> int:
    return main_for(ControllerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
