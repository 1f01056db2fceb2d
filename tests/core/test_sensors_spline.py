"""The numpy not-a-knot spline against scipy's CubicSpline, and the polished Prop. 1 extremes
against scipy's L-BFGS-B from the same grid point (independent implementations)."""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize

from mfi_sensors.ocelli import (
    SECANT_GRID_FRAC,
    SECANT_GRID_R33,
    Ocelli,
    OcelliConfig,
    _polish,
)
from mfi_sensors.spline import MIN_KNOTS, UniformCubicSpline

pytestmark = pytest.mark.core


@pytest.mark.parametrize('seed', range(6))
@pytest.mark.parametrize('m', [MIN_KNOTS, 5, 17, 1201])
def test_spline_equals_scipys_not_a_knot_spline(seed, m):
    rng = np.random.default_rng(seed)
    x = np.linspace(-1.0, 1.0, m) if seed % 2 == 0 else np.sort(rng.uniform(-1, 1, m))
    y = np.tanh(3 * x) + 0.1 * rng.standard_normal(m)
    ours, ref = UniformCubicSpline(x, y), CubicSpline(x, y)
    scale = np.abs(ref.c).max()
    np.testing.assert_allclose(ours.c, ref.c, rtol=0, atol=1e-9 * scale)
    xq = rng.uniform(-1.2, 1.2, 500)  # inside and beyond the knots (the end cubics extend)
    for nu in (0, 1):
        np.testing.assert_allclose(ours(xq, nu), ref(xq, nu), rtol=1e-9,
                                   atol=1e-9 * np.abs(ref(xq, nu)).max())


def test_spline_reproduces_a_cubic_exactly():
    """Not-a-knot ends reproduce any cubic (a closed form, without scipy)."""
    x = np.linspace(0.0, 2.0, 11)
    f = lambda t: 0.5 * t**3 - t**2 + 3 * t - 1  # noqa: E731
    s = UniformCubicSpline(x, f(x))
    t = np.linspace(-0.5, 2.5, 41)
    np.testing.assert_allclose(s(t), f(t), atol=1e-12)
    np.testing.assert_allclose(s(t, 1), 1.5 * t**2 - 2 * t + 3, atol=1e-11)
    assert isinstance(s(1.0), float)


@pytest.mark.parametrize('x, y, nu', [
    (np.linspace(0, 1, 3), np.zeros(3), 0),
    (np.array([0.0, 1.0, 1.0, 2.0]), np.zeros(4), 0),
    (np.linspace(0, 1, 5), np.zeros(4), 0),
    (np.linspace(0, 1, 5), np.zeros(5), 2),
])
def test_spline_rejects_bad_input(x, y, nu):
    with pytest.raises(ValueError, match='spline'):
        UniformCubicSpline(x, y)(0.5, nu)


@pytest.mark.parametrize('elevation_deg', [25.0, 30.0, 40.0])
def test_polished_extremes_match_lbfgsb_from_the_same_grid_point(elevation_deg):
    oc = Ocelli(OcelliConfig(elevation_rad=np.deg2rad(elevation_deg)))

    def gain(r33, frac):
        return oc.secant_gain(r33, frac * np.sqrt(np.maximum(1.0 - r33**2, 0.0)))

    r33 = np.linspace(-1.0, 1.0, SECANT_GRID_R33)
    frac = np.linspace(0.0, 1.0, SECANT_GRID_FRAC)
    R33, F = np.meshgrid(r33, frac, indexing='ij')
    K = gain(R33, F)
    k = oc.constants
    for sign, idx, ours in ((1.0, np.argmin(K), k.k_min), (-1.0, np.argmax(K), k.k_max)):
        i, j = np.unravel_index(idx, K.shape)
        res = minimize(lambda p, s=sign: s * float(gain(np.clip(p[:1], -1, 1),
                                                        np.clip(p[1:], 0, 1))[0]),
                       x0=np.array([R33[i, j], F[i, j]]), method='L-BFGS-B',
                       bounds=[(-1.0, 1.0), (0.0, 1.0)])
        ref = sign * min(sign * K[i, j], res.fun)
        assert abs(ours - ref) < 1e-8
        assert sign * ours <= sign * ref + 1e-12  # at least as extreme as L-BFGS-B found
        assert sign * ours <= sign * K[i, j]      # never worse than the grid



def test_polish_finds_a_minimum_within_its_reach_to_round_off():
    """A quadratic bowl whose minimum is within one coarse step of the start: found to 1e-20
    (the reach is 4/3 of a step: the rounds' half-widths sum to h (1 + 1/4 + ...))."""
    f = lambda a, b: (a - 0.3) ** 2 + (b - 0.7) ** 2  # noqa: E731
    assert _polish(f, (0.25, 0.5), (0.2, 0.2)) < 1e-20
    assert _polish(f, (0.0, 0.0), (0.1, 0.1)) > 0.01  # beyond the reach: a local polish only
