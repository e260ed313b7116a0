"""The packed forecast wind's sampler (numba; ``uav_env.world.wind_grid.WindGrid.sample`` calls :func:`sample_points`,
the env's and the planners' kernels :func:`sample_wind`) and a compiled copy of the wind triangle
(``uav_env.world.flight.ground_speed``: the same arithmetic, for the kernels). ``flat`` is
``WindGrid.flat()`` (levels, times, then the (nt, nx, ny, nz, 3) values raveled) starting at ``base``. Outside the
packed times the nearest holds, as in ``WindGrid.sample`` (the rule is in ``uav_env.world.wind_grid``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np


@nb.njit(cache=True, error_model="numpy", inline="always")
def _bracket(flat, start, n, value):  # pragma: no cover - compiled
    """(k0, fraction) of ``value`` among the n increasing entries flat[start:start + n], clamped (n >= 2)."""
    if value <= flat[start]:
        return 0, 0.0
    if value >= flat[start + n - 1]:
        return n - 2, 1.0
    k = 0
    while k < n - 2 and flat[start + k + 1] <= value:
        k += 1
    lo = flat[start + k]
    return k, (value - lo) / (flat[start + k + 1] - lo)


@nb.njit(cache=True, error_model="numpy", inline="always")
def sample_wind(flat, base, nx, ny, nz, nt, dx, dy, x, y, agl, t):  # pragma: no cover - compiled
    """(wx, wy, wz) m/s of the packed grid at (x, y) metres, ``agl`` metres above ground, time t seconds."""
    i0, j0, fu, fv = horizontal_cell(nx, ny, dx, dy, x, y)
    return sample_in_cell(flat, base, nx, ny, nz, nt, i0, j0, fu, fv, agl, t)


@nb.njit(cache=True, error_model="numpy")
def sample_points(flat, nx, ny, nz, nt, dx, dy, x, y, agl, t):  # pragma: no cover - compiled
    """(N, 3) :func:`sample_wind` at N points: x, y metres, ``agl`` metres above ground, t seconds (each (N,))."""
    out = np.empty((x.shape[0], 3))
    for q in range(x.shape[0]):
        out[q, 0], out[q, 1], out[q, 2] = sample_wind(flat, 0, nx, ny, nz, nt, dx, dy, x[q], y[q], agl[q], t[q])
    return out


@nb.njit(cache=True, error_model="numpy", inline="always")
def horizontal_cell(nx, ny, dx, dy, x, y):  # pragma: no cover - compiled
    """(i0, j0, fu, fv): the packed grid's cell holding (x, y) metres (clamped) and the fractions within it."""
    u = min(max(x / dx, 0.0), nx - 1.0)
    v = min(max(y / dy, 0.0), ny - 1.0)
    i0 = min(math.floor(u), nx - 2)
    j0 = min(math.floor(v), ny - 2)
    return i0, j0, u - i0, v - j0


@nb.njit(cache=True, error_model="numpy", inline="always")
def sample_in_cell(flat, base, nx, ny, nz, nt, i0, j0, fu, fv, agl, t):  # pragma: no cover - compiled
    """:func:`sample_wind` at the point of :func:`horizontal_cell`'s (i0, j0, fu, fv): the same arithmetic, for a
    caller that samples many heights above one point."""
    k0, fk = _bracket(flat, base, nz, agl)
    if nt > 1:
        n0, ft = _bracket(flat, base + nz, nt, t)
    else:
        n0, ft = 0, 0.0
    vals = base + nz + nt
    sx = ny * nz * 3
    sy = nz * 3
    out0 = 0.0
    out1 = 0.0
    out2 = 0.0
    for layer in range(2 if nt > 1 else 1):
        wt = (1.0 - ft) if layer == 0 else ft
        if nt == 1:
            wt = 1.0
        b = vals + (n0 + layer) * nx * sx + i0 * sx + j0 * sy + k0 * 3
        for c in range(3):
            c00 = flat[b + c] + fk * (flat[b + c + 3] - flat[b + c])
            c01 = flat[b + sy + c] + fk * (flat[b + sy + c + 3] - flat[b + sy + c])
            c10 = flat[b + sx + c] + fk * (flat[b + sx + c + 3] - flat[b + sx + c])
            c11 = flat[b + sx + sy + c] + fk * (flat[b + sx + sy + c + 3] - flat[b + sx + sy + c])
            a = c00 + fv * (c01 - c00)
            bb = c10 + fv * (c11 - c10)
            val = wt * (a + fu * (bb - a))
            if c == 0:
                out0 += val
            elif c == 1:
                out1 += val
            else:
                out2 += val
    return out0, out1, out2


@nb.njit(cache=True, error_model="numpy", inline="always")
def ground_speed(tx, ty, tz, wx, wy, wz, airspeed):  # pragma: no cover - compiled
    """Ground speed m/s along the unit track (tx, ty, tz) in the wind (wx, wy, wz) holding the track; NaN when
    the crosswind is at least the airspeed (``flight.ground_speed``)."""
    along = wx * tx + wy * ty + wz * tz
    cross2 = max(wx * wx + wy * wy + wz * wz - along * along, 0.0)
    disc = airspeed * airspeed - cross2
    if disc > 0.0:
        return along + math.sqrt(disc)
    return math.nan
