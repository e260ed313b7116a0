"""Compiled (numba) bilinear sampling of a terrain's heights inside its grid, in ``scipy.ndimage.map_coordinates``'
order-1 arithmetic (the same bits, tested), for :meth:`uav_env.world.terrain.Terrain.height_at`: scipy's
general-purpose spline code costs about 200 ns a point, this loop about 10 ns. Near the grid's edges (within one
cell) scipy's ``mode="nearest"`` boundary handling sums differently, so those points are left to scipy."""

from __future__ import annotations

import math

import numba as nb


@nb.njit(cache=True, error_model="numpy")
def bilinear_inside(heights, u, v, out, edge):  # pragma: no cover - compiled
    """out[q]: the bilinear height at the cell coordinates (u[q], v[q]) (x / dx, y / dy) where
    1 <= u < nx - 2 and 1 <= v < ny - 2: the four corners' heights times their weights (1 - f, f) per axis, summed
    in map_coordinates' order; edge[q] = True elsewhere (NaN included), where ``out[q]`` is not written. Returns
    the number of such edge points."""
    nx, ny = heights.shape
    n_edge = 0
    for q in range(u.shape[0]):
        uq = u[q]
        vq = v[q]
        if not (uq >= 1.0 and uq < nx - 2.0 and vq >= 1.0 and vq < ny - 2.0):
            edge[q] = True
            n_edge += 1
            continue
        edge[q] = False
        fi = math.floor(uq)
        fj = math.floor(vq)
        i0 = int(fi)
        j0 = int(fj)
        wx1 = uq - fi
        wy1 = vq - fj
        wx0 = 1.0 - wx1
        wy0 = 1.0 - wy1
        t = 0.0
        t += heights[i0, j0] * wx0 * wy0
        t += heights[i0, j0 + 1] * wx0 * wy1
        t += heights[i0 + 1, j0] * wx1 * wy0
        t += heights[i0 + 1, j0 + 1] * wx1 * wy1
        out[q] = t
    return n_edge
