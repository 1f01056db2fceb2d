"""A second process for the interface round-trip test: echoes every mfi_msgs message type from
rt/in/<Type> to rt/out/<Type>, and answers ResetPlant on rt/reset with the request echoed back."""

from __future__ import annotations

import sys
from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from rclpy.node import Node

import mfi_msgs.msg
from mfi_common.ros.qos import WINGBEAT_QOS
from mfi_common.ros.runner import run_nodes
from mfi_msgs.srv import ResetPlant


def message_names() -> list[str]:
    share = Path(get_package_share_directory('mfi_msgs'))
    return sorted(p.stem for p in (share / 'msg').glob('*.msg'))


class Echo(Node):
    def __init__(self) -> None:
        super().__init__('interface_echo')
        self._pubs = {}
        self._subs = []
        for name in message_names():
            cls = getattr(mfi_msgs.msg, name)
            pub = self.create_publisher(cls, f'rt/out/{name}', WINGBEAT_QOS)
            self._pubs[name] = pub
            self._subs.append(self.create_subscription(cls, f'rt/in/{name}', pub.publish,
                                                       WINGBEAT_QOS))
        self._srv = self.create_service(ResetPlant, 'rt/reset', self._reset)

    def _reset(self, request, response):
        response.success = True
        response.message = repr((request.roll, request.pitch, request.yaw,
                                 request.angular_velocity.x, request.angular_velocity.y,
                                 request.angular_velocity.z, request.reset_thorax))
        response.wingbeat_index = -1
        return response


def _ready_echo() -> Echo:
    node = Echo()
    print('ECHO READY', flush=True)
    return node


def main() -> int:
    return run_nodes([_ready_echo], None, 'interface_echo')


if __name__ == '__main__':
    sys.exit(main())
