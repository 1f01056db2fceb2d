"""Message conversion, in one place: core arrays <-> mfi_msgs, plus the validation that turns a
malformed or non-finite message into a MessageError (which nodes log, count and drop).

Sim time is kept in integer nanoseconds so wingbeat boundaries never drift: the end of wingbeat k
is round((k + 1) * 1e9 / f) for a constant frequency f.
"""

from __future__ import annotations

import array
import math
import struct
from dataclasses import dataclass

import numpy as np
from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped, Quaternion, TwistStamped

from mfi_common import command
from mfi_common.errors import MfiCommonError
from mfi_common.timing import NS_PER_S
from mfi_msgs.msg import (
    CompassReading,
    HalteresReading,
    KinematicCommand,
    MocapWingbeat,
    OcelliReading,
    PlantWingbeat,
    ThoraxWingbeat,
    TruthState,
)

#: Frame ids (REP 103 names): the fixed frame and the body frame at the centre of mass.
FIXED_FRAME = 'world'
BODY_FRAME = 'base_link'


#: Accepted deviation of a pose quaternion's norm from 1: float32 drivers round to ~1e-7, a
#: malformed message is off by far more.
QUATERNION_NORM_TOL = 1e-3


class MessageError(MfiCommonError):
    """A message that cannot be used: wrong sizes, non-finite values, out-of-range parameters."""


def time_msg(ns: int) -> Time:
    """builtin_interfaces/Time from integer nanoseconds."""
    return Time(sec=int(ns // NS_PER_S), nanosec=int(ns % NS_PER_S))


def set_time(stamp: Time, ns: int) -> None:
    """Set a Time in place from integer nanoseconds (as time_msg; no new message)."""
    stamp.sec, stamp.nanosec = divmod(int(ns), NS_PER_S)


def time_ns(stamp: Time) -> int:
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def _darray(a: np.ndarray) -> array.array:
    # array.array from bytes is ~10x faster than from a list (toolchain notes).
    return array.array('d', np.ascontiguousarray(a, dtype=np.float64).tobytes())


def _finite(name: str, values) -> None:
    if not np.isfinite(np.asarray(values, dtype=float)).all():
        raise MessageError(f'{name} contains non-finite values')


def _vec(a) -> np.ndarray:
    """A float64 ndarray for a fixed-size float64[k] field: the generated setter takes it as is
    (a list is checked element by element and converted, several times slower)."""
    return np.array(a, dtype=np.float64)


# --- commands ---------------------------------------------------------------------------------

def command_msg(index: int, params, frequency_hz: float, start_ns: int) -> KinematicCommand:
    msg = KinematicCommand()
    set_time(msg.header.stamp, start_ns)
    msg.wingbeat_index = int(index)
    msg.gamma, msg.alpha_l, msg.alpha_r = (float(v) for v in params)
    msg.frequency_hz = float(frequency_hz)
    return msg


def command_from_msg(msg: KinematicCommand) -> command.KinematicCommand:
    """The core command of a message, validated by the core's one rule (finite, parameters in
    [-INPUT_LIMIT, INPUT_LIMIT], frequency > 0); a violation is a MessageError (rejected, not
    clipped)."""
    try:
        return command.KinematicCommand(msg.gamma, msg.alpha_l, msg.alpha_r, msg.frequency_hz,
                                        msg.wingbeat_index)
    except command.CommandError as err:
        raise MessageError(f'KinematicCommand: {err}') from err


# --- plant output -----------------------------------------------------------------------------

@dataclass(frozen=True)
class WingbeatSamples:
    """The fine-step samples of one wingbeat, as the sensors need them."""

    index: int
    end_ns: int
    frequency_hz: float
    t_s: np.ndarray  # (n,) [s]
    R: np.ndarray  # (n, 3, 3) body to fixed
    omega_rad_s: np.ndarray  # (n, 3) body frame
    position_m: np.ndarray | None = None  # (n, 3) CoM [m, fixed frame]; None: not sent
    velocity_m_s: np.ndarray | None = None  # (n, 3) CoM [m/s, fixed frame]; None: not sent


def plant_wingbeat_msg(index: int, end_ns: int, frequency_hz: float, start_s: float,
                       t_s: np.ndarray, R: np.ndarray, omega_rad_s: np.ndarray,
                       mean_euler: np.ndarray, mean_omega: np.ndarray,
                       position_m: np.ndarray | None = None,
                       velocity_m_s: np.ndarray | None = None,
                       out: PlantWingbeat | None = None) -> PlantWingbeat:
    """PlantWingbeat of one wingbeat's samples; position (n, 3) [m] and velocity (n, 3) [m/s]
    in the fixed frame (None: the origin and zero, the attitude plant at rest). `out`: a message
    to fill in place (a publisher's own, reused every wingbeat: building a message costs more
    than its fields; publish serializes it at once)."""
    msg = out if out is not None else PlantWingbeat()
    set_time(msg.header.stamp, end_ns)
    msg.header.frame_id = FIXED_FRAME
    msg.wingbeat_index = int(index)
    msg.frequency_hz = float(frequency_hz)
    msg.wingbeat_start_s = float(start_s)
    msg.num_samples = len(t_s)
    msg.sample_time_s = _darray(t_s)
    msg.rotation = _darray(R.reshape(-1))
    msg.angular_velocity = _darray(omega_rad_s.reshape(-1))
    n = len(t_s)
    msg.position = _darray(np.zeros(3 * n) if position_m is None
                           else np.asarray(position_m, dtype=float).reshape(-1))
    msg.velocity = _darray(np.zeros(3 * n) if velocity_m_s is None
                           else np.asarray(velocity_m_s, dtype=float).reshape(-1))
    msg.mean_euler = _vec(mean_euler)
    msg.mean_angular_velocity = _vec(mean_omega)
    return msg


def _wingbeat_samples(index: int, end_ns: int, frequency_hz: float, n: int, t: np.ndarray,
                      R: np.ndarray, om: np.ndarray, pos: np.ndarray,
                      vel: np.ndarray, finite: bool = False) -> WingbeatSamples:
    """The one validation of a PlantWingbeat's fields, however they were read (typed message or
    raw CDR): the flat float64 arrays as sent, checked and reshaped. `finite`: the caller has
    shown all five arrays finite (their finiteness tests are skipped)."""
    if n < 1 or t.size != n or R.size != 9 * n or om.size != 3 * n:
        raise MessageError(f'PlantWingbeat sizes inconsistent: num_samples={n}, '
                           f'sample_time_s={t.size}, rotation={R.size}, '
                           f'angular_velocity={om.size}')
    # One finiteness test over the three arrays (the sum of finite values is finite, barring an
    # overflow to inf, which is then reported like any non-finite input); name the culprit after.
    if not finite and not math.isfinite(float(t.sum()) + float(R.sum()) + float(om.sum())):
        _finite('PlantWingbeat.sample_time_s', t)
        _finite('PlantWingbeat.rotation', R)
        _finite('PlantWingbeat.angular_velocity', om)
        raise MessageError('PlantWingbeat samples overflow to a non-finite sum')
    if not (math.isfinite(frequency_hz) and frequency_hz > 0.0):
        raise MessageError(f'PlantWingbeat.frequency_hz = {frequency_hz} must be > 0')
    trans = []
    for name, a in (('position', pos), ('velocity', vel)):
        if a.size not in (0, 3 * n):
            raise MessageError(f'PlantWingbeat.{name} has {a.size} entries; expected 0 or '
                               f'3 num_samples = {3 * n}')
        if a.size and not finite and not math.isfinite(float(a.sum())):
            _finite(f'PlantWingbeat.{name}', a)
            raise MessageError(f'PlantWingbeat.{name} overflows to a non-finite sum')
        trans.append(a.reshape(n, 3) if a.size else None)
    return WingbeatSamples(index, end_ns, frequency_hz, t, R.reshape(n, 3, 3), om.reshape(n, 3),
                           *trans)


def samples_from_msg(msg: PlantWingbeat) -> WingbeatSamples:
    """Validate and unpack a PlantWingbeat (sizes consistent, all finite). Position and
    velocity are optional (empty: None; a source without translation); if sent, 3 n each."""
    return _wingbeat_samples(*_typed_wingbeat_fields(msg)[:-1])


def _typed_wingbeat_fields(msg: PlantWingbeat) -> tuple:
    """(index, end_ns, frequency_hz, n, t, R, omega, position, velocity, start_s) of a message:
    the flat arrays as views of its array.array fields."""
    def flat(values) -> np.ndarray:
        return np.frombuffer(values, dtype=np.float64)
    return (int(msg.wingbeat_index), time_ns(msg.header.stamp), float(msg.frequency_hz),
            int(msg.num_samples), flat(msg.sample_time_s), flat(msg.rotation),
            flat(msg.angular_velocity), flat(msg.position), flat(msg.velocity),
            float(msg.wingbeat_start_s))


# --- PlantWingbeat as serialized CDR (a raw subscription) --------------------------------------
# rclpy's deserialize_message of a 100-sample PlantWingbeat costs more than the sensor callback
# it feeds; its fields are read here straight from the bytes the subscription delivers (XCDR1, as
# rmw_fastrtps writes it): a 4-byte encapsulation header, then each field at its natural
# alignment counted from the end of that header; a float64 sequence is a uint32 count, then (if
# not empty) padding to 8 and the doubles. The arrays are read-only views of the buffer.

#: Encapsulation identifier of plain CDR, little endian (the first two header bytes).
CDR_LE = b'\x00\x01'
#: The body starts after the encapsulation header [bytes]; alignment counts from here.
_CDR_BODY = 4
_CDR_STAMP = struct.Struct('<iII')  # header.stamp sec, nanosec; frame_id length (incl. NUL)
_CDR_SCALARS = struct.Struct('<qddI')  # wingbeat_index, frequency_hz, wingbeat_start_s, n
_CDR_COUNT = struct.Struct('<I')
_CDR_MEANS = struct.Struct('<6d')  # mean_euler, mean_angular_velocity (read: their bytes exist)
#: Body offset of frame_id's characters (after the stamp and its length) and of its length.
_CDR_FRAME_CHARS = _CDR_STAMP.size
_CDR_FRAME_LEN = _CDR_FRAME_CHARS - _CDR_COUNT.size
#: Bytes per float64 [-].
_F64 = 8
#: The float64 sequences of PlantWingbeat, in field order.
_CDR_SEQUENCES = ('sample_time_s', 'rotation', 'angular_velocity', 'position', 'velocity')
_EMPTY = np.empty(0)
_EMPTY.flags.writeable = False


def _align8(offset: int) -> int:
    return (offset + 7) & ~7


def _cdr_wingbeat_fields(data: bytes) -> tuple:
    """_typed_wingbeat_fields of a serialized PlantWingbeat; MessageError if the bytes are not
    one (other encapsulation, truncated, a length past the end)."""
    if data[:2] != CDR_LE:
        raise MessageError(f'PlantWingbeat CDR: encapsulation {bytes(data[:2]).hex() or "none"}, '
                           f'expected {CDR_LE.hex()} (plain CDR, little endian)')
    size = len(data)
    try:
        sec, nanosec, frame_len = _CDR_STAMP.unpack_from(data, _CDR_BODY)
        rel = _align8(_CDR_FRAME_CHARS + frame_len)  # the body offset after the frame_id
        index, frequency_hz, start_s, n = _CDR_SCALARS.unpack_from(data, _CDR_BODY + rel)
        rel += _CDR_SCALARS.size
        arrays = []
        first = None  # body offset of the first double
        for name in _CDR_SEQUENCES:
            (count,) = _CDR_COUNT.unpack_from(data, _CDR_BODY + rel)
            rel += _CDR_COUNT.size
            if count:
                rel = _align8(rel)
                first = rel if first is None else first
                if _CDR_BODY + rel + _F64 * count > size:
                    raise MessageError(f'PlantWingbeat CDR truncated: {name} has {count} '
                                       f'entries, past the end of {size} bytes')
                arrays.append(np.frombuffer(data, np.float64, count, _CDR_BODY + rel))
                rel += _F64 * count
            else:
                arrays.append(_EMPTY)
        _CDR_MEANS.unpack_from(data, _CDR_BODY + _align8(rel))
    except struct.error:
        raise MessageError(f'PlantWingbeat CDR truncated: {size} bytes') from None
    return (index, sec * NS_PER_S + nanosec, frequency_hz, n, *arrays, start_s), first, rel


def _cdr_fields_checked(data: bytes) -> tuple[tuple, bool]:
    """_cdr_wingbeat_fields and whether all its arrays are finite, shown by one sum over the
    span from the first double to the last: 8-aligned at both ends, so it reads as doubles,
    the arrays and the counts and padding between them. A finite sum proves every array finite;
    otherwise (a non-finite sample, or padding bytes that read as one) the validation tests
    each array itself."""
    fields, first, end = _cdr_wingbeat_fields(data)
    if first is None:
        return fields, False
    span = np.frombuffer(data, np.float64, (end - first) // _F64, _CDR_BODY + first)
    return fields, math.isfinite(float(span.sum()))


def samples_from_cdr(data: bytes) -> WingbeatSamples:
    """samples_from_msg of a serialized PlantWingbeat (a raw subscription's bytes), without
    building the message: the same result and checks; arrays are read-only views of `data`."""
    fields, finite = _cdr_fields_checked(data)
    return _wingbeat_samples(*fields[:-1], finite=finite)


def wingbeat_index_from_cdr(data: bytes) -> int | None:
    """The wingbeat_index of a serialized PlantWingbeat, for a rejection's log line; None if
    the bytes do not reach it or are not little-endian CDR."""
    if data[:2] != CDR_LE:
        return None
    try:
        (frame_len,) = _CDR_COUNT.unpack_from(data, _CDR_BODY + _CDR_FRAME_LEN)
        return _CDR_SCALARS.unpack_from(data, _CDR_BODY + _align8(_CDR_FRAME_CHARS + frame_len))[0]
    except struct.error:
        return None


class NoPositionError(MessageError):
    """A PlantWingbeat without position samples: the plant does not publish position (the
    attitude-only plant before 6-DOF), so there is no pose to track."""


@dataclass(frozen=True)
class PoseSamples:
    """The fine-step poses of one wingbeat, as the motion capture needs them."""

    index: int
    start_ns: int  # the wingbeat's start [ns, sim time]
    end_ns: int
    t_s: np.ndarray  # (n,) [s]
    R: np.ndarray  # (n, 3, 3) body to fixed
    position: np.ndarray  # (n, 3) [m, fixed frame]


def _pose_samples(fields: tuple, finite: bool = False) -> PoseSamples:
    s = _wingbeat_samples(*fields[:-1], finite=finite)
    start_s = fields[-1]
    if s.position_m is None:
        raise NoPositionError('PlantWingbeat.position is empty: this plant publishes no position '
                              '(attitude-only plant), so there is no pose to track')
    if not math.isfinite(start_s):
        raise MessageError('PlantWingbeat.wingbeat_start_s contains non-finite values')
    return PoseSamples(s.index, round(start_s * NS_PER_S), s.end_ns, s.t_s, s.R, s.position_m)


def pose_samples_from_msg(msg: PlantWingbeat) -> PoseSamples:
    """Validate and unpack a PlantWingbeat's poses: samples_from_msg's checks (position and
    velocity 3n or empty, finite), then position not empty (NoPositionError) and a finite start
    time."""
    return _pose_samples(_typed_wingbeat_fields(msg))


def pose_samples_from_cdr(data: bytes) -> PoseSamples:
    """pose_samples_from_msg of a serialized PlantWingbeat (as samples_from_cdr)."""
    return _pose_samples(*_cdr_fields_checked(data))


def thorax_msg(index: int, end_ns: int, t_s: np.ndarray, inputs_uNm: np.ndarray,
               wing_angle_rad: np.ndarray, desired_rad: np.ndarray,
               out: ThoraxWingbeat | None = None) -> ThoraxWingbeat:
    """inputs (n, 2 wings, 2 actuators), angles (n, 2 wings, 2 [stroke, rotation]); `out` as in
    plant_wingbeat_msg."""
    msg = out if out is not None else ThoraxWingbeat()
    set_time(msg.header.stamp, end_ns)
    msg.header.frame_id = BODY_FRAME
    msg.wingbeat_index = int(index)
    msg.num_samples = len(t_s)
    msg.sample_time_s = _darray(t_s)
    msg.thorax_input = _darray(inputs_uNm.reshape(-1))
    msg.wing_angle = _darray(wing_angle_rad.reshape(-1))
    msg.desired_wing_angle = _darray(desired_rad.reshape(-1))
    msg.saturated = bool(np.abs(inputs_uNm).max(initial=0.0)
                         >= ThoraxWingbeat.INPUT_LIMIT_UNM - 1e-12)
    return msg


def quaternion_from_matrix(R: np.ndarray) -> Quaternion:
    """Unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method, w >= 0)."""
    m = np.asarray(R, dtype=float).tolist()  # Python floats: scalar maths without numpy overhead
    tr = m[0][0] + m[1][1] + m[2][2]
    candidates = [tr, m[0][0], m[1][1], m[2][2]]
    i = candidates.index(max(candidates))  # first maximum, as np.argmax
    if i == 0:
        w = math.sqrt(1.0 + tr) / 2.0
        x, y, z = ((m[2][1] - m[1][2]) / (4 * w), (m[0][2] - m[2][0]) / (4 * w),
                   (m[1][0] - m[0][1]) / (4 * w))
    elif i == 1:
        x = math.sqrt(1.0 + 2 * m[0][0] - tr) / 2.0
        w, y, z = ((m[2][1] - m[1][2]) / (4 * x), (m[0][1] + m[1][0]) / (4 * x),
                   (m[0][2] + m[2][0]) / (4 * x))
    elif i == 2:
        y = math.sqrt(1.0 + 2 * m[1][1] - tr) / 2.0
        w, x, z = ((m[0][2] - m[2][0]) / (4 * y), (m[0][1] + m[1][0]) / (4 * y),
                   (m[1][2] + m[2][1]) / (4 * y))
    else:
        z = math.sqrt(1.0 + 2 * m[2][2] - tr) / 2.0
        w, x, y = ((m[1][0] - m[0][1]) / (4 * z), (m[0][2] + m[2][0]) / (4 * z),
                   (m[1][2] + m[2][1]) / (4 * z))
    if w < 0:
        x, y, z, w = -x, -y, -z, -w
    return Quaternion(x=float(x), y=float(y), z=float(z), w=float(w))


def truth_msgs(index: int, end_ns: int, mean_state: np.ndarray, R_end: np.ndarray,
               euler_end: np.ndarray, omega_end: np.ndarray, mean_torque: np.ndarray,
               mean_force: np.ndarray, position_end: np.ndarray | None = None,
               velocity_end: np.ndarray | None = None, mean_position: np.ndarray | None = None,
               mean_velocity: np.ndarray | None = None,
               out: tuple[TruthState, PoseStamped, TwistStamped] | None = None,
               ) -> tuple[TruthState, PoseStamped, TwistStamped]:
    """The truth of one wingbeat as TruthState and the standard pose and twist views; `out` as
    in plant_wingbeat_msg.

    Position and velocity [m, m/s; fixed frame] default to zero (an attitude plant at the
    origin). The pose carries the end position and orientation (fixed frame); the twist is in
    the body frame: the body rates and the end velocity rotated into it (R_end^T v).
    """
    zero = np.zeros(3)
    p_end, v_end = (zero if x is None else np.asarray(x, dtype=float)
                    for x in (position_end, velocity_end))
    q = quaternion_from_matrix(R_end)
    truth, pose, twist = out if out is not None else (TruthState(), PoseStamped(), TwistStamped())
    for header in (truth.header, pose.header, twist.header):
        set_time(header.stamp, end_ns)
    truth.header.frame_id = FIXED_FRAME
    truth.wingbeat_index = int(index)
    truth.mean_state = _vec(mean_state)
    truth.orientation_end = q
    truth.euler_end = _vec(euler_end)
    truth.angular_velocity_end = _vec(omega_end)
    truth.mean_torque = _vec(mean_torque)
    truth.mean_force = _vec(mean_force)
    truth.position_end = _vec(p_end)
    truth.velocity_end = _vec(v_end)
    truth.mean_position = _vec(zero if mean_position is None else mean_position)
    truth.mean_velocity = _vec(zero if mean_velocity is None else mean_velocity)
    pose.header.frame_id = FIXED_FRAME
    pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = p_end.tolist()
    pose.pose.orientation = q
    twist.header.frame_id = BODY_FRAME
    twist.twist.angular.x, twist.twist.angular.y, twist.twist.angular.z = (
        np.asarray(omega_end, dtype=float).tolist())
    twist.twist.linear.x, twist.twist.linear.y, twist.twist.linear.z = (
        np.asarray(R_end, dtype=float).T @ v_end).tolist()
    return truth, pose, twist


# --- motion capture ---------------------------------------------------------------------------

def _quaternion_xyzw(R: np.ndarray) -> list[float]:
    q = quaternion_from_matrix(R)
    return [q.x, q.y, q.z, q.w]


def mocap_pose_msg(t_ns: int, position, R: np.ndarray) -> PoseStamped:
    """One motion-capture sample: stamp = measurement time, fixed frame (REP 103)."""
    msg = PoseStamped()
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = FIXED_FRAME
    p = msg.pose.position
    p.x, p.y, p.z = (float(v) for v in position)
    msg.pose.orientation = quaternion_from_matrix(R)
    return msg


def mocap_twist_msg(t_ns: int, velocity) -> TwistStamped:
    """The velocity estimate at a sample [m/s, fixed frame]; angular is not estimated (zero)."""
    msg = TwistStamped()
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = FIXED_FRAME
    v = msg.twist.linear
    v.x, v.y, v.z = (float(x) for x in velocity)
    return msg


def mocap_wingbeat_msg(index: int, end_ns: int, t_ns, position: np.ndarray, R: np.ndarray,
                       velocity, velocity_valid: bool, dropped: int) -> MocapWingbeat:
    """The bundle of the m samples released in wingbeat `index` (m may be 0)."""
    msg = MocapWingbeat()
    set_time(msg.header.stamp, end_ns)
    msg.header.frame_id = FIXED_FRAME
    msg.wingbeat_index = int(index)
    m = len(t_ns)
    msg.num_samples = m
    msg.sample_time_s = _darray(np.asarray(t_ns, dtype=np.float64) / NS_PER_S)
    msg.position = _darray(np.asarray(position, dtype=float).reshape(-1))
    msg.orientation = _darray(np.array([_quaternion_xyzw(r) for r in R]).reshape(-1))
    msg.velocity_estimate = _vec(velocity)
    msg.velocity_valid = bool(velocity_valid)
    msg.dropped = int(dropped)
    return msg


@dataclass(frozen=True)
class MocapSamples:
    """A MocapWingbeat unpacked: the m samples released in wingbeat `index`."""

    index: int
    end_ns: int
    t_s: np.ndarray  # (m,) measurement times [s]
    position: np.ndarray  # (m, 3) [m, fixed frame]
    orientation: np.ndarray  # (m, 4) quaternion (x, y, z, w), body to fixed
    velocity: np.ndarray  # (3,) estimate at the last released sample [m/s, fixed frame]
    velocity_valid: bool
    dropped: int


def mocap_samples_from_msg(msg: MocapWingbeat) -> MocapSamples:
    """Validate and unpack a MocapWingbeat (sizes consistent, all finite; m = 0 is valid)."""
    m = int(msg.num_samples)
    t = np.frombuffer(msg.sample_time_s, dtype=np.float64) if m else np.empty(0)
    p = np.frombuffer(msg.position, dtype=np.float64) if m else np.empty(0)
    q = np.frombuffer(msg.orientation, dtype=np.float64) if m else np.empty(0)
    if t.size != m or p.size != 3 * m or q.size != 4 * m or len(msg.sample_time_s) != m:
        raise MessageError(f'MocapWingbeat sizes inconsistent: num_samples={m}, '
                           f'sample_time_s={t.size}, position={p.size}, orientation={q.size}')
    v = np.array(msg.velocity_estimate, dtype=float)
    for name, values in (('sample_time_s', t), ('position', p), ('orientation', q),
                         ('velocity_estimate', v)):
        _finite(f'MocapWingbeat.{name}', values)
    return MocapSamples(int(msg.wingbeat_index), time_ns(msg.header.stamp), t, p.reshape(m, 3),
                        q.reshape(m, 4), v, bool(msg.velocity_valid), int(msg.dropped))


def pose_from_msg(msg: PoseStamped) -> tuple[int, np.ndarray, np.ndarray]:
    """(stamp [ns], position (3,) [m], quaternion (x, y, z, w)) of a pose, validated: finite, the
    quaternion of unit norm within QUATERNION_NORM_TOL (a hardware driver's pose included)."""
    p, o = msg.pose.position, msg.pose.orientation
    pos, q = np.array([p.x, p.y, p.z]), np.array([o.x, o.y, o.z, o.w])
    _finite('PoseStamped.pose', np.concatenate([pos, q]))
    if abs(float(np.linalg.norm(q)) - 1.0) > QUATERNION_NORM_TOL:
        raise MessageError(f'PoseStamped orientation is not a unit quaternion '
                           f'(norm {np.linalg.norm(q):.6g})')
    return time_ns(msg.header.stamp), pos, q


# --- sensor readings --------------------------------------------------------------------------

def ocelli_msg(index: int, end_ns: int, receptors, raw, roll_pitch) -> OcelliReading:
    msg = OcelliReading()
    set_time(msg.header.stamp, end_ns)
    msg.header.frame_id = BODY_FRAME
    msg.wingbeat_index = int(index)
    msg.intensity = _vec(receptors)
    msg.y1, msg.y2 = float(raw[0]), float(raw[1])
    msg.roll, msg.pitch = float(roll_pitch[0]), float(roll_pitch[1])
    return msg


def compass_msg(index: int, end_ns: int, raw: float, yaw: float) -> CompassReading:
    msg = CompassReading()
    set_time(msg.header.stamp, end_ns)
    msg.header.frame_id = BODY_FRAME
    msg.wingbeat_index = int(index)
    msg.strain_signal = float(raw)
    msg.yaw = float(yaw)
    return msg


def halteres_msg(index: int, end_ns: int, raw, rates) -> HalteresReading:
    msg = HalteresReading()
    set_time(msg.header.stamp, end_ns)
    msg.header.frame_id = BODY_FRAME
    msg.wingbeat_index = int(index)
    msg.raw = _vec(raw)
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = (
        np.asarray(rates, dtype=float).tolist())
    return msg


def measurement_from_msgs(ocelli: OcelliReading, compass: CompassReading,
                          halteres: HalteresReading) -> np.ndarray:
    """The Eq. 12 measurement y = [roll, pitch, yaw, w_x, w_y, w_z] from the three readings."""
    idx = {ocelli.wingbeat_index, compass.wingbeat_index, halteres.wingbeat_index}
    if len(idx) != 1:
        raise MessageError(f'sensor readings of different wingbeats: {sorted(idx)}')
    av = halteres.angular_velocity
    y = np.array([ocelli.roll, ocelli.pitch, compass.yaw, av.x, av.y, av.z], dtype=float)
    if not math.isfinite(float(y.sum())):
        _finite('sensor readings', y)
        raise MessageError('sensor readings overflow to a non-finite sum')
    return y


# --- position control -------------------------------------------------------------------------

def position_setpoint_from_msg(msg) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(position [m], velocity [m/s], acceleration [m/s^2], yaw [rad]) of a PositionSetpoint
    (fixed frame), validated finite (MessageError otherwise)."""
    p, v, a = msg.position, msg.velocity, msg.acceleration
    vals = [np.array([p.x, p.y, p.z]), np.array([v.x, v.y, v.z]), np.array([a.x, a.y, a.z])]
    _finite('PositionSetpoint', np.concatenate([*vals, [msg.yaw]]))
    return vals[0], vals[1], vals[2], float(msg.yaw)


def position_setpoint_msg(t_ns: int, position, velocity=(0.0, 0.0, 0.0),
                          acceleration=(0.0, 0.0, 0.0), yaw: float = 0.0):
    """A PositionSetpoint holding from sim time t_ns (fixed frame)."""
    from mfi_msgs.msg import PositionSetpoint

    msg = PositionSetpoint()
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = FIXED_FRAME
    for field, values in ((msg.position, position), (msg.velocity, velocity),
                          (msg.acceleration, acceleration)):
        field.x, field.y, field.z = (float(x) for x in values)
    msg.yaw = float(yaw)
    return msg


def attitude_setpoint_msg(t_ns: int, roll: float, pitch: float, yaw: float):
    """An AttitudeSetpoint (zero rate) holding from sim time t_ns."""
    from mfi_msgs.msg import AttitudeSetpoint

    msg = AttitudeSetpoint()
    msg.header.stamp = time_msg(t_ns)
    msg.header.frame_id = FIXED_FRAME
    msg.roll, msg.pitch, msg.yaw = float(roll), float(pitch), float(yaw)
    return msg
