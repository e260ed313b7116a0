"""The grid move rule and ISAA's move decoder, written once as inline numba functions for every compiled kernel.

The rule (:meth:`uav_env.world.grid.PlanningGrid.move_ok` is its array form): a move from voxel (i, j, k) by
(di, dj, dk) is flyable when its target is inside the grid and ``free``, it moves one cell horizontally at most
and at least one cell in (x, y) (no straight up or down), one layer at most, and a layer change has its upper end
``layer_ok`` (the target when climbing, the origin when diving). Under this rule a move and its reverse are
allowed together whenever both ends are free, so the free voxels split into undirected components
(:func:`reachable` tests whether two voxels share one, with the rule, before any search).

ISAA's successor m in 0 .. 3 (2 s + 1) - 1 of a state with heading h (s = ``turn_steps``, the 45 deg steps the turn
limit allows): heading ``(h + m // 3 - s) % 8``, layer change ``m % 3 - 1``.
"""

from __future__ import annotations

import numba as nb
import numpy as np

# The eight horizontal lattice headings, counter-clockwise from east: (di, dj) cells per move.
HEADINGS = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1]], dtype=np.int64)
HEADINGS.setflags(write=False)
_HEAD = HEADINGS.copy()


@nb.njit(cache=True, inline="always")
def layer_rule(dk, free_to, layer_ok_to, layer_ok_from):  # pragma: no cover - compiled
    """The layer rule on fetched bits: the target is free, and a climb (dk > 0) needs the target ``layer_ok``, a
    dive (dk < 0) the origin ``layer_ok``. For kernels that store the grid otherwise (the env's packed bits)."""
    if not free_to:
        return False
    if dk > 0:
        return layer_ok_to
    if dk < 0:
        return layer_ok_from
    return True


@nb.njit(cache=True, inline="always")
def grid_move_ok(free, layer_ok, i, j, k, di, dj, dk):  # pragma: no cover - compiled
    """Whether the move (i, j, k) -> (i + di, j + dj, k + dk) is flyable on the (nx, ny, nz) bool arrays ``free``
    and ``layer_ok`` (the origin is taken as free, as a search state is)."""
    if di < -1 or di > 1 or dj < -1 or dj > 1 or dk < -1 or dk > 1 or (di == 0 and dj == 0):
        return False
    ni = i + di
    nj = j + dj
    nk = k + dk
    nx, ny, nz = free.shape
    if ni < 0 or nj < 0 or nk < 0 or ni >= nx or nj >= ny or nk >= nz:
        return False
    return layer_rule(dk, free[ni, nj, nk], dk > 0 and layer_ok[ni, nj, nk], dk < 0 and layer_ok[i, j, k])


@nb.njit(cache=True, inline="always")
def isaa_move(h, m, turn_steps):  # pragma: no cover - compiled
    """ISAA's successor ``m`` of a state with heading ``h``: (new heading, di, dj, dk)."""
    nh = (h + m // 3 - turn_steps) % 8
    return nh, _HEAD[nh, 0], _HEAD[nh, 1], m % 3 - 1


@nb.njit(cache=True)
def _grid_move_ok_many(free, layer_ok, a, d, out):  # pragma: no cover - compiled
    for n in range(a.shape[0]):
        out[n] = grid_move_ok(free, layer_ok, a[n, 0], a[n, 1], a[n, 2], d[n, 0], d[n, 1], d[n, 2])


def grid_move_ok_many(free: np.ndarray, layer_ok: np.ndarray, a: np.ndarray, d: np.ndarray) -> np.ndarray:
    """(N,) bool: :func:`grid_move_ok` of the (N, 3) int64 origins ``a`` and steps ``d`` (the compiled rule as
    the tests and Python callers see it)."""
    a = np.ascontiguousarray(a, dtype=np.int64).reshape(-1, 3)
    d = np.ascontiguousarray(d, dtype=np.int64).reshape(-1, 3)
    out = np.zeros(len(a), dtype=np.bool_)
    _grid_move_ok_many(free, layer_ok, a, d, out)
    return out


@nb.njit(cache=True)
def reachable_kernel(free, layer_ok, a, b, mark, queue, max_visits):  # pragma: no cover - compiled
    """Bidirectional breadth-first flood from voxels a and b under :func:`grid_move_ok`, always growing the side
    with the smaller frontier by one whole frontier; returns 1 when the floods meet, 0 when either runs dry (its
    component does not hold the other end), -1 when more than ``max_visits`` voxels were marked first.

    ``mark`` (n,) uint8 must be zero and is zero again on return; ``queue`` (n,) int32 or int64 holds a's queue
    from its front and b's from its back (each voxel joins one of them at most once, so n entries suffice)."""
    _nx, ny, nz = free.shape
    n = queue.shape[0]
    va = (a[0] * ny + a[1]) * nz + a[2]
    vb = (b[0] * ny + b[1]) * nz + b[2]
    if va == vb:
        return 1
    mark[va] = 1
    mark[vb] = 2
    queue[0] = va
    queue[n - 1] = vb
    head = np.zeros(2, dtype=np.int64)  # per side: entries taken, entries added (b's count from the back)
    tail = np.ones(2, dtype=np.int64)
    result = -1
    visits = 2
    while visits <= max_visits:
        if head[0] == tail[0] or head[1] == tail[1]:
            result = 0
            break
        side = 0 if tail[0] - head[0] <= tail[1] - head[1] else 1
        me = side + 1
        other = 2 - side
        met = False
        end = tail[side]
        while head[side] < end and not met:
            p = head[side] if side == 0 else n - 1 - head[side]
            v = queue[p]
            head[side] += 1
            k = v % nz
            j = (v // nz) % ny
            i = v // (nz * ny)
            for di in range(-1, 2):
                for dj in range(-1, 2):
                    for dk in range(-1, 2):
                        if not grid_move_ok(free, layer_ok, i, j, k, di, dj, dk):
                            continue
                        nv = ((i + di) * ny + (j + dj)) * nz + (k + dk)
                        if mark[nv] == other:
                            met = True
                        elif mark[nv] == 0:
                            mark[nv] = me
                            t = tail[side] if side == 0 else n - 1 - tail[side]
                            queue[t] = nv
                            tail[side] += 1
                            visits += 1
        if met:
            result = 1
            break
    for q in range(tail[0]):
        mark[queue[q]] = 0
    for q in range(tail[1]):
        mark[queue[n - 1 - q]] = 0
    return result
