"""Compiled kernels of the ant colony (numba): the clear segments between two layers, their flight in the air, and
one step of all ants.

Layer nodes are sorted by column (lateral index k, lateral offset v = k * step from the start-goal axis) and then
by altitude. ``clear_edges`` turns sampled ground profiles into the edges (source node, target node) whose straight
segment stays ``clearance`` above the ground at every sample and within the climb and dive limits; ``ant_step``
moves every ant one layer by eq. 1 (in log space), honouring the turn limit against each ant's previous heading.
``flown_edges`` flies each edge by the flight model's compiled leg (``planners.search._air_kernel.air_leg``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from planners.search._air_kernel import A_WINDY, air_leg


@nb.njit(cache=True)
def clear_edges(
    a_col, a_k, a_z, ground, t, b_kmin, b_colptr, b_z, ds, step, k_off, clearance, tan_climb, tan_dive
):  # pragma: no cover - compiled
    """Edges from the source nodes (lateral index ``a_k``, altitude ``a_z``, profile column ``a_col``) to the
    target layer (columns ``b_kmin + c`` holding nodes ``b_colptr[c]:b_colptr[c+1]`` at altitudes ``b_z``).

    ``ground[a_col, o, s]`` is the terrain height at sample ``t[s]`` (0..1) of the horizontal segment from
    column a_k to column a_k + o - k_off. A segment z(t) = za + t (zb - za) is clear when z(t) >= ground + clearance
    at every sample: the lowest clear zb is max_s (ground_s + clearance - za (1 - t_s)) / t_s.
    Returns (indptr (n_a + 1,), indices (n_e,)) in CSR order."""
    n_a = a_k.shape[0]
    n_o = 2 * k_off + 1
    nt = t.shape[0]
    n_bcols = b_colptr.shape[0] - 1
    lo = np.full((n_a, n_o), np.inf)
    hi = np.full((n_a, n_o), -np.inf)
    counts = np.zeros(n_a + 1, dtype=np.int64)
    for i in range(n_a):
        za = a_z[i]
        c = a_col[i]
        for o in range(n_o):
            cb = a_k[i] + o - k_off - b_kmin
            if cb < 0 or cb >= n_bcols or b_colptr[cb] == b_colptr[cb + 1]:
                continue
            if za < ground[c, o, 0] + clearance:
                continue
            need = -np.inf
            for s in range(1, nt):
                ts = t[s]
                v = (ground[c, o, s] + clearance - za * (1.0 - ts)) / ts
                if v > need:
                    need = v
            dv = (o - k_off) * step
            lh = math.sqrt(ds * ds + dv * dv)
            zlo = max(need, za - lh * tan_dive)
            zhi = za + lh * tan_climb
            lo[i, o] = zlo
            hi[i, o] = zhi
            for j in range(b_colptr[cb], b_colptr[cb + 1]):
                if zlo <= b_z[j] <= zhi:
                    counts[i + 1] += 1
    indptr = np.cumsum(counts)
    indices = np.empty(indptr[-1], dtype=np.int64)
    for i in range(n_a):
        q = indptr[i]
        for o in range(n_o):
            if lo[i, o] > hi[i, o]:
                continue
            cb = a_k[i] + o - k_off - b_kmin
            for j in range(b_colptr[cb], b_colptr[cb + 1]):
                if lo[i, o] <= b_z[j] <= hi[i, o]:
                    indices[q] = j
                    q += 1
    return indptr, indices


@nb.njit(cache=True, error_model="numpy")
def flown_edges(
    indptr, target, a_pts, b_pts, a_k, a_kmin, b_k, k_off, ground_mid, wp, wq, wq_per_edge, weights, air, wflat
):  # pragma: no cover - compiled
    """The edges i -> target[q] (CSR: source i's are ``indptr[i]:indptr[i+1]``) from the nodes ``a_pts`` (n_a, 3) to
    ``b_pts`` (n_b, 3), metres, flown by ``air_leg`` (the flight model, the ``air`` table of
    ``planners.search.air.leg_table``). Returns per edge (cost under the objective, duration s, closed: the wind
    forbids it). ``ground_mid[a_k[i] - a_kmin, b_k[j] - a_k[i] + k_off]`` is the terrain height (m) below the
    midpoint between the columns of i and j (read in wind only); ``wp`` (n_a,) the threat at the sources, ``wq``
    the threat at the targets: (n_e,) per edge when ``wq_per_edge``, else (n_b,) per node."""
    n_e = target.shape[0]
    cost = np.empty(n_e)
    duration = np.empty(n_e)
    closed = np.zeros(n_e, dtype=np.bool_)
    windy = air[A_WINDY] != 0.0
    for i in range(indptr.shape[0] - 1):
        px, py, pz = a_pts[i, 0], a_pts[i, 1], a_pts[i, 2]
        for q in range(indptr[i], indptr[i + 1]):
            j = target[q]
            ground = ground_mid[a_k[i] - a_kmin, b_k[j] - a_k[i] + k_off] if windy else 0.0
            ex = b_pts[j, 0] - px
            ey = b_pts[j, 1] - py
            ez = b_pts[j, 2] - pz
            w_q = wq[q] if wq_per_edge else wq[j]
            cost[q], duration[q], closed[q] = air_leg(px, py, pz, ex, ey, ez, ground, wp[i], w_q, weights, air, wflat)
    return cost, duration, closed


@nb.njit(cache=True)
def ant_step(
    cur,
    prev_phi,
    indptr,
    indices,
    logeta,
    phi,
    length,
    alpha_logtau,
    beta,
    u,
    max_turn,
    last,
    phi_goal,
    out_node,
    out_phi,
    out_len,
    scratch,
):  # pragma: no cover - compiled
    """Move each ant ``a`` from node ``cur[a]`` (-1: dead) to a node of the next layer, drawn with probability
    tau^alpha * eta^beta (eq. 1) over its allowed edges: not banned (logeta > -inf), a heading change
    |phi - prev_phi| <= max_turn (no limit when prev_phi is NaN, i.e. at the start) and, when ``last``, a turn
    onto the final leg ``phi_goal[target]`` within the limit too. ``u[a]`` in [0, 1) is the ant's uniform draw.
    Writes out_node (-1 when no edge is allowed), out_phi (heading of the chosen edge, rad) and out_len (its
    length, m); returns the number of edges evaluated."""
    evaluated = 0
    for a in range(cur.shape[0]):
        i = cur[a]
        out_node[a] = -1
        if i < 0:
            continue
        s, e = indptr[i], indptr[i + 1]
        evaluated += e - s
        p0 = prev_phi[a]
        best = -np.inf
        for q in range(s, e):
            lw = -np.inf
            if logeta[q] > -np.inf and (math.isnan(p0) or abs(phi[q] - p0) <= max_turn):
                j = indices[q]
                if not last or abs(phi_goal[j] - phi[q]) <= max_turn:
                    lw = alpha_logtau[j] + beta * logeta[q]
            scratch[q - s] = lw
            if lw > best:
                best = lw
        if best == -np.inf:
            continue
        total = 0.0
        for q in range(e - s):
            total += math.exp(scratch[q] - best) if scratch[q] > -np.inf else 0.0
            scratch[q] = total
        target = u[a] * total
        pick = e - s - 1
        for q in range(e - s):
            if scratch[q] > target:
                pick = q
                break
        while pick > 0 and scratch[pick] == scratch[pick - 1]:  # never land on a zero-weight edge
            pick -= 1
        q = s + pick
        out_node[a] = indices[q]
        out_phi[a] = phi[q]
        out_len[a] = length[q]
    return evaluated


@nb.njit(cache=True)
def turn_viability(indptr, target, phi, allowed_next, lo_angle, bin_w, max_turn):  # pragma: no cover - compiled
    """Backward step of the turn lookahead. ``allowed_next[j, b]``: an ant entering node j of the next layer with a
    heading in bin b (bin b = [lo_angle + b bin_w, lo_angle + (b + 1) bin_w)) can still reach the goal within the turn
    limit. Returns (edge_ok (n_e,), allowed (n_src, n_bins)): edge_ok where the edge's own heading bin is allowed at
    its target; allowed[i, b] where a bin lies wholly within max_turn of the heading of an ok edge of node i
    (conservative: an ant that only takes ok edges never meets a dead end)."""
    n_src = indptr.shape[0] - 1
    n_bins = allowed_next.shape[1]
    edge_ok = np.zeros(target.shape[0], dtype=np.bool_)
    allowed = np.zeros((n_src, n_bins), dtype=np.bool_)
    cover = np.zeros(n_bins + 1, dtype=np.int64)  # difference array of the bins each ok edge covers
    for i in range(n_src):
        cover[:] = 0
        any_ok = False
        for q in range(indptr[i], indptr[i + 1]):
            b = min(n_bins - 1, max(0, int((phi[q] - lo_angle) / bin_w)))
            if not allowed_next[target[q], b]:
                continue
            edge_ok[q] = True
            any_ok = True
            first = max(0, math.ceil((phi[q] - max_turn - lo_angle) / bin_w))
            last = min(n_bins, math.floor((phi[q] + max_turn - lo_angle) / bin_w))
            if first < last:
                cover[first] += 1
                cover[last] -= 1
        if any_ok:
            run = 0
            for c in range(n_bins):
                run += cover[c]
                allowed[i, c] = run > 0
    return edge_ok, allowed
