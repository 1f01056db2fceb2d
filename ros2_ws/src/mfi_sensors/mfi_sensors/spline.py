"""A not-a-knot cubic spline on a uniform grid, in numpy (the ocelli's tabulated response curve).

The same spline as ``scipy.interpolate.CubicSpline(x, y)`` (default not-a-knot ends: the third
derivative continuous at the second and the second-to-last knot), with the same piecewise
polynomial coefficients (scipy's PPoly layout, highest power first), so that the ocelli node's
start does not import scipy.interpolate and scipy.optimize (0.2-0.3 s of CPU on the start-up's
critical path, docs/performance.md). tests/core/test_sensors_spline.py checks it against scipy.
ROS-free, numpy only.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Fewest knots of a not-a-knot cubic (with 3, scipy's CubicSpline fits one parabola instead).
MIN_KNOTS = 4


class UniformCubicSpline:
    """Not-a-knot cubic spline through (x, y), x strictly increasing (uniform in the ocelli's
    use; any increasing grid gives scipy's spline too).

    Attributes
    ----------
    x : (m,) knots; c : (4, m - 1) coefficients of each interval, highest power first, in the
    local coordinate x - x[i] (scipy's PPoly ``c``).
    """

    def __init__(self, x: ArrayLike, y: ArrayLike) -> None:
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.ndim != 1 or y.shape != x.shape or x.size < MIN_KNOTS:
            raise ValueError(f'spline: x and y must be 1-d of one length >= {MIN_KNOTS}')
        dx = np.diff(x)
        if not np.all(dx > 0):
            raise ValueError('spline: x must be strictly increasing')
        self.x = x
        self.c = _coefficients(x, y, dx, _slopes(x, y, dx))

    def __call__(self, xq: ArrayLike, nu: int = 0) -> NDArray[np.float64] | float:
        """Value (nu = 0) or first derivative (nu = 1) at xq; outside [x0, x_end] the end
        intervals' polynomials extend (as scipy's extrapolate=True)."""
        if nu not in (0, 1):
            raise ValueError(f'spline: derivative order nu = {nu}; allowed: 0 or 1')
        xq_arr = np.asarray(xq, dtype=float)
        i = np.clip(np.searchsorted(self.x, xq_arr, side='right') - 1, 0, self.c.shape[1] - 1)
        d = xq_arr - self.x[i]
        c0, c1, c2, c3 = (self.c[k, i] for k in range(4))
        out = ((c0 * d + c1) * d + c2) * d + c3 if nu == 0 else (3.0 * c0 * d + 2.0 * c1) * d + c2
        return float(out) if np.ndim(out) == 0 else out


def _slopes(x: NDArray, y: NDArray, dx: NDArray) -> NDArray[np.float64]:
    """Knot slopes s of the not-a-knot spline: a tridiagonal system (rows as scipy sets them)."""
    m = x.size
    slope = np.diff(y) / dx
    lower = np.zeros(m)  # a[i, i - 1]
    diag = np.zeros(m)
    upper = np.zeros(m)  # a[i, i + 1]
    b = np.zeros(m)
    lower[1:-1] = dx[1:]
    diag[1:-1] = 2.0 * (dx[:-1] + dx[1:])
    upper[1:-1] = dx[:-1]
    b[1:-1] = 3.0 * (dx[1:] * slope[:-1] + dx[:-1] * slope[1:])
    d0 = x[2] - x[0]  # not-a-knot at x[1]
    diag[0], upper[0] = dx[1], d0
    b[0] = ((dx[0] + 2.0 * d0) * dx[1] * slope[0] + dx[0] ** 2 * slope[1]) / d0
    d1 = x[-1] - x[-3]  # not-a-knot at x[-2]
    lower[-1], diag[-1] = d1, dx[-2]
    b[-1] = (dx[-1] ** 2 * slope[-2] + (2.0 * d1 + dx[-1]) * dx[-2] * slope[-1]) / d1
    return _solve_tridiagonal(lower, diag, upper, b)


def _solve_tridiagonal(lower: NDArray, diag: NDArray, upper: NDArray,
                       b: NDArray) -> NDArray[np.float64]:
    """Thomas algorithm (no pivoting): the interior rows are diagonally dominant (2 (h + h)
    against h + h); after the first not-a-knot row is eliminated the pivots stay of order h
    (on a uniform grid: h, then 2 h, ...), so no pivoting is needed (checked against scipy)."""
    m = b.size
    cp = np.empty(m)
    dp = np.empty(m)
    cp[0] = upper[0] / diag[0]
    dp[0] = b[0] / diag[0]
    for i in range(1, m):
        den = diag[i] - lower[i] * cp[i - 1]
        cp[i] = upper[i] / den
        dp[i] = (b[i] - lower[i] * dp[i - 1]) / den
    s = np.empty(m)
    s[-1] = dp[-1]
    for i in range(m - 2, -1, -1):
        s[i] = dp[i] - cp[i] * s[i + 1]
    return s


def _coefficients(x: NDArray, y: NDArray, dx: NDArray, s: NDArray) -> NDArray[np.float64]:
    """Cubic Hermite coefficients of each interval from the knot values and slopes."""
    slope = np.diff(y) / dx
    t = (s[:-1] + s[1:] - 2.0 * slope) / dx
    c = np.empty((4, x.size - 1))
    c[0] = t / dx
    c[1] = (slope - s[:-1]) / dx - t
    c[2] = s[:-1]
    c[3] = y[:-1]
    return c
