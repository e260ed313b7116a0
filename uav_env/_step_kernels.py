"""Compiled (numba) step and observation kernels of the Gymnasium env: one leg of many UAVs (continuous or the 9
ISAA moves on the planning grid), the discrete action masks and the egocentric observations, over the packed world
table of :mod:`uav_env.dynamics` and the feasibility twins of :mod:`uav_env._env_kernels` (see its docstring for
the array layout).
"""

from __future__ import annotations

import math

import numba as nb

from uav_env._env_kernels import (
    C_ALT,
    C_BONUS,
    C_DIST,
    C_K,
    C_PENALTY,
    F_CEIL,
    F_CLIMB,
    F_DIVE,
    F_DX,
    F_DY,
    F_GDX,
    F_GDY,
    F_GDZ,
    F_GX,
    F_GY,
    F_GZ,
    F_GZ0,
    F_H,
    F_SCALE,
    F_SPEED,
    F_STEP,
    F_TURN,
    F_W,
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
    N_OWN,
    ground,
    leg_code,
    leg_cost,
    point_code,
    threat,
)
from uav_env.grid import HEADINGS

_HEAD = HEADINGS.copy()
# Every kernel (here and in _env_kernels) uses numpy's error model: no zero-division checks, no divisor is zero. The
# observation kernel also lets LLVM reassociate and contract floating point (never assuming away NaN or inf, so an
# unbounded weather top stays correct); the feasibility check and the cost keep IEEE semantics, to equal the world
# model.
_FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}


@nb.njit(cache=True, error_model="numpy")
def _clip(v, lo, hi):  # pragma: no cover - compiled
    return min(max(v, lo), hi)


@nb.njit(cache=True, error_model="numpy", fastmath=_FAST)
def observe_one(fpar, ipar, heights, objs, cfg, w, x, y, z, psi, gamma, t, out):  # pragma: no cover - compiled
    """Write one observation (see uav_env.observation) into the float32 row ``out``."""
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
    half = k // 2
    kk = k * k
    sp = fpar[w, F_STEP]
    width = fpar[w, F_W]
    height = fpar[w, F_H]
    nx = ipar[w, I_NX]
    ny = ipar[w, I_NY]
    off = ipar[w, I_HOFF]
    inv_dx = 1.0 / fpar[w, F_DX]
    inv_dy = 1.0 / fpar[w, F_DY]
    # The weather cells whose influence disc can reach the patch (below their top at the UAV's altitude).
    reach = (half * 1.4142135623730951 + 1e-6) * sp
    c0 = ipar[w, I_COFF]
    near = 0
    for c in range(c0, c0 + ipar[w, I_CN]):
        if z <= objs[c, 4]:
            d = math.hypot(x - (objs[c, 0] + objs[c, 5] * t), y - (objs[c, 1] + objs[c, 6] * t))
            if d < objs[c, 3] + reach:
                near += 1
    # Terrain patch, walked in the DEM's index space: one step ahead moves (ur, vr) samples, one to the left (uc, vc).
    ur = sp * cf * inv_dx
    vr = sp * sf * inv_dy
    uc = -sp * sf * inv_dx
    vc = sp * cf * inv_dy
    u0 = x * inv_dx - half * (ur + uc)
    v0 = y * inv_dy - half * (vr + vc)
    umax = nx - 1.0
    vmax = ny - 1.0
    for r in range(k):
        ua = u0 + r * ur
        va = v0 + r * vr
        for c in range(k):
            u = ua + c * uc
            v = va + c * vc
            q = N_OWN + r * k + c
            if u >= 0.0 and u <= umax and v >= 0.0 and v <= vmax:
                i0 = min(int(u), nx - 2)
                j0 = min(int(v), ny - 2)
                fu = u - i0
                fv = v - j0
                b = off + i0 * ny + j0
                h0 = heights[b] + fv * (heights[b + 1] - heights[b])
                h1 = heights[b + ny] + fv * (heights[b + ny + 1] - heights[b + ny])
                out[q] = min(max((h0 + fu * (h1 - h0) - z) * inv_alt, -10.0), 10.0)
            else:
                out[q] = 10.0
            out[q + kk] = 0.0
    if near > 0:
        for r in range(k):
            fwd = (r - half) * sp
            for c in range(k):
                left = (c - half) * sp
                px = x + fwd * cf - left * sf
                py = y + fwd * sf + left * cf
                if px >= 0.0 and px <= width and py >= 0.0 and py <= height:
                    out[N_OWN + kk + r * k + c] = threat(fpar, ipar, objs, w, px, py, z, t)


@nb.njit(cache=True, error_model="numpy")
def _observe_env(fpar, ipar, heights, objs, cfg, fst, ist, obs, e):  # pragma: no cover - compiled
    w = ist[e, 5]
    t = ist[e, 4] * fpar[w, F_STEP] / fpar[w, F_SPEED]
    observe_one(fpar, ipar, heights, objs, cfg, w, fst[e, 0], fst[e, 1], fst[e, 2], fst[e, 3], fst[e, 4], t, obs[e])


@nb.njit(cache=True, error_model="numpy")
def observe(fpar, ipar, heights, objs, cfg, fst, ist, active, obs):  # pragma: no cover - compiled
    """Observations of the active envs at their current time (steps * step_m / speed_mps)."""
    for e in range(fst.shape[0]):
        if active[e]:
            _observe_env(fpar, ipar, heights, objs, cfg, fst, ist, obs, e)


@nb.njit(cache=True, error_model="numpy", parallel=True)
def observe_par(fpar, ipar, heights, objs, cfg, fst, ist, active, obs):  # pragma: no cover - compiled
    """:func:`observe` with the envs spread over threads (for large batches)."""
    for e in nb.prange(fst.shape[0]):
        if active[e]:
            _observe_env(fpar, ipar, heights, objs, cfg, fst, ist, obs, e)


@nb.njit(cache=True, error_model="numpy")
def _grid_move(fpar, ipar, heights, objs, gbits, w, i, j, k, m, h, t):  # pragma: no cover - compiled
    """(code, ni, nj, nk, nh) of the ISAA successor m of voxel (i, j, k) with heading h: code 0 when
    PlanningGrid.move_ok allows it and (drifting weather) its target is not in a core at time t."""
    nh = (h + m // 3 - 1) % 8
    ni = i + _HEAD[nh, 0]
    nj = j + _HEAD[nh, 1]
    dk = m % 3 - 1
    nk = k + dk
    gnx = ipar[w, I_GNX]
    gny = ipar[w, I_GNY]
    gnz = ipar[w, I_GNZ]
    if ni < 0 or nj < 0 or ni >= gnx or nj >= gny:
        return 1, ni, nj, nk, nh
    if nk >= gnz:
        return 3, ni, nj, nk, nh
    if nk < 0:
        return 2, ni, nj, nk, nh
    off = ipar[w, I_GOFF]
    bq = gbits[off + (ni * gny + nj) * gnz + nk]
    ok = (bq & 1) != 0
    if dk > 0:
        ok = ok and (bq & 2) != 0
    elif dk < 0:
        ok = ok and (gbits[off + (i * gny + j) * gnz + k] & 2) != 0
    qx = ni * fpar[w, F_GDX]
    qy = nj * fpar[w, F_GDY]
    qz = fpar[w, F_GZ0] + nk * fpar[w, F_GDZ]
    if ok and ipar[w, I_DYNW] != 0:
        c0 = ipar[w, I_COFF]
        for c in range(c0, c0 + ipar[w, I_CN]):
            d = math.hypot(qx - (objs[c, 0] + objs[c, 5] * t), qy - (objs[c, 1] + objs[c, 6] * t))
            if d <= objs[c, 2] and qz <= objs[c, 4]:
                return 4, ni, nj, nk, nh
    if ok:
        return 0, ni, nj, nk, nh
    code = point_code(fpar, ipar, heights, objs, w, qx, qy, qz, t)
    return (code if code != 0 else GRID), ni, nj, nk, nh


@nb.njit(cache=True, error_model="numpy")
def masks(fpar, ipar, heights, objs, gbits, ist, out):  # pragma: no cover - compiled
    """(n, 9) bool: the discrete actions whose move is allowed from each env's voxel and heading."""
    for e in range(ist.shape[0]):
        w = ist[e, 5]
        t = ist[e, 4] * fpar[w, F_STEP] / fpar[w, F_SPEED]
        for m in range(9):
            code = _grid_move(fpar, ipar, heights, objs, gbits, w, ist[e, 0], ist[e, 1], ist[e, 2], m, ist[e, 3], t)[0]
            out[e, m] = code == 0


@nb.njit(cache=True, error_model="numpy")
def _step_env(
    discrete, act_f, act_i, fpar, ipar, heights, objs, gbits, cfg, fst, ist, obs, outf, outi, e
):  # pragma: no cover - compiled
    """One leg of env e (see :func:`step`)."""
    w = ist[e, 5]
    dt = fpar[w, F_STEP] / fpar[w, F_SPEED]
    t = ist[e, 4] * dt
    px = fst[e, 0]
    py = fst[e, 1]
    pz = fst[e, 2]
    success = False
    if discrete:
        code, ni, nj, nk, nh = _grid_move(
            fpar, ipar, heights, objs, gbits, w, ist[e, 0], ist[e, 1], ist[e, 2], act_i[e], ist[e, 3], t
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
        success = code == 0 and ni == ipar[w, I_GOALI] and nj == ipar[w, I_GOALJ] and nk == ipar[w, I_GOALK]
    else:
        psi = fst[e, 3] + act_f[e, 0] * fpar[w, F_TURN]  # wrapped into (-pi, pi]
        if psi > math.pi:
            psi -= 2.0 * math.pi
        elif psi <= -math.pi:
            psi += 2.0 * math.pi
        a1 = act_f[e, 1]
        gamma = a1 * fpar[w, F_CLIMB] if a1 >= 0.0 else a1 * fpar[w, F_DIVE]
        sp = fpar[w, F_STEP]
        qx = px + sp * math.cos(gamma) * math.cos(psi)
        qy = py + sp * math.cos(gamma) * math.sin(psi)
        qz = pz + sp * math.sin(gamma)
        code = leg_code(fpar, ipar, heights, objs, w, px, py, pz, qx, qy, qz, t)
        if code == 0:
            ex = qx - fpar[w, F_GX]
            ey = qy - fpar[w, F_GY]
            ez = qz - fpar[w, F_GZ]
            success = math.sqrt(ex * ex + ey * ey + ez * ez) <= sp
    cost = leg_cost(fpar, ipar, objs, w, px, py, pz, qx, qy, qz, t)
    fst[e, 0] = qx
    fst[e, 1] = qy
    fst[e, 2] = qz
    fst[e, 3] = psi
    fst[e, 4] = gamma
    ist[e, 4] += 1
    c_term = -cost / fpar[w, F_SCALE]
    g_term = cfg[C_BONUS] if success else 0.0
    x_term = -cfg[C_PENALTY] if code != 0 else 0.0
    outf[e, 0] = c_term + g_term + x_term
    outf[e, 1] = c_term
    outf[e, 2] = g_term
    outf[e, 3] = x_term
    t1 = t + dt
    outf[e, 4] = threat(fpar, ipar, objs, w, qx, qy, qz, t1)
    outi[e, 0] = code
    outi[e, 1] = 1 if success else 0
    observe_one(fpar, ipar, heights, objs, cfg, w, qx, qy, qz, psi, gamma, t1, obs[e])


@nb.njit(cache=True, error_model="numpy")
def step(
    discrete, act_f, act_i, active, fpar, ipar, heights, objs, gbits, cfg, fst, ist, obs, outf, outi
):  # pragma: no cover - compiled
    """Advance every active env by one leg, in place.

    outf (n, 5): [reward, cost term, goal term, crash term, threat at the new point]; outi (n, 2): [collision
    code, success]. The leg is checked and costed with the weather at the departure time; the observation is
    at the arrival time."""
    for e in range(fst.shape[0]):
        if active[e]:
            _step_env(discrete, act_f, act_i, fpar, ipar, heights, objs, gbits, cfg, fst, ist, obs, outf, outi, e)


@nb.njit(cache=True, error_model="numpy", parallel=True)
def step_par(
    discrete, act_f, act_i, active, fpar, ipar, heights, objs, gbits, cfg, fst, ist, obs, outf, outi
):  # pragma: no cover - compiled
    """:func:`step` with the envs spread over threads (for large batches; the same result per env)."""
    for e in nb.prange(fst.shape[0]):
        if active[e]:
            _step_env(discrete, act_f, act_i, fpar, ipar, heights, objs, gbits, cfg, fst, ist, obs, outf, outi, e)
