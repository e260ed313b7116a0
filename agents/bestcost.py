"""The best-cost field under the scenario's objective, in its forecast wind: the ``"bestcost-field"`` potential of
:mod:`agents.shaping` for a scenario whose objective is not the ISAA cost (flight time, energy or a mix).

The ISAA cost's field is ISAA's best-cost grid heuristic (``planners.search.heuristics.best_cost_grid``, unchanged,
bit for bit). Under another objective the same relaxation is priced by the flight model's rules: a 2D backward
Dijkstra from the goal's column over the eight horizontal moves, each move u -> v of length L along the unit track
d priced at the lowest cost any free layer allows, climb ignored:

- its duration ``L (1 / V_g(u, d) + 1 / V_g(v, d)) / 2``, with ``V_g(c, d)`` the fastest ground speed over the free
  voxels of column c along d (the wind triangle, :func:`uav_env.world.flight.ground_speed`, in the forecast wind at
  the voxels' centres at t = 0; the air still: the airspeed); a column where no free layer can hold the track d
  cannot be left or entered along d;
- its energy: the airframe's level power at the airspeed times that duration;
- its cost under the objective: ``w_isaa (k1 L + k3 L (min W(u) + min W(v)) / 2) + w_time V_a t + w_energy E /
  e_level`` for a mix, the duration for ``"time"`` (seconds to the goal at the ground speed), the energy for
  ``"energy"``.

The moves are directed (a headwind one way is a tailwind the other), so the field is the exact cost-to-go of that
relaxed problem by ``scipy.sparse.csgraph.dijkstra`` over the reversed graph: a lower bound of the cost to go
wherever the wind at the voxels' centres bounds the wind along the moves (planners plan on the forecast; gusts and
turbulence are the episode's).
"""

from __future__ import annotations

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import dijkstra

from agents._bestcost_kernel import column_speeds
from uav_env.world.grid import PlanningGrid
from uav_env.world.scenario import Scenario

MOVES = ((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1))  # the eight horizontal moves
LAYER_SAMPLES = 8  # free layers a column's ground speed is sampled at: its lowest, then every nz // 8 layers


def column_ground_speeds(scenario: Scenario, grid: PlanningGrid) -> np.ndarray:
    """(nx, ny, 8) m/s: the fastest ground speed over each column's free voxels along each of :data:`MOVES`
    (level track) in the forecast wind at t = 0, sampled at the column's lowest free voxel and the free voxels of
    every ``nz // LAYER_SAMPLES``-th layer (the wind varies smoothly with height), by the compiled
    :func:`agents._bestcost_kernel.column_speeds`; the airspeed in still air; 0 where no sampled layer can hold the
    track (or the column has no free voxel)."""
    nx, ny, nz = grid.shape
    va = scenario.limits.speed_mps
    free = grid.free
    out = np.zeros((nx, ny, len(MOVES)))
    if not scenario.wind_fields:
        out[free.any(axis=2)] = va
        return out
    stride = max(1, nz // LAYER_SAMPLES)
    xs = grid.origin[0] + np.arange(nx) * grid.cell[0]
    ys = grid.origin[1] + np.arange(ny) * grid.cell[1]
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    ground = scenario.terrain.height_at(gx.ravel(), gy.ravel()).reshape(nx, ny)  # once a column
    wg = scenario.wind_grid()  # what Scenario.forecast_wind samples
    dirs = np.array([(di * grid.cell[0], dj * grid.cell[1]) for di, dj in MOVES], dtype=float)
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    shape = np.array(wg.values.shape[:4], dtype=np.int64)
    spacing = np.array([wg.dx, wg.dy], dtype=float)
    origin, cell = np.asarray(grid.origin, dtype=float), np.asarray(grid.cell, dtype=float)
    column_speeds(wg.flat(), shape, spacing, np.ascontiguousarray(free), ground, origin, cell, stride, dirs, va, out)
    return out


def objective_field(scenario: Scenario, grid: PlanningGrid, goal: tuple[int, int, int]) -> np.ndarray:
    """(nx, ny) float64 lower bound of the cost, under ``scenario.objective``, from each column to the goal voxel's
    column in the forecast wind (inf where cut off); see the module docstring."""
    obj = scenario.objective
    w_isaa, w_time, w_energy = obj.mix_weights()
    lim = scenario.limits
    va = lim.speed_mps
    p_level = float(scenario.airframe.power_w(va, 0.0))
    e_level = scenario.airframe.level_energy_per_m(va)
    per_s = {"time": 1.0, "energy": p_level}.get(obj.kind, w_time * va + w_energy * p_level / e_level)
    k1, _, k3 = scenario.weights
    nx, ny, _ = grid.shape
    open_col = grid.free.any(axis=2)
    w_min = np.where(grid.free, grid.threat, np.inf).min(axis=2)
    w_min = np.where(open_col, w_min, 0.0)
    speeds = column_ground_speeds(scenario, grid)
    ids = np.arange(nx * ny).reshape(nx, ny)
    rows, cols, vals = [], [], []
    with np.errstate(divide="ignore"):
        slow = 1.0 / speeds  # s/m: inf where the track cannot be held
    for m, (di, dj) in enumerate(MOVES):
        a = (slice(max(0, -di), nx - max(0, di)), slice(max(0, -dj), ny - max(0, dj)))  # u
        b = (slice(max(0, di), nx - max(0, -di)), slice(max(0, dj), ny - max(0, -dj)))  # v = u + (di, dj)
        length = float(np.hypot(di * grid.cell[0], dj * grid.cell[1]))
        duration = length * 0.5 * (slow[(*a, m)] + slow[(*b, m)])
        ok = open_col[a] & open_col[b] & np.isfinite(duration)
        cost = per_s * duration
        if w_isaa > 0.0:
            cost = cost + w_isaa * (k1 * length + k3 * length * 0.5 * (w_min[a] + w_min[b]))
        cost = np.maximum(cost, 1e-12)  # csgraph drops a zero weight: a tiny one keeps the edge
        rows.append(ids[b][ok])  # the reversed graph: v -> u carries the cost of u -> v
        cols.append(ids[a][ok])
        vals.append(cost[ok])
    n = nx * ny
    graph = sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))
    return dijkstra(graph, directed=True, indices=int(ids[goal[0], goal[1]])).reshape(nx, ny)
