"""Compiled kernels of the fluid planner (numba): the blended flow field, the fixed-step RK4 streamline
integrator of a whole bundle, and the chamfer cone envelope used for the terrain floor.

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
def blend_weights(b: np.ndarray, alpha: np.ndarray) -> None:
    """alpha_i = prod_{j != i} b_j / (b_i + b_j) (seed eq. 6), normalised to sum 1, from surface distances b."""
    n = b.shape[0]
    total = 0.0
    for i in range(n):
        bi = max(b[i], 1e-12)
        a = 1.0
        for j in range(n):
            if j != i:
                bj = max(b[j], 1e-12)
                a *= bj / (bi + bj)
        alpha[i] = a
        total += a
    if total > 0.0 and np.isfinite(total):
        for i in range(n):
            alpha[i] /= total
    else:  # every product underflowed: the nearest obstacle alone
        k = np.argmin(b)
        for i in range(n):
            alpha[i] = 1.0 if i == k else 0.0


@nb.njit(cache=True)
def velocity(
    p: np.ndarray, goal: np.ndarray, sc: np.ndarray, sr: np.ndarray, cc: np.ndarray, cr: np.ndarray,
    b: np.ndarray, alpha: np.ndarray, out: np.ndarray,
) -> float:  # fmt: skip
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
    starts: np.ndarray, goal: np.ndarray, sc: np.ndarray, sr: np.ndarray, cc: np.ndarray, cr: np.ndarray,
    ds: float, max_steps: int, lo: np.ndarray, hi: np.ndarray, out: np.ndarray, counts: np.ndarray,
    status: np.ndarray,
) -> int:  # fmt: skip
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
