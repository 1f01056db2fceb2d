"""Ocelli: four photoreceptors comparing sky brightness (paper Sec. III-A, Eqs. 2-5).

Geometry (body frame B, FLU)
----------------------------
Four receptors share the elevation ``e`` above the body x-y plane (a pyramid with its vertex at
the head). Azimuths are chosen so that the pairwise differences of Eq. 2 measure the entries of
the third row of ``R`` the paper names::

    P1: azimuth  90 deg (left)     P2: azimuth 270 deg (right)    y1 = I(P1) - I(P2)  ~ k r32
    P3: azimuth   0 deg (front)    P4: azimuth 180 deg (back)     y2 = I(P3) - I(P4)  ~ k r31

The light source sits at fixed-frame ``(0, 0, 1)``; in body coordinates it is
``s = R^T e3 = (r31, r32, r33)``. A receptor with axis ``p`` sees the source at angle ``beta`` with
``cos(beta) = p . s``; for P1/P2 ``cos(beta) = sin(e) r33 +- cos(e) r32``, for P3/P4
``sin(e) r33 +- cos(e) r31``. With the Z-Y-X convention ``r32 = cos(pitch) sin(roll)`` (roll) and
``r31 = -sin(pitch)`` (minus pitch): a positive roll lifts the left receptor towards the source
(y1 > 0); a positive pitch (nose down in FLU) lowers the front receptor (y2 < 0).

Sky and receptor model
----------------------
The sky radiance depends only on the angle from the source (``c = d . s`` for a view direction
``d``). ``'horizon'``: a bright sky over a dark ground with a blurred horizon,
``L(c) = L_g + (L_s - L_g) sigmoid(c / w)``; ``'cosine'``: ``L(c) = L_g + (L_s - L_g)(1 + c)/2``,
for which the ocelli are exactly linear in ``r`` (a closed-form check). Each receptor integrates
the radiance over a cone of half-angle ``alpha`` around its axis with a Lambertian (cosine)
sensitivity, normalised to a unit weight sum (I is a mean radiance, relative units). The cone
integral is a fixed quadrature (Gauss-Legendre in the off-axis angle, uniform in azimuth)
precomputed once. Because the sky is symmetric about the source axis the cone integral depends
on ``beta`` only, so the default ``method='table'`` tabulates ``G(cos beta)`` with that quadrature
on a fine grid and evaluates a cubic spline at ``p_i . s`` (four look-ups per sample, about 50x
faster than ``method='quadrature'``, which integrates every node in body coordinates at every
sample and serves as the cross-check).

Because ``L`` increases with ``c`` the receptor output ``G(cos beta)`` decreases monotonically with
``beta`` (the hypothesis of Proposition 1). By the mean value theorem ``y1 = G(a + h) - G(a - h) =
k r32`` with ``a = sin(e) r33``, ``h = cos(e) r32`` and ``k`` the secant slope ``cos(e) (G(a + h) -
G(a - h)) / h``; :func:`proposition1_constants` bounds that slope over every attitude (``(r32,
r33)`` anywhere in the unit disc), which gives ``k_min`` and ``k_max``, and ``k_o = 2 cos(e)
G'(sin(e))`` is its limit as ``r33 -> 1``.

Calibration
-----------
Outputs are averaged over the wingbeat's samples (a photodiode front end low-passes far below the
150 Hz flapping). Estimates: ``pitch = asin(-y2 / k_o)``, ``roll = asin(y1 / (k_o cos(pitch)))``,
arguments clipped to [-1, 1]. Near hover this inverts ``r31 = -sin(pitch)``, ``r32 = cos(pitch)
sin(roll)`` to third order; for large angles the estimate is too small but keeps the sign of
``r32`` / ``-r31`` (Proposition 1 with ``k_min > 0``), i.e. the sign of the roll and pitch errors,
so a controller acting on it still turns the insect towards upright.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cache, cached_property
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import (
    check_rotations,
    require_choice,
    require_int_range,
    require_range,
)
from .noise import NoiseModel
from .spline import UniformCubicSpline

# Receptor elevation above the body x-y plane: 30 deg is the common choice in ocellar models
# [physics notes, "Four receptors at 30 deg elevation, 90 deg apart"].
DEFAULT_ELEVATION_RAD = np.deg2rad(30.0)
# Acceptance half-angle: ocelli are wide-angle receptors [paper Sec. III-A, lit: Schuppe and
# Hengstenberg 1993]; 45 deg makes every cone straddle the horizon over the attitudes near hover
# and upside down, so the outputs never saturate to a flat zero slope [assumed].
DEFAULT_ACCEPTANCE_HALF_ANGLE_RAD = np.deg2rad(45.0)
# Relative radiance of the sky and the ground (dimensionless; the sky is the unit). Dark ground at
# 5 % of the sky [assumed, typical albedo-lit ground against open sky].
DEFAULT_SKY_RADIANCE = 1.0
DEFAULT_GROUND_RADIANCE = 0.05
# Blur of the horizon in units of the sine of the elevation from the source equator: 0.1 is about
# 6 deg [assumed; a smooth horizon keeps the response differentiable].
DEFAULT_HORIZON_WIDTH = 0.1
# Quadrature sizes over the acceptance cone: 12 x 24 nodes keep the cone integral within ~1e-5 of
# full scale of a 40 x 80 rule for the default sky (checked in tests/core/test_sensors_ocelli.py).
DEFAULT_N_POLAR = 12
DEFAULT_N_AZIMUTH = 24
# Default noise: 1 % of full scale [physics notes, "ocelli 1% of full scale"].
DEFAULT_NOISE_FRACTION = 0.01

# Receptor azimuths in the body x-y plane [rad]: P1 left, P2 right, P3 front, P4 back (see module
# docstring: y1 ~ r32, y2 ~ r31).
RECEPTOR_AZIMUTHS_RAD = (0.5 * np.pi, 1.5 * np.pi, 0.0, np.pi)
# Grid of the tabulated response curve (points on cos(beta) in [-1, 1]): the cubic spline on it is
# accurate to better than 1e-8 of full scale for the default sky.
RESPONSE_GRID_POINTS = 1201
# Attitude grid used to locate the extreme secant slopes before polishing them.
SECANT_GRID_R33 = 241
SECANT_GRID_FRAC = 120
# Guard on cos(pitch) when converting y1 to roll (rad-free; avoids 0/0 at pitch = +-90 deg).
MIN_COS_PITCH = 1e-6


@dataclass(frozen=True)
class OcelliConfig:
    """Ocelli geometry, sky model and noise.

    Attributes
    ----------
    elevation_rad : float
        Common receptor elevation above the body x-y plane [rad], in (0, pi/2).
    acceptance_half_angle_rad : float
        Half-angle of each receptor's acceptance cone [rad], in (0, pi/2]; must exceed
        ``elevation_rad`` for the horizon sky (else the upright receptors see only sky and the
        response near hover is flat).
    sky_model : str
        ``'horizon'`` (bright sky, dark ground, blurred horizon) or ``'cosine'`` (linear in
        the cosine of the angle from the source; makes the ocelli exactly linear).
    sky_radiance, ground_radiance : float
        Relative radiances, ``0 <= ground_radiance < sky_radiance``.
    horizon_width : float
        Horizon blur (in sine-of-elevation units), in (0, 1]; ``'horizon'`` only.
    n_polar, n_azimuth : int
        Quadrature nodes over the cone (off-axis angle, azimuth), in [2, 64] and [4, 256].
    method : str
        ``'table'`` (spline of the tabulated cone integral, default) or ``'quadrature'`` (direct
        per-node integration in body coordinates; same rule, slower).
    noise : NoiseModel
        Per-wingbeat noise of (y1, y2) in fractions of full scale (see :attr:`Ocelli.full_scale`).
    """

    elevation_rad: float = DEFAULT_ELEVATION_RAD
    acceptance_half_angle_rad: float = DEFAULT_ACCEPTANCE_HALF_ANGLE_RAD
    sky_model: str = 'horizon'
    sky_radiance: float = DEFAULT_SKY_RADIANCE
    ground_radiance: float = DEFAULT_GROUND_RADIANCE
    horizon_width: float = DEFAULT_HORIZON_WIDTH
    n_polar: int = DEFAULT_N_POLAR
    n_azimuth: int = DEFAULT_N_AZIMUTH
    method: str = 'table'
    noise: NoiseModel = field(default_factory=lambda: NoiseModel(std=DEFAULT_NOISE_FRACTION))

    def __post_init__(self) -> None:
        require_range(
            'ocelli.elevation_rad',
            self.elevation_rad,
            0.0,
            0.5 * np.pi,
            low_open=True,
            high_open=True,
        )
        require_range(
            'ocelli.acceptance_half_angle_rad',
            self.acceptance_half_angle_rad,
            0.0,
            0.5 * np.pi,
            low_open=True,
        )
        require_choice('ocelli.sky_model', self.sky_model, ('horizon', 'cosine'))
        require_range(
            'ocelli.sky_radiance', self.sky_radiance, 0.0, np.inf, low_open=True, high_open=True
        )
        require_range(
            'ocelli.ground_radiance', self.ground_radiance, 0.0, self.sky_radiance, high_open=True
        )
        require_range('ocelli.horizon_width', self.horizon_width, 0.0, 1.0, low_open=True)
        if self.sky_model == 'horizon':
            require_range(
                'ocelli.acceptance_half_angle_rad',
                self.acceptance_half_angle_rad,
                self.elevation_rad,
                0.5 * np.pi,
                low_open=True,
            )
        require_int_range('ocelli.n_polar', self.n_polar, 2, 64)
        require_int_range('ocelli.n_azimuth', self.n_azimuth, 4, 256)
        require_choice('ocelli.method', self.method, ('table', 'quadrature'))
        if not isinstance(self.noise, NoiseModel):
            raise TypeError('ocelli.noise must be a NoiseModel')
        self.noise.check_channels(2, 'ocelli')


class Proposition1Constants(NamedTuple):
    """Proposition 1 constants: ``k_min r <= y <= k_max r`` (r >= 0), ``y -> k_o r`` as r33 -> 1.

    All in relative radiance units per unit of ``r`` (the same unit as ``y1``, ``y2``).
    """

    k_min: float
    k_o: float
    k_max: float


class OcelliReading(NamedTuple):
    """One wingbeat of the ocelli (leading axes as the input minus the sample axis).

    Attributes
    ----------
    receptors : ndarray, shape (..., 4)
        Wingbeat-mean intensities I(P1..P4) [relative radiance], noise-free.
    raw : ndarray, shape (..., 2)
        (y1, y2) of Eq. 2, wingbeat means, with noise, bias and scale error.
    roll_pitch_rad : ndarray, shape (..., 2)
        Calibrated (roll, pitch) estimates [rad].
    """

    receptors: NDArray[np.float64]
    raw: NDArray[np.float64]
    roll_pitch_rad: NDArray[np.float64]


def _receptor_axes(elevation_rad: float) -> NDArray[np.float64]:
    """Unit axes of P1..P4 in body coordinates, shape (4, 3)."""
    az = np.asarray(RECEPTOR_AZIMUTHS_RAD)
    ce, se = np.cos(elevation_rad), np.sin(elevation_rad)
    return np.stack([ce * np.cos(az), ce * np.sin(az), np.full(4, se)], axis=-1)


def _cone_rule(
    half_angle_rad: float, n_polar: int, n_azimuth: int
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Quadrature over a cone around the local +z axis with Lambertian weighting.

    Returns
    -------
    directions : ndarray, shape (m, 3)
        Unit node directions in the cone's local frame (z = receptor axis), m = n_polar n_azimuth.
    weights : ndarray, shape (m,)
        Weights proportional to cos(t) sin(t) dt dphi, summing to 1.
    """
    x, w = np.polynomial.legendre.leggauss(n_polar)
    t = 0.5 * half_angle_rad * (x + 1.0)
    wt = 0.5 * half_angle_rad * w * np.cos(t) * np.sin(t)
    # Azimuth nodes offset by half a step so the rule is mirror-symmetric about the local x-z
    # plane (keeps y1 exactly zero when r32 = 0).
    phi = 2.0 * np.pi * (np.arange(n_azimuth) + 0.5) / n_azimuth
    T, P = np.meshgrid(t, phi, indexing='ij')
    dirs = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], axis=-1).reshape(
        -1, 3
    )
    weights = np.repeat(wt, n_azimuth)
    return dirs, weights / weights.sum()


def _local_frame(axis: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation (3, 3) with third column ``axis`` and first column in the vertical plane."""
    z = axis / np.linalg.norm(axis)
    horiz = np.array([z[0], z[1], 0.0])
    if np.linalg.norm(horiz) < 1e-12:
        horiz = np.array([1.0, 0.0, 0.0])
    # e1: "up along the receptor's meridian"; e2 completes a right-handed frame.
    e1 = np.array([0.0, 0.0, 1.0]) - z[2] * z
    if np.linalg.norm(e1) < 1e-12:
        e1 = horiz
    e1 = e1 / np.linalg.norm(e1)
    e2 = np.cross(z, e1)
    return np.stack([e1, e2, z], axis=-1)


def _uniform_spline(x, x0, inv_h, coef, out):
    """Piecewise cubic on a uniform grid, at the points x (k,) into out (k,).

    ``coef`` (4, m - 1) holds scipy's PPoly coefficients (highest power first) of the m - 1
    intervals starting at ``x0 + i / inv_h``; the same polynomial scipy evaluates, without its
    per-call overhead (searchsorted and dispatch cost more than the four look-ups).
    """
    last = coef.shape[1] - 1
    h = 1.0 / inv_h
    for j in range(x.shape[0]):
        u = (x[j] - x0) * inv_h
        i = int(np.floor(u))
        if i < 0:
            i = 0
        elif i > last:
            i = last
        d = x[j] - (x0 + i * h)
        out[j] = ((coef[0, i] * d + coef[1, i]) * d + coef[2, i]) * d + coef[3, i]


@cache
def _eval_uniform_spline():
    """:func:`_uniform_spline` compiled by numba (cached on disk), built on first use: importing
    this module (for OcelliConfig, as every sensor node's parameter table does) loads no numba."""
    import numba as nb

    return nb.njit(cache=True)(_uniform_spline)


class Ocelli:
    """The ocelli sensor model (one definition for single insects and batches).

    Parameters
    ----------
    config : OcelliConfig
    """

    def __init__(self, config: OcelliConfig | None = None) -> None:
        self.config = config if config is not None else OcelliConfig()
        c = self.config
        self._axes = _receptor_axes(c.elevation_rad)
        local, self._weights = _cone_rule(c.acceptance_half_angle_rad, c.n_polar, c.n_azimuth)
        self._local_dirs = local
        # Node directions of every receptor in body coordinates, shape (4, m, 3).
        self._nodes = np.stack([local @ _local_frame(p).T for p in self._axes])

    # --- sky and response -------------------------------------------------------------------
    def sky(self, cos_from_source: ArrayLike) -> NDArray[np.float64]:
        """Sky radiance [relative] as a function of the cosine of the angle from the source."""
        c = self.config
        x = np.asarray(cos_from_source, dtype=float)
        span = c.sky_radiance - c.ground_radiance
        if c.sky_model == 'cosine':
            return c.ground_radiance + span * 0.5 * (1.0 + x)
        # sigmoid(u) = (1 + tanh(u / 2)) / 2, overflow-free.
        return c.ground_radiance + span * 0.5 * (1.0 + np.tanh(0.5 * x / c.horizon_width))

    def response(self, cos_beta: ArrayLike) -> NDArray[np.float64]:
        """Receptor output G(cos beta) [relative radiance], axis at angle beta from the source.

        Evaluates the cone quadrature directly (the sky is symmetric about the source axis, so the
        output depends on beta only, up to the quadrature's small azimuthal anisotropy).

        Parameters
        ----------
        cos_beta : array_like, shape (k,)
            Cosines of the receptor axis' angle from the source, in [-1, 1].

        Returns
        -------
        ndarray, shape (k,)
        """
        cb = np.clip(np.atleast_1d(np.asarray(cos_beta, dtype=float)), -1.0, 1.0)
        sb = np.sqrt(1.0 - cb**2)
        # Receptor axis p = (sin beta, 0, cos beta) with the source along +z.
        d = self._local_dirs
        # Local frame: e1 towards the source along the meridian, e2 = y, e3 = p.
        e1 = np.stack([-cb, np.zeros_like(cb), sb], axis=-1)
        cos_nodes = d[None, :, 0] * e1[:, None, 2] + d[None, :, 2] * cb[:, None]
        return self.sky(cos_nodes) @ self._weights

    @cached_property
    def full_scale(self) -> float:
        """Span G(1) - G(-1) of one receptor [relative radiance]; bounds |y1| and |y2|."""
        g = self.response(np.array([1.0, -1.0]))
        return float(g[0] - g[1])

    @cached_property
    def _spline(self) -> UniformCubicSpline:
        grid = np.linspace(-1.0, 1.0, RESPONSE_GRID_POINTS)
        return UniformCubicSpline(grid, self.response(grid))

    @cached_property
    def _spline_table(self) -> tuple[float, float, NDArray[np.float64]]:
        """(first knot, 1 / knot spacing, PPoly coefficients) of the uniform-grid spline."""
        spl = self._spline
        x = spl.x
        return float(x[0]), float((x.size - 1) / (x[-1] - x[0])), np.ascontiguousarray(spl.c)

    def secant_gain(self, r33: ArrayLike, r_other: ArrayLike) -> NDArray[np.float64]:
        """Gain ``k = y / r`` of a receptor pair from the response curve (Prop. 1 secant slope).

        Parameters
        ----------
        r33 : array_like
            Third diagonal entry of R.
        r_other : array_like, same shape
            ``r32`` (for y1) or ``r31`` (for y2); where it is ~0 the derivative limit is used.

        Returns
        -------
        ndarray
            ``(G(a + h) - G(a - h)) / r`` with ``a = sin(e) r33``, ``h = cos(e) r``.
        """
        e = self.config.elevation_rad
        ce, se = np.cos(e), np.sin(e)
        r33 = np.asarray(r33, dtype=float)
        r = np.asarray(r_other, dtype=float)
        a = se * r33
        h = ce * r
        spl = self._spline
        small = np.abs(h) < 1e-7
        safe_r = np.where(small, 1.0, r)
        sec = (spl(np.clip(a + h, -1, 1)) - spl(np.clip(a - h, -1, 1))) / safe_r
        return np.where(small, 2.0 * ce * spl(a, 1), sec)

    @cached_property
    def constants(self) -> Proposition1Constants:
        """Proposition 1 constants from the response curve (:func:`proposition1_constants`)."""
        return _derive_constants(self)

    # --- per-sample model -------------------------------------------------------------------
    def receptor_intensities(self, R: ArrayLike) -> NDArray[np.float64]:
        """Intensities I(P1..P4) [relative radiance] per attitude, (..., 3, 3) -> (..., 4)."""
        R = np.asarray(R, dtype=float)
        source_body = R[..., 2, :]  # R^T e3 = third row of R
        if self.config.method == 'table':
            cos_beta = np.clip(source_body @ self._axes.T, -1.0, 1.0)
            flat = np.ascontiguousarray(cos_beta).reshape(-1)
            out = np.empty_like(flat)
            x0, inv_h, coef = self._spline_table
            _eval_uniform_spline()(flat, x0, inv_h, coef, out)
            return out.reshape(cos_beta.shape)
        cos_nodes = np.einsum('...k,pmk->...pm', source_body, self._nodes)
        return self.sky(cos_nodes) @ self._weights

    def signals(self, R: ArrayLike) -> NDArray[np.float64]:
        """Noise-free Eq. 2 outputs (y1, y2) at each attitude, shape (..., 3, 3) -> (..., 2)."""
        intensity = self.receptor_intensities(R)
        return np.stack(
            [intensity[..., 0] - intensity[..., 1], intensity[..., 2] - intensity[..., 3]], axis=-1
        )

    def estimate(self, raw: ArrayLike) -> NDArray[np.float64]:
        """Calibrated (roll, pitch) [rad] from (y1, y2), shape (..., 2) -> (..., 2)."""
        raw = np.asarray(raw, dtype=float)
        k_o = self.constants.k_o
        if raw.shape == (2,):  # one wingbeat: the same formulas on Python floats (no ufunc cost)
            y1, y2 = raw.tolist()
            p = math.asin(min(1.0, max(-1.0, -y2 / k_o)))
            cp = max(math.cos(p), MIN_COS_PITCH)
            return np.array([math.asin(min(1.0, max(-1.0, y1 / (k_o * cp)))), p])
        pitch = np.arcsin(np.clip(-raw[..., 1] / k_o, -1.0, 1.0))
        cos_pitch = np.maximum(np.cos(pitch), MIN_COS_PITCH)
        roll = np.arcsin(np.clip(raw[..., 0] / (k_o * cos_pitch), -1.0, 1.0))
        return np.stack([roll, pitch], axis=-1)

    def measure(self, R: ArrayLike, rng: np.random.Generator | None = None) -> OcelliReading:
        """One wingbeat: average the receptor outputs over the samples, add noise, calibrate.

        Parameters
        ----------
        R : array_like, shape (..., n, 3, 3)
            Body-to-fixed rotations at the wingbeat's fine-step samples.
        rng : numpy.random.Generator, optional
            Needed if the noise model has ``std > 0``.

        Returns
        -------
        OcelliReading
        """
        R = check_rotations(R)
        intensity = self.receptor_intensities(R)
        receptors = intensity.sum(axis=-2) / intensity.shape[-2]  # = mean, without its overhead
        clean = np.stack(
            [receptors[..., 0] - receptors[..., 1], receptors[..., 2] - receptors[..., 3]], axis=-1
        )
        raw = self.config.noise.apply(clean, rng, unit=self.full_scale)
        return OcelliReading(receptors, raw, self.estimate(raw))


def _derive_constants(oc: Ocelli) -> Proposition1Constants:
    """Extreme secant gains over the unit disc of (r33, r) and the r33 -> 1 limit."""
    ce, se = np.cos(oc.config.elevation_rad), np.sin(oc.config.elevation_rad)
    k_o = float(2.0 * ce * oc._spline(se, 1))

    def gain(r33: NDArray[np.float64], frac: NDArray[np.float64]) -> NDArray[np.float64]:
        return oc.secant_gain(r33, frac * np.sqrt(np.maximum(1.0 - r33**2, 0.0)))

    r33 = np.linspace(-1.0, 1.0, SECANT_GRID_R33)
    frac = np.linspace(0.0, 1.0, SECANT_GRID_FRAC)
    R33, F = np.meshgrid(r33, frac, indexing='ij')
    K = gain(R33, F)
    steps = (r33[1] - r33[0], frac[1] - frac[0])
    extremes = []
    for sign, idx in ((1.0, np.argmin(K)), (-1.0, np.argmax(K))):
        i, j = np.unravel_index(idx, K.shape)
        extremes.append(sign * _polish(lambda a, b, s=sign: s * gain(a, b),
                                       (R33[i, j], F[i, j]), steps))
    return Proposition1Constants(k_min=extremes[0], k_o=k_o, k_max=extremes[1])


# Polishing of a grid extremum (_polish): each round evaluates a POLISH_POINTS^2 grid spanning
# +-1 current step around the best point so far, then shrinks the step by POLISH_SHRINK; after
# POLISH_ROUNDS the step is 4^-30 of the coarse grid's, far below what the spline resolves. It
# replaces scipy's L-BFGS-B (the same extremes to 1e-8, tests/core/test_sensors_spline.py) so that
# the node's start imports no scipy.optimize (docs/performance.md).
POLISH_POINTS = 9
POLISH_SHRINK = 4.0
POLISH_ROUNDS = 30


def _polish(f, start: tuple[float, float], steps: tuple[float, float]) -> float:
    """Minimum of f(r33, frac) (vectorised) near `start` on [-1, 1] x [0, 1] by local grids:
    within 4/3 of `steps` of it (the rounds' half-widths sum to that), where the extremum of a
    smooth function lies when `start` is the best point of a grid of those steps."""
    best = np.array(start, dtype=float)
    best_val = float(f(best[:1], best[1:])[0])
    h = np.array(steps, dtype=float)
    offsets = np.linspace(-1.0, 1.0, POLISH_POINTS)
    for _ in range(POLISH_ROUNDS):
        a = np.clip(best[0] + h[0] * offsets, -1.0, 1.0)
        b = np.clip(best[1] + h[1] * offsets, 0.0, 1.0)
        A, B = np.meshgrid(a, b, indexing='ij')
        vals = f(A.ravel(), B.ravel())
        k = int(np.argmin(vals))
        if vals[k] < best_val:
            best_val, best = float(vals[k]), np.array([A.ravel()[k], B.ravel()[k]])
        h /= POLISH_SHRINK
    return best_val


def proposition1_constants(config: OcelliConfig | None = None) -> Proposition1Constants:
    """Derive Proposition 1's ``k_min``, ``k_o``, ``k_max`` from the receptor response curve.

    ``y1 = G(a + h) - G(a - h)`` with ``a = sin(e) r33``, ``h = cos(e) r32`` (likewise ``y2`` with
    ``r31``); the ratio ``y / r`` is a secant slope of the monotone response ``G`` and is bounded,
    over the unit disc ``r32^2 + r33^2 <= 1``, by the values found here (grid search over the disc
    polished by shrinking local grids, :func:`_polish`, on a cubic spline of ``G``).
    ``k_o = 2 cos(e) G'(sin(e))`` is the limit as ``r33 -> 1``.

    Parameters
    ----------
    config : OcelliConfig, optional

    Returns
    -------
    Proposition1Constants
    """
    return Ocelli(config).constants
