"""Eq. 11, written once (mfi_sim.kinematics.motion_tensor): its closed form, its derivatives, and
the plant kernel's feed-forward inputs, which fly from the same definition."""

from __future__ import annotations

import numpy as np
import pytest

from mfi_common.timing import WINGBEAT_FREQUENCY_HZ
from mfi_sim import thorax
from mfi_sim.kinematics import desired_angles, desired_motion, g_basis
from mfi_sim.params import ThoraxParams
from mfi_sim.plant import BatchPlant

pytestmark = pytest.mark.core

A_S, A_R = np.pi / 3.0, np.pi / 4.0  # paper Eq. 11


def eq11(theta, gamma, alpha_l, alpha_r):
    """The paper's Eq. 11, typed in again: angles [wing, (phi, varphi)] at theta."""
    g = 0.3 * np.sin(theta / 2) - 0.1 * np.sin(3 * theta / 2)
    return np.array([
        [A_S * (np.cos(theta) + gamma / 2 * g), A_R * (np.sin(theta) + alpha_l * g)],
        [A_S * (np.cos(theta) - gamma / 2 * g), A_R * (np.sin(theta) + alpha_r * g)],
    ])


def test_angles_are_eq11_and_derivatives_are_its_time_derivatives():
    rng = np.random.default_rng(21)
    for _ in range(20):
        p = rng.uniform(-1, 1, 3)
        omega = rng.uniform(0.5, 1.5)  # rad per time unit
        t = rng.uniform(0.0, 2 * np.pi / omega, 7)
        q, qd, qdd = desired_motion(omega * t, omega, *p)
        expected = np.array([eq11(omega * ti, *p) for ti in t])
        np.testing.assert_allclose(q, expected, atol=1e-15)
        h = 1e-4  # central differences in time: error h^2 q''' / 6 ~ 1e-9
        fd1 = (np.array([eq11(omega * (ti + h), *p) for ti in t])
               - np.array([eq11(omega * (ti - h), *p) for ti in t])) / (2 * h)
        fd2 = (np.array([eq11(omega * (ti + h), *p) for ti in t]) - 2 * expected
               + np.array([eq11(omega * (ti - h), *p) for ti in t])) / h**2
        np.testing.assert_allclose(qd, fd1, atol=1e-8)
        np.testing.assert_allclose(qdd, fd2, atol=1e-6)
        np.testing.assert_allclose(desired_angles(g_basis(omega * t), tuple(p)), q, atol=1e-15)


def test_motion_is_continuous_across_wingbeats_whatever_the_parameters():
    """g, g', g'' vanish at theta = 0 and 2 pi: the end of a wingbeat under one command is the
    start of the next under any other (position, rate, acceleration)."""
    rng = np.random.default_rng(22)
    for _ in range(10):
        p1, p2 = rng.uniform(-1, 1, (2, 3))
        end = desired_motion(2 * np.pi, 1.0, *p1)
        start = desired_motion(0.0, 1.0, *p2)
        for a, b in zip(end, start, strict=True):
            np.testing.assert_allclose(a, b, atol=1e-15)


def test_kernel_feedforward_inputs_equal_the_inverse_dynamics_of_kinematics():
    """Random commands and frequencies: every thorax input the kernel flies is the saturated
    inverse dynamics T0^-1 (M0 q'' + B0 q' + K0 q) of desired_motion, to rounding."""
    rng = np.random.default_rng(23)
    n_insects = 8
    th = ThoraxParams()
    mats = thorax.ThoraxMatrices(
        *(np.array(m) for m in (th.M0_mg_mm2, th.B0_mg_mm2_ms, th.K0_uNm_rad, th.T0)))
    plant = BatchPlant(n_insects=n_insects)
    n = plant.steps_per_wingbeat
    theta = 2 * np.pi * np.arange(1, n + 1) / n  # the samples: ends of the fine steps
    saturated = 0
    for _ in range(3):
        U = rng.uniform(-1, 1, (n_insects, 3))
        f = WINGBEAT_FREQUENCY_HZ * rng.uniform(0.9, 1.1, n_insects)  # above ~152 Hz: saturates
        wb = plant.step_wingbeat(U, f)
        for i in range(n_insects):
            w = 2 * np.pi * f[i] * 1e-3  # rad/ms, the thorax's time unit
            u = thorax.feedforward_inputs(mats, *desired_motion(theta, w, *U[i]))
            expected = np.clip(u, -th.input_limit_uNm, th.input_limit_uNm)  # actuator limit
            saturated += int(np.any(np.abs(u) > th.input_limit_uNm))
            np.testing.assert_allclose(wb.thorax_input_uNm[i], expected, rtol=0, atol=1e-11)
    assert saturated > 0  # the actuator limit was exercised too
