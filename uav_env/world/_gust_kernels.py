"""Compiled copies (numba) of the stochastic wind models: the Dryden step and scales (``uav_env.world.dryden``) and
the discrete gusts' sampler and event draw (``uav_env.world.gusts``), scalar and inline for the env's kernels; noise
and uniforms are drawn in Python from the env's generator and passed in. ``tests`` check each against its numpy
form.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from uav_env.world import gusts
from uav_env.world.dryden import (
    FT,
    HIGH_ALTITUDE_FT,
    HIGH_BOTTOM_FT,
    HIGH_SCALE_FT,
    LOW_TOP_FT,
    MIN_HEIGHT_FT,
    OUT_1,
    OUT_2,
)
from uav_env.world.gusts import GustColumn

_ALT_FT = HIGH_ALTITUDE_FT.copy()

G_START = int(GustColumn.START)
G_RISE = int(GustColumn.RISE)
G_HOLD = int(GustColumn.HOLD)
G_CX = int(GustColumn.CX)
G_CY = int(GustColumn.CY)
G_CZ = int(GustColumn.CZ)
G_DX = int(GustColumn.DX)
G_DY = int(GustColumn.DY)
G_DZ = int(GustColumn.DZ)
G_AMPLITUDE = int(GustColumn.AMPLITUDE)
G_LENGTH = int(GustColumn.LENGTH)
G_RADIUS = int(GustColumn.RADIUS)


@nb.njit(cache=True, inline="always")
def _decay(s):  # pragma: no cover - compiled
    """(e, q11, l11) = (exp(-s), 1 - exp(-2 s), sqrt(q11)) over s = V dt / L: the first-order filter's coefficients
    (``dryden.first_order_coefficients``), which are also the first row of a second-order one's."""
    q11 = -math.expm1(-2.0 * s)
    return math.exp(-s), q11, math.sqrt(q11)


@nb.njit(cache=True, inline="always")
def _second_order(z1, z2, s, e, q11, l11, n1, n2):  # pragma: no cover - compiled
    """(z1, z2) of a second-order Dryden filter after s = V dt / L (``(e, q11, l11) = _decay(s)``), driven by
    standard normals n1, n2 (``dryden.second_order_coefficients``)."""
    e2 = e * e
    q12 = 0.5 * q11 - s * e2
    q22 = 0.5 * q11 - e2 * s * (s + 1.0)
    l21 = q12 / l11 if l11 > 0.0 else 0.0
    l22 = math.sqrt(max(q22 - l21 * l21, 0.0))
    return e * z1 + l11 * n1, e * (s * z1 + z2) + l21 * n1 + l22 * n2


@nb.njit(cache=True, inline="always")
def dryden_step(zu, zv1, zv2, zw1, zw2, dt, v, lu, lv, lw, su, sv, sw, n0, n1, n2, n3, n4):  # pragma: no cover
    """One exact Dryden step (``dryden.advance`` and ``dryden.gust_of``): the state ``zu, zv1, zv2, zw1, zw2``
    after ``dt`` s at airspeed ``v`` m/s, scale lengths ``lu, lv, lw`` m, intensities ``su, sv, sw`` m/s and five
    standard normals; returns the new state (5 floats) and its gust u, v, w m/s (along track, left, up). The spec's
    L_v = L_u (below 1000 ft and above 2000 ft, the blend between them too) shares the u filter's exponentials."""
    d = dt * v
    s_u = d / lu
    e_u, q_u, l_u = _decay(s_u)
    zu = e_u * zu + l_u * n0
    s_v = d / lv
    e_v, q_v, l_v = (e_u, q_u, l_u) if lv == lu else _decay(s_v)
    zv1, zv2 = _second_order(zv1, zv2, s_v, e_v, q_v, l_v, n1, n2)
    s_w = d / lw
    e_w, q_w, l_w = _decay(s_w)
    zw1, zw2 = _second_order(zw1, zw2, s_w, e_w, q_w, l_w, n3, n4)
    return zu, zv1, zv2, zw1, zw2, su * zu, sv * (OUT_1 * zv1 + OUT_2 * zv2), sw * (OUT_1 * zw1 + OUT_2 * zw2)


@nb.njit(cache=True, inline="always")
def dryden_scales(row, high_sigma_ftps, h_m):  # pragma: no cover - compiled
    """(sigma_u, sigma_v, sigma_w m/s, L_u, L_v, L_w m) at h_m metres above ground, for a config's packed ``row``
    and table (``DrydenTurbulence.pack``): the spec's values (``dryden.spec_scales``) unless the row overrides."""
    h = max(h_m / FT, MIN_HEIGHT_FT)
    hl = min(h, LOW_TOP_FT)
    k = 0.177 + 0.000823 * hl
    l_uv = hl / k**1.2
    s_w = 0.1 * (row[0] / FT)
    s_uv = s_w / k**0.4
    g = min(max((h - LOW_TOP_FT) / (HIGH_BOTTOM_FT - LOW_TOP_FT), 0.0), 1.0)
    # the medium/high-altitude table only above 1000 ft (below, its weight g is 0: the same numbers, no lookup)
    s_high = np.interp(max(h, HIGH_BOTTOM_FT), _ALT_FT, high_sigma_ftps) if g > 0.0 else 0.0
    out = (
        ((1 - g) * s_uv + g * s_high) * FT,
        ((1 - g) * s_uv + g * s_high) * FT,
        ((1 - g) * s_w + g * s_high) * FT,
        ((1 - g) * l_uv + g * HIGH_SCALE_FT) * FT,
        ((1 - g) * l_uv + g * HIGH_SCALE_FT) * FT,
        ((1 - g) * hl + g * HIGH_SCALE_FT) * FT,
    )
    if not math.isnan(row[1]):
        out = (row[1], row[2], row[3], out[3], out[4], out[5])
    if not math.isnan(row[4]):
        out = (out[0], out[1], out[2], row[4], row[5], row[6])
    return out


@nb.njit(cache=True)
def dryden_step_batch(state, dt, v, scale, sigma, noise, gust):  # pragma: no cover - compiled
    """In place over n envs: (n, 5) ``state`` advanced by (n,) ``dt`` s at (n,) ``v`` m/s with (n, 3) ``scale``
    m, (n, 3) ``sigma`` m/s and (n, 5) ``noise``; the (n, 3) ``gust`` is written."""
    for i in range(state.shape[0]):
        x = state[i]
        n = noise[i]
        r = dryden_step(
            x[0],
            x[1],
            x[2],
            x[3],
            x[4],
            dt[i],
            v[i],
            scale[i, 0],
            scale[i, 1],
            scale[i, 2],
            sigma[i, 0],
            sigma[i, 1],
            sigma[i, 2],
            n[0],
            n[1],
            n[2],
            n[3],
            n[4],
        )
        for k in range(5):
            state[i, k] = r[k]
        for k in range(3):
            gust[i, k] = r[5 + k]


@nb.njit(cache=True, inline="always")
def one_minus_cosine(x, d):  # pragma: no cover - compiled
    """MIL-F-8785C's discrete gust shape over penetration x (0 before, 1 - cos over d, then 1)."""
    if x <= 0.0:
        return 0.0
    if x >= d:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * x / d))


@nb.njit(cache=True, inline="always")
def gust_event_velocity(rows, c, x, y, z, t):  # pragma: no cover - compiled
    """(east, north, up) m/s of gust row c (``gusts.GustColumn``) at (x, y, z) m and time t s."""
    start = rows[c, G_START]
    rise = rows[c, G_RISE]
    envelope = one_minus_cosine(t - start, rise) * one_minus_cosine(start + 2.0 * rise + rows[c, G_HOLD] - t, rise)
    if envelope == 0.0:
        return 0.0, 0.0, 0.0
    r = math.sqrt((x - rows[c, G_CX]) ** 2 + (y - rows[c, G_CY]) ** 2 + (z - rows[c, G_CZ]) ** 2)
    length = rows[c, G_LENGTH]
    a = rows[c, G_AMPLITUDE] * envelope * one_minus_cosine(rows[c, G_RADIUS] + length - r, length)
    return a * rows[c, G_DX], a * rows[c, G_DY], a * rows[c, G_DZ]


@nb.njit(cache=True, inline="always")
def gusts_velocity(rows, x, y, z, t):  # pragma: no cover - compiled
    """Summed (east, north, up) m/s of every gust row at (x, y, z) m and time t s."""
    ve = 0.0
    vn = 0.0
    vu = 0.0
    for c in range(rows.shape[0]):
        e, n, u = gust_event_velocity(rows, c, x, y, z, t)
        ve += e
        vn += n
        vu += u
    return ve, vn, vu


# The one rule turning (N_UNIFORMS,) uniforms into a gust row, compiled from ``gusts.gust_row_from_uniforms``.
gust_row_from_uniforms = nb.njit(cache=True, inline="always")(gusts.gust_row_from_uniforms)
