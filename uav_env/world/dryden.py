"""Dryden turbulence (MIL-F-8785C 3.7, as restated in MIL-HDBK-1797): the random gust the UAV meets.

Spec form (MIL-F-8785C 3.7.1.1, the Dryden spectra; the 1797 form with ``L_v = L_u / 2``, ``L_w = h / 2`` is the
same process written with half lengths): along track ``Phi_u = sigma_u^2 (2 L_u / pi) / (1 + (L_u W)^2)``, lateral
and vertical ``Phi = sigma^2 (L / pi) (1 + 3 (L W)^2) / (1 + (L W)^2)^2``, W rad/m, so the autocorrelations at a
distance ``x = V tau`` flown are ``exp(-x / L_u)`` and ``(1 - x / (2 L)) exp(-x / L)``.

Scales (:func:`spec_scales`), h the height above ground in feet, floored at 10 ft:

- low altitude, h <= 1000 ft (MIL-F-8785C 3.7.3): ``L_u = L_v = h / (0.177 + 0.000823 h)^1.2``, ``L_w = h``;
  ``sigma_w = 0.1 W20``, ``sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4``; W20, the wind at 20 ft, is
  15 / 30 / 45 kt for light / moderate / severe turbulence;
- medium/high altitude, h >= 2000 ft (MIL-F-8785C 3.7.2): ``L_u = L_v = L_w = 1750 ft``, ``sigma_u = sigma_v =
  sigma_w`` from the spec's exceedance curves (probability 1e-2 light, 1e-3 moderate, 1e-5 severe), tabulated in
  :data:`HIGH_ALTITUDE_SIGMA_FTPS` and interpolated linearly in height;
- between 1000 and 2000 ft: each sigma and L linearly between its values at 1000 and 2000 ft. (MATLAB's Dryden
  block blends the two models' *outputs*; blending the parameters keeps one filter whose statistics are the
  interpolated ones.) The medium/high model is indexed by the same height above ground, the one height we have.

Filters, discretised exactly over a step ``d = V dt`` metres (any dt, including dt >> L / V): the state is five
unit-scaled components ``(z_u, z_v1, z_v2, z_w1, z_w2)``; ``z_u`` is an Ornstein-Uhlenbeck process with
``z <- phi z + sqrt(1 - phi^2) n``, ``phi = exp(-d / L_u)``; each second-order component is two cascaded lags with
a double pole at ``-V / L`` (``z1' = -a z1 + sqrt(2a) xi``, ``z2' = -a z2 + a z1``), stepped with
``e^{A t} = e^{-a t}(I + (A + a I) t)`` and noise covariance ``Q = P - Phi P Phi^T`` from the stationary
``P = [[1, 1/2], [1/2, 1/2]]``; the gust is ``sigma (sqrt(3) z1 + (1 - sqrt(3)) z2) / sqrt(2)``. The state's
stationary law does not depend on L or sigma, so a changing height or airspeed keeps every sigma exact.

Gust axes (the aircraft's track frame): u along the track, v to the *left* (x forward, y left, z up: right-handed
like east-north-up), w up. :func:`track_to_enu` turns them into east, north, up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

Severity = Literal["light", "moderate", "severe"]
SEVERITIES: tuple[str, ...] = ("light", "moderate", "severe")
W20_KT: dict[str, float] = {"light": 15.0, "moderate": 30.0, "severe": 45.0}  # MIL-F-8785C 3.7.3
FT = 0.3048  # m
KT = 1852.0 / 3600.0  # m/s
MIN_HEIGHT_FT = 10.0  # the low-altitude model's floor
LOW_TOP_FT = 1000.0
HIGH_BOTTOM_FT = 2000.0
HIGH_SCALE_FT = 1750.0  # MIL-F-8785C 3.7.2.1, Dryden form
# MIL-F-8785C 3.7.2.1, its exceedance curves as MATLAB and JSBSim tabulate them: sigma ft/s against altitude ft.
HIGH_ALTITUDE_FT = np.array([500, 1750, 3750, 7500, 15000, 25000, 35000, 45000, 55000, 65000, 75000, 80000], float)
HIGH_ALTITUDE_SIGMA_FTPS: dict[str, np.ndarray] = {
    "light": np.array([6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0]),  # 1e-2
    "moderate": np.array([8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0]),  # 1e-3
    "severe": np.array([15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1]),  # 1e-5
}
N_STATE = 5
STATIONARY_P = np.array([[1.0, 0.5], [0.5, 0.5]])  # stationary covariance of (z1, z2) of a second-order filter
OUT_1 = math.sqrt(1.5)  # sqrt(3) / sqrt(2): the gust is sigma (OUT_1 z1 + OUT_2 z2)
OUT_2 = (1.0 - math.sqrt(3.0)) / math.sqrt(2.0)


def check_severity(value: Any, name: str = "severity") -> str:
    """A turbulence severity name ('light', 'moderate', 'severe'), or a ValueError naming ``name``."""
    if not isinstance(value, str) or value not in SEVERITIES:
        raise ValueError(f"{name}={value!r} must be one of {list(SEVERITIES)}")
    return value


def _check_values(value: Any, name: str, unit: str, low: float | None) -> np.ndarray:
    """float array of ``value``, finite and (with ``low``) >= low, or a ValueError naming the field and value."""
    arr = np.asarray(value, dtype=float)
    bad = ~np.isfinite(arr) if low is None else ~(np.isfinite(arr) & (arr >= low))
    if bad.any():
        first = float(arr[bad].flat[0])
        allowed = "finite" if low is None else f"finite and >= {low:g}"
        raise ValueError(f"{name}={first!r} ({unit}) must be {allowed}")
    return arr


def _per_env(value: Any, name: str, unit: str, low: float | None, n: int) -> np.ndarray:
    arr = _check_values(value, name, unit, low)
    if arr.ndim > 1 or (arr.ndim == 1 and len(arr) != n):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got shape {arr.shape}")
    return np.broadcast_to(arr, (n,))


def spec_scales(h_agl_m: Any, w20_mps: float, high_sigma_ftps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MIL-F-8785C intensities and scale lengths at heights ``h_agl_m`` (metres above ground, any shape S):
    (sigma (S + (3,)) m/s, L (S + (3,)) m), columns u, v, w. ``w20_mps`` is the wind at 20 ft, ``high_sigma_ftps``
    the medium/high-altitude sigma (ft/s) at :data:`HIGH_ALTITUDE_FT`."""
    h = np.maximum(_check_values(h_agl_m, "h_agl", "m", None) / FT, MIN_HEIGHT_FT)
    hl = np.minimum(h, LOW_TOP_FT)
    k = 0.177 + 0.000823 * hl
    l_uv_low = hl / k**1.2
    s_w_low = 0.1 * (w20_mps / FT)
    s_uv_low = s_w_low / k**0.4
    s_high = np.interp(np.maximum(h, HIGH_BOTTOM_FT), HIGH_ALTITUDE_FT, high_sigma_ftps)
    g = np.clip((h - LOW_TOP_FT) / (HIGH_BOTTOM_FT - LOW_TOP_FT), 0.0, 1.0)
    s_uv, s_w = (1 - g) * s_uv_low + g * s_high, (1 - g) * s_w_low + g * s_high
    l_uv, l_w = (1 - g) * l_uv_low + g * HIGH_SCALE_FT, (1 - g) * hl + g * HIGH_SCALE_FT
    sigma, scale = np.stack([s_uv, s_uv, s_w], -1), np.stack([l_uv, l_uv, l_w], -1)
    return sigma * FT, scale * FT


def first_order_coefficients(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(phi, sqrt(1 - phi^2)) of the along-track filter over s = V dt / L (>= 0)."""
    return np.exp(-s), np.sqrt(-np.expm1(-2.0 * s))


def second_order_coefficients(s: np.ndarray) -> tuple[np.ndarray, ...]:
    """(e, l11, l21, l22) of a second-order filter over s = V dt / L (>= 0): ``Phi = e [[1, 0], [s, 1]]`` with
    ``e = exp(-s)``, and the lower Cholesky factor ``[[l11, 0], [l21, l22]]`` of ``Q = P - Phi P Phi^T``."""
    e = np.exp(-s)
    e2 = e * e
    q11 = -np.expm1(-2.0 * s)
    q12 = 0.5 * q11 - s * e2
    q22 = 0.5 * q11 - e2 * s * (s + 1.0)
    l11 = np.sqrt(q11)
    l21 = np.divide(q12, l11, out=np.zeros_like(q12), where=l11 > 0)
    return e, l11, l21, np.sqrt(np.maximum(q22 - l21 * l21, 0.0))


def advance(state: np.ndarray, dist_m: np.ndarray, scale_m: np.ndarray, noise: np.ndarray) -> np.ndarray:
    """(n, 5) state after flying ``dist_m`` (n,) metres through turbulence of scale lengths (n, 3) m, driven by
    (n, 5) standard normal draws (column k drives state component k)."""
    s = dist_m[:, None] / scale_m
    phi, q = first_order_coefficients(s[:, 0])
    new = np.empty_like(state)
    new[:, 0] = phi * state[:, 0] + q * noise[:, 0]
    for c, j in ((1, 1), (2, 3)):
        e, l11, l21, l22 = second_order_coefficients(s[:, c])
        z1, z2 = state[:, j], state[:, j + 1]
        new[:, j] = e * z1 + l11 * noise[:, j]
        new[:, j + 1] = e * (s[:, c] * z1 + z2) + l21 * noise[:, j] + l22 * noise[:, j + 1]
    return new


def gust_of(state: np.ndarray, sigma_mps: np.ndarray) -> np.ndarray:
    """(n, 3) gust u, v, w m/s (track frame: along, left, up) of an (n, 5) state at intensities (n, 3) m/s."""
    return sigma_mps * np.column_stack(
        [state[:, 0], OUT_1 * state[:, 1] + OUT_2 * state[:, 2], OUT_1 * state[:, 3] + OUT_2 * state[:, 4]]
    )


def track_to_enu(gust_uvw: np.ndarray, heading_rad: Any) -> np.ndarray:
    """(n, 3) east, north, up m/s of (n, 3) track-frame gusts (u along, v left, w up) at headings (n,) or scalar,
    radians counter-clockwise from east (the flight model's heading)."""
    g = np.asarray(gust_uvw, dtype=float).reshape(-1, 3)
    psi = _check_values(heading_rad, "heading", "rad", None)
    c, s = np.cos(psi), np.sin(psi)
    return np.column_stack([c * g[:, 0] - s * g[:, 1], s * g[:, 0] + c * g[:, 1], g[:, 2]])


def _check_triple(value: Any, name: str, low: float, strict: bool) -> tuple[float, float, float] | None:
    if value is None:
        return None
    t = tuple(float(v) for v in np.asarray(value, dtype=float).reshape(-1))
    ok = len(t) == 3 and all(math.isfinite(v) and (v > low if strict else v >= low) for v in t)
    if not ok:
        raise ValueError(f"{name}={value!r} must be three finite numbers (u, v, w) {'>' if strict else '>='} {low:g}")
    return t  # type: ignore[return-value]


@dataclass(frozen=True)
class DrydenTurbulence:
    """Dryden turbulence of a ``severity`` ('light', 'moderate', 'severe'). Optional overrides: ``w20_mps`` (the
    wind at 20 ft, m/s, instead of the severity's 15 / 30 / 45 kt, low altitude only), ``sigma_mps`` and
    ``scale_m`` ((u, v, w) m/s and m, used at every height instead of the spec's)."""

    severity: Severity = "light"
    w20_mps: float | None = None
    sigma_mps: tuple[float, float, float] | None = None
    scale_m: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        check_severity(self.severity, "DrydenTurbulence.severity")
        if self.w20_mps is not None:
            w = _check_values(self.w20_mps, "DrydenTurbulence.w20_mps", "m/s", 0.0)
            object.__setattr__(self, "w20_mps", float(w))
        object.__setattr__(self, "sigma_mps", _check_triple(self.sigma_mps, "DrydenTurbulence.sigma_mps", 0.0, False))
        object.__setattr__(self, "scale_m", _check_triple(self.scale_m, "DrydenTurbulence.scale_m", 0.0, True))

    @property
    def w20(self) -> float:
        """The wind at 20 ft, m/s."""
        return self.w20_mps if self.w20_mps is not None else W20_KT[self.severity] * KT

    def pack(self) -> tuple[np.ndarray, np.ndarray]:
        """For the kernels (``_gust_kernels.dryden_scales``): a (7,) row ``[w20, sigma_u, sigma_v, sigma_w, L_u,
        L_v, L_w]`` (NaN where the spec decides) and the (12,) medium/high-altitude sigma table, ft/s."""
        sig = self.sigma_mps or (math.nan,) * 3
        scl = self.scale_m or (math.nan,) * 3
        return np.array([self.w20, *sig, *scl]), HIGH_ALTITUDE_SIGMA_FTPS[self.severity].copy()

    def scales(self, h_agl_m: Any) -> tuple[np.ndarray, np.ndarray]:
        """(sigma (S + (3,)) m/s, L (S + (3,)) m) at heights above ground of shape S, with the overrides."""
        sigma, scale = spec_scales(h_agl_m, self.w20, HIGH_ALTITUDE_SIGMA_FTPS[self.severity])
        if self.sigma_mps is not None:
            sigma = np.broadcast_to(np.array(self.sigma_mps), sigma.shape).copy()
        if self.scale_m is not None:
            scale = np.broadcast_to(np.array(self.scale_m), scale.shape).copy()
        return sigma, scale

    def initial_state(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """(n, 5) states drawn from the stationary law (the turbulence has been blowing for ever)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise ValueError(f"n={n!r} must be an int >= 0 (the number of envs)")
        x = rng.standard_normal((int(n), N_STATE))
        # (z1, z2) = chol(P) (n1, n2), chol(P) = [[1, 0], [1/2, 1/2]], for the v (columns 1, 2) and w (3, 4) filters
        x[:, 2::2] = 0.5 * (x[:, 1::2] + x[:, 2::2])
        return x

    def gust(self, state: np.ndarray, h_agl_m: Any) -> np.ndarray:
        """(n, 3) gust u, v, w m/s (along track, left, up) of an (n, 5) state at heights (n,) or scalar m."""
        state = _check_state(state)
        sigma, _ = self.scales(_per_env(h_agl_m, "h_agl", "m", None, len(state)))
        return gust_of(state, sigma)

    def step(
        self, state: np.ndarray, dt: Any, airspeed: Any, h_agl: Any, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """Advance (n, 5) states by ``dt`` s (>= 0) at ``airspeed`` m/s (>= 0) and height above ground ``h_agl``
        m (each scalar or (n,)): (new (n, 5) state, its (n, 3) gust u, v, w m/s along track, left, up). Draws
        ``rng.standard_normal((n, 5))``, once per call."""
        state = _check_state(state)
        n = len(state)
        dt = _per_env(dt, "dt", "s", 0.0, n)
        v = _per_env(airspeed, "airspeed", "m/s", 0.0, n)
        sigma, scale = self.scales(_per_env(h_agl, "h_agl", "m", None, n))
        new = advance(state, dt * v, scale, rng.standard_normal((n, N_STATE)))
        return new, gust_of(new, sigma)


def _check_state(state: Any) -> np.ndarray:
    arr = np.asarray(state, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != N_STATE or not np.isfinite(arr).all():
        raise ValueError(f"state must be a finite (n, {N_STATE}) array (from initial_state), got shape {arr.shape}")
    return arr
