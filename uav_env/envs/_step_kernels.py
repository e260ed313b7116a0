"""Compiled (numba) step and observation kernels of the Gymnasium env: one leg of many UAVs (continuous or the 9 ISAA
moves on the planning grid), the discrete action masks and the egocentric observations, over the packed world table of
:mod:`uav_env.envs.world_table` and the feasibility twins of :mod:`uav_env.envs._env_kernels` (see its docstring for the
array layout).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from uav_env.envs._env_kernels import (
    C_ALT,
    C_BONUS,
    C_CK,
    C_CLIMB,
    C_COARSE,
    C_CSTRIDE,
    C_DEAD,
    C_DIST,
    C_GAMMA,
    C_GUST,
    C_K,
    C_LAST,
    C_MOVES,
    C_OPTIONS,
    C_PENALTY,
    C_SENSOR,
    C_SHAPE,
    C_SHIELD,
    C_SHIELDOBS,
    C_TURB,
    C_WCOL,
    C_WIND,
    C_WPATCH,
    C_WPC,
    F_CEIL,
    F_CLEAR,
    F_CLIMB,
    F_DIVE,
    F_DX,
    F_DY,
    F_ELEV,
    F_GDX,
    F_GDY,
    F_GDZ,
    F_GX,
    F_GY,
    F_GZ,
    F_GZ0,
    F_H,
    F_OBJ,
    F_OW0,
    F_OW1,
    F_OW2,
    F_PALT,
    F_PDEAD,
    F_SCALE,
    F_SPEED,
    F_STEP,
    F_W,
    FS_A0,
    FS_A1,
    FS_PHI,
    FS_T,
    GRID,
    I_CN,
    I_COFF,
    I_DYNW,
    I_GNX,
    I_GNY,
    I_GNZ,
    I_GOALI,
    I_GOALJ,
    I_GOALK,
    I_GOFF,
    I_HOFF,
    I_NX,
    I_NY,
    I_PHIKIND,
    I_PHIOFF,
    IS_STEP,
    IS_WORLD,
    N_GUST_SLOTS,
    N_OWN,
    O_CODE,
    O_COST,
    O_CRASH,
    O_DURATION,
    O_ENERGY,
    O_GOAL,
    O_REWARD,
    O_SHAPING,
    O_SUCCESS,
    O_THREAT,
    PHI_COLUMN,
    PHI_NONE,
    TURB_ROW,
    TURB_TABLE,
    V_CEILING,
    V_CORE,
    V_FREE,
    V_OUTSIDE,
    V_TERRAIN,
    WS_D0,
    WS_G0,
    WS_GU,
    WS_N0,
    WS_SEV,
    ground,
    has_wind,
    leg_code,
    leg_cost,
    leg_end,
    leg_flight,
    leg_flight_in_wind,
    leg_in_air,
    mid_forecast,
    point_code,
    threat,
    wind_at,
)
from uav_env.envs._shield_kernel import shield_action
from uav_env.world._field_kernels import T_CORE_R, T_INFLUENCE_R, T_PEAK, centre_at, in_core, outside_band
from uav_env.world._flight_kernel import objective_cost
from uav_env.world._gust_kernels import dryden_scales, dryden_step, gust_row_from_uniforms, gusts_velocity
from uav_env.world.dryden import OUT_1, OUT_2
from uav_env.world.move_rule import isaa_move, layer_rule

# Every kernel (here and in _env_kernels) uses numpy's error model: no zero-division checks, no divisor is zero. The
# observation kernel also lets LLVM reassociate and contract floating point (never assuming away NaN or inf, so an
# unbounded weather top stays correct); the feasibility check and the cost keep IEEE semantics, to equal the world
# model.
_FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}
CHUNK = 64  # envs per task of the threaded kernels (each task allocates its scratch once)


# A patch sample counts as inside the area up to this far beyond its edge (metres). Lattice UAVs sit on multiples
# of the cell, so their samples often fall on the edge up to rounding (cos(pi / 2) = 6e-17); without a tolerance,
# which side they land on would depend on how the compiler orders the arithmetic (seen: a cold numba compile and a
# cached one disagreed on 27 of 1.2 M observation values).
EDGE_TOL_M = 1e-6


@nb.njit(cache=True, error_model="numpy")
def _clip(v, lo, hi):  # pragma: no cover - compiled
    return min(max(v, lo), hi)


@nb.njit(cache=True, error_model="numpy")
def _frame_wind(out, q, wx, wy, cf, sf, inv):  # pragma: no cover - compiled
    """out[q], out[q + 1]: the horizontal wind (wx, wy) along the heading (cos, sin = cf, sf) and to its left, times
    ``inv`` (one over the airspeed), clipped to [-2, 2]."""
    out[q] = _clip((wx * cf + wy * sf) * inv, -2.0, 2.0)
    out[q + 1] = _clip((wy * cf - wx * sf) * inv, -2.0, 2.0)


@nb.njit(cache=True, error_model="numpy")
def scratch(cfg):  # pragma: no cover - compiled
    """Work arrays of :func:`observe_one` for one batch (or one thread's chunk): ``wf`` (8, max(k*k, c*c)) float64
    with rows 0, 1 the patch row and column of each slot (constant), rows 6, 7 the same for the coarse patch and
    rows 2-5 per-sample values, ``wi`` (max(k*k, c*c),) int64."""
    k = int(cfg[C_K])
    kk = k * k
    c = int(cfg[C_CK])
    cc = c * c
    wf = np.empty((8, max(kk, cc)))
    for q in range(kk):
        wf[0, q] = q // k
        wf[1, q] = q % k
    for q in range(cc):
        wf[6, q] = q // c
        wf[7, q] = q % c
    return wf, np.empty(max(kk, cc), dtype=np.int64)


@nb.njit(cache=True, error_model="numpy", fastmath=_FAST, inline="always")
def _terrain_patch(fpar, ipar, heights, cfg, w, x, y, z, cf, sf, out, wf, wi, k, sp, off, r0):  # pragma: no cover
    """Terrain slots of one observation (k x k samples ``sp`` metres apart, into ``out[off:]``, patch rows and
    columns in rows ``r0``, ``r0 + 1`` of ``wf``), in two passes: the sample coordinates of all k*k slots (a
    branch-free loop that LLVM vectorises), then the bilinear gathers. Walked in the DEM's index space: one step
    ahead moves (ur, vr) samples, one to the left (uc, vc)."""
    half = k // 2
    kk = k * k
    inv_alt = 1.0 / cfg[C_ALT]
    nx = ipar[w, I_NX]
    ny = ipar[w, I_NY]
    inv_dx = 1.0 / fpar[w, F_DX]
    inv_dy = 1.0 / fpar[w, F_DY]
    ur = sp * cf * inv_dx
    vr = sp * sf * inv_dy
    uc = -sp * sf * inv_dx
    vc = sp * cf * inv_dy
    u0 = x * inv_dx - half * (ur + uc)
    v0 = y * inv_dy - half * (vr + vc)
    umax = nx - 1.0
    vmax = ny - 1.0
    imax = nx - 2.0
    jmax = ny - 2.0
    bmax = (nx - 2) * ny + ny - 2  # the last cell's base: every gather stays inside this world's heights
    tu = EDGE_TOL_M * inv_dx  # the edge tolerance in samples
    tv = EDGE_TOL_M * inv_dy
    for q in range(kk):
        u = u0 + wf[r0, q] * ur + wf[r0 + 1, q] * uc
        v = v0 + wf[r0, q] * vr + wf[r0 + 1, q] * vc
        inside = u >= -tu and u <= umax + tu and v >= -tv and v <= vmax + tv
        uu = min(max(u, 0.0), umax)
        vv = min(max(v, 0.0), vmax)
        fi = min(math.floor(uu), imax)
        fj = min(math.floor(vv), jmax)
        wf[2, q] = uu - fi
        wf[3, q] = vv - fj
        wf[4, q] = 1.0 if inside else 0.0
        wi[q] = min(max(int(fi) * ny + int(fj), 0), bmax)
    h = heights[ipar[w, I_HOFF] :]
    one = np.uint64(1)
    nyu = np.uint64(ny)
    for q in range(kk):
        b = np.uint64(wi[q])  # unsigned: no negative-index wraparound in the gathers
        fu = wf[2, q]
        fv = wf[3, q]
        h0 = h[b] + fv * (h[b + one] - h[b])
        h1 = h[b + nyu] + fv * (h[b + nyu + one] - h[b + nyu])
        val = min(max((h0 + fu * (h1 - h0) - z) * inv_alt, -10.0), 10.0)
        out[off + q] = val if wf[4, q] != 0.0 else 10.0


@nb.njit(cache=True, error_model="numpy")
def _threat_patch(fpar, ipar, objs, cfg, w, x, y, z, cf, sf, t, reach, out, wf):  # pragma: no cover - compiled
    """Threat slots of one observation: W = max over the weather cells that can reach the patch (below their top
    at the UAV's altitude, centre closer than influence radius + ``reach``, the patch's half-diagonal), accumulated
    cell by cell over all samples (the arithmetic of ``threat``)."""
    k = int(cfg[C_K])
    half = k // 2
    kk = k * k
    sp = fpar[w, F_STEP]
    width = fpar[w, F_W]
    height = fpar[w, F_H]
    c0 = ipar[w, I_COFF]
    for q in range(kk):
        fwd = (wf[0, q] - half) * sp
        left = (wf[1, q] - half) * sp
        wf[2, q] = x + fwd * cf - left * sf
        wf[3, q] = y + fwd * sf + left * cf
        wf[5, q] = 0.0
    for c in range(c0, c0 + ipar[w, I_CN]):
        if outside_band(objs, c, z):
            continue
        cx, cy = centre_at(objs, c, t)
        big_r = objs[c, T_INFLUENCE_R]
        if math.hypot(x - cx, y - cy) >= big_r + reach:
            continue  # cannot reach the patch: W = 0 at every sample
        r2 = big_r * big_r * (1.0 + 1e-12)
        inv_band = 1.0 / (big_r - objs[c, T_CORE_R])
        peak = objs[c, T_PEAK]
        for q in range(kk):
            ex = wf[2, q] - cx
            ey = wf[3, q] - cy
            if ex * ex + ey * ey < r2:
                v = min(max((big_r - math.hypot(ex, ey)) * inv_band, 0.0), 1.0) * peak
                wf[5, q] = max(wf[5, q], v)
    for q in range(kk):
        px = wf[2, q]
        py = wf[3, q]
        inside = px >= -EDGE_TOL_M and px <= width + EDGE_TOL_M and py >= -EDGE_TOL_M and py <= height + EDGE_TOL_M
        out[N_OWN + kk + q] = wf[5, q] if inside else 0.0


@nb.njit(cache=True, error_model="numpy", inline="always")
def lattice_state(fpar, ipar, w, x, y, z, psi):  # pragma: no cover - compiled
    """(i, j, k, h): the planning-grid voxel nearest (x, y, z), clamped to the grid, and the lattice heading
    nearest psi (``PlanningGrid.to_index`` and ``heading_index``)."""
    i = min(max(int(np.rint(x / fpar[w, F_GDX])), 0), ipar[w, I_GNX] - 1)
    j = min(max(int(np.rint(y / fpar[w, F_GDY])), 0), ipar[w, I_GNY] - 1)
    k = min(max(int(np.rint((z - fpar[w, F_GZ0]) / fpar[w, F_GDZ])), 0), ipar[w, I_GNZ] - 1)
    return i, j, k, int(np.rint(psi / (math.pi / 4))) % 8


@nb.njit(cache=True, error_model="numpy", inline="always")
def potential(fpar, ipar, phi, w, discrete, x, y, z, psi, i, j, k, h):  # pragma: no cover - compiled
    """The shaping potential (legs) of world ``w`` at a state: the lattice state (i, j, k, h) when ``discrete``,
    else the voxel nearest (x, y, z) and the lattice heading nearest psi (``PlanningGrid.to_index`` and
    ``heading_index``); 0 for a world without shaping."""
    kind = ipar[w, I_PHIKIND]
    if kind == PHI_NONE:
        return 0.0
    gny = ipar[w, I_GNY]
    gnz = ipar[w, I_GNZ]
    if not discrete:
        i, j, k, h = lattice_state(fpar, ipar, w, x, y, z, psi)
    off = ipar[w, I_PHIOFF]
    if kind == PHI_COLUMN:
        return phi[off + i * gny + j] - fpar[w, F_PALT] * max(ipar[w, I_GOALK] - k, 0)
    return phi[off + ((i * gny + j) * gnz + k) * 8 + h]


@nb.njit(cache=True, error_model="numpy", fastmath=_FAST)
def observe_one(fpar, ipar, heights, objs, cfg, w, x, y, z, psi, gamma, t, out, wf, wi):  # pragma: no cover
    """Write the default observation slots (see uav_env.envs.observation) into the float32 row ``out`` (``wf``,
    ``wi``: see :func:`scratch`); :func:`observe_options` writes the optional ones after them."""
    alt = cfg[C_ALT]
    inv_alt = 1.0 / alt
    g0 = ground(fpar, ipar, heights, w, x, y)
    out[0] = _clip((z - g0) * inv_alt, -10.0, 10.0)
    out[1] = _clip(z / fpar[w, F_CEIL], -10.0, 10.0)
    cf = math.cos(psi)
    sf = math.sin(psi)
    out[2] = sf
    out[3] = cf
    out[4] = _clip(gamma / (0.5 * math.pi), -1.0, 1.0)
    dx = fpar[w, F_GX] - x
    dy = fpar[w, F_GY] - y
    dz = fpar[w, F_GZ] - z
    horiz = math.hypot(dx, dy)
    out[5] = _clip(math.sqrt(horiz * horiz + dz * dz) / cfg[C_DIST], 0.0, 10.0)
    if horiz > 0.0:  # sin, cos of (bearing - psi) from the cross and dot products with the heading
        out[6] = (dy * cf - dx * sf) / horiz
        out[7] = (dx * cf + dy * sf) / horiz
    else:
        out[6] = 0.0
        out[7] = 1.0
    out[8] = _clip(math.atan2(dz, horiz) / (0.5 * math.pi), -1.0, 1.0)
    k = int(cfg[C_K])
    kk = k * k
    _terrain_patch(fpar, ipar, heights, cfg, w, x, y, z, cf, sf, out, wf, wi, k, fpar[w, F_STEP], N_OWN, 0)
    reach = ((k // 2) * 1.4142135623730951 + 1e-6) * fpar[w, F_STEP]
    c0 = ipar[w, I_COFF]
    near = 0
    for c in range(c0, c0 + ipar[w, I_CN]):
        if not outside_band(objs, c, z):
            cx, cy = centre_at(objs, c, t)
            if math.hypot(x - cx, y - cy) < objs[c, T_INFLUENCE_R] + reach:
                near += 1
    if near > 0:
        _threat_patch(fpar, ipar, objs, cfg, w, x, y, z, cf, sf, t, reach, out, wf)
    else:
        for q in range(kk):
            out[N_OWN + kk + q] = 0.0


@nb.njit(cache=True, error_model="numpy", inline="always")
def _has_options(cfg):  # pragma: no cover - compiled
    return cfg[C_OPTIONS] != 0.0


@nb.njit(cache=True, error_model="numpy", fastmath=_FAST)
def observe_options(fpar, ipar, heights, phi, cfg, wst, e, w, x, y, z, psi, a0, a1, t, out, wf, wi):  # pragma: no cover
    """The optional observation slots after the two patches: the coarse patch, the last action (``a0``, ``a1``),
    the field sensor, the move sensor, the wind patch, the wind column, the climb sensor and the wind sensor (env
    e's weather state ``wst``), each at
    the first slot its cfg entry carries (0: off; the slot table of :mod:`uav_env.envs.slots` sets them). A call of
    its own, made only when an option is on: inside :func:`observe_one` it cost the default observation 3-5 %
    (measured)."""
    cf = math.cos(psi)
    sf = math.sin(psi)
    c = int(cfg[C_CK])
    if c > 0:  # the coarse patch: c x c samples C_CSTRIDE legs apart (a minimap of the relief further out)
        end = int(cfg[C_COARSE])
        _terrain_patch(
            fpar, ipar, heights, cfg, w, x, y, z, cf, sf, out, wf, wi, c, fpar[w, F_STEP] * cfg[C_CSTRIDE], end, 6
        )
    if cfg[C_LAST] != 0.0:
        end = int(cfg[C_LAST])
        out[end] = a0
        out[end + 1] = a1
    if cfg[C_SENSOR] != 0.0:  # the planner as a sensor: the potential's slope ahead and to the left, legs per leg
        end = int(cfg[C_SENSOR])
        sp = fpar[w, F_STEP]
        fx, fy, lx, ly = sp * cf, sp * sf, -sp * sf, sp * cf
        ahead = potential(fpar, ipar, phi, w, False, x + fx, y + fy, z, psi, 0, 0, 0, 0)
        behind = potential(fpar, ipar, phi, w, False, x - fx, y - fy, z, psi, 0, 0, 0, 0)
        left = potential(fpar, ipar, phi, w, False, x + lx, y + ly, z, psi, 0, 0, 0, 0)
        right = potential(fpar, ipar, phi, w, False, x - lx, y - ly, z, psi, 0, 0, 0, 0)
        out[end] = _clip(0.5 * (ahead - behind), -2.0, 2.0)
        out[end + 1] = _clip(0.5 * (left - right), -2.0, 2.0)
    if cfg[C_MOVES] != 0.0:  # the potential's change over each lattice move (the discrete UAV sits on the lattice)
        _move_sensor(fpar, ipar, phi, w, x, y, z, psi, out, int(cfg[C_MOVES]))
    if cfg[C_WPATCH] != 0.0:  # the coarse wind patch around the UAV, in its frame
        _wind_patch(fpar, ipar, heights, cfg, w, x, y, z, cf, sf, t, out)
    if cfg[C_WCOL] != 0.0:  # the forecast above and below the UAV, in its frame
        _wind_column(fpar, ipar, heights, cfg, w, x, y, z, cf, sf, t, out)
    if cfg[C_CLIMB] != 0.0:  # the climb the terrain ahead demands, along five bearings
        _climb_sensor(fpar, ipar, heights, w, x, y, z, psi, out, int(cfg[C_CLIMB]))
    if cfg[C_SHIELDOBS] != 0.0:  # whether the safety shield checks the actions
        out[int(cfg[C_SHIELDOBS])] = 1.0 if cfg[C_SHIELD] > 0.0 else 0.0
    if cfg[C_WIND] != 0.0:  # the wind the UAV meets, in its frame, over the airspeed
        at = int(cfg[C_WIND])
        weather = cfg[C_TURB] != 0.0 or cfg[C_GUST] != 0.0
        if has_wind(ipar, w) or weather:
            wx = wy = wz = 0.0
            if has_wind(ipar, w):
                wx, wy, wz = wind_at(fpar, ipar, heights, w, x, y, z, t)
            if weather:  # what an air-data system measures: the forecast plus the episode's gusts, now
                gx, gy, gz = _episode_gust(fpar, ipar, heights, cfg, wst, e, w, x, y, z, psi, t)
                wx += gx
                wy += gy
                wz += gz
            inv = 1.0 / fpar[w, F_SPEED]
            _frame_wind(out, at, wx, wy, cf, sf, inv)
            out[at + 2] = _clip(wz * inv, -2.0, 2.0)
        else:
            out[at] = 0.0
            out[at + 1] = 0.0
            out[at + 2] = 0.0


@nb.njit(cache=True, error_model="numpy")
def _wind_patch(fpar, ipar, heights, cfg, w, x, y, z, cf, sf, t, out):  # pragma: no cover - compiled
    """out[at + 2 q], out[at + 2 q + 1]: the forecast wind along the heading and to the left, over the airspeed, at
    sample q of a c x c patch ``coarse_stride`` legs apart (row ahead, column left) at the UAV's altitude."""
    at = int(cfg[C_WPATCH])
    c = int(cfg[C_WPC])
    half = c // 2
    sp = fpar[w, F_STEP] * cfg[C_CSTRIDE]
    inv = 1.0 / fpar[w, F_SPEED]
    windy = has_wind(ipar, w)
    for a in range(c):
        for b in range(c):
            q = at + 2 * (a * c + b)
            if not windy:
                out[q] = 0.0
                out[q + 1] = 0.0
                continue
            fwd = (a - half) * sp
            left = (b - half) * sp
            wx, wy, _ = wind_at(fpar, ipar, heights, w, x + fwd * cf - left * sf, y + fwd * sf + left * cf, z, t)
            _frame_wind(out, q, wx, wy, cf, sf, inv)


WIND_COLUMN_LEGS = (3.0, 1.0, -1.0, -3.0)  # the wind column's heights: legs of full climb (+) or full dive (-)


@nb.njit(cache=True, error_model="numpy")
def _wind_column(fpar, ipar, heights, cfg, w, x, y, z, cf, sf, t, out):  # pragma: no cover - compiled
    """out[at + 2 r], out[at + 2 r + 1]: the forecast wind along the heading and to the left, over the airspeed, at
    the UAV's (x, y) and the height of row r of ``WIND_COLUMN_LEGS``: n legs of full climb above (n > 0) or of full
    dive below (n < 0), ``step * sin(angle)`` metres a leg."""
    at = int(cfg[C_WCOL])
    inv = 1.0 / fpar[w, F_SPEED]
    windy = has_wind(ipar, w)
    for r in range(len(WIND_COLUMN_LEGS)):
        n = WIND_COLUMN_LEGS[r]
        q = at + 2 * r
        if not windy:
            out[q] = 0.0
            out[q + 1] = 0.0
            continue
        angle = fpar[w, F_CLIMB] if n > 0.0 else fpar[w, F_DIVE]
        wx, wy, _ = wind_at(fpar, ipar, heights, w, x, y, z + n * fpar[w, F_STEP] * math.sin(angle), t)
        _frame_wind(out, q, wx, wy, cf, sf, inv)


CLIMB_BEARINGS = (-0.5 * math.pi, -0.25 * math.pi, 0.0, 0.25 * math.pi, 0.5 * math.pi)  # rad, left positive
CLIMB_SAMPLES = 16  # samples along each bearing, half a leg apart (out to 8 legs)


@nb.njit(cache=True, error_model="numpy")
def _climb_sensor(fpar, ipar, heights, w, x, y, z, psi, out, at):  # pragma: no cover - compiled
    """out[at + b]: along bearing b of ``CLIMB_BEARINGS`` (relative to the heading ``psi``), the largest
    (terrain + clearance - z) / d over the samples at d = n step / 2, n = 1 .. ``CLIMB_SAMPLES``, over
    tan(max climb), clipped to [-2, 2]; 2 from the first sample outside the area on (a wall)."""
    half = 0.5 * fpar[w, F_STEP]
    inv_tan = 1.0 / math.tan(fpar[w, F_CLIMB])
    wx = fpar[w, F_W]  # the area's width and height, metres
    wy = fpar[w, F_H]
    clear = fpar[w, F_CLEAR]
    for b in range(len(CLIMB_BEARINGS)):
        cb = math.cos(psi + CLIMB_BEARINGS[b])
        sb = math.sin(psi + CLIMB_BEARINGS[b])
        best = -2.0
        for n in range(1, CLIMB_SAMPLES + 1):
            d = n * half
            px = x + d * cb
            py = y + d * sb
            if px < -EDGE_TOL_M or py < -EDGE_TOL_M or px > wx + EDGE_TOL_M or py > wy + EDGE_TOL_M:
                best = 2.0
                break
            best = max(best, (ground(fpar, ipar, heights, w, px, py) + clear - z) / d * inv_tan)
        out[at + b] = _clip(best, -2.0, 2.0)


@nb.njit(cache=True, error_model="numpy")
def _move_sensor(fpar, ipar, phi, w, x, y, z, psi, out, end):  # pragma: no cover - compiled
    """out[end + m] = Phi(landing state of ISAA move m) - Phi(current lattice state), legs, clipped to [-2, 2];
    -2 for a move off the grid."""
    i, j, k, h = lattice_state(fpar, ipar, w, x, y, z, psi)
    phi0 = potential(fpar, ipar, phi, w, True, x, y, z, psi, i, j, k, h)
    for m in range(9):
        nh, di, dj, dk = isaa_move(h, m, 1)
        ni, nj, nk = i + di, j + dj, k + dk
        if ni < 0 or nj < 0 or nk < 0 or ni >= ipar[w, I_GNX] or nj >= ipar[w, I_GNY] or nk >= ipar[w, I_GNZ]:
            out[end + m] = -2.0
        else:
            phi1 = potential(fpar, ipar, phi, w, True, x, y, z, psi, ni, nj, nk, nh)
            out[end + m] = _clip(phi1 - phi0, -2.0, 2.0)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _observe_env(fpar, ipar, heights, objs, phi, cfg, fst, ist, wst, obs, e, wf, wi):  # pragma: no cover - compiled
    w = ist[e, IS_WORLD]
    x, y, z, psi, gamma, t = fst[e, 0], fst[e, 1], fst[e, 2], fst[e, 3], fst[e, 4], fst[e, FS_T]
    a0, a1 = fst[e, FS_A0], fst[e, FS_A1]
    observe_one(fpar, ipar, heights, objs, cfg, w, x, y, z, psi, gamma, t, obs[e], wf, wi)
    if _has_options(cfg):
        observe_options(fpar, ipar, heights, phi, cfg, wst, e, w, x, y, z, psi, a0, a1, t, obs[e], wf, wi)


@nb.njit(cache=True, error_model="numpy")
def observe(tab, cfg, st, active, obs):  # pragma: no cover - compiled
    """Observations of the active envs (``tab``: :class:`Tables`, ``st``: :class:`State`) at their current flight
    time, into ``obs`` (n, size) float32."""
    fpar, ipar, heights, objs, phi = tab.fpar, tab.ipar, tab.heights, tab.objs, tab.phi
    fst, ist, wst = st.fst, st.ist, st.wst
    wf, wi = scratch(cfg)
    for e in range(fst.shape[0]):
        if active[e]:
            _observe_env(fpar, ipar, heights, objs, phi, cfg, fst, ist, wst, obs, e, wf, wi)


@nb.njit(cache=True, error_model="numpy", parallel=True)
def observe_par(tab, cfg, st, active, obs):  # pragma: no cover - compiled
    """:func:`observe` with the envs spread over threads (for large batches), in chunks of ``CHUNK`` envs."""
    fpar, ipar, heights, objs, phi = tab.fpar, tab.ipar, tab.heights, tab.objs, tab.phi
    fst, ist, wst = st.fst, st.ist, st.wst
    n = fst.shape[0]
    for ch in nb.prange((n + CHUNK - 1) // CHUNK):
        wf, wi = scratch(cfg)
        for e in range(ch * CHUNK, min(n, (ch + 1) * CHUNK)):
            if active[e]:
                _observe_env(fpar, ipar, heights, objs, phi, cfg, fst, ist, wst, obs, e, wf, wi)


@nb.njit(cache=True, error_model="numpy")
def _grid_move(fpar, ipar, heights, objs, gbits, w, i, j, k, m, h, t, wind):  # pragma: no cover - compiled
    """(code, ni, nj, nk, nh) of the ISAA successor m of voxel (i, j, k) with heading h: code 0 when
    PlanningGrid.move_ok allows it, (drifting weather) its target is not in a core at time t and (``wind``) the
    UAV can fly it in the forecast wind (the step checks the wind itself, as it flies the leg)."""
    nh, di, dj, dk = isaa_move(h, m, 1)
    ni = i + di
    nj = j + dj
    nk = k + dk
    gnx = ipar[w, I_GNX]
    gny = ipar[w, I_GNY]
    gnz = ipar[w, I_GNZ]
    if ni < 0 or nj < 0 or ni >= gnx or nj >= gny:
        return V_OUTSIDE, ni, nj, nk, nh
    if nk >= gnz:
        return V_CEILING, ni, nj, nk, nh
    if nk < 0:
        return V_TERRAIN, ni, nj, nk, nh
    off = ipar[w, I_GOFF]
    bq = gbits[off + (ni * gny + nj) * gnz + nk]
    ok = layer_rule(
        dk, (bq & 1) != 0, dk > 0 and (bq & 2) != 0, dk < 0 and (gbits[off + (i * gny + j) * gnz + k] & 2) != 0
    )
    qx = ni * fpar[w, F_GDX]
    qy = nj * fpar[w, F_GDY]
    qz = fpar[w, F_GZ0] + nk * fpar[w, F_GDZ]
    if ok and ipar[w, I_DYNW] != 0:
        c0 = ipar[w, I_COFF]
        for c in range(c0, c0 + ipar[w, I_CN]):
            if in_core(objs, c, qx, qy, qz, t):
                return V_CORE, ni, nj, nk, nh
    if ok and wind and has_wind(ipar, w):  # a move the UAV cannot fly in the wind (the flight model)
        px = i * fpar[w, F_GDX]
        py = j * fpar[w, F_GDY]
        pz = fpar[w, F_GZ0] + k * fpar[w, F_GDZ]
        flown = math.sqrt((qx - px) ** 2 + (qy - py) ** 2 + (qz - pz) ** 2)
        code = leg_flight_in_wind(fpar, ipar, heights, w, px, py, pz, qx, qy, qz, flown, t, 0.0, 0.0, 0.0)[2]
        return code, ni, nj, nk, nh
    if ok:
        return V_FREE, ni, nj, nk, nh
    code = point_code(fpar, ipar, heights, objs, w, qx, qy, qz, t)
    return (code if code != V_FREE else GRID), ni, nj, nk, nh


@nb.njit(cache=True, error_model="numpy")
def masks(tab, cfg, st, out):  # pragma: no cover - compiled
    """(n, 9) bool into ``out``: the discrete actions whose move is allowed from each env's voxel and heading, at
    its flight time; with ``cfg[C_DEAD]``, not into a dead end of the world's potential (below ``F_PDEAD``)."""
    fpar, ipar, heights, objs, gbits, phi = tab.fpar, tab.ipar, tab.heights, tab.objs, tab.gbits, tab.phi
    fst, ist = st.fst, st.ist
    dead = cfg[C_DEAD] != 0.0
    for e in range(ist.shape[0]):
        w = ist[e, IS_WORLD]
        t = fst[e, FS_T]
        for m in range(9):
            code, ni, nj, nk, nh = _grid_move(
                fpar, ipar, heights, objs, gbits, w, ist[e, 0], ist[e, 1], ist[e, 2], m, ist[e, 3], t, True
            )
            ok = code == 0
            if ok and dead:
                ok = potential(fpar, ipar, phi, w, True, 0.0, 0.0, 0.0, 0.0, ni, nj, nk, nh) >= fpar[w, F_PDEAD]
            out[e, m] = ok


@nb.njit(cache=True, error_model="numpy")
def _shape(fpar, ipar, phi, cfg, fst, outf, e, w, discrete, terminal, x, y, z, psi, i, j, k, h):  # pragma: no cover
    """Potential-based shaping of env e's step: F = gamma Phi(s') - Phi(s), Phi = 0 when terminal, added to the
    reward (out of line, so that the unshaped step stays lean)."""
    phi1 = 0.0 if terminal else potential(fpar, ipar, phi, w, discrete, x, y, z, psi, i, j, k, h)
    f_term = cfg[C_GAMMA] * phi1 - fst[e, FS_PHI]
    fst[e, FS_PHI] = phi1
    outf[e, O_SHAPING] = f_term
    outf[e, O_REWARD] += f_term


@nb.njit(cache=True, error_model="numpy")
def _objective(fpar, w, isaa, duration, energy, flown, dz):  # pragma: no cover - compiled
    """The leg's cost under world w's objective; a leg the UAV cannot fly in the wind (inf) is priced as in still
    air (its crash penalty says the rest), so that a reward stays finite."""
    if not duration < math.inf:
        duration, energy = leg_flight(fpar, w, flown, dz)
    kind = int(fpar[w, F_OBJ])
    return objective_cost(
        kind, fpar[w, F_OW0], fpar[w, F_OW1], fpar[w, F_OW2], isaa, duration, energy, fpar[w, F_SPEED], fpar[w, F_ELEV]
    )


@nb.njit(cache=True, error_model="numpy", inline="always")
def _turbulence_scales(fpar, ipar, heights, cfg, wst, e, w, x, y, z):  # pragma: no cover - compiled
    """(sigma_u, sigma_v, sigma_w, L_u, L_v, L_w) of env e's turbulence at (x, y, z) (its height above ground), at
    the episode's severity (its block among the cfg's turbulence blocks, ``wst[e, WS_SEV]``)."""
    b = int(cfg[C_TURB]) + int(wst[e, WS_SEV]) * (TURB_ROW + TURB_TABLE)
    h = z - ground(fpar, ipar, heights, w, x, y)
    return dryden_scales(cfg[b : b + TURB_ROW], cfg[b + TURB_ROW : b + TURB_ROW + TURB_TABLE], max(h, 0.0))


@nb.njit(cache=True, error_model="numpy", inline="always")
def _dryden_gust(wst, e, su, sv, sw, psi):  # pragma: no cover - compiled
    """(east, north, up) m/s of env e's Dryden gust: along the track (u), to its left (v) and up (w) at heading
    psi, from its state and the sigmas (uav_env.world.dryden.gust_of)."""
    gu = su * wst[e, WS_D0]
    gv = sv * (OUT_1 * wst[e, WS_D0 + 1] + OUT_2 * wst[e, WS_D0 + 2])
    gw = sw * (OUT_1 * wst[e, WS_D0 + 3] + OUT_2 * wst[e, WS_D0 + 4])
    c = math.cos(psi)
    s = math.sin(psi)
    return gu * c - gv * s, gu * s + gv * c, gw


@nb.njit(cache=True, error_model="numpy")
def _episode_gust(fpar, ipar, heights, cfg, wst, e, w, x, y, z, psi, t):  # pragma: no cover - compiled
    """(east, north, up) m/s of the episode's weather env e meets at (x, y, z), heading psi, time t: the Dryden
    gust of its turbulence state plus the discrete gusts that have started by t (never a future one): what the
    wind sensor adds to the forecast."""
    gx = gy = gz = 0.0
    if cfg[C_TURB] != 0.0:
        su, sv, sw, _, _, _ = _turbulence_scales(fpar, ipar, heights, cfg, wst, e, w, x, y, z)
        gx, gy, gz = _dryden_gust(wst, e, su, sv, sw, psi)
    if cfg[C_GUST] != 0.0:
        rows = wst[e, WS_G0 : WS_G0 + N_GUST_SLOTS * 12].reshape((N_GUST_SLOTS, 12))
        ex, ey, ez = gusts_velocity(rows, x, y, z, t)
        gx += ex
        gy += ey
        gz += ez
    return gx, gy, gz


@nb.njit(cache=True, error_model="numpy")
def _fly_in_weather(
    fpar, ipar, heights, cfg, wst, e, w, px, py, pz, qx, qy, qz, psi, flown, t, forecast
):  # pragma: no cover - compiled
    """(duration s, energy J, code) of env e's leg p -> q in moving air: the forecast wind, the turbulence's gust
    and the discrete gusts it meets; the turbulence then evolves over the leg's duration (the exact Dryden step,
    with the normals in WS_N0..). With ``forecast`` (the lattice moves, which the masks check in the forecast
    wind), a leg the forecast alone forbids is V_WIND too, from the same one sample of the forecast. A call of its
    own, so that the still-air step stays small."""
    gx = gy = gz = 0.0
    su = sv = sw = lu = lv = lw = 1.0
    turbulent = cfg[C_TURB] != 0.0
    if turbulent:  # the Dryden gust along the track (u), to its left (v) and up (w), in the world's axes
        su, sv, sw, lu, lv, lw = _turbulence_scales(fpar, ipar, heights, cfg, wst, e, w, px, py, pz)
        gx, gy, gz = _dryden_gust(wst, e, su, sv, sw, psi)
    if cfg[C_GUST] != 0.0:
        ex, ey, ez = _discrete_gusts(fpar, cfg, wst, e, w, px, py, pz, t, flown / fpar[w, F_SPEED])
        gx += ex
        gy += ey
        gz += ez
    calm = gx == 0.0 and gy == 0.0 and gz == 0.0
    if calm and not has_wind(ipar, w):  # no gust met, no forecast wind: still air
        duration, energy = leg_flight(fpar, w, flown, qz - pz)
        code = V_FREE
    else:  # one sample of the forecast serves the leg and (lattice moves) the masks' forecast check
        fx, fy, fz = mid_forecast(fpar, ipar, heights, w, px, py, pz, qx, qy, qz, t)
        duration, energy, code = leg_in_air(fpar, w, px, py, pz, qx, qy, qz, flown, fx + gx, fy + gy, fz + gz)
        if forecast and code == V_FREE and not calm:
            code = leg_in_air(fpar, w, px, py, pz, qx, qy, qz, flown, fx, fy, fz)[2]
    if turbulent:  # a leg the UAV cannot fly takes no time
        dt = duration if duration < math.inf else 0.0
        n = wst[e, WS_N0 : WS_N0 + 5]
        out = dryden_step(
            wst[e, WS_D0],
            wst[e, WS_D0 + 1],
            wst[e, WS_D0 + 2],
            wst[e, WS_D0 + 3],
            wst[e, WS_D0 + 4],
            dt,
            fpar[w, F_SPEED],
            lu,
            lv,
            lw,
            su,
            sv,
            sw,
            n[0],
            n[1],
            n[2],
            n[3],
            n[4],
        )
        for i in range(5):
            wst[e, WS_D0 + i] = out[i]
    return duration, energy, code


@nb.njit(cache=True, error_model="numpy")
def _discrete_gusts(fpar, cfg, wst, e, w, x, y, z, t, dt):  # pragma: no cover - compiled
    """(east, north, up) m/s of the discrete gusts env e meets at (x, y, z) at the middle of the leg that starts at
    time t, after a new gust may have
    arrived for the coming leg of ``dt`` s: with probability rate x dt (a Poisson arrival; the uniform in WS_GU), a
    gust (the 1 - cos of MIL-F-8785C, uav_env.world.gusts) starts within the leg, centred in a box around the UAV,
    in the slot whose gust ends first."""
    b = int(cfg[C_GUST])
    u = wst[e, WS_GU : WS_GU + 12]
    rows = wst[e, WS_G0 : WS_G0 + N_GUST_SLOTS * 12].reshape((N_GUST_SLOTS, 12))
    if u[0] < cfg[b] * dt / 60.0:  # cfg[b]: gusts a minute
        slot = 0
        end = math.inf
        for c in range(N_GUST_SLOTS):
            ends = rows[c, 0] + 2.0 * rows[c, 1] + rows[c, 2]  # start + 2 rise + hold
            if ends < end:
                end = ends
                slot = c
        half = cfg[b + 12]
        area = np.array([x - half, x + half, y - half, y + half, z - 0.25 * half, z + 0.25 * half])
        gust_row_from_uniforms(cfg[b : b + 12], area, dt, u[1:12], rows[slot])
        rows[slot, 0] += t  # its start: within the leg, from now
    return gusts_velocity(rows, x, y, z, t + 0.5 * dt)


@nb.njit(cache=True, error_model="numpy")
def _step_env(
    discrete, act_f, act_i, fpar, ipar, heights, objs, gbits, phi, cfg, fst, ist, wst, obs, outf, outi, e, wf, wi
):  # pragma: no cover - compiled
    """One leg of env e (see :func:`step`; the world table's arrays passed one by one, which keeps this per-env
    call as cheap as it was before the named tuples)."""
    w = ist[e, IS_WORLD]
    t = fst[e, FS_T]
    px = fst[e, 0]
    py = fst[e, 1]
    pz = fst[e, 2]
    success = False
    if discrete:
        code, ni, nj, nk, nh = _grid_move(
            fpar, ipar, heights, objs, gbits, w, ist[e, 0], ist[e, 1], ist[e, 2], act_i[e], ist[e, 3], t, False
        )
        qx = ni * fpar[w, F_GDX]
        qy = nj * fpar[w, F_GDY]
        qz = fpar[w, F_GZ0] + nk * fpar[w, F_GDZ]
        psi = nh * (math.pi / 4.0)
        gamma = math.atan2(qz - pz, math.hypot(qx - px, qy - py))
        ist[e, 0] = ni
        ist[e, 1] = nj
        ist[e, 2] = nk
        ist[e, 3] = nh
        flown = math.sqrt((qx - px) ** 2 + (qy - py) ** 2 + (qz - pz) ** 2)  # a lattice move: its own length
        a0 = float(act_i[e] // 3 - 1)
        a1 = float(act_i[e] % 3 - 1)
    else:
        ni = nj = nk = nh = 0
        a0 = act_f[e, 0]
        a1 = act_f[e, 1]
        if cfg[C_SHIELD] > 0.0:  # the safety shield may replace the action (uav_env.envs._shield_kernel)
            gx = gy = gz = 0.0
            if cfg[C_TURB] != 0.0 or cfg[C_GUST] != 0.0:  # the gust met now, as the wind sensor reads it
                gx, gy, gz = _episode_gust(fpar, ipar, heights, cfg, wst, e, w, px, py, pz, fst[e, 3], t)
            legs = int(cfg[C_SHIELD])
            a0, a1 = shield_action(fpar, ipar, heights, objs, w, px, py, pz, fst[e, 3], t, a0, a1, legs, gx, gy, gz)
        qx, qy, qz, psi, gamma = leg_end(fpar, w, px, py, pz, fst[e, 3], a0, a1)
        sp = fpar[w, F_STEP]
        code = leg_code(fpar, ipar, heights, objs, w, px, py, pz, qx, qy, qz, t)
        flown = sp  # a continuous leg is commanded step_m long
    if has_wind(ipar, w) or cfg[C_TURB] != 0.0 or cfg[C_GUST] != 0.0:  # (lattice moves: the masks' forecast check)
        duration, energy, wcode = _fly_in_weather(
            fpar, ipar, heights, cfg, wst, e, w, px, py, pz, qx, qy, qz, psi, flown, t, discrete
        )
    else:  # still air: the leg takes flown / airspeed
        duration, energy = leg_flight(fpar, w, flown, qz - pz)
        wcode = V_FREE
    if code == 0:
        code = wcode  # a leg the UAV cannot fly in the wind met
    if code == 0:
        if discrete:
            success = ni == ipar[w, I_GOALI] and nj == ipar[w, I_GOALJ] and nk == ipar[w, I_GOALK]
        else:
            ex = qx - fpar[w, F_GX]
            ey = qy - fpar[w, F_GY]
            ez = qz - fpar[w, F_GZ]
            success = math.sqrt(ex * ex + ey * ey + ez * ez) <= fpar[w, F_STEP]
    # The flight model timed the leg above (a leg it cannot fly takes inf and does not advance the clock); its end
    # meets the weather at the arrival time.
    t1 = t + duration if duration < math.inf else t
    cost = leg_cost(fpar, ipar, objs, w, px, py, pz, qx, qy, qz, t, t1)
    if fpar[w, F_OBJ] != 0.0:  # the scenario's objective (uav_env.world.objective)
        cost = _objective(fpar, w, cost, duration, energy, flown, qz - pz)
    fst[e, 0] = qx
    fst[e, 1] = qy
    fst[e, 2] = qz
    fst[e, 3] = psi
    fst[e, 4] = gamma
    ist[e, IS_STEP] += 1
    c_term = -cost / fpar[w, F_SCALE]
    g_term = cfg[C_BONUS] if success else 0.0
    x_term = -cfg[C_PENALTY] if code != 0 else 0.0
    outf[e, O_REWARD] = c_term + g_term + x_term
    outf[e, O_COST] = c_term
    outf[e, O_GOAL] = g_term
    outf[e, O_CRASH] = x_term
    outf[e, O_SHAPING] = 0.0
    if ipar[w, I_PHIKIND] != PHI_NONE and cfg[C_SHAPE] != 0.0:
        terminal = success or code != 0
        _shape(fpar, ipar, phi, cfg, fst, outf, e, w, discrete, terminal, qx, qy, qz, psi, ni, nj, nk, nh)
    fst[e, FS_T] = t1
    outf[e, O_DURATION] = duration
    outf[e, O_ENERGY] = energy
    outf[e, O_THREAT] = threat(fpar, ipar, objs, w, qx, qy, qz, t1)
    outi[e, O_CODE] = code
    outi[e, O_SUCCESS] = 1 if success else 0
    fst[e, FS_A0] = a0
    fst[e, FS_A1] = a1
    observe_one(fpar, ipar, heights, objs, cfg, w, qx, qy, qz, psi, gamma, t1, obs[e], wf, wi)
    if _has_options(cfg):
        observe_options(fpar, ipar, heights, phi, cfg, wst, e, w, qx, qy, qz, psi, a0, a1, t1, obs[e], wf, wi)


@nb.njit(cache=True, error_model="numpy")
def _step_envs(discrete, act_f, act_i, active, tab, cfg, st, out, e0, e1):  # pragma: no cover - compiled
    """:func:`_step_env` of the active envs e0 .. e1 - 1, with one scratch (the tables' arrays unpacked once)."""
    fpar, ipar, heights, objs, gbits, phi = tab.fpar, tab.ipar, tab.heights, tab.objs, tab.gbits, tab.phi
    fst, ist, wst = st.fst, st.ist, st.wst
    obs, outf, outi = out.obs, out.outf, out.outi
    wf, wi = scratch(cfg)
    for e in range(e0, e1):
        if active[e]:
            _step_env(
                discrete,
                act_f,
                act_i,
                fpar,
                ipar,
                heights,
                objs,
                gbits,
                phi,
                cfg,
                fst,
                ist,
                wst,
                obs,
                outf,
                outi,
                e,
                wf,
                wi,
            )


@nb.njit(cache=True, error_model="numpy")
def step(discrete, act_f, act_i, active, tab, cfg, st, out):  # pragma: no cover - compiled
    """Advance every active env by one leg, in place: ``tab`` the :class:`Tables`, ``st`` the :class:`State`,
    ``out`` the :class:`StepOut` (columns ``O_*``: reward, its cost, goal, crash and shaping terms, the threat at
    the new point, the collision code and success). The leg is checked with the weather at the departure time and
    costed with its start there and its end at the arrival time; the observation is at the arrival time."""
    _step_envs(discrete, act_f, act_i, active, tab, cfg, st, out, 0, st.fst.shape[0])


@nb.njit(cache=True, error_model="numpy", parallel=True)
def step_par(discrete, act_f, act_i, active, tab, cfg, st, out):  # pragma: no cover - compiled
    """:func:`step` with the envs spread over threads in chunks of ``CHUNK`` envs (the same result per env)."""
    n = st.fst.shape[0]
    for ch in nb.prange((n + CHUNK - 1) // CHUNK):
        _step_envs(discrete, act_f, act_i, active, tab, cfg, st, out, ch * CHUNK, min(n, (ch + 1) * CHUNK))
