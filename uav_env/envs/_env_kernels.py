"""Compiled (numba) twins of the world model for the Gymnasium env: the point and leg feasibility check, the threat and
the move cost over a packed world table (:mod:`uav_env.envs.world_table`); :mod:`uav_env.envs._step_kernels` steps and
observes many UAVs with them.

These are compiled twins of the world model, not new definitions: ``point_code`` equals
:meth:`Scenario.violation_codes`, ``leg_code`` equals :meth:`Scenario.first_violation` of one leg (same dense
samples), ``threat`` equals ``Scenario.threat_at`` and ``leg_cost`` equals :func:`uav_env.world.metrics.move_cost` (both
through the compiled field sampler and flight rules of ``uav_env.world._field_kernels`` and ``_flight_kernel``);
``tests/test_env_kernels.py`` checks each on many random points.

World table (one row per world w; column indices are the constants below), the named tuple
:class:`uav_env.envs.world_table.Tables`:
    fpar (W, NF) float64, ipar (W, NI) int64, heights (flat float64), objs (rows of N_COLUMNS float64, the named
    columns of :mod:`uav_env.world.columns`: the threat rows of the scenario's fields, then spheres, then no-fly
    zones),
    gbits (flat uint8: bit 0 free, bit 1 layer_ok of the planning grid), phi (flat float64: the shaping potential
    of each world that has one, in legs; see ``ipar[:, I_PHIKIND]``).
Per-env state, the named tuple :class:`uav_env.envs.world_table.State`: fst (n, N_FST) float64 columns FS_X, FS_Y,
FS_Z (metres), FS_PSI (heading, rad), FS_GAMMA (flight-path angle, rad), FS_T (flight time s: flown distance /
speed_mps), FS_PHI (the shaping potential of the current state, 0 without shaping), FS_A0, FS_A1 (the last action:
the continuous one, or the lattice move's turn and climb in {-1, 0, 1}; 0 at the start); ist (n, N_IST) int64 columns
IS_I, IS_J, IS_K (voxel), IS_H (lattice heading), IS_STEP (steps taken), IS_WORLD (world id).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from uav_env.envs.slots import CFG_INDEX as _CFG
from uav_env.envs.slots import N_CFG as _N_CFG
from uav_env.envs.slots import N_OWN as _N_OWN
from uav_env.world._field_kernels import T_CORE_R, T_FLOOR, T_SOLID, T_TOP, centre_at, in_core, rows_threat
from uav_env.world._flight_kernel import leg_duration, leg_energy, move_cost
from uav_env.world._wind_kernels import ground_speed, sample_wind
from uav_env.world.columns import NoFlyColumn, SphereColumn
from uav_env.world.violations import Violation

# fpar columns
F_DX, F_DY, F_W, F_H, F_CLEAR, F_CEIL, F_STEP, F_SPEED = 0, 1, 2, 3, 4, 5, 6, 7
F_TURN, F_CLIMB, F_DIVE, F_SPACING, F_K1, F_K2, F_K3 = 8, 9, 10, 11, 12, 13, 14
F_GX, F_GY, F_GZ, F_GDX, F_GDY, F_GDZ, F_GZ0, F_SCALE = 15, 16, 17, 18, 19, 20, 21, 22
F_PALT = 23  # shaping: legs of potential per layer below the goal's (k2 * layer height / scale; 0: no altitude term)
F_PDEAD = 24  # a lattice state whose potential is below this is a dead end (no path to the goal); -inf: not known
F_AT0, F_AKV, F_AW, F_AVETA = 25, 26, 27, 28  # the airframe's power model at its airspeed (Airframe.at_airspeed)
F_WDX, F_WDY, F_VMIN = 29, 30, 31  # the packed wind's node spacing (m); the slowest ground speed a leg may take (m/s)
F_OBJ, F_OW0, F_OW1, F_OW2, F_ELEV = 32, 33, 34, 35, 36  # the objective's code and weights; J/m of level flight
NF = 37
# ipar columns
I_HOFF, I_NX, I_NY, I_COFF, I_CN, I_SOFF, I_SN, I_NOFF, I_NN = 0, 1, 2, 3, 4, 5, 6, 7, 8
I_GOFF, I_GNX, I_GNY, I_GNZ, I_GOALI, I_GOALJ, I_GOALK, I_DYNW = 9, 10, 11, 12, 13, 14, 15, 16
I_PHIOFF, I_PHIKIND = 17, 18  # offset into phi; PHI_NONE, PHI_COLUMN (gnx, gny) or PHI_STATE (gnx, gny, gnz, 8)
# the packed forecast wind (uav_env.world.wind_grid.WindGrid.flat) sits in ``heights`` after the terrain, I_WREL
# samples after I_HOFF; its shape (nt, nx, ny, nz); I_WNT = 0: still air
I_WREL, I_WNX, I_WNY, I_WNZ, I_WNT = 19, 20, 21, 22, 23
NI = 24
PHI_NONE, PHI_COLUMN, PHI_STATE = 0, 1, 2
# cfg entries (env options shared by all envs of a batch): module-level ints generated at import from the one layout,
# uav_env.envs.slots.CFG_LAYOUT (append only), so that numba compiles them in as constants.
C_BONUS = _CFG["C_BONUS"]  # reward terms (uav_env.envs.reward.RewardConfig): the goal bonus
C_PENALTY = _CFG["C_PENALTY"]  # the crash penalty
C_GAMMA = _CFG["C_GAMMA"]  # the shaping's discount
C_SHAPE = _CFG["C_SHAPE"]  # add the potential's shaping to the reward (0/1)
C_ALT = _CFG["C_ALT"]  # observation options (uav_env.envs.slots.OPTIONS): alt_scale_m
C_DIST = _CFG["C_DIST"]  # dist_scale_m
C_K = _CFG["C_K"]  # patch_size
C_CK = _CFG["C_CK"]  # coarse_size (0: none)
C_CSTRIDE = _CFG["C_CSTRIDE"]  # coarse_stride, legs
C_COARSE = _CFG["C_COARSE"]  # first slot of each optional slot group (0: off): the coarse patch
C_LAST = _CFG["C_LAST"]  # the last action
C_SENSOR = _CFG["C_SENSOR"]  # the field sensor
C_MOVES = _CFG["C_MOVES"]  # the discrete env's move sensor
C_WIND = _CFG["C_WIND"]  # the wind sensor
C_WPC, C_WPATCH = _CFG["C_WPC"], _CFG["C_WPATCH"]  # the wind patch: its size c, its first slot
C_WCOL = _CFG["C_WCOL"]  # the wind column
C_CLIMB = _CFG["C_CLIMB"]  # the climb sensor
C_SHIELDOBS = _CFG["C_SHIELDOBS"]  # the shield sensor (whether C_SHIELD is on)
C_OPTIONS = _CFG["C_OPTIONS"]  # the number of optional slots (0: observe_options is not called)
C_SHIELD = _CFG["C_SHIELD"]  # the continuous action's safety shield: legs of look-ahead (0: off; _shield_kernel)
C_DEAD = _CFG["C_DEAD"]  # the discrete env's dead-end masks: also mask moves into dead ends of the potential (0/1)
C_TURB = _CFG["C_TURB"]  # the turbulence's block in cfg (its Dryden row, then its sigma table; 0: none)
TURB_ROW, TURB_TABLE = 7, 12  # the block's sizes (uav_env.world.dryden.DrydenTurbulence.pack); one block per severity
C_GUST = _CFG["C_GUST"]  # the gusts' block in cfg: DiscreteGusts.pack(), then the half-size of the box they start in
assert all(globals().get(n) == i for n, i in _CFG.items()), "every entry of CFG_LAYOUT has its C_* constant"
N_CFG = _N_CFG
N_OWN = _N_OWN  # observation slots before the two patches (the slot table's head)
# per-env state columns (see the module docstring)
FS_X, FS_Y, FS_Z, FS_PSI, FS_GAMMA, FS_T, FS_PHI, FS_A0, FS_A1 = 0, 1, 2, 3, 4, 5, 6, 7, 8
N_FST = 9
# per-env weather state, the State's ``wst`` (n, N_WST) float64 (zeros at each reset; untouched in calm air):
WS_D0 = 0  # WS_D0 .. WS_D0 + 4: the Dryden turbulence's state (uav_env.world.dryden)
WS_N0 = 5  # WS_N0 .. WS_N0 + 4: the standard normals of its next step, drawn in Python from the env's generator
N_GUST_SLOTS = 4  # discrete gusts an env meets at once: WS_G0 .. + N_GUST_SLOTS * 12, rows of gusts.GustColumn
WS_G0 = 10
WS_GU = WS_G0 + N_GUST_SLOTS * 12  # WS_GU .. + 12: a uniform for a gust's arrival, then its 11 (gusts.N_UNIFORMS)
WS_SEV = WS_GU + 12  # the episode's turbulence severity: its block among the cfg's turbulence blocks (0: the first)
N_WST = WS_SEV + 1
IS_I, IS_J, IS_K, IS_H, IS_STEP, IS_WORLD = 0, 1, 2, 3, 4, 5
N_IST = 6
# step outputs: outf (n, N_OUTF) columns, outi (n, N_OUTI) columns
O_REWARD, O_COST, O_GOAL, O_CRASH, O_THREAT, O_SHAPING = 0, 1, 2, 3, 4, 5
O_DURATION, O_ENERGY = 6, 7  # the leg's flight time (s) and energy (J), from the flight model
N_OUTF = 8
O_CODE, O_SUCCESS = 0, 1
N_OUTI = 2
# violation codes (uav_env.world.violations.Violation) as compile-time ints
V_FREE, V_OUTSIDE, V_TERRAIN, V_CEILING = (
    int(Violation.FREE),
    int(Violation.OUTSIDE),
    int(Violation.TERRAIN),
    int(Violation.CEILING),
)
V_CORE, V_NO_FLY, V_SPHERE = int(Violation.WEATHER_CORE), int(Violation.NO_FLY), int(Violation.SPHERE)
GRID = int(Violation.GRID)  # a discrete move the planning grid forbids (free/layer rule) at a free point
V_WIND = int(Violation.WIND)  # a leg the UAV cannot fly in the wind
# object row columns (uav_env.world.columns)
S_CX, S_CY, S_CZ, S_R = (int(c) for c in SphereColumn)
N_CX, N_CY, N_R, N_FLOOR, N_TOP = (int(c) for c in NoFlyColumn)


@nb.njit(cache=True, error_model="numpy", inline="always")
def ground(fpar, ipar, heights, w, x, y):  # pragma: no cover - compiled
    """Bilinear terrain height at (x, y) metres, clamped at the edges (scipy map_coordinates order=1, nearest)."""
    nx = ipar[w, I_NX]
    ny = ipar[w, I_NY]
    off = ipar[w, I_HOFF]
    u = min(max(x / fpar[w, F_DX], 0.0), nx - 1.0)
    v = min(max(y / fpar[w, F_DY], 0.0), ny - 1.0)
    i0 = min(math.floor(u), nx - 2)
    j0 = min(math.floor(v), ny - 2)
    fu = u - i0
    fv = v - j0
    b = off + i0 * ny + j0
    h00 = heights[b]
    h01 = heights[b + 1]
    h10 = heights[b + ny]
    h11 = heights[b + ny + 1]
    return (1.0 - fu) * ((1.0 - fv) * h00 + fv * h01) + fu * ((1.0 - fv) * h10 + fv * h11)


@nb.njit(cache=True, error_model="numpy", inline="always")
def threat(fpar, ipar, objs, w, x, y, z, t):  # pragma: no cover - compiled
    """Threat max_i W_i in [0, 1] at (x, y, z) and time t over world w's threat rows (uav_env.world.fields)."""
    return rows_threat(objs, ipar[w, I_COFF], ipar[w, I_CN], x, y, z, t)


@nb.njit(cache=True, error_model="numpy", inline="always")
def point_code(fpar, ipar, heights, objs, w, x, y, z, t):  # pragma: no cover - compiled
    """Violation code of one point (uav_env.world.violations: free, outside, terrain, ceiling, weather core,
    no-fly, sphere)."""
    if not (x >= 0.0 and x <= fpar[w, F_W] and y >= 0.0 and y <= fpar[w, F_H]):
        return V_OUTSIDE
    if z < ground(fpar, ipar, heights, w, x, y) + fpar[w, F_CLEAR] - 1e-9:
        return V_TERRAIN
    if z > fpar[w, F_CEIL]:
        return V_CEILING
    c0 = ipar[w, I_COFF]
    for c in range(c0, c0 + ipar[w, I_CN]):
        if in_core(objs, c, x, y, z, t):
            return V_CORE
    n0 = ipar[w, I_NOFF]
    for c in range(n0, n0 + ipar[w, I_NN]):
        ex = x - objs[c, N_CX]
        ey = y - objs[c, N_CY]
        r = objs[c, N_R]
        if (
            ex * ex + ey * ey <= r * r * (1.0 + 1e-9)
            and math.hypot(ex, ey) <= r
            and z >= objs[c, N_FLOOR]
            and z <= objs[c, N_TOP]
        ):
            return V_NO_FLY
    s0 = ipar[w, I_SOFF]
    for c in range(s0, s0 + ipar[w, I_SN]):
        ex = x - objs[c, S_CX]
        ey = y - objs[c, S_CY]
        ez = z - objs[c, S_CZ]
        if math.sqrt(ex * ex + ey * ey + ez * ez) - objs[c, S_R] <= 0.0:
            return V_SPHERE
    return V_FREE


@nb.njit(cache=True, error_model="numpy", inline="always")
def _leg_surely_clear(fpar, ipar, heights, objs, w, px, py, pz, qx, qy, qz, t):  # pragma: no cover - compiled
    """A conservative broad phase: True only when every point of the leg is free with a margin (inside the area,
    below the ceiling, above the highest DEM sample around it + clearance, away from every obstacle's bounding
    distance), so that the dense check would find nothing; False means "check densely"."""
    eps = 1e-6
    x0 = min(px, qx)
    x1 = max(px, qx)
    y0 = min(py, qy)
    y1 = max(py, qy)
    z0 = min(pz, qz)
    z1 = max(pz, qz)
    if x0 < eps or y0 < eps or x1 > fpar[w, F_W] - eps or y1 > fpar[w, F_H] - eps or z1 > fpar[w, F_CEIL] - eps:
        return False
    nx = ipar[w, I_NX]
    ny = ipar[w, I_NY]
    off = ipar[w, I_HOFF]
    i0 = max(int(x0 / fpar[w, F_DX]), 0)
    i1 = min(int(x1 / fpar[w, F_DX]) + 1, nx - 1)
    j0 = max(int(y0 / fpar[w, F_DY]), 0)
    j1 = min(int(y1 / fpar[w, F_DY]) + 1, ny - 1)
    if (i1 - i0 + 1) * (j1 - j0 + 1) > 64:
        return False
    top = -np.inf
    for i in range(i0, i1 + 1):
        for j in range(j0, j1 + 1):
            top = max(top, heights[off + i * ny + j])
    if z0 < top + fpar[w, F_CLEAR] + eps:  # bilinear heights never exceed the samples around them
        return False
    c0 = ipar[w, I_COFF]
    for c in range(c0, c0 + ipar[w, I_CN]):
        if objs[c, T_SOLID] != 0.0 and z0 <= objs[c, T_TOP] + eps and z1 >= objs[c, T_FLOOR] - eps:
            cx, cy = centre_at(objs, c, t)
            dx = max(x0 - cx, 0.0, cx - x1)
            dy = max(y0 - cy, 0.0, cy - y1)
            if dx * dx + dy * dy <= (objs[c, T_CORE_R] + eps) ** 2:
                return False
    n0 = ipar[w, I_NOFF]
    for c in range(n0, n0 + ipar[w, I_NN]):
        if z1 >= objs[c, N_FLOOR] - eps and z0 <= objs[c, N_TOP] + eps:
            dx = max(x0 - objs[c, N_CX], 0.0, objs[c, N_CX] - x1)
            dy = max(y0 - objs[c, N_CY], 0.0, objs[c, N_CY] - y1)
            if dx * dx + dy * dy <= (objs[c, N_R] + eps) ** 2:
                return False
    s0 = ipar[w, I_SOFF]
    for c in range(s0, s0 + ipar[w, I_SN]):
        dx = max(x0 - objs[c, S_CX], 0.0, objs[c, S_CX] - x1)
        dy = max(y0 - objs[c, S_CY], 0.0, objs[c, S_CY] - y1)
        dz = max(z0 - objs[c, S_CZ], 0.0, objs[c, S_CZ] - z1)
        if dx * dx + dy * dy + dz * dz <= (objs[c, S_R] + eps) ** 2:
            return False
    return True


@nb.njit(cache=True, error_model="numpy", inline="always")
def leg_end(fpar, w, px, py, pz, psi, a0, a1):  # pragma: no cover - compiled
    """(qx, qy, qz, psi', gamma) of the continuous leg from (px, py, pz) with heading psi and action (a0, a1):
    the heading turns by a0 x the turn limit (wrapped into (-pi, pi]), the flight-path angle is a1 x the climb
    (a1 >= 0) or dive limit, and the leg is step_m long."""
    psi1 = psi + a0 * fpar[w, F_TURN]
    if psi1 > math.pi:
        psi1 -= 2.0 * math.pi
    elif psi1 <= -math.pi:
        psi1 += 2.0 * math.pi
    gamma = a1 * fpar[w, F_CLIMB] if a1 >= 0.0 else a1 * fpar[w, F_DIVE]
    sp = fpar[w, F_STEP]
    qx = px + sp * math.cos(gamma) * math.cos(psi1)
    qy = py + sp * math.cos(gamma) * math.sin(psi1)
    qz = pz + sp * math.sin(gamma)
    return qx, qy, qz, psi1, gamma


@nb.njit(cache=True, error_model="numpy", inline="always")
def leg_code(fpar, ipar, heights, objs, w, px, py, pz, qx, qy, qz, t):  # pragma: no cover - compiled
    """First violation along the leg p -> q at the dense samples of Scenario.densify (0 when clear)."""
    if _leg_surely_clear(fpar, ipar, heights, objs, w, px, py, pz, qx, qy, qz, t):
        return 0
    ex = qx - px
    ey = qy - py
    ez = qz - pz
    length = math.sqrt(ex * ex + ey * ey + ez * ez)
    n = max(1, math.ceil(length / fpar[w, F_SPACING]))
    for s in range(n):
        f = s / n
        c = point_code(fpar, ipar, heights, objs, w, px + f * ex, py + f * ey, pz + f * ez, t)
        if c != 0:
            return c
    return point_code(fpar, ipar, heights, objs, w, qx, qy, qz, t)


@nb.njit(cache=True, error_model="numpy", inline="always")
def leg_cost(fpar, ipar, objs, w, px, py, pz, qx, qy, qz, t, t1):  # pragma: no cover - compiled
    """move_cost = k1 L + k2 max(0, dz) + k3 L (W(p) + W(q)) / 2 with p's threat at the departure time t and q's at
    the arrival time t1 (the flight model's rule, ``uav_env.world.flight``)."""
    ex = qx - px
    ey = qy - py
    ez = qz - pz
    length = math.sqrt(ex * ex + ey * ey + ez * ez)
    k3 = fpar[w, F_K3]
    wp = wq = 0.0
    if k3 > 0.0 and ipar[w, I_CN] > 0:
        wp = threat(fpar, ipar, objs, w, px, py, pz, t)
        wq = threat(fpar, ipar, objs, w, qx, qy, qz, t1)
    return move_cost(fpar[w, F_K1], fpar[w, F_K2], k3, length, max(0.0, ez), wp, wq)


@nb.njit(cache=True, error_model="numpy", inline="always")
def has_wind(ipar, w):  # pragma: no cover - compiled
    """True when world w has a packed wind."""
    return ipar[w, I_WNT] > 0


@nb.njit(cache=True, error_model="numpy")
def wind_at(fpar, ipar, heights, w, x, y, z, t):  # pragma: no cover - compiled
    """(wx, wy, wz) m/s of world w's packed forecast wind at (x, y, z) and time t (Scenario.forecast_wind)."""
    agl = z - ground(fpar, ipar, heights, w, x, y)
    base = ipar[w, I_HOFF] + ipar[w, I_WREL]
    nx, ny, nz, nt = ipar[w, I_WNX], ipar[w, I_WNY], ipar[w, I_WNZ], ipar[w, I_WNT]
    return sample_wind(heights, base, nx, ny, nz, nt, fpar[w, F_WDX], fpar[w, F_WDY], x, y, agl, t)


@nb.njit(cache=True, error_model="numpy", inline="always")
def leg_flight_in_wind(fpar, ipar, heights, w, px, py, pz, qx, qy, qz, flown, t, gx, gy, gz):  # pragma: no cover
    """(duration s, energy J, code) of the leg p -> q (``flown`` metres commanded) departing at time t in world w:
    the flight model's (uav_env.world.flight): the forecast wind at the midpoint plus the episode's gust
    (gx, gy, gz) m/s (turbulence; 0 for a plan), the wind triangle, V_WIND (inf, inf) when the leg cannot be flown,
    the energy at the air-relative climb; still air: :func:`leg_flight`."""
    if not has_wind(ipar, w) and gx == 0.0 and gy == 0.0 and gz == 0.0:  # still air: inline and lean
        duration, energy = leg_flight(fpar, w, flown, qz - pz)
        return duration, energy, V_FREE
    return _leg_in_wind(fpar, ipar, heights, w, px, py, pz, qx, qy, qz, flown, t, gx, gy, gz)


@nb.njit(cache=True, error_model="numpy")
def _leg_in_wind(fpar, ipar, heights, w, px, py, pz, qx, qy, qz, flown, t, gx, gy, gz):  # pragma: no cover
    """:func:`leg_flight_in_wind` in moving air (a call of its own, so that the still-air step stays small)."""
    fx, fy, fz = mid_forecast(fpar, ipar, heights, w, px, py, pz, qx, qy, qz, t)
    return leg_in_air(fpar, w, px, py, pz, qx, qy, qz, flown, fx + gx, fy + gy, fz + gz)


@nb.njit(cache=True, error_model="numpy", inline="always")
def mid_forecast(fpar, ipar, heights, w, px, py, pz, qx, qy, qz, t):  # pragma: no cover - compiled
    """(wx, wy, wz) m/s of world w's forecast wind at the leg's midpoint at time t (0 in still air): the wind the
    flight model flies the leg p -> q in."""
    if not has_wind(ipar, w):
        return 0.0, 0.0, 0.0
    return wind_at(fpar, ipar, heights, w, px + 0.5 * (qx - px), py + 0.5 * (qy - py), pz + 0.5 * (qz - pz), t)


@nb.njit(cache=True, error_model="numpy", inline="always")
def leg_in_air(fpar, w, px, py, pz, qx, qy, qz, flown, wx, wy, wz):  # pragma: no cover - compiled
    """(duration s, energy J, code) of the leg p -> q (``flown`` metres commanded) in world w through air moving
    at (wx, wy, wz) m/s: the wind triangle, V_WIND (inf, inf) when the leg cannot be flown, the energy at the
    air-relative climb (``uav_env.world.flight``)."""
    ex = qx - px
    ey = qy - py
    ez = qz - pz
    length = math.sqrt(ex * ex + ey * ey + ez * ez)
    if length <= 0.0:
        duration, energy = leg_flight(fpar, w, flown, ez)
        return duration, energy, V_FREE
    va = fpar[w, F_SPEED]
    tz = ez / length
    vg = ground_speed(ex / length, ey / length, tz, wx, wy, wz, va)
    if not vg >= fpar[w, F_VMIN]:  # NaN: the crosswind is at least the airspeed
        return math.inf, math.inf, V_WIND
    duration = flown / vg
    air_climb = vg * tz - wz
    t0, kv, weight, v_eta = fpar[w, F_AT0], fpar[w, F_AKV], fpar[w, F_AW], fpar[w, F_AVETA]
    energy = leg_energy(t0, kv, weight, v_eta, va * duration, air_climb * duration, duration)
    return duration, energy, V_FREE


@nb.njit(cache=True, error_model="numpy", inline="always")
def leg_flight(fpar, w, length, dz):  # pragma: no cover - compiled
    """(duration s, energy J) of a leg of ``length`` metres rising ``dz`` metres in world w (still air: the
    airspeed over ground), by the flight model's compiled rules."""
    v = fpar[w, F_SPEED]
    duration = leg_duration(length, v)
    energy = leg_energy(fpar[w, F_AT0], fpar[w, F_AKV], fpar[w, F_AW], fpar[w, F_AVETA], length, dz, duration)
    return duration, energy


@nb.njit(cache=True, error_model="numpy")
def point_codes(fpar, ipar, heights, objs, w, pts, t):  # pragma: no cover - compiled
    """(N,) int8 codes of (N, 3) points (for tests against Scenario.violation_codes)."""
    out = np.empty(pts.shape[0], dtype=np.int8)
    for q in range(pts.shape[0]):
        out[q] = point_code(fpar, ipar, heights, objs, w, pts[q, 0], pts[q, 1], pts[q, 2], t)
    return out


@nb.njit(cache=True, error_model="numpy")
def leg_codes(fpar, ipar, heights, objs, w, p, q, t):  # pragma: no cover - compiled
    """(N,) codes of the legs p[i] -> q[i] (for tests against Scenario.first_violation)."""
    out = np.empty(p.shape[0], dtype=np.int8)
    for e in range(p.shape[0]):
        out[e] = leg_code(fpar, ipar, heights, objs, w, p[e, 0], p[e, 1], p[e, 2], q[e, 0], q[e, 1], q[e, 2], t)
    return out


@nb.njit(cache=True, error_model="numpy")
def threats_and_costs(fpar, ipar, objs, w, p, q, t, t1):  # pragma: no cover - compiled
    """((N,) threat at q at time t, (N,) move cost p -> q departing at t, arriving at (N,) times t1) (for tests
    against threat_at and move_cost)."""
    th = np.empty(p.shape[0])
    co = np.empty(p.shape[0])
    for e in range(p.shape[0]):
        th[e] = threat(fpar, ipar, objs, w, q[e, 0], q[e, 1], q[e, 2], t)
        co[e] = leg_cost(fpar, ipar, objs, w, p[e, 0], p[e, 1], p[e, 2], q[e, 0], q[e, 1], q[e, 2], t, t1[e])
    return th, co
