"""The one kinematic command (mfi_common.command): validation names the field and the range,
saturation is the only clip, and the message interface agrees with the core's constants."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from mfi_common.command import (
    INPUT_LIMIT,
    PARAMETER_NAMES,
    CommandError,
    KinematicCommand,
    check_frequency,
    check_parameters,
    saturate,
)
from mfi_common.errors import MfiCommonError
from mfi_common.timing import WINGBEAT_FREQUENCY_HZ

pytestmark = pytest.mark.core

MSG = Path(__file__).resolve().parents[2] / 'ros2_ws' / 'src' / 'mfi_msgs' / 'msg'


def test_input_limit_and_frequency_are_the_papers():
    # Paper Sec. V: Eq. 11 is parameterised on [-1, 1]^3; Secs. I and IV: the MFI flaps at 150 Hz.
    assert INPUT_LIMIT == 1.0
    assert PARAMETER_NAMES == ('gamma', 'alpha_l', 'alpha_r')
    assert WINGBEAT_FREQUENCY_HZ == 150.0


@pytest.mark.parametrize(('kwargs', 'field'), [
    ({'frequency_hz': 0.0}, 'command.frequency_hz'),
    ({'frequency_hz': -150.0}, 'command.frequency_hz'),
    ({'frequency_hz': float('inf')}, 'command.frequency_hz'),
    ({'alpha_l': float('nan')}, 'command.alpha_l'),
    ({'gamma': 3.0}, 'command.gamma'),
    ({'alpha_r': -1.0000001}, 'command.alpha_r'),
    ({'alpha_r': float('-inf')}, 'command.alpha_r'),
])
def test_bad_command_is_an_error_naming_the_field_and_range(kwargs, field):
    with pytest.raises(CommandError, match=re.escape(field)) as err:
        KinematicCommand(**kwargs)
    assert issubclass(CommandError, MfiCommonError) and issubclass(CommandError, ValueError)
    if field != 'command.frequency_hz':
        assert '[-1.0, 1.0]' in str(err.value)


def test_command_holds_its_values_and_the_box_edges_are_admissible():
    c = KinematicCommand(1.0, -1.0, 0.25, 140.0, index=7)
    assert c.params == (1.0, -1.0, 0.25) and c.frequency_hz == 140.0 and c.index == 7
    d = KinematicCommand()
    assert d.params == (0.0, 0.0, 0.0) and d.frequency_hz == WINGBEAT_FREQUENCY_HZ
    assert isinstance(KinematicCommand(np.float32(0.5)).gamma, float)


def test_saturate_is_the_clip_to_the_box_on_random_demands():
    rng = np.random.default_rng(11)
    u = rng.normal(scale=3.0, size=(500, 3))
    s = saturate(u)
    inside = np.abs(u) <= 1.0
    np.testing.assert_array_equal(s[inside], u[inside])  # inside: untouched
    np.testing.assert_array_equal(s[~inside], np.sign(u[~inside]))  # outside: the nearest edge
    check_parameters(s)  # every saturated demand is an admissible command
    for row in s[:20]:
        KinematicCommand(*row)
    np.testing.assert_array_equal(saturate(u, 0.4), np.clip(u, -0.4, 0.4))


def test_check_parameters_names_the_first_offending_entry():
    u = np.zeros((4, 3))
    u[2, 1] = -1.5
    with pytest.raises(CommandError, match=r'u\[2\]\.alpha_l = -1\.5'):
        check_parameters(u, 'u')
    with pytest.raises(CommandError, match=r'shape \(\.\.\., 3\)'):
        check_parameters(np.zeros((4, 2)))
    with pytest.raises(CommandError, match=r'frequency_hz'):
        check_frequency([150.0, float('nan')])
    np.testing.assert_array_equal(check_parameters([0.5, -1.0, 1.0]), [0.5, -1.0, 1.0])


def _msg_constants(name: str) -> dict[str, float]:
    out = {}
    for line in (MSG / f'{name}.msg').read_text().splitlines():
        m = re.match(r'^float64\s+([A-Z_]+)\s*=\s*([-+0-9.eE]+)', line.strip())
        if m:
            out[m.group(1)] = float(m.group(2))
    return out


def test_message_constants_agree_with_the_core():
    """The .msg files cannot import the core's constants; hold them equal here."""
    from mfi_sim.params import INPUT_LIMIT_UNM

    k = _msg_constants('KinematicCommand')
    assert (k['PARAM_MIN'], k['PARAM_MAX']) == (-INPUT_LIMIT, INPUT_LIMIT)
    assert k['NOMINAL_FREQUENCY_HZ'] == WINGBEAT_FREQUENCY_HZ
    assert _msg_constants('ThoraxWingbeat')['INPUT_LIMIT_UNM'] == INPUT_LIMIT_UNM
