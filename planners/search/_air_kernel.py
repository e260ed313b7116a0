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
from uav_env.world._wind_kernels import ground_speed, sample_wind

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
        climb_rate = vg * tz - wz  # the air-relative vertical speed
        energy = leg_energy(t0, kv, wt, v_eta, va * duration, climb_rate * duration, duration)
    else:
        duration = length / va
        energy = leg_energy(t0, kv, wt, v_eta, length, ez, duration)
    kind = int(air[A_KIND])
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
