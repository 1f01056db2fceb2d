"""The raw PlantWingbeat decoder (conversions.samples_from_cdr / pose_samples_from_cdr) against
the typed path on bytes serialized by rclpy (rmw_fastrtps, the bytes a raw subscription gets):
equal results on random messages, the same MessageError texts on bad values, and a MessageError
(never IndexError or struct.error) on truncated or garbled bytes.

A node-tier test: it needs rclpy.serialization, not a graph."""

from __future__ import annotations

import array
import math
import struct

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from mfi_common.ros import conversions as conv
from mfi_msgs.msg import PlantWingbeat

pytestmark = pytest.mark.node

N_RANDOM = 60
#: Body offset of sample_time_s's first double for frame_id 'world' (CDR layout, counted after
#: the 4-byte encapsulation header): stamp 0..8, frame_id length 8..12 and 'world\0' 12..18,
#: align 8 -> index 24, frequency 32, start 40, num_samples 48, count 52, doubles from 56.
WORLD_T0 = 56
HEADER = 4


def _message(rng: np.random.Generator, n: int, position: bool, velocity: bool,
             frame_id: str = 'world') -> PlantWingbeat:
    msg = PlantWingbeat()
    msg.header.stamp.sec = int(rng.integers(-2**31, 2**31))
    msg.header.stamp.nanosec = int(rng.integers(0, 10**9))
    msg.header.frame_id = frame_id
    msg.wingbeat_index = int(rng.integers(-2**63, 2**63, dtype=np.int64))
    msg.frequency_hz = float(rng.uniform(1.0, 300.0))
    msg.wingbeat_start_s = float(rng.normal(0.0, 1e3))
    msg.num_samples = n

    def doubles(k: int) -> array.array:
        return array.array('d', (rng.normal(0.0, 1.0, k) * 10.0 ** rng.integers(-150, 150, k))
                           .tobytes())
    msg.sample_time_s = doubles(n)
    msg.rotation = doubles(9 * n)
    msg.angular_velocity = doubles(3 * n)
    msg.position = doubles(3 * n if position else 0)
    msg.velocity = doubles(3 * n if velocity else 0)
    msg.mean_euler = rng.normal(size=3)
    msg.mean_angular_velocity = rng.normal(size=3)
    return msg


def _align(offset: int, k: int) -> int:
    return -(-offset // k) * k


def _cdr_size(msg: PlantWingbeat) -> int:
    """Where the last field ends, by the CDR rules (XCDR1: natural alignment counted after the
    encapsulation header; an empty sequence is its count alone). rclpy's buffer may run on past
    it (the rmw sizes empty sequences as if padded)."""
    end = _align(8 + 4 + len(msg.header.frame_id) + 1, 8) + 8 + 8 + 8 + 4
    for name in ('sample_time_s', 'rotation', 'angular_velocity', 'position', 'velocity'):
        count = len(getattr(msg, name))
        end = _align(end, 4) + 4
        end = _align(end, 8) + 8 * count if count else end
    return HEADER + _align(end, 8) + 2 * 3 * 8


def _outcome(f, arg):
    """The result of f(arg), or the MessageError's type and text."""
    try:
        return f(arg)
    except conv.MessageError as err:
        return type(err), str(err)


def _assert_same(a, b) -> None:
    if isinstance(a, tuple):
        assert a == b
        return
    assert type(a) is type(b)
    for name, x in vars(a).items():
        y = getattr(b, name)
        if isinstance(x, np.ndarray):
            assert isinstance(y, np.ndarray) and x.shape == y.shape and x.dtype == y.dtype
            np.testing.assert_array_equal(x, y)
        else:
            assert x == y and type(x) is type(y), name


@pytest.mark.parametrize('seed', range(N_RANDOM))
def test_the_decoder_equals_the_typed_path_on_random_messages(seed) -> None:
    rng = np.random.default_rng(seed)
    # frame_id lengths 0..16 walk the string's end through every alignment of the int64 after it
    msg = _message(rng, int(rng.integers(1, 40)), bool(rng.integers(2)), bool(rng.integers(2)),
                   'f' * (seed % 17))
    data = serialize_message(msg)
    want = conv.samples_from_msg(msg)
    _assert_same(want, conv.samples_from_cdr(data))
    _assert_same(_outcome(conv.pose_samples_from_msg, msg),
                 _outcome(conv.pose_samples_from_cdr, data))
    assert conv.wingbeat_index_from_cdr(data) == msg.wingbeat_index


def test_arrays_are_read_only_views_of_the_buffer() -> None:
    data = serialize_message(_message(np.random.default_rng(1), 5, True, True))
    s = conv.samples_from_cdr(data)
    whole = np.frombuffer(data, dtype=np.uint8)
    for a in (s.t_s, s.R, s.omega_rad_s, s.position_m, s.velocity_m_s):
        assert np.shares_memory(a, whole) and not a.flags.writeable


def test_padding_that_reads_as_nan_is_not_a_non_finite_sample() -> None:
    """The padding before rotation's doubles is unspecified; all ones reads as a NaN in the span
    the decoder sums, and the message is still valid."""
    n = 4
    msg = _message(np.random.default_rng(2), n, True, False)
    data = bytearray(serialize_message(msg))
    pad = HEADER + WORLD_T0 + 8 * n + 4  # after rotation's count
    data[pad:pad + 4] = b'\xff' * 4
    _assert_same(conv.samples_from_msg(msg), conv.samples_from_cdr(bytes(data)))


@pytest.mark.parametrize('n,position,velocity', [(1, False, False), (2, True, True),
                                                  (3, True, False), (1, False, True)])
def test_every_truncation_is_a_message_error(n, position, velocity) -> None:
    msg = _message(np.random.default_rng(n), n, position, velocity)
    data = serialize_message(msg)
    want = conv.samples_from_msg(msg)
    complete = _cdr_size(msg)
    assert complete <= len(data)
    for size in range(len(data) + 1):
        got = _outcome(conv.samples_from_cdr, data[:size])
        if size < complete:
            assert got[0] is conv.MessageError, size
            assert conv.wingbeat_index_from_cdr(data[:size]) in (None, msg.wingbeat_index)
        else:
            _assert_same(want, got)


@pytest.mark.parametrize('head', [b'\x00\x00', b'\x00\x07', b'\x00\x09', b'\x01\x00',
                                  b'\xff\xff'])
def test_other_encapsulations_are_message_errors(head) -> None:
    """Only plain little-endian CDR (00 01) is read: big endian (00 00), XCDR2 (00 07, 00 09)
    and garbage are rejected, not misread; so are an empty buffer and a lone byte."""
    data = serialize_message(_message(np.random.default_rng(3), 2, True, True))
    for bad in (head + data[2:], b'', data[:1]):
        err = _outcome(conv.samples_from_cdr, bad)
        assert err[0] is conv.MessageError and 'encapsulation' in err[1]
        assert conv.wingbeat_index_from_cdr(bad) is None


@pytest.mark.parametrize('offset,count', [(HEADER + 8, 2**32 - 1), (HEADER + 8, 10**5),
                                          (HEADER + WORLD_T0 - 4, 2**32 - 1),
                                          (HEADER + WORLD_T0 - 4, 10**6)])
def test_lengths_past_the_end_are_message_errors(offset, count) -> None:
    """A frame_id length or a sequence count beyond the buffer."""
    data = bytearray(serialize_message(_message(np.random.default_rng(4), 3, True, True)))
    data[offset:offset + 4] = struct.pack('<I', count)
    for decode in (conv.samples_from_cdr, conv.pose_samples_from_cdr):
        assert _outcome(decode, bytes(data))[0] is conv.MessageError


def test_a_count_other_than_num_samples_is_the_typed_size_error() -> None:
    msg = _message(np.random.default_rng(5), 3, True, True)
    msg.rotation = array.array('d', list(msg.rotation)[:-9])
    want = _outcome(conv.samples_from_msg, msg)
    assert want[0] is conv.MessageError and 'sizes inconsistent' in want[1]
    assert _outcome(conv.samples_from_cdr, serialize_message(msg)) == want


@pytest.mark.parametrize('field', ['sample_time_s', 'rotation', 'angular_velocity', 'position',
                                   'velocity'])
@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_non_finite_samples_are_message_errors_naming_the_field(field, bad) -> None:
    rng = np.random.default_rng(6)
    msg = _message(rng, 4, True, True)
    values = list(getattr(msg, field))
    values[int(rng.integers(len(values)))] = bad
    setattr(msg, field, array.array('d', values))
    data = serialize_message(msg)
    for typed, raw in ((conv.samples_from_msg, conv.samples_from_cdr),
                       (conv.pose_samples_from_msg, conv.pose_samples_from_cdr)):
        got = _outcome(raw, data)
        assert got[0] is conv.MessageError and f'PlantWingbeat.{field}' in got[1]
        assert got == _outcome(typed, msg)
    assert conv.wingbeat_index_from_cdr(data) == msg.wingbeat_index


@pytest.mark.parametrize('field,value,decode', [
    ('frequency_hz', 0.0, conv.samples_from_cdr), ('frequency_hz', -150.0, conv.samples_from_cdr),
    ('frequency_hz', math.nan, conv.samples_from_cdr),
    ('wingbeat_start_s', math.inf, conv.pose_samples_from_cdr),
])
def test_bad_scalars_are_message_errors_naming_the_field(field, value, decode) -> None:
    msg = _message(np.random.default_rng(7), 2, True, True)
    setattr(msg, field, value)
    typed = {conv.samples_from_cdr: conv.samples_from_msg,
             conv.pose_samples_from_cdr: conv.pose_samples_from_msg}[decode]
    got = _outcome(decode, serialize_message(msg))
    assert got[0] is conv.MessageError and f'PlantWingbeat.{field}' in got[1]
    assert got == _outcome(typed, msg)


def test_no_position_is_the_typed_no_position_error() -> None:
    msg = _message(np.random.default_rng(8), 2, False, False)
    got = _outcome(conv.pose_samples_from_cdr, serialize_message(msg))
    assert got[0] is conv.NoPositionError and got == _outcome(conv.pose_samples_from_msg, msg)
