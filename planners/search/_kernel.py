"""Compiled A* / ISAA search over a PlanningGrid (numba).

States: a voxel ``v = (i * ny + j) * nz + k`` for voxel A* and voxel-closing ISAA, or ``v * 8 + h`` for exact ISAA, with
h one of the eight horizontal headings (``uav_env.world.grid.HEADINGS``, counter-clockwise from east in 45 deg steps).
The edge cost is the flight model's compiled ``move_cost`` (``uav_env.world._flight_kernel``) between voxel centres
(k1 L + k2 max(0, dz) + k3 L (W_p + W_q) / 2, with W the grid's threat at the centres), so the returned cost equals
``uav_env.world.metrics.path_cost`` of the waypoints.

The work arrays (g, parent, closed, head) are allocated once per grid by the caller and reset here, after each query,
only where the query touched them.
"""

from __future__ import annotations

import heapq
import math

import numba as nb
import numpy as np

from planners.search._air_kernel import A_ON, A_OZ, H_SMAX, air_edge_cost, air_heuristic
from uav_env.world._flight_kernel import move_cost
from uav_env.world.move_rule import HEADINGS, grid_move_ok, isaa_move, layer_rule

FOUND, EXHAUSTED, BUDGET = 0, 1, 2
UNSEEN, OPEN, CLOSED = 0, 1, 2  # a key's state in ``search``'s ``seen``


@nb.njit(cache=True)
def _edge_cost(i, j, k, ni, nj, nk, dx, dy, dz, threat, k1, k2, k3):  # pragma: no cover - compiled
    ex = (ni - i) * dx
    ey = (nj - j) * dy
    ez = (nk - k) * dz
    length = math.sqrt(ex * ex + ey * ey + ez * ez)
    climb = ez if nk > k else 0.0
    return move_cost(k1, k2, k3, length, climb, threat[i, j, k], threat[ni, nj, nk])


@nb.njit(cache=True, inline="always")
def _move(i, j, k, ni, nj, nk, cell, threat, weights, air, hmid, wflat):  # pragma: no cover - compiled
    """The cost of the edge (i, j, k) -> (ni, nj, nk): the still-air ISAA cost, or the flight model's in moving air
    or under another objective (inf where the wind forbids it; ``_air_kernel``)."""
    if air[A_ON] != 0.0:
        return air_edge_cost(i, j, k, ni, nj, nk, cell, threat, weights, air, hmid, wflat)
    return _edge_cost(i, j, k, ni, nj, nk, cell[0], cell[1], cell[2], threat, weights[0], weights[1], weights[2])


@nb.njit(cache=True)
def _heuristic(i, j, k, goal, dx, dy, dz, h_weight, hgrid, use_hgrid, climb):  # pragma: no cover - compiled
    if use_hgrid:
        if climb[0] > 0.0:  # climb = (k2, z0, then the (nx, ny) altitude each column must still climb to, raveled)
            ny = hgrid.shape[1]
            rise = climb[2 + i * ny + j] - (climb[1] + k * dz)
            if rise > 0.0:
                return hgrid[i, j] + climb[0] * rise
        return hgrid[i, j]
    ex = (goal[0] - i) * dx
    ey = (goal[1] - j) * dy
    ez = (goal[2] - k) * dz
    return h_weight * math.sqrt(ex * ex + ey * ey + ez * ez)


@nb.njit(cache=True)
def _heuristic_air(i, j, k, goal, cell, h_weight, hgrid, use_hgrid, climb, air, tgrid, heur):  # pragma: no cover
    """The search's heuristic: ``_heuristic`` (the ISAA cost's bound), and in moving air or under another
    objective the objective's bound of ``_air_kernel.air_heuristic`` over the flight-time bound ``tgrid`` (or the
    distance over the fastest ground speed ``heur[H_SMAX]`` without a grid)."""
    dx, dy, dz = cell[0], cell[1], cell[2]
    h = _heuristic(i, j, k, goal, dx, dy, dz, h_weight, hgrid, use_hgrid, climb)
    if air[A_ON] == 0.0:
        return h
    if use_hgrid:
        tb = tgrid[i, j]
    elif heur[H_SMAX] > 0.0:
        ex = (goal[0] - i) * dx
        ey = (goal[1] - j) * dy
        ez = (goal[2] - k) * dz
        tb = math.sqrt(ex * ex + ey * ey + ez * ez) / heur[H_SMAX]
    else:
        tb = 0.0
    return air_heuristic(h, tb, k, heur, dz, air[A_OZ])


@nb.njit(cache=True)
def _trace(parent, s0, goal_state):  # pragma: no cover - compiled
    """The keys from ``s0`` to ``goal_state`` by the ``parent`` links, (n,) int64."""
    n = 1
    s = goal_state
    while s != s0:
        s = parent[s]
        n += 1
    path = np.empty(n, dtype=np.int64)
    s = goal_state
    for q in range(n - 1, -1, -1):
        path[q] = s
        if q > 0:
            s = parent[s]
    return path


@nb.njit(cache=True)
def search(
    free,
    layer_ok,
    threat,
    cell,
    weights,
    start,
    start_heading,
    goal,
    isaa,
    close_on_voxel,
    turn_steps,
    moves,
    h_weight,
    hgrid,
    use_hgrid,
    climb,
    max_expanded,
    g,
    parent,
    seen,
    head,
    air,
    hmid,
    wflat,
    tgrid,
    heur,
):  # pragma: no cover - compiled
    """Run one query; returns (status, path keys from start to goal, expanded count, cost). ``air``, ``hmid``,
    ``wflat``, ``tgrid`` and ``heur`` are the moving air's and the objective's tables (``planners.search.air``;
    ``air[A_ON] == 0``: the still-air ISAA cost).

    A key is a voxel for A*, ``voxel * 8 + heading`` for exact ISAA, and a voxel for voxel-closing ISAA, which
    keeps one g, parent and arrival heading (``head``) per voxel, as the paper's sparse A* does: a voxel is
    expanded once, with the heading of its best arrival.

    ``seen`` (int8) is the state of a key: ``UNSEEN`` (its g and parent not yet written: they may hold anything),
    ``OPEN`` or ``CLOSED``. The search returns the keys it touched to ``UNSEEN``, so the work arrays are reused
    without a fill: g and parent may come from ``np.empty`` and ``seen`` from ``np.zeros``, whose pages the
    operating system maps on first touch (a search pays for the keys it visits, not for the grid)."""
    _nx, ny, nz = free.shape
    nh = 8 if (isaa and not close_on_voxel) else 1
    v0 = (start[0] * ny + start[1]) * nz + start[2]
    s0 = v0 * nh + (start_heading if nh == 8 else 0)
    if isaa and close_on_voxel:
        head[v0] = start_heading
    touched = [s0]
    g[s0] = 0.0
    seen[s0] = OPEN
    h0 = _heuristic_air(start[0], start[1], start[2], goal, cell, h_weight, hgrid, use_hgrid, climb, air, tgrid, heur)
    heap = [(h0, 0.0, s0)]
    status = EXHAUSTED
    goal_state = -1
    expanded = 0
    n_moves = (2 * turn_steps + 1) * 3 if isaa else moves.shape[0]
    while len(heap) > 0:
        _f, gs, s = heapq.heappop(heap)
        if seen[s] == CLOSED or gs > g[s]:
            continue
        seen[s] = CLOSED
        v = s // nh
        k = v % nz
        j = (v // nz) % ny
        i = v // (nz * ny)
        if i == goal[0] and j == goal[1] and k == goal[2]:
            status = FOUND
            goal_state = s
            break
        expanded += 1
        if expanded > max_expanded:
            status = BUDGET
            break
        h = (s % 8 if nh == 8 else head[v]) if isaa else 0
        for m in range(n_moves):
            if isaa:
                nh_, di, dj, dk = isaa_move(h, m, turn_steps)
            else:
                nh_ = 0
                di = moves[m, 0]
                dj = moves[m, 1]
                dk = moves[m, 2]
            if not grid_move_ok(free, layer_ok, i, j, k, di, dj, dk):
                continue
            ni = i + di
            nj = j + dj
            nk = k + dk
            nv = (ni * ny + nj) * nz + nk
            ns = nv * nh + (nh_ if nh == 8 else 0)
            if seen[ns] == CLOSED:
                continue
            ng = gs + _move(i, j, k, ni, nj, nk, cell, threat, weights, air, hmid, wflat)  # inf: never taken
            if not ng < np.inf:
                continue
            if seen[ns] == UNSEEN:
                touched.append(ns)
                seen[ns] = OPEN
            elif ng >= g[ns]:
                continue
            g[ns] = ng
            parent[ns] = s
            if isaa and close_on_voxel:
                head[nv] = nh_
            hv = _heuristic_air(ni, nj, nk, goal, cell, h_weight, hgrid, use_hgrid, climb, air, tgrid, heur)
            heapq.heappush(heap, (ng + hv, ng, ns))
    cost = g[goal_state] if status == FOUND else np.inf
    path = _trace(parent, s0, goal_state) if status == FOUND else np.empty(0, dtype=np.int64)
    for s in touched:
        seen[s] = UNSEEN
    return status, path, expanded, cost


@nb.njit(cache=True)
def backward_dijkstra(
    free, layer_ok, threat, cell, weights, goal, isaa, turn_steps, moves, max_cost, out, air, hmid, wflat
):  # pragma: no cover - compiled
    """Cost to reach the goal voxel from every state, over the same moves and costs as ``search`` (reversed; in
    moving air each move's directed cost is that of flying it forwards, ``air`` as for ``search``).

    ``out`` is (n_voxels * nh,) float64, filled in place (inf where the goal is unreachable or the cost exceeds
    ``max_cost``); nh = 8 for ISAA's (voxel, heading) states, whose heading is that of the move that reached the
    voxel, else 1. Returns the number of states settled."""
    nx, ny, nz = free.shape
    nh = 8 if isaa else 1
    out[:] = np.inf
    vg = (goal[0] * ny + goal[1]) * nz + goal[2]
    heap = [(0.0, vg * nh)]
    for h in range(nh):
        out[vg * nh + h] = 0.0
        if h > 0:
            heap.append((0.0, vg * nh + h))
    heapq.heapify(heap)
    n_moves = 3 if isaa else moves.shape[0]
    settled = 0
    while len(heap) > 0:
        gs, s = heapq.heappop(heap)
        if gs > out[s]:
            continue
        if gs > max_cost:
            break
        settled += 1
        v = s // nh
        h2 = s % nh
        k = v % nz
        j = (v // nz) % ny
        i = v // (nz * ny)
        for m in range(n_moves):
            if isaa:  # the move into (i, j, k) went along heading h2, one layer down, level or up
                di = HEADINGS[h2, 0]
                dj = HEADINGS[h2, 1]
                dk = m - 1
            else:
                di = moves[m, 0]
                dj = moves[m, 1]
                dk = moves[m, 2]
            pi = i - di
            pj = j - dj
            pk = k - dk
            if pi < 0 or pj < 0 or pk < 0 or pi >= nx or pj >= ny or pk >= nz:
                continue
            if not free[pi, pj, pk] or not grid_move_ok(free, layer_ok, pi, pj, pk, di, dj, dk):
                continue
            ng = gs + _move(pi, pj, pk, i, j, k, cell, threat, weights, air, hmid, wflat)  # inf: never taken
            pv = (pi * ny + pj) * nz + pk
            for dh in range(-turn_steps if isaa else 0, (turn_steps if isaa else 0) + 1):
                ps = pv * nh + ((h2 - dh) % 8 if isaa else 0)
                if ng < out[ps]:
                    out[ps] = ng
                    heapq.heappush(heap, (ng, ps))
    for s in range(out.shape[0]):  # tentative values beyond max_cost are not final
        if out[s] > max_cost:
            out[s] = np.inf
    return settled


@nb.njit(cache=True)
def move_tables(cell, isaa, moves):  # pragma: no cover - compiled
    """The backward kernels' moves: (n, 3) steps (for ISAA, row ``3 h + m`` is heading h with layer change m - 1)
    and each one's length and climb, computed as ``_edge_cost`` computes them (so the same bits)."""
    if isaa:
        steps = np.empty((24, 3), dtype=np.int64)
        for h in range(8):
            for m in range(3):
                steps[3 * h + m, 0] = HEADINGS[h, 0]
                steps[3 * h + m, 1] = HEADINGS[h, 1]
                steps[3 * h + m, 2] = m - 1
    else:
        steps = moves.copy()
    length = np.empty(steps.shape[0])
    climb = np.empty(steps.shape[0])
    for d in range(steps.shape[0]):
        ex = steps[d, 0] * cell[0]
        ey = steps[d, 1] * cell[1]
        ez = steps[d, 2] * cell[2]
        length[d] = math.sqrt(ex * ex + ey * ey + ez * ez)
        climb[d] = ez if steps[d, 2] > 0 else 0.0
    return steps, length, climb


@nb.njit(cache=True)
def backward_dijkstra_buckets(
    free, layer_ok, threat, weights, goal, isaa, turn_steps, steps, length, climb, max_cost, width, n_buckets, cap, out
):  # pragma: no cover - compiled
    """``backward_dijkstra`` with a bucket (Dial) queue instead of a binary heap: the same values, bit for bit.

    Bucket b holds the states whose tentative cost c has ``floor(c * (1 / width)) == b``, on a ring of ``n_buckets`` (a
    power of two) stacks of ``cap`` states. When every move costs more than ``width`` and less than the ring, a
    state's relaxations land in later buckets only, so the states of the current bucket are all final and are
    expanded in any order; the values are then the unique fixed point of the same relaxations as the heap's (c(s) =
    min over moves of c(successor) + move cost), whatever the order. Each push checks that it lands in buckets
    b + 1 .. b + n_buckets - 1: if one does not it returns -1 at once (run ``backward_dijkstra``), if a stack is
    full -2 (run again with a larger ``cap``). Else the number of states settled, as ``backward_dijkstra``.

    ``steps``, ``length`` and ``climb`` are :func:`move_tables`; a state is queued as ``i << 40 | j << 20 | k << 3
    | h`` (the caller checks that the grid fits), at most once per bucket."""
    nx, ny, nz = free.shape
    k1, k2, k3 = weights[0], weights[1], weights[2]
    nh = 8 if isaa else 1
    n = out.shape[0]
    out[:] = np.inf
    mask = n_buckets - 1
    buf = np.empty((n_buckets, cap), dtype=np.int64)
    cnt = np.zeros(n_buckets, dtype=np.int64)
    vg = (goal[0] * ny + goal[1]) * nz + goal[2]
    for h in range(nh):
        out[vg * nh + h] = 0.0
        buf[0, h] = (goal[0] << 40) | (goal[1] << 20) | (goal[2] << 3) | h
    cnt[0] = nh
    live = nh
    inv = 1.0 / width
    last = max_cost * inv  # the buckets after floor(last) hold costs above max_cost only
    n_dirs = 3 if isaa else steps.shape[0]
    t_lo = -turn_steps if isaa else 0
    t_hi = turn_steps if isaa else 0
    settled = 0
    b = 0
    while live > 0 and b <= last:
        row = b & mask
        for q in range(cnt[row]):
            key = buf[row, q]
            h2 = key & 7
            k = (key >> 3) & 0x1FFFF
            j = (key >> 20) & 0xFFFFF
            i = key >> 40
            s = ((i * ny + j) * nz + k) * nh + h2
            gs = out[s]
            if int(gs * inv) != b:  # settled in an earlier bucket (queued again when it moved down)
                continue
            if gs > max_cost:
                continue
            settled += 1
            wq = threat[i, j, k]
            d0 = 3 * h2 if isaa else 0
            for d in range(d0, d0 + n_dirs):
                di = steps[d, 0]
                dj = steps[d, 1]
                dk = steps[d, 2]
                pi = i - di
                pj = j - dj
                pk = k - dk
                if pi < 0 or pj < 0 or pk < 0 or pi >= nx or pj >= ny or pk >= nz:
                    continue
                # the move (pi, pj, pk) -> (i, j, k), whose target is free (a queued state)
                if not free[pi, pj, pk] or not layer_rule(
                    dk, True, dk > 0 and layer_ok[i, j, k], dk < 0 and layer_ok[pi, pj, pk]
                ):
                    continue
                ng = gs + move_cost(k1, k2, k3, length[d], climb[d], threat[pi, pj, pk], wq)
                pv = (pi * ny + pj) * nz + pk
                base = (pi << 40) | (pj << 20) | (pk << 3)
                t = ng * inv
                if not (t >= b + 1 and t < b + n_buckets):
                    return -1
                nb_ = int(t)
                for dh in range(t_lo, t_hi + 1):
                    ph = (h2 - dh) & 7 if isaa else 0
                    ps = pv * nh + ph
                    old = out[ps]
                    if ng < old:
                        out[ps] = ng
                        if old < np.inf and int(old * inv) == nb_:
                            continue  # already queued in that bucket
                        r = nb_ & mask
                        c = cnt[r]
                        if c == cap:
                            return -2
                        buf[r, c] = base | ph
                        cnt[r] = c + 1
                        live += 1
        live -= cnt[row]
        cnt[row] = 0
        b += 1
    if max_cost < np.inf:
        for s in range(n):  # tentative values beyond max_cost are not final
            if out[s] > max_cost:
                out[s] = np.inf
    return settled


@nb.njit(cache=True)
def bottleneck_field(open_col, zmin, gi, gj):  # pragma: no cover - compiled
    """Minimax 2D Dijkstra from column (gi, gj) over the eight horizontal moves: the lowest altitude b(c) such
    that some column path from c to the goal never needs a column whose lowest free voxel is above b; (nx, ny)
    float64, inf where cut off (see ``planners.search.heuristics.climb_bound_grid``)."""
    nx, ny = open_col.shape
    best = np.full((nx, ny), np.inf)
    done = np.zeros((nx, ny), dtype=np.bool_)
    best[gi, gj] = zmin[gi, gj]
    heap = [(zmin[gi, gj], gi * ny + gj)]
    while len(heap) > 0:
        b, c = heapq.heappop(heap)
        i = c // ny
        j = c % ny
        if done[i, j]:
            continue
        done[i, j] = True
        for h in range(8):
            ni = i + HEADINGS[h, 0]
            nj = j + HEADINGS[h, 1]
            if ni < 0 or nj < 0 or ni >= nx or nj >= ny or done[ni, nj] or not open_col[ni, nj]:
                continue
            nb_ = max(b, zmin[ni, nj])
            if nb_ < best[ni, nj]:
                best[ni, nj] = nb_
                heapq.heappush(heap, (nb_, ni * ny + nj))
    return best


@nb.njit(cache=True)
def best_cost_field(open_col, w_min, dx, dy, k1, k3, scale, gi, gj):  # pragma: no cover - compiled
    """2D Dijkstra from column (gi, gj) over the eight horizontal moves, each priced k1 s_d L + k3 L (w_p + w_q) / 2
    with w the column's lowest free threat and s_d = ``scale[i, j, d]`` the factor of the heading d the move is
    flown along from column (i, j) (``scale`` (nx, ny, 8), or (1, 1, 8) for one factor per heading everywhere: ones
    for the best-cost grid, ``planners.search.heuristics``; the inverse progress speeds for the flight-time bound,
    ``planners.search.air``); (nx, ny) float64, inf where cut off."""
    nx, ny = open_col.shape
    per_column = scale.shape[0] > 1
    dist = np.full((nx, ny), np.inf)
    done = np.zeros((nx, ny), dtype=np.bool_)
    dist[gi, gj] = 0.0
    heap = [(0.0, gi * ny + gj)]
    while len(heap) > 0:
        d, c = heapq.heappop(heap)
        i = c // ny
        j = c % ny
        if done[i, j]:
            continue
        done[i, j] = True
        for h in range(8):
            ni = i + HEADINGS[h, 0]
            nj = j + HEADINGS[h, 1]
            if ni < 0 or nj < 0 or ni >= nx or nj >= ny or done[ni, nj] or not open_col[ni, nj]:
                continue
            length = math.hypot(HEADINGS[h, 0] * dx, HEADINGS[h, 1] * dy)
            # the move flown is (ni, nj) -> (i, j): along the opposite heading
            s_d = scale[ni, nj, (h + 4) % 8] if per_column else scale[0, 0, (h + 4) % 8]
            nd = d + k1 * s_d * length + k3 * length * 0.5 * (w_min[i, j] + w_min[ni, nj])
            if nd < dist[ni, nj]:
                dist[ni, nj] = nd
                heapq.heappush(heap, (nd, ni * ny + nj))
    return dist
