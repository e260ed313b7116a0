"""Compiled (numba) ground speeds of the best-cost field in wind (:mod:`agents.bestcost`): the fastest ground speed
over each column's sampled free voxels along each horizontal move, through the world model's compiled wind sampler
and wind triangle (``uav_env.world._wind_kernels``: ``WindGrid.sample`` and ``flight.ground_speed``, tested equal to
them)."""

from __future__ import annotations

import numba as nb

from uav_env.world._wind_kernels import ground_speed, sample_wind


@nb.njit(cache=True, error_model="numpy")
def column_speeds(flat, shape, spacing, free, ground, origin, cell, stride, dirs, airspeed, out):  # pragma: no cover
    """Into ``out`` (nx, ny, M), zeros on entry: the fastest ground speed m/s along each of the M level unit tracks
    ``dirs`` (M, 2) over the free voxels of each column of ``free`` (nx, ny, nz) bool that are its lowest or on a
    layer k with k % stride == 0, in the packed wind ``flat`` (``WindGrid.flat()``, ``shape`` (nt, nx, ny, nz) and
    ``spacing`` (dx, dy) of its nodes) at t = 0; ``ground`` (nx, ny) the terrain under each column, ``origin`` and
    ``cell`` the grid's. A track no sampled layer can hold keeps 0."""
    nx, ny, nz = free.shape
    for i in range(nx):
        x = origin[0] + i * cell[0]
        for j in range(ny):
            y = origin[1] + j * cell[1]
            first = True
            for k in range(nz):
                if not free[i, j, k] or not (first or k % stride == 0):
                    continue
                first = False
                agl = origin[2] + k * cell[2] - ground[i, j]
                wx, wy, wz = sample_wind(
                    flat, 0, shape[1], shape[2], shape[3], shape[0], spacing[0], spacing[1], x, y, agl, 0.0
                )
                for m in range(dirs.shape[0]):
                    vg = ground_speed(dirs[m, 0], dirs[m, 1], 0.0, wx, wy, wz, airspeed)
                    if vg > out[i, j, m]:  # NaN (the track cannot be held) is never larger
                        out[i, j, m] = vg
