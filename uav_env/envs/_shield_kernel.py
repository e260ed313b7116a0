"""A safety shield for the continuous env's actions (``EnvConfig.shield_legs``): before a leg is flown, the action
is kept when the leg is feasible and an escape exists after it, else replaced by the nearest action of a 5 x 5 grid
that has both (Alshiekh et al., "Safe reinforcement learning via shielding", AAAI 2018, as a post-posed shield).

An escape is one of six manoeuvres flown for ``legs`` legs from the end of the leg: a steady turn (left, none,
right, at the turn limit) at the climb limit or level, every leg of it feasible by the env's own leg check
(:func:`uav_env.envs._env_kernels.leg_code`, the world model's twin), with the weather at its time; reaching the
goal ends a manoeuvre as safe. When no action of the grid is safe, the proposed one is flown.

In moving air every leg is flown in the forecast plus the gust the UAV meets now (gx, gy, gz: the episode's
turbulence state and the discrete gusts begun, what the wind sensor reads; never a future gust), held for the
look-ahead: a leg a gust already blowing would make unflyable is not safe.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from uav_env.envs._env_kernels import (
    F_GX,
    F_GY,
    F_GZ,
    F_SPEED,
    F_STEP,
    has_wind,
    leg_code,
    leg_end,
    leg_flight_in_wind,
)
from uav_env.world._flight_kernel import leg_duration

GRID = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])


@nb.njit(cache=True, error_model="numpy")
def _at_goal(fpar, w, x, y, z):  # pragma: no cover - compiled
    ex, ey, ez = x - fpar[w, F_GX], y - fpar[w, F_GY], z - fpar[w, F_GZ]
    return math.sqrt(ex * ex + ey * ey + ez * ez) <= fpar[w, F_STEP]


@nb.njit(cache=True, error_model="numpy")
def _safe(fpar, ipar, heights, objs, w, px, py, pz, psi, t, a0, a1, legs, gx, gy, gz):  # pragma: no cover
    """Whether the leg of (a0, a1) is feasible and, unless it reaches the goal, an escape follows it, in the
    forecast plus the gust (gx, gy, gz) m/s met now."""
    qx, qy, qz, psi1, _ = leg_end(fpar, w, px, py, pz, psi, a0, a1)
    if leg_code(fpar, ipar, heights, objs, w, px, py, pz, qx, qy, qz, t) != 0:
        return False
    windy = has_wind(ipar, w) or gx != 0.0 or gy != 0.0 or gz != 0.0
    sp = fpar[w, F_STEP]
    first = 0.0
    if windy:  # the flight model: a leg the UAV cannot fly in the wind is not safe; the clock runs at its pace
        first, _, code = leg_flight_in_wind(fpar, ipar, heights, w, px, py, pz, qx, qy, qz, sp, t, gx, gy, gz)
        if code != 0:
            return False
    if _at_goal(fpar, w, qx, qy, qz):
        return True
    dt = leg_duration(sp, fpar[w, F_SPEED])  # in still air every escape leg takes step_m / speed
    for climb in (1.0, 0.0):
        for turn in (0.0, -1.0, 1.0):
            x, y, z, h = qx, qy, qz, psi1
            tt = t + first if windy else t
            ok = True
            for d in range(legs):
                nx, ny, nz, nh, _ = leg_end(fpar, w, x, y, z, h, turn, climb)
                at = tt if windy else t + (d + 1) * dt
                if leg_code(fpar, ipar, heights, objs, w, x, y, z, nx, ny, nz, at) != 0:
                    ok = False
                    break
                if windy:
                    dur, _, code = leg_flight_in_wind(fpar, ipar, heights, w, x, y, z, nx, ny, nz, sp, tt, gx, gy, gz)
                    if code != 0:
                        ok = False
                        break
                    tt += dur
                if _at_goal(fpar, w, nx, ny, nz):
                    break
                x, y, z, h = nx, ny, nz, nh
            if ok:
                return True
    return False


@nb.njit(cache=True, error_model="numpy")
def shield_action(fpar, ipar, heights, objs, w, px, py, pz, psi, t, a0, a1, legs, gx, gy, gz):  # pragma: no cover
    """The action (a0, a1) in [-1, 1]^2 to fly from (px, py, pz) with heading psi at time t (see the module
    docstring), with the gust (gx, gy, gz) m/s met now: the proposed one when it is safe, else the safe grid
    action nearest it."""
    a0 = min(max(a0, -1.0), 1.0)
    a1 = min(max(a1, -1.0), 1.0)
    if _safe(fpar, ipar, heights, objs, w, px, py, pz, psi, t, a0, a1, legs, gx, gy, gz):
        return a0, a1
    n = GRID.size
    dist = np.empty(n * n)
    for i in range(n):
        for j in range(n):
            dist[i * n + j] = (GRID[i] - a0) ** 2 + (GRID[j] - a1) ** 2
    for q in np.argsort(dist, kind="mergesort"):  # stable: ties in the grid's order
        b0, b1 = GRID[q // n], GRID[q % n]
        if _safe(fpar, ipar, heights, objs, w, px, py, pz, psi, t, b0, b1, legs, gx, gy, gz):
            return b0, b1
    return a0, a1
