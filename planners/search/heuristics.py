"""The best-cost grid heuristic of the sparse-A* lineage (Szczerba et al. 2000; US patent 6259988).

A 2D backward Dijkstra from the goal's column over the eight horizontal moves, each move priced at the lowest
cost any free layer allows: k1 * L + k3 * L * (min W(p) + min W(q)) / 2 with L the horizontal length and min W
the smallest threat among a column's free voxels (climb ignored); a column with no free voxel is impassable.
Every 3D move costs at least its projection's price, so this is the exact cost-to-go of a relaxed problem:
admissible and consistent, and it sees weather and ridges that the Euclidean distance does not.

It ignores climb, so over mountains it guides little. ``heuristic="climb"`` adds a climb bound that stays
admissible and consistent: every path from a column to the goal crosses columns whose lowest free voxel is at
least b(c), the minimax ("bottleneck") altitude of the column graph from c to the goal (:func:`climb_bound_grid`),
and ends at the goal's altitude z_g, so it climbs at least max(0, max(b(c), z_g) - z), each metre priced k2. The
two bounds may come from different column paths, and the sum of two minima is at most the minimum of the sums:
h = best-cost(c) + k2 max(0, max(b(c), z_g) - z) <= the true cost. A move u -> v changes the climb term by at
most k2 max(0, z_v - z_u), because b(u) <= max(zmin(u), b(v)) and z_u >= zmin(u): consistent.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import dijkstra

from planners.search import _kernel as kernel
from uav_env.world.grid import PlanningGrid

_ONES = np.ones((1, 1, 8))  # every heading's price per metre is k1, in every column


def best_cost_grid(grid: PlanningGrid, goal: tuple[int, int, int], weights: tuple[float, float, float]) -> np.ndarray:
    """(nx, ny) float64 lower bound of the cost from each column to the goal voxel's column (inf if cut off);
    compiled 2D Dijkstra (:func:`best_cost_grid_csgraph` is the same bound by ``scipy.sparse.csgraph``)."""
    open_col, w_min = _columns(grid)
    k1, _, k3 = weights
    return kernel.best_cost_field(open_col, w_min, grid.cell[0], grid.cell[1], k1, k3, _ONES, goal[0], goal[1])


def climb_bound_grid(grid: PlanningGrid, goal: tuple[int, int, int]) -> np.ndarray:
    """(nx, ny) float64 altitude (metres) that any path from each column to the goal voxel must reach at least:
    max(bottleneck altitude of the lowest free voxels, the goal's altitude); 0 where cut off (the best-cost grid is
    inf there)."""
    open_col = grid.free.any(axis=2)
    zmin = grid.origin[2] + grid.cell[2] * np.argmax(grid.free, axis=2).astype(float)
    b = kernel.bottleneck_field(open_col, zmin, goal[0], goal[1])
    zg = grid.origin[2] + grid.cell[2] * goal[2]
    return np.where(np.isfinite(b), np.maximum(b, zg), 0.0)


def _columns(grid: PlanningGrid) -> tuple[np.ndarray, np.ndarray]:
    """(columns with a free voxel, their lowest threat among free voxels (0 where closed)), cached on the
    grid's scenario (a grid is determined by its scenario, cell, time and, for a window, origin and shape)."""

    def make() -> tuple[np.ndarray, np.ndarray]:
        open_col = grid.free.any(axis=2)
        w_min = np.where(grid.free, grid.threat, np.inf).min(axis=2)
        return open_col, np.where(open_col, w_min, 0.0)

    return grid.scenario.cached(("bestcost_columns", grid.cell, grid.t, grid.origin, grid.shape), make)


def best_cost_grid_csgraph(
    grid: PlanningGrid, goal: tuple[int, int, int], weights: tuple[float, float, float]
) -> np.ndarray:
    """The best-cost grid by ``scipy.sparse.csgraph.dijkstra`` over an explicit graph (the reference)."""
    nx, ny, _ = grid.shape
    k1, _, k3 = weights
    open_col, w_min = _columns(grid)
    ids = np.arange(nx * ny).reshape(nx, ny)
    rows, cols, vals = [], [], []
    dx, dy = grid.cell[0], grid.cell[1]
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        a = (slice(0, nx - di), slice(max(0, -dj), ny - max(0, dj)))
        b = (slice(di, nx), slice(max(0, dj), ny - max(0, -dj)))
        ok = open_col[a] & open_col[b]
        length = float(np.hypot(di * dx, dj * dy))
        price = k1 * length + k3 * length * 0.5 * (w_min[a] + w_min[b])
        # Dijkstra needs strictly positive stored weights to keep an edge; a zero price (k1 = 0, no threat) is
        # stored as a tiny positive number, which keeps the bound admissible to within it.
        price = np.maximum(price, 1e-12)
        rows += [ids[a][ok], ids[b][ok]]
        cols += [ids[b][ok], ids[a][ok]]
        vals += [price[ok], price[ok]]
    n = nx * ny
    graph = sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    dist = dijkstra(graph, directed=True, indices=int(ids[goal[0], goal[1]]))
    # distances from the goal over a symmetric graph are the costs to the goal
    return dist.reshape(nx, ny)
