"""Long missions: plan coarse, then refine at the UAV's leg in a corridor around the coarse path.

A mission of 80-100 km over high relief does not fit in memory at the leg (the exact ISAA work arrays are
136 bytes per voxel), so ``plan("isaa", scenario, coarse_factor=F)`` plans in two stages:

1. ISAA on the grid of cell ``F x leg`` (its layers are F times higher, by the same layer rule): F**3 fewer voxels.
   Its voxels are voxels of the fine grid too (the coarse lattice is a sub-lattice of the fine one, with the same
   first layer, and a coarse column's footprint holds the fine one's), so each coarse waypoint is a free fine voxel.
2. The coarse path is cut into pieces of about ``piece_m`` metres; each piece is planned exactly at the leg on a
   window of the fine grid (:meth:`PlanningGrid.from_scenario` with ``window``) that holds the piece's coarse
   waypoints with ``corridor_m`` to spare on every side, from where the previous piece ended (with its arrival
   heading, so the turn limit holds across the joins) to the piece's last coarse waypoint (the mission's goal for
   the last piece). A piece that finds no path in its window is retried once in a window twice as wide.

The plan is feasible at the leg (every move is a fine grid move); it is not optimal: the optimality loss against
the full-resolution plan, where both fit, is measured by ``scripts/bench_resolution.py``.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from planners.base import PlanResult
from planners.search import _kernel as kernel
from planners.search.astar import GridSearch, ISAAParams, finish, grid_query, grid_search, start_heading
from uav_env.world.grid import PlanningGrid, heading_index
from uav_env.world.metrics import path_cost
from uav_env.world.scenario import Scenario


def plan_coarse_refine(scenario: Scenario, params: ISAAParams) -> PlanResult:
    """ISAA in two stages (module docstring); ``params.coarse_factor`` > 1."""
    t0 = time.perf_counter()
    f = params.coarse_factor
    leg = float(params.cell_m if params.cell_m is not None else scenario.limits.step_m)
    fine_params = replace(params, coarse_factor=1, cell_m=leg)
    # 1. coarse
    cgs = grid_search(scenario, leg * f, params.max_memory_gb)
    cgrid = cgs.grid
    cs, cg = cgrid.nearest_free(scenario.start), cgrid.nearest_free(scenario.goal)
    stats: dict = {"coarse_cell_m": leg * f, "coarse_grid_shape": cgrid.shape, "pieces": 0, "expanded": 0}
    if cs is None or cg is None:
        which = "start" if cs is None else "goal"
        return _fail(f"coarse plan at {leg * f:g} m: no free voxel near the {which}", stats, t0)
    q = grid_query(cgs, scenario, cs, cg, fine_params, True, False, start_heading(scenario, params))
    stats["coarse_expanded"] = q.expanded
    stats["expanded"] = q.expanded
    if q.status != kernel.FOUND:
        return _fail(f"coarse plan at {leg * f:g} m: {q.reason}", stats, t0)
    coarse_pts = cgrid.to_point(q.voxels)
    stats["coarse_cost"] = q.cost
    # 2. refine piece by piece
    corridor = params.corridor_m if params.corridor_m is not None else max(2000.0, 3 * leg * f)
    legs_per_piece = max(2, round(params.piece_m / (leg * f)))
    ends = [*range(legs_per_piece, len(coarse_pts) - 1, legs_per_piece), len(coarse_pts) - 1]
    first = 0
    pieces: list[np.ndarray] = []
    here = np.asarray(scenario.start, dtype=float)
    heading = start_heading(scenario, params)
    peak_voxels = 0
    for n, last in enumerate(ends):
        goal_pt = np.asarray(scenario.goal if n == len(ends) - 1 else coarse_pts[last], dtype=float)
        span = np.vstack([coarse_pts[first : last + 1], here[None], goal_pt[None]])
        result = None
        for widen in (1.0, 2.0):
            lo, hi = span[:, :2].min(axis=0) - widen * corridor, span[:, :2].max(axis=0) + widen * corridor
            window = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
            grid = PlanningGrid.from_scenario(scenario, leg, t=0.0, max_memory_gb=params.max_memory_gb, window=window)
            peak_voxels = max(peak_voxels, grid.free.size)
            a, b = grid.nearest_free(here), grid.nearest_free(goal_pt)
            if a is None or b is None:
                result = f"piece {n + 1}/{len(ends)}: no free voxel near its {'start' if a is None else 'goal'}"
                continue
            # no connectivity check: the coarse path joins the ends, and a window is small enough to exhaust; the
            # work arrays are the thread's (planners.search.workspace), grown to the largest window
            pq = grid_query(GridSearch(grid), scenario, a, b, fine_params, True, False, heading, check=False)
            stats["expanded"] += pq.expanded
            if pq.status == kernel.FOUND:
                pts = grid.to_point(pq.voxels)
                pieces.append(pts if not pieces else pts[1:])
                result = None
                break
            result = f"piece {n + 1}/{len(ends)} in a {window} m window: {pq.reason}"
        if result is not None:
            stats["pieces"] = n
            return _fail(result, stats, t0)
        pts = pieces[-1]
        here = pts[-1]
        if len(pts) >= 2:
            d = pts[-1] - pts[-2]
            heading = heading_index(math.atan2(d[1], d[0]))
        first = last
    waypoints = np.vstack(pieces)
    stats["pieces"] = len(ends)
    stats["peak_window_voxels"] = peak_voxels
    stats["grid_shape"] = cgrid.shape
    stats["heuristic_s"] = stats["search_s"] = float("nan")
    cost = path_cost(scenario, waypoints)
    return finish(scenario, params, waypoints, cost, stats, t0)


def _fail(reason: str, stats: dict, t0: float) -> PlanResult:
    stats["time_s"] = time.perf_counter() - t0
    return PlanResult(False, reason, stats=stats)
