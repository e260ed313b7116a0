"""Compiled edge costs of the A* / ISAA search in moving air or under a flight-time / energy objective (numba).

A search is given an ``air`` table (:func:`planners.search.air.air_tables`); ``air[A_ON] == 0`` keeps the still-air
ISAA cost of ``_kernel._edge_cost`` (today's plans, bit for bit). Otherwise an edge p -> q between voxel centres
(p = origin + index * cell, as ``PlanningGrid.to_point``) is flown as ``uav_env.world.flight.fly_legs`` flies it:

- the wind is the packed forecast (``Scenario.forecast_wind``) at the edge's midpoint p + (q - p) / 2, at the plan's
  departure time ``air[A_T]`` (the one rule: every edge at the time the plan starts, as ``path_cost`` measures a
  path; the height above ground comes from ``hmid``, the terrain at the midpoints of the lattice's columns);
- the wind triangle gives the ground speed; an edge whose crosswind is at least the airspeed or whose ground speed
  is under the minimum is closed (cost inf), as ``Violation.WIND`` makes it infeasible in the flight model;
- the duration, the energy at the air-relative climb and the cost under the scenario's objective are the flight
  model's compiled rules (``uav_env.world._flight_kernel``).

``air_leg`` is that flight of one leg given its ends; the colony prices its layer graph's edges with it too
(``planners.aco._kernel.flown_edges``, over the table of :func:`planners.search.air.leg_table`). So the cost of a
path found equals ``path_cost`` of its waypoints (to rounding), and the search's directed costs (p -> q is not
q -> p in wind) are those an independent Dijkstra over the same lattice sees.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from uav_env.world._flight_kernel import leg_energy, move_cost, objective_cost
from uav_env.world._wind_kernels import ground_speed, horizontal_cell, sample_in_cell, sample_wind
from uav_env.world.move_rule import HEADINGS

# The air table (float64), written by planners.search.air.air_table:
A_ON, A_KIND, A_W0, A_W1, A_W2, A_VA, A_VMIN, A_T0, A_KV, A_W, A_VETA, A_LEVEL, A_T = range(13)
A_OX, A_OY, A_OZ, A_WINDY, A_WDX, A_WDY, A_WNX, A_WNY, A_WNZ, A_WNT = range(13, 23)
AIR_SIZE = 23

# The heuristic's parameters (float64), written by planners.search.air.heuristic_table:
H_ISAA, H_TIME, H_ENERGY, H_EC, H_EW, H_ZG, H_SMAX = range(7)
HEUR_SIZE = 7


@nb.njit(cache=True, error_model="numpy", inline="always")
def air_edge_cost(i, j, k, ni, nj, nk, cell, threat, weights, air, hmid, wflat):  # pragma: no cover - compiled
    """The objective's cost of the edge from voxel (i, j, k) to (ni, nj, nk) in the forecast wind (inf when the
    wind forbids it): the flight model's, see the module docstring."""
    dx, dy, dz = cell[0], cell[1], cell[2]
    px = air[A_OX] + i * dx
    py = air[A_OY] + j * dy
    pz = air[A_OZ] + k * dz
    ex = (air[A_OX] + ni * dx) - px
    ey = (air[A_OY] + nj * dy) - py
    ez = (air[A_OZ] + nk * dz) - pz
    ground = hmid[i + ni, j + nj] if air[A_WINDY] != 0.0 else 0.0
    cost, _, _ = air_leg(px, py, pz, ex, ey, ez, ground, threat[i, j, k], threat[ni, nj, nk], weights, air, wflat)
    return cost


@nb.njit(cache=True, error_model="numpy", inline="always")
def air_leg(px, py, pz, ex, ey, ez, ground, wp, wq, weights, air, wflat):  # pragma: no cover - compiled
    """(cost under the objective, duration s, closed) of the leg from (px, py, pz) by (ex, ey, ez) metres departing
    at ``air[A_T]``: the flight model's (``flight.fly_legs``), with the forecast wind at its midpoint (``ground``
    metres: the terrain height below the midpoint, read only in wind), the end threats ``wp`` and ``wq`` and the
    ISAA ``weights`` (k1, k2, k3). ``closed`` when the wind forbids it (the crosswind is at least the airspeed or the
    ground speed under the minimum: ``Violation.WIND``); its cost and duration are then inf."""
    length = math.sqrt(ex * ex + ey * ey + ez * ez)
    kind = int(air[A_KIND])
    isaa = 0.0
    if kind == 0 or kind == 3:  # the ISAA cost is a term of the objective
        isaa = move_cost(weights[0], weights[1], weights[2], length, max(0.0, ez), wp, wq)
    va = air[A_VA]
    t0, kv, wt, v_eta = air[A_T0], air[A_KV], air[A_W], air[A_VETA]
    if air[A_WINDY] != 0.0 and length > 0.0:
        mx = px + 0.5 * ex
        my = py + 0.5 * ey
        agl = (pz + 0.5 * ez) - ground
        nx, ny, nz, nt = int(air[A_WNX]), int(air[A_WNY]), int(air[A_WNZ]), int(air[A_WNT])
        wx, wy, wz = sample_wind(wflat, 0, nx, ny, nz, nt, air[A_WDX], air[A_WDY], mx, my, agl, air[A_T])
        tz = ez / length
        vg = ground_speed(ex / length, ey / length, tz, wx, wy, wz, va)
        if not vg >= air[A_VMIN]:  # NaN: the crosswind is at least the airspeed
            return np.inf, np.inf, True
        duration = length / vg
        if kind == 1:
            return duration, duration, False
        climb_rate = vg * tz - wz  # the air-relative vertical speed
        energy = leg_energy(t0, kv, wt, v_eta, va * duration, climb_rate * duration, duration)
    else:
        duration = length / va
        if kind == 1:
            return duration, duration, False
        energy = leg_energy(t0, kv, wt, v_eta, length, ez, duration)
    cost = objective_cost(kind, air[A_W0], air[A_W1], air[A_W2], isaa, duration, energy, va, air[A_LEVEL])
    return cost, duration, False


@nb.njit(cache=True, error_model="numpy", inline="always")
def air_heuristic(h_isaa, tbound, k, heur, dz, oz):  # pragma: no cover - compiled
    """The admissible heuristic of the objective from a column's bounds: ``h_isaa`` (the ISAA cost's bound, its
    coefficient ``heur[H_ISAA]``), ``tbound`` (seconds, a lower bound on the flight time to the goal) and the
    energy's bound max(0, ec tau + ew (z_goal - z)) (joules; see ``planners.search.air``)."""
    h = 0.0
    if heur[H_ISAA] != 0.0:
        h += heur[H_ISAA] * h_isaa
    if heur[H_TIME] != 0.0:
        h += heur[H_TIME] * tbound
    if heur[H_ENERGY] != 0.0 and heur[H_EC] >= 0.0:
        e = heur[H_EC] * tbound + heur[H_EW] * (heur[H_ZG] - (oz + k * dz))
        if e > 0.0:
            h += heur[H_ENERGY] * e
    return h


@nb.njit(cache=True, error_model="numpy", inline="always")
def _segment_max(a0, a1, c0, c1, va):  # pragma: no cover - compiled
    """max over s in [0, 1] of a(s) + sqrt(max(va^2 - c(s)^2, 0)), with a and c linear from (a0, c0) to (a1, c1):
    the fastest horizontal progress along a heading over the winds of one segment of a vertical wind profile
    (along-track a, crosswind c). Where the crosswind is below the airspeed the function is concave, so its
    maximum is at an end, at its stationary point or where the crosswind reaches the airspeed."""
    b = a1 - a0
    d = c1 - c0
    best = max(a0 + math.sqrt(max(va * va - c0 * c0, 0.0)), a1 + math.sqrt(max(va * va - c1 * c1, 0.0)))
    if d != 0.0:
        x_star = b * va * math.copysign(1.0, d) / math.sqrt(b * b + d * d)
        for x in (x_star, va, -va):
            s = (x - c0) / d
            if 0.0 < s < 1.0:
                c = c0 + s * d
                best = max(best, a0 + s * b + math.sqrt(max(va * va - c * c, 0.0)))
    return best


@nb.njit(cache=True, error_model="numpy")
def column_speeds(open_col, z_low, z_high, z_ok, cell, hmid, air, wflat):  # pragma: no cover - compiled
    """(nx, ny, 8) the fastest horizontal progress, m/s, of any edge leaving column (i, j) along heading d in the
    forecast wind (0 where none can progress or no edge leaves): an edge's wind is sampled at its midpoint, at
    one horizontal point per (column, heading), between the lowest and the highest midpoint an edge between the
    two columns' free voxels can have (from their lowest and highest free voxels ``z_low``, ``z_high``, metres,
    their lowest ``layer_ok`` voxel ``z_ok`` (inf where none), and the layer rule: one layer a move, a dive from a
    ``layer_ok`` voxel, a climb into one), above the terrain there; the sampler is linear in
    the height between the packed levels, so the winds met lie on a polyline whose segments :func:`_segment_max`
    bounds exactly. Any edge's progress is at most w_h . u_d + sqrt(V_a^2 - (w_h . n_d)^2).

    The two headings between a pair of columns (d and d + 4) share the midpoint: its winds at the packed levels
    are sampled once for both (the same arithmetic as ``sample_wind``, so the same bits)."""
    nx, ny = open_col.shape
    dx, dy = cell[0], cell[1]
    wnx, wny, wnz, wnt = int(air[A_WNX]), int(air[A_WNY]), int(air[A_WNZ]), int(air[A_WNT])
    out = np.zeros((nx, ny, 8))
    lw = np.empty((wnz, 2))  # the midpoint's wind (east, north) at each packed level
    for h in range(4):
        di, dj = HEADINGS[h, 0], HEADINGS[h, 1]
        for i in range(nx):
            ni = i + di
            if ni < 0 or ni >= nx:
                continue
            for j in range(ny):
                nj = j + dj
                if nj < 0 or nj >= ny or not open_col[i, j] or not open_col[ni, nj]:
                    continue
                mx = air[A_OX] + (i + 0.5 * di) * dx
                my = air[A_OY] + (j + 0.5 * dj) * dy
                ground = hmid[2 * i + di, 2 * j + dj]
                lo0, hi0 = _edge_band(
                    z_low[i, j], z_high[i, j], z_ok[i, j], z_low[ni, nj], z_high[ni, nj], z_ok[ni, nj], cell[2]
                )
                lo1, hi1 = _edge_band(
                    z_low[ni, nj], z_high[ni, nj], z_ok[ni, nj], z_low[i, j], z_high[i, j], z_ok[i, j], cell[2]
                )
                lo0, hi0, lo1, hi1 = lo0 - ground, hi0 - ground, lo1 - ground, hi1 - ground
                i0, j0, fu, fv = horizontal_cell(wnx, wny, air[A_WDX], air[A_WDY], mx, my)
                lo, hi = min(lo0, lo1), max(hi0, hi1)
                for k in range(wnz):
                    at = wflat[k]
                    if lo < at < hi:
                        wx, wy, _ = sample_in_cell(wflat, 0, wnx, wny, wnz, wnt, i0, j0, fu, fv, at, air[A_T])
                        lw[k, 0] = wx
                        lw[k, 1] = wy
                out[i, j, h] = _fastest(h, lo0, hi0, lw, wflat, wnx, wny, wnz, wnt, i0, j0, fu, fv, cell, air)
                out[ni, nj, h + 4] = _fastest(h + 4, lo1, hi1, lw, wflat, wnx, wny, wnz, wnt, i0, j0, fu, fv, cell, air)
    return out


@nb.njit(cache=True, error_model="numpy", inline="always")
def _edge_band(zl, zh, zo, zn, zm, zno, dz):  # pragma: no cover - compiled
    """(lowest, highest) altitude, metres, of the midpoint of an edge from a column whose lowest and highest free
    voxels are at ``zl``, ``zh`` (its lowest ``layer_ok`` one at ``zo``) to one with ``zn``, ``zm`` (``zno``): a
    level, a diving and a climbing edge (a dive leaves a layer_ok voxel, a climb ends in one)."""
    dive = max(zo, zn + dz) - 0.5 * dz
    climb = max(zl, zno - dz) + 0.5 * dz
    lo = min(max(zl, zn), dive, climb)
    hi = max(min(zh, zm), min(zh, zm + dz) - 0.5 * dz, min(zh, zm - dz) + 0.5 * dz)
    return lo, hi


@nb.njit(cache=True, error_model="numpy", inline="always")
def _fastest(h, lo, hi, lw, wflat, wnx, wny, wnz, wnt, i0, j0, fu, fv, cell, air):  # pragma: no cover - compiled
    """The fastest horizontal progress (m/s, >= 0) along heading h over the winds of the midpoint between heights
    ``lo`` and ``hi`` above ground: the polyline from lo through the packed levels strictly inside (``lw``) to hi."""
    va = air[A_VA]
    di, dj = HEADINGS[h, 0], HEADINGS[h, 1]
    norm = math.hypot(di * cell[0], dj * cell[1])
    ux, uy = di * cell[0] / norm, dj * cell[1] / norm
    wx, wy, _ = sample_in_cell(wflat, 0, wnx, wny, wnz, wnt, i0, j0, fu, fv, lo, air[A_T])
    a_prev, c_prev = wx * ux + wy * uy, uy * wx - ux * wy
    best = a_prev + math.sqrt(max(va * va - c_prev * c_prev, 0.0))
    for k in range(wnz + 1):  # the levels strictly inside (lo, hi), then hi
        if k < wnz:
            if not lo < wflat[k] < hi:
                continue
            wx, wy = lw[k, 0], lw[k, 1]
        else:
            wx, wy, _ = sample_in_cell(wflat, 0, wnx, wny, wnz, wnt, i0, j0, fu, fv, hi, air[A_T])
        a, c = wx * ux + wy * uy, uy * wx - ux * wy
        best = max(best, _segment_max(a_prev, a, c_prev, c, va))
        a_prev, c_prev = a, c
    return max(best, 0.0)
