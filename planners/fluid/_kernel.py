"""Compiled kernels of the fluid planner (numba): the blended flow field, the fixed-step RK4 streamline
integrator of a whole bundle, the chamfer cone envelope used for the terrain floor, and the distance of many
points to the nearest sphere (f2).

Coordinates are metres in the planner's flow frame (x, y as the scenario, z = height above the terrain floor,
see ``planners.fluid.obstacles``). Obstacles: spheres (centre (n, 3), radius (n,)) and vertical cylinders
(centre (m, 2), radius (m,)). The free stream at a point is the unit vector towards the goal (the paper's
"sink flow"); each obstacle's own field is the exact ideal flow past it in that stream (seed eq. 4 for a
sphere, the 2D doublet for an infinite vertical cylinder) and the fields are blended by the normalised
weights of seed eqs. 5-6.
"""

from __future__ import annotations

import numba as nb
import numpy as np

REACHED, BUDGET, STAGNATION, INSIDE, OUTSIDE = 0, 1, 2, 3, 4


@nb.njit(cache=True)
def surface_distances(p: np.ndarray, sc: np.ndarray, sr: np.ndarray, cc: np.ndarray, cr: np.ndarray, b: np.ndarray):
    """Distance (m) from p to each obstacle's surface (spheres first, then cylinders) into b; negative inside."""
    ns = sr.shape[0]
    for i in range(ns):
        dx, dy, dz = p[0] - sc[i, 0], p[1] - sc[i, 1], p[2] - sc[i, 2]
        b[i] = np.sqrt(dx * dx + dy * dy + dz * dz) - sr[i]
    for i in range(cr.shape[0]):
        dx, dy = p[0] - cc[i, 0], p[1] - cc[i, 1]
        b[ns + i] = np.sqrt(dx * dx + dy * dy) - cr[i]


@nb.njit(cache=True)
def nearest_sphere_distance(pts: np.ndarray, sc: np.ndarray, sr: np.ndarray, out: np.ndarray) -> None:
    """out[k] = min(out[k], min_i |pts[k] - sc[i]| - sr[i]): the distance (m) from each of (N, 3) points to the
    nearest sphere surface (negative inside), folded into ``out`` (N,)."""
    for k in range(pts.shape[0]):
        d = out[k]
        for i in range(sr.shape[0]):
            dx, dy, dz = pts[k, 0] - sc[i, 0], pts[k, 1] - sc[i, 1], pts[k, 2] - sc[i, 2]
            d = min(d, np.sqrt(dx * dx + dy * dy + dz * dz) - sr[i])
        out[k] = d


@nb.njit(cache=True)
def blend_weights(b: np.ndarray, alpha: np.ndarray) -> None:
    """alpha_i = prod_{j != i} b_j / (b_i + b_j) (seed eq. 6), normalised to sum 1, from surface distances b.

    Computed as 1 / prod_{j != i} (1 + b_i / b_j): 2 n divisions instead of n^2, and the products over j run
    across i at once (they vectorise); a product that overflows gives alpha_i = 0, as the quotients' product
    underflows to 0."""
    n = b.shape[0]
    for i in range(n):
        alpha[i] = 1.0
    for j in range(n):
        inv_j = 1.0 / max(b[j], 1e-12)
        for i in range(n):
            f = 1.0 + max(b[i], 1e-12) * inv_j
            alpha[i] *= f if i != j else 1.0
    total = 0.0
    for i in range(n):
        alpha[i] = 1.0 / alpha[i]
        total += alpha[i]
    if total > 0.0 and np.isfinite(total):
        scale = 1.0 / total
        for i in range(n):
            alpha[i] *= scale
    else:  # every product overflowed: the nearest obstacle alone
        k = np.argmin(b)
        for i in range(n):
            alpha[i] = 1.0 if i == k else 0.0


@nb.njit(cache=True)
def velocity(
    p: np.ndarray,
    goal: np.ndarray,
    sc: np.ndarray,
    sr: np.ndarray,
    cc: np.ndarray,
    cr: np.ndarray,
    b: np.ndarray,
    alpha: np.ndarray,
    out: np.ndarray,
) -> float:
    """Blended flow velocity at p (unit free stream towards the goal) into out; returns min surface distance."""
    d0, d1, d2 = goal[0] - p[0], goal[1] - p[1], goal[2] - p[2]
    nd = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if nd < 1e-12:
        out[:] = 0.0
        return np.inf
    d0, d1, d2 = d0 / nd, d1 / nd, d2 / nd
    ns, n = sr.shape[0], b.shape[0]
    if n == 0:
        out[0], out[1], out[2] = d0, d1, d2
        return np.inf
    surface_distances(p, sc, sr, cc, cr, b)
    blend_weights(b, alpha)
    u0 = u1 = u2 = 0.0
    for i in range(ns):  # eq. 4, frame-free: u = d (1 + a^3/(2 r^3)) - 3 a^3 (r.d) r / (2 r^5)
        if alpha[i] == 0.0:
            continue
        rx, ry, rz = p[0] - sc[i, 0], p[1] - sc[i, 1], p[2] - sc[i, 2]
        r2 = rx * rx + ry * ry + rz * rz
        r = np.sqrt(r2)
        a3 = sr[i] ** 3
        c1 = 1.0 + a3 / (2.0 * r2 * r)
        c2 = 3.0 * a3 * (rx * d0 + ry * d1 + rz * d2) / (2.0 * r2 * r2 * r)
        u0 += alpha[i] * (c1 * d0 - c2 * rx)
        u1 += alpha[i] * (c1 * d1 - c2 * ry)
        u2 += alpha[i] * (c1 * d2 - c2 * rz)
    for k in range(cr.shape[0]):  # 2D doublet: u_h = d_h - a^2 (2 (d_h.q) q - q^2 d_h) / q^4; w = d_z
        i = ns + k
        if alpha[i] == 0.0:
            continue
        qx, qy = p[0] - cc[k, 0], p[1] - cc[k, 1]
        q2 = qx * qx + qy * qy
        a2 = cr[k] * cr[k]
        dq = d0 * qx + d1 * qy
        u0 += alpha[i] * (d0 - a2 * (2.0 * dq * qx - q2 * d0) / (q2 * q2))
        u1 += alpha[i] * (d1 - a2 * (2.0 * dq * qy - q2 * d1) / (q2 * q2))
        u2 += alpha[i] * d2
    out[0], out[1], out[2] = u0, u1, u2
    return b.min()


@nb.njit(cache=True)
def _direction(p, goal, sc, sr, cc, cr, b, alpha, out) -> bool:
    """Unit flow direction at p into out; False at a stagnation point."""
    velocity(p, goal, sc, sr, cc, cr, b, alpha, out)
    s = np.sqrt(out[0] ** 2 + out[1] ** 2 + out[2] ** 2)
    if s < 1e-9:
        return False
    out /= s
    return True


@nb.njit(cache=True)
def integrate_bundle(
    starts: np.ndarray,
    goal: np.ndarray,
    sc: np.ndarray,
    sr: np.ndarray,
    cc: np.ndarray,
    cr: np.ndarray,
    ds: float,
    max_steps: int,
    lo: np.ndarray,
    hi: np.ndarray,
    out: np.ndarray,
    counts: np.ndarray,
    status: np.ndarray,
) -> int:
    """Integrate one streamline per start (n, 3) by fixed-step RK4 in arc length (step ds metres) until it is
    within ds of the goal (then the goal is appended), leaves the box [lo, hi], stagnates, enters an obstacle
    or spends max_steps. Points go to out (n, max_steps + 2, 3), their number to counts, the outcome to status
    (REACHED, BUDGET, ...). Returns the total number of steps."""
    n_obs = sr.shape[0] + cr.shape[0]
    b = np.empty(n_obs)
    alpha = np.empty(n_obs)
    k1, k2, k3, k4 = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    q = np.empty(3)
    total = 0
    for s in range(starts.shape[0]):
        p = starts[s].copy()
        out[s, 0] = p
        m = 1
        status[s] = BUDGET
        for _ in range(max_steps):
            gap = np.sqrt(np.sum((goal - p) ** 2))
            if gap <= ds:
                out[s, m] = goal
                m += 1
                status[s] = REACHED
                break
            ok = _direction(p, goal, sc, sr, cc, cr, b, alpha, k1)
            q[:] = p + 0.5 * ds * k1
            ok = ok and _direction(q, goal, sc, sr, cc, cr, b, alpha, k2)
            q[:] = p + 0.5 * ds * k2
            ok = ok and _direction(q, goal, sc, sr, cc, cr, b, alpha, k3)
            q[:] = p + ds * k3
            ok = ok and _direction(q, goal, sc, sr, cc, cr, b, alpha, k4)
            if not ok:
                status[s] = STAGNATION
                break
            p += ds / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            total += 1
            out[s, m] = p
            m += 1
            if np.any(p < lo) or np.any(p > hi):
                status[s] = OUTSIDE
                break
            if n_obs > 0:
                surface_distances(p, sc, sr, cc, cr, b)
                if b.min() <= 0.0:
                    status[s] = INSIDE
                    break
        counts[s] = m
    return total


@nb.njit(cache=True)
def cone_envelope(h: np.ndarray, dx: float, dy: float, slope: float) -> np.ndarray:
    """E = max_q (h(q) - slope * d(p, q)) on the grid (chamfer 3x3 distances, two raster passes): the lowest
    surface above h whose slope between neighbouring samples is at most ``slope``."""
    nx, ny = h.shape
    e = h.copy()
    cx, cy, cd = slope * dx, slope * dy, slope * np.sqrt(dx * dx + dy * dy)
    for _ in range(2):  # two sweeps of both passes settle chamfer propagation on any grid
        for i in range(nx):
            for j in range(ny):
                v = e[i, j]
                if i > 0:
                    v = max(v, e[i - 1, j] - cx)
                    if j > 0:
                        v = max(v, e[i - 1, j - 1] - cd)
                    if j < ny - 1:
                        v = max(v, e[i - 1, j + 1] - cd)
                if j > 0:
                    v = max(v, e[i, j - 1] - cy)
                e[i, j] = v
        for i in range(nx - 1, -1, -1):
            for j in range(ny - 1, -1, -1):
                v = e[i, j]
                if i < nx - 1:
                    v = max(v, e[i + 1, j] - cx)
                    if j > 0:
                        v = max(v, e[i + 1, j - 1] - cd)
                    if j < ny - 1:
                        v = max(v, e[i + 1, j + 1] - cd)
                if j < ny - 1:
                    v = max(v, e[i, j + 1] - cy)
                e[i, j] = v
    return e


# --- the terrain as an obstacle of the flow (IFDS) -------------------------------------------------------------
# Status codes of the IFDS integrator beyond the ones above.
TERRAIN, CEILING = 5, 6


@nb.njit(cache=True)
def surface_at(hh: np.ndarray, x0: float, y0: float, dx: float, dy: float, x: float, y: float, out: np.ndarray):
    """Bilinear height of the grid hh (nx, ny) (x = x0 + i dx, y = y0 + j dy; clamped at the edges) and its
    gradient at (x, y): out = (h, dh/dx, dh/dy)."""
    nx, ny = hh.shape
    fx = min(max((x - x0) / dx, 0.0), nx - 1.000001)
    fy = min(max((y - y0) / dy, 0.0), ny - 1.000001)
    i, j = int(fx), int(fy)
    tx, ty = fx - i, fy - j
    h00, h10, h01, h11 = hh[i, j], hh[i + 1, j], hh[i, j + 1], hh[i + 1, j + 1]
    out[0] = h00 * (1 - tx) * (1 - ty) + h10 * tx * (1 - ty) + h01 * (1 - tx) * ty + h11 * tx * ty
    out[1] = ((h10 - h00) * (1 - ty) + (h11 - h01) * ty) / dx
    out[2] = ((h01 - h00) * (1 - tx) + (h11 - h10) * tx) / dy


@nb.njit(cache=True)
def modulate(
    p: np.ndarray,
    u: np.ndarray,
    surf: np.ndarray,
    ground: np.ndarray,
    grid: np.ndarray,
    top: float,
    goal: np.ndarray,
    shape: np.ndarray,
    side: float,
    tmp: np.ndarray,
) -> None:
    """The IFDS modulation of the flow u (3,) at p (in place) by the terrain obstacle and the ceiling.

    Terrain: above the surface S, Gamma = 1 + (z - S) / scale_m and the normal n = (-S_x, -S_y, 1); below it,
    Gamma = (z - G) / (S - G) with G the ground (terrain + clearance), so 1 on S and 0 on the ground (floored at
    0.05): the repulsion grows as the margin shrinks, and n = Gamma n_S + (1 - Gamma) n_G. Where the flow goes
    into the surface (u.n < 0),
    u <- u - k n (n.u) / |n|^2 + tangent * side * k |n.u| / |n| t, k = fade * Gamma^(-1/rho), t the level
    contour direction: on S the normal part is removed (the flow slides along S), below it reversed, far above
    it fades. fade = min(1, |p - goal| / fade_m) lets the sink flow reach a goal below S. Ceiling: u_z <- u_z
    (1 - Gamma^(-1/rho)) for u_z > 0, Gamma = 1 + (top - z) / scale_m. Two alternating passes, so that between
    the two surfaces the flow follows their intersection (a contour); above S the terrain term thus removes
    1 - (1 - k)^2 of the normal part (all of it on S). grid = (x0, y0, dx, dy); shape =
    (scale_m, rho, tangent, tan_climb, tan_dive, max_dpsi, fade_m, max_dgam) (max_dgam: the integrator's)."""
    x0, y0, dx, dy = grid[0], grid[1], grid[2], grid[3]
    scale_m, rho, tangent, fade_m = shape[0], shape[1], shape[2], shape[6]
    dg = np.sqrt((p[0] - goal[0]) ** 2 + (p[1] - goal[1]) ** 2 + (p[2] - goal[2]) ** 2)
    fade = min(1.0, dg / fade_m) if fade_m > 0.0 else 1.0
    surface_at(ground, x0, y0, dx, dy, p[0], p[1], tmp)
    g_low, gx, gy = tmp[0], tmp[1], tmp[2]
    surface_at(surf, x0, y0, dx, dy, p[0], p[1], tmp)
    if p[2] >= tmp[0]:
        gam = 1.0 + (p[2] - tmp[0]) / scale_m
        nx_, ny_ = -tmp[1], -tmp[2]
    else:  # below S: the normal turns from S's to the ground's as the ground comes near
        gam = max((p[2] - g_low) / max(tmp[0] - g_low, 1e-6), 0.05)
        nx_, ny_ = -(gam * tmp[1] + (1.0 - gam) * gx), -(gam * tmp[2] + (1.0 - gam) * gy)
    k = fade * gam ** (-1.0 / rho)
    if fade < 1.0 and p[2] - g_low < scale_m:  # near the goal the ground alone still repels, within scale_m
        kg = max((p[2] - g_low) / scale_m, 0.05) ** (-1.0 / rho) - 1.0
        if kg > k:
            k, nx_, ny_ = kg, -gx, -gy
    for _ in range(2):
        un = u[0] * nx_ + u[1] * ny_ + u[2]
        if un < 0.0 and k > 0.0:
            n2 = nx_ * nx_ + ny_ * ny_ + 1.0
            u[0] -= k * nx_ * un / n2
            u[1] -= k * ny_ * un / n2
            u[2] -= k * un / n2
            nh = np.sqrt(nx_ * nx_ + ny_ * ny_)
            if tangent > 0.0 and nh > 1e-6:
                mag = tangent * side * k * (-un) / np.sqrt(n2)
                u[0] += mag * (-ny_ / nh)
                u[1] += mag * (nx_ / nh)
        if u[2] > 0.0 and np.isfinite(top):
            gam = max(1.0 + (top - p[2]) / scale_m, 0.05)
            u[2] -= gam ** (-1.0 / rho) * u[2]


@nb.njit(cache=True)
def _ifds_field(p, goal, sc, sr, cc, cr, surf, ground, grid, top, shape, side, b, alpha, tmp, out) -> None:
    """The blended obstacle field (``velocity``) at p, modulated by the spheres and cylinders
    (``modulate_obstacles``), then by the terrain and the ceiling (``modulate``), into out."""
    velocity(p, goal, sc, sr, cc, cr, b, alpha, out)
    modulate_obstacles(p, out, sc, sr, cc, cr, shape[0], shape[1], side)
    modulate(p, out, surf, ground, grid, top, goal, shape, side, tmp)


@nb.njit(cache=True)
def modulate_obstacles(
    p: np.ndarray,
    u: np.ndarray,
    sc: np.ndarray,
    sr: np.ndarray,
    cc: np.ndarray,
    cr: np.ndarray,
    scale_m: float,
    rho: float,
    side: float,
) -> None:
    """IFDS modulation of u (in place) by each sphere and cylinder whose surface is within 2 scale_m: where u
    goes into it (u.n < 0, n the outward normal), u <- u - Gamma^(-1/rho) n (n.u) + side Gamma^(-1/rho) |n.u| t
    with Gamma = max(1 + b / scale_m, 0.05), b the distance to the surface, t = z x n (cylinders) or the level
    direction across n (spheres). The paper's fields already slide along the surfaces; this keeps the streamlines
    out when the limits bend them inwards."""
    for i in range(sr.shape[0]):
        rx, ry, rz = p[0] - sc[i, 0], p[1] - sc[i, 1], p[2] - sc[i, 2]
        r = np.sqrt(rx * rx + ry * ry + rz * rz)
        bi = r - sr[i]
        if bi > 2.0 * scale_m or r < 1e-9:
            continue
        nx_, ny_, nz_ = rx / r, ry / r, rz / r
        un = u[0] * nx_ + u[1] * ny_ + u[2] * nz_
        if un < 0.0:
            k = max(1.0 + bi / scale_m, 0.05) ** (-1.0 / rho)
            u[0] -= k * nx_ * un
            u[1] -= k * ny_ * un
            u[2] -= k * nz_ * un
            nh = np.sqrt(nx_ * nx_ + ny_ * ny_)
            if nh > 1e-6:
                u[0] += side * k * (-un) * (-ny_ / nh)
                u[1] += side * k * (-un) * (nx_ / nh)
    for i in range(cr.shape[0]):
        qx, qy = p[0] - cc[i, 0], p[1] - cc[i, 1]
        q = np.sqrt(qx * qx + qy * qy)
        bi = q - cr[i]
        if bi > 2.0 * scale_m or q < 1e-9:
            continue
        nx_, ny_ = qx / q, qy / q
        un = u[0] * nx_ + u[1] * ny_
        if un < 0.0:
            k = max(1.0 + bi / scale_m, 0.05) ** (-1.0 / rho)
            u[0] += -k * nx_ * un + side * k * (-un) * (-ny_)
            u[1] += -k * ny_ * un + side * k * (-un) * nx_


@nb.njit(cache=True)
def limit_direction(
    prev: np.ndarray, v: np.ndarray, tan_climb: float, tan_dive: float, max_dpsi: float, max_dgam: float = 0.0
) -> None:
    """Bend the wanted direction v (3,) in place into the limits, from the previous unit direction prev: the
    heading turns by at most max_dpsi (radians per step), the flight-path angle changes by at most max_dgam
    (radians per step; 0: any change) and is saturated at atan(tan_climb) up and atan(tan_dive) down; v comes
    back unit. A vertical or zero v keeps prev's heading."""
    hp = np.sqrt(prev[0] ** 2 + prev[1] ** 2)
    hv = np.sqrt(v[0] ** 2 + v[1] ** 2)
    psi_p = np.arctan2(prev[1], prev[0])
    psi = np.arctan2(v[1], v[0]) if hv > 1e-9 else psi_p
    if hp > 1e-9:
        dpsi = (psi - psi_p + np.pi) % (2.0 * np.pi) - np.pi
        psi = psi_p + min(max(dpsi, -max_dpsi), max_dpsi)
    slope = v[2] / hv if hv > 1e-9 else (tan_climb if v[2] > 0 else -tan_dive)
    if max_dgam > 0.0:  # the pitch rate: within max_dgam of prev's flight-path angle
        gam_p = np.arctan2(prev[2], hp)
        slope = np.tan(min(max(np.arctan(slope), gam_p - max_dgam), gam_p + max_dgam))
    slope = min(max(slope, -tan_dive), tan_climb)
    c = 1.0 / np.sqrt(1.0 + slope * slope)
    v[0], v[1], v[2] = c * np.cos(psi), c * np.sin(psi), c * slope


@nb.njit(cache=True)
def integrate_bundle_ifds(
    starts: np.ndarray,
    dirs: np.ndarray,
    sides: np.ndarray,
    goal: np.ndarray,
    sc: np.ndarray,
    sr: np.ndarray,
    cc: np.ndarray,
    cr: np.ndarray,
    surf: np.ndarray,
    ground: np.ndarray,
    grid: np.ndarray,
    top: float,
    ceiling: float,
    shape: np.ndarray,
    ds: float,
    max_steps: int,
    lo: np.ndarray,
    hi: np.ndarray,
    out: np.ndarray,
    counts: np.ndarray,
    status: np.ndarray,
) -> int:
    """Integrate one streamline per start (n, 3) of the IFDS field in the world frame (metres AMSL), with a
    midpoint step of ds metres along the flow bent into the limits (``limit_direction``) from its initial unit
    direction dirs (n, 3). grid = (x0, y0, dx, dy) of the surface S and the ground (terrain + clearance), both
    (nx, ny); shape as ``modulate``'s; sides (n,) +-1: the way each
    streamline turns along a contour. Stops within ds of the goal (REACHED, the goal appended), below the ground
    (TERRAIN), above ``ceiling`` (CEILING), inside an obstacle (INSIDE), outside [lo, hi] (OUTSIDE) or after
    max_steps (BUDGET). Points to out (n, max_steps + 2, 3), counts, status; returns the total steps."""
    n_obs = sr.shape[0] + cr.shape[0]
    b, alpha = np.empty(n_obs), np.empty(n_obs)
    x0, y0, dx, dy = grid[0], grid[1], grid[2], grid[3]
    tan_climb, tan_dive, max_dpsi, max_dgam = shape[3], shape[4], shape[5], shape[7]
    v, q, prev, tmp = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    total = 0
    for s in range(starts.shape[0]):
        p = starts[s].copy()
        prev[:] = dirs[s]
        out[s, 0] = p
        m = 1
        status[s] = BUDGET
        for _ in range(max_steps):
            gap = np.sqrt(np.sum((goal - p) ** 2))
            if gap <= ds:
                out[s, m] = goal
                m += 1
                status[s] = REACHED
                break
            _ifds_field(p, goal, sc, sr, cc, cr, surf, ground, grid, top, shape, sides[s], b, alpha, tmp, v)
            dgam = max_dgam if gap > shape[6] else 0.0  # no pitch-rate limit in the goal's fade zone
            limit_direction(prev, v, tan_climb, tan_dive, 0.5 * max_dpsi, 0.5 * dgam)
            q[:] = p + 0.5 * ds * v
            _ifds_field(q, goal, sc, sr, cc, cr, surf, ground, grid, top, shape, sides[s], b, alpha, tmp, v)
            limit_direction(prev, v, tan_climb, tan_dive, max_dpsi, dgam)
            p += ds * v
            prev[:] = v
            total += 1
            out[s, m] = p
            m += 1
            if np.any(p < lo) or np.any(p > hi):
                status[s] = OUTSIDE
                break
            surface_at(ground, x0, y0, dx, dy, p[0], p[1], tmp)
            if p[2] < tmp[0]:
                status[s] = TERRAIN
                break
            if p[2] > ceiling:
                status[s] = CEILING
                break
            if n_obs > 0:
                surface_distances(p, sc, sr, cc, cr, b)
                if b.min() <= 0.0:
                    status[s] = INSIDE
                    break
        counts[s] = m
    return total
