"""Classic 3D A* (and Dijkstra) and ISAA, the improved sparse A* of the ISAA paper, on the shared PlanningGrid.

- ``astar`` / ``dijkstra``: voxel search over the 26 neighbours less the two pure vertical moves (no UAV with a
  climb limit below 90 deg flies them), h = k1 * Euclidean distance (admissible: every move costs >= k1 * L) or 0.
- ``isaa``: search over (voxel, heading) states with the UAV's pruning: the heading changes by at most
  ``max_turn_deg`` (h - 1, h, h + 1 at 45 deg), the altitude by one layer up, none or one down (one layer per
  step respects the climb and dive limits by the grid's layer rule), so at most 9 successors. Useless nodes are
  closed before the search through the grid's ``free`` mask. ``close_on="state"`` (default) is exact;
  ``close_on="voxel"`` closes a voxel at its first expansion whatever the heading (the fast paper-style variant,
  not optimal once the turn limit binds).

The planner ``isaa`` itself (the full grid, or coarse then refined in a corridor) is ``planners.search.isaa``.
The edge cost is ``uav_env.world.metrics.move_cost`` between voxel centres, so ``PlanResult.cost`` equals
``path_cost(scenario, waypoints)``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from planners.base import PlanResult
from planners.search import _kernel as kernel
from planners.search import workspace
from planners.search.air import air_tables, heuristic_tables, wind_reason
from planners.search.heuristics import best_cost_grid, climb_bound_grid
from planners.smoothing import METHODS, check_tension, smooth
from uav_env.world.grid import PlanningGrid, heading_index, planning_grid
from uav_env.world.memory import SEARCH_BYTES_PER_STATE, check_allocation, memory_budget_bytes
from uav_env.world.metrics import path_cost, path_metrics
from uav_env.world.scenario import Scenario

VOXEL_MOVES = np.array(
    [(di, dj, dk) for di in (-1, 0, 1) for dj in (-1, 0, 1) for dk in (-1, 0, 1) if (di, dj) != (0, 0)],
    dtype=np.int64,
)  # 24 moves: the 26-neighbourhood without straight up and straight down

HEURISTICS = ("bestcost", "climb", "euclidean", "zero")
REACH_CHECK_VISITS = 500_000
"""Voxels the connectivity check before a search may visit (about 25 ms): an enclosed start or goal whose component
is smaller is refused at once; beyond it the search itself decides."""
_STATUS = {kernel.EXHAUSTED: "no path: the goal is unreachable on the planning grid", kernel.BUDGET: "budget"}


@dataclass(frozen=True)
class AStarParams:
    """Parameters of ``astar`` and ``dijkstra``: ``heuristic`` "bestcost" (the best-cost grid,
    ``planners.search.heuristics``), "climb" (the best-cost grid plus an admissible climb bound, for mountains),
    "euclidean" (k1 * distance) or "zero" (dijkstra ignores it);
    ``max_expanded`` node budget; ``cell_m`` horizontal grid cell (default: the UAV's leg); ``smoothing``
    "cardinal" (with ``tension``), "natural" or "none" (``planners.smoothing``); ``max_memory_gb`` the memory
    budget of the grid and the work arrays (default ``$UAV_MEMORY_BUDGET_GB`` or 2 GB, ``uav_env.world.memory``)."""

    heuristic: str = "bestcost"
    max_expanded: int = 20_000_000
    cell_m: float | None = None
    smoothing: str = "cardinal"
    tension: float = 0.0
    max_memory_gb: float | None = None

    def __post_init__(self) -> None:
        _check_choice("heuristic", self.heuristic, HEURISTICS)
        _check_budget(self.max_expanded)
        _check_smoothing(self.smoothing, self.tension)
        _check_memory(self.max_memory_gb)


@dataclass(frozen=True)
class ISAAParams:
    """Parameters of ``isaa``: ``heuristic`` "bestcost", "climb", "euclidean" or "zero"; ``close_on`` "state"
    (exact) or "voxel" (fast, paper-style); ``start_heading_deg`` (default: the bearing to the goal,
    counter-clockwise from east); ``max_expanded`` state budget; ``cell_m`` horizontal grid cell; ``smoothing``
    "cardinal" (ISAA's, with ``tension``), "natural" or "none"; ``max_memory_gb`` as for A*; ``coarse_factor`` > 1
    plans long missions coarse (cell ``coarse_factor`` x leg) then refines at the leg in a corridor around the
    coarse path, in pieces of about ``piece_m`` metres with ``corridor_m`` (default max(2 km, 3 coarse cells)) to
    spare (``planners.search.corridor``; feasible, not optimal)."""

    heuristic: str = "bestcost"
    close_on: str = "state"
    start_heading_deg: float | None = None
    max_expanded: int = 50_000_000
    cell_m: float | None = None
    smoothing: str = "cardinal"
    tension: float = 0.0
    max_memory_gb: float | None = None
    coarse_factor: int = 1
    piece_m: float = 10_000.0
    corridor_m: float | None = None

    def __post_init__(self) -> None:
        _check_memory(self.max_memory_gb)
        if isinstance(self.coarse_factor, bool) or not isinstance(self.coarse_factor, int) or self.coarse_factor < 1:
            raise ValueError(f"coarse_factor={self.coarse_factor!r} must be an integer >= 1 (1 = no coarse stage)")
        if not (isinstance(self.piece_m, int | float) and math.isfinite(self.piece_m) and self.piece_m > 0):
            raise ValueError(f"piece_m={self.piece_m!r} must be a positive length in metres")
        if self.corridor_m is not None and not (math.isfinite(self.corridor_m) and self.corridor_m > 0):
            raise ValueError(f"corridor_m={self.corridor_m!r} must be a positive length in metres (or None)")
        _check_choice("heuristic", self.heuristic, HEURISTICS)
        _check_choice("close_on", self.close_on, ("state", "voxel"))
        _check_budget(self.max_expanded)
        _check_smoothing(self.smoothing, self.tension)
        if self.start_heading_deg is not None and not math.isfinite(self.start_heading_deg):
            raise ValueError(f"start_heading_deg={self.start_heading_deg} must be a finite angle in degrees")


def _check_choice(name: str, value: str, allowed: tuple[str, ...]) -> None:
    if value not in allowed:
        raise ValueError(f"{name}={value!r} is not one of {list(allowed)}")


def _check_smoothing(method: str, tension: float) -> None:
    _check_choice("smoothing", method, (*METHODS, "none"))
    check_tension(tension)


def _check_memory(gb: float | None) -> None:
    if gb is not None:
        memory_budget_bytes(gb)


def _check_budget(n: int) -> None:
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"max_expanded={n!r} must be a positive integer")


class GridSearch:
    """A PlanningGrid with its search work arrays, reused by every query on it.

    ``shared``: a dict that holds work arrays across several GridSearch of different grids (the corridor's
    windows): a grid takes views of the first entries when they are large enough, else allocates larger ones there.
    Without it, the thread's pool (``planners.search.workspace``) is that dict, so the next plan reuses them too.
    The kernel leaves the arrays as it found them (every key unseen: ``_kernel.search``), so any query may reuse
    them; g and parent are never filled (``np.empty``) and the seen flags are ``np.zeros``: the operating system maps
    their pages on first touch, so a query pays for the states it visits, not for the grid."""

    def __init__(self, grid: PlanningGrid, shared: dict | None = None) -> None:
        self.grid = grid
        self._arrays: dict[bool, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
        self._shared = shared

    def arrays(
        self, per_heading: bool, max_memory_gb: float | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(g, parent, seen, head) per voxel, or per (voxel, heading) state for exact ISAA; head (the arrival
        heading of voxel-closing ISAA) is per voxel. Raises ValueError before allocating above the memory
        budget (``uav_env.world.memory``)."""
        if per_heading not in self._arrays:
            shape = (*self.grid.shape, 8) if per_heading else self.grid.shape
            check_allocation(
                "search work arrays (nx, ny, nz" + (", 8 headings)" if per_heading else ")"),
                shape,
                SEARCH_BYTES_PER_STATE + (0 if per_heading else 1),
                f"raise cell_m (now {self.grid.cell[0]:g} m), plan over a smaller window, or plan coarse then refine "
                "(planners.search.corridor)" + (", or use close_on='voxel' (8 x less)" if per_heading else ""),
                max_memory_gb=max_memory_gb,
            )
            n = self.grid.free.size * (8 if per_heading else 1)
            nhead = self.grid.free.size if not per_heading else 1
            pool = self._shared if self._shared is not None else workspace.thread_pool()
            have = pool.get(per_heading)
            if have is None or have[0].size < n or have[3].size < nhead:
                have = (
                    np.empty(n),
                    np.empty(n, dtype=np.int64),
                    np.zeros(n, dtype=np.int8),
                    np.zeros(nhead, dtype=np.int8),
                )
                if self._shared is not None or workspace.keep(n * SEARCH_BYTES_PER_STATE + nhead, max_memory_gb):
                    pool[per_heading] = have
            self._arrays[per_heading] = (have[0][:n], have[1][:n], have[2][:n], have[3][:nhead])
        return self._arrays[per_heading]


def grid_search(scenario: Scenario, cell_m: float | None = None, max_memory_gb: float | None = None) -> GridSearch:
    """The GridSearch of a scenario at a cell size (built on first use, cached on the scenario, freed with it)."""
    return scenario.cached(
        ("grid_search", cell_m),
        lambda: GridSearch(planning_grid(scenario, cell_m=cell_m, max_memory_gb=max_memory_gb)),
    )


@dataclass(frozen=True, eq=False)
class SearchHeuristic:
    """The inputs of the search's heuristic (``_kernel._heuristic_air``): the ISAA cost's bound (``h_weight`` x
    distance, or the best-cost grid ``hgrid`` with the ``climb`` bound) and the objective's bounds in moving air
    (``tgrid``, ``heur``; ``planners.search.air``)."""

    h_weight: float
    hgrid: np.ndarray
    use_hgrid: bool
    climb: np.ndarray
    tgrid: np.ndarray
    heur: np.ndarray

    def ordinary(self) -> tuple[float, np.ndarray, bool, np.ndarray]:
        """(h_weight, hgrid, use_hgrid, climb): the ISAA cost's part, as the kernel takes it."""
        return self.h_weight, self.hgrid, self.use_hgrid, self.climb


def search_heuristic(
    scenario: Scenario, grid: PlanningGrid, goal: tuple[int, int, int], heuristic: str, dijkstra: bool
) -> SearchHeuristic:
    """The heuristic ``heuristic`` (``HEURISTICS``; none for Dijkstra) towards voxel ``goal`` of ``grid``, admissible
    under the scenario's objective in its forecast wind."""
    zero = dijkstra or heuristic == "zero"
    h_weight = 0.0 if zero else scenario.weights[0]
    use_hgrid = not dijkstra and heuristic in ("bestcost", "climb")
    hgrid = best_cost_grid(grid, goal, scenario.weights) if use_hgrid else np.zeros((1, 1))
    climb = np.zeros(2)
    if use_hgrid and heuristic == "climb" and scenario.weights[1] > 0:
        climb = np.concatenate([[scenario.weights[1], grid.origin[2]], climb_bound_grid(grid, goal).ravel()])
    tgrid, heur = heuristic_tables(scenario, grid, goal, air_tables(scenario, grid), use_hgrid, zero)
    return SearchHeuristic(h_weight, hgrid, use_hgrid, climb, tgrid, heur)


UNREACHABLE = 3  # a query status beside the kernel's FOUND, EXHAUSTED, BUDGET: refused by the connectivity check


@dataclass(frozen=True, eq=False)
class GridQuery:
    """One search on a GridSearch: ``status`` (kernel.FOUND, EXHAUSTED, BUDGET or UNREACHABLE), the path's voxels
    (N, 3) int64 from start to goal (empty unless found), expanded states, cost, seconds for the heuristic and the
    search, the reason of a failure ("" when found), and the heuristic at the start (the cost's units; NaN when the
    search did not run): ``h_start / cost`` says how tight it is."""

    status: int
    voxels: np.ndarray
    expanded: int
    cost: float
    heuristic_s: float
    search_s: float
    reason: str
    h_start: float = math.nan


def grid_query(
    gs: GridSearch,
    scenario: Scenario,
    start: tuple[int, int, int],
    goal: tuple[int, int, int],
    params: AStarParams | ISAAParams,
    isaa: bool,
    dijkstra: bool,
    heading: int = 0,
    check: bool = True,
) -> GridQuery:
    """Search from voxel ``start`` (ISAA: arriving with lattice heading ``heading``) to voxel ``goal`` of ``gs``'s
    grid: the connectivity check first (:meth:`PlanningGrid.reachable`; ``check=False`` skips it), then the
    compiled search."""
    grid = gs.grid
    empty = np.empty((0, 3), dtype=np.int64)
    if check and not grid.reachable(start, goal, max_visits=REACH_CHECK_VISITS, max_memory_gb=params.max_memory_gb):
        reason = (
            f"no path: the goal is unreachable: the start voxel {start} and the goal voxel {goal} lie in different "
            "components of the planning grid (3D connectivity under the move rule, checked before the search)"
        )
        return GridQuery(UNREACHABLE, empty, 0, math.inf, 0.0, 0.0, reason)
    turn_steps, close_voxel = 0, False
    if isinstance(params, ISAAParams):
        turn_steps = math.floor(scenario.limits.max_turn_deg / 45.0 + 1e-9)
        close_voxel = params.close_on == "voxel"
    t_h = time.perf_counter()
    heur = search_heuristic(scenario, grid, goal, params.heuristic, dijkstra)
    air = air_tables(scenario, grid)
    t_h = time.perf_counter() - t_h
    per_heading = isaa and not close_voxel
    g, parent, seen, head = gs.arrays(per_heading, params.max_memory_gb)
    t_s = time.perf_counter()
    try:
        status, states, expanded, cost = kernel.search(
            grid.free,
            grid.layer_ok,
            grid.threat,
            np.asarray(grid.cell),
            np.asarray(scenario.weights),
            np.asarray(start),
            heading,
            np.asarray(goal),
            isaa,
            close_voxel,
            turn_steps,
            VOXEL_MOVES,
            *heur.ordinary(),
            params.max_expanded,
            g,
            parent,
            seen,
            head,
            air.air,
            air.hmid,
            air.wflat,
            heur.tgrid,
            heur.heur,
        )
    except BaseException:  # a search cut short leaves states marked: unmark them all (every view of them is clean)
        seen[:] = kernel.UNSEEN
        raise
    t_s = time.perf_counter() - t_s
    cell, goal_ = np.asarray(grid.cell), np.asarray(goal)
    h0 = kernel._heuristic_air(*start, goal_, cell, *heur.ordinary(), air.air, heur.tgrid, heur.heur)
    if status != kernel.FOUND:
        reason = _STATUS[status]
        if status == kernel.EXHAUSTED and air.windy:
            reason = wind_reason(scenario, int(expanded))
        if status == kernel.BUDGET:
            reason = f"budget: expanded {expanded} states, max_expanded={params.max_expanded}"
        return GridQuery(int(status), empty, int(expanded), math.inf, t_h, t_s, reason, float(h0))
    voxels = states // 8 if per_heading else states
    idx = np.column_stack(np.unravel_index(voxels, grid.shape)).astype(np.int64)
    return GridQuery(int(status), idx, int(expanded), float(cost), t_h, t_s, "", float(h0))


def start_heading(scenario: Scenario, params: AStarParams | ISAAParams) -> int:
    """ISAA's start heading: ``start_heading_deg``, else the bearing from start to goal (0 for A*)."""
    if not isinstance(params, ISAAParams):
        return 0
    d = scenario.goal - scenario.start
    bearing = math.atan2(d[1], d[0]) if params.start_heading_deg is None else math.radians(params.start_heading_deg)
    return heading_index(bearing)


def finish(
    scenario: Scenario,
    params: AStarParams | ISAAParams,
    waypoints: np.ndarray,
    cost: float,
    stats: dict,
    t0: float,
    t: float = 0.0,
) -> PlanResult:
    """A found plan: smoothing (``params.smoothing``), metrics and the total time."""
    path = waypoints.copy()
    if params.smoothing != "none":
        t_sm = time.perf_counter()
        smoothed = smooth(scenario, waypoints, params.smoothing, params.tension, t=t)
        path = smoothed.path
        stats["smoothing"] = smoothed.as_stats()
        stats["smoothing_s"] = time.perf_counter() - t_sm
    metrics = path_metrics(scenario, path, t=t)
    stats["time_s"] = time.perf_counter() - t0
    return PlanResult(True, "", waypoints, path, float(cost), metrics, stats)


def search_plan(scenario: Scenario, params: AStarParams | ISAAParams, isaa: bool, dijkstra: bool) -> PlanResult:
    """One search of the full grid: A* (``isaa=False``), Dijkstra (and ``dijkstra=True``) or ISAA (``isaa=True``;
    the planner ``isaa`` is :func:`planners.search.isaa.plan_isaa`, which also plans coarse, then refined)."""
    t0 = time.perf_counter()
    gs = grid_search(scenario, params.cell_m, params.max_memory_gb)
    grid = gs.grid
    grid_s = time.perf_counter() - t0
    start, goal = grid.nearest_free(scenario.start), grid.nearest_free(scenario.goal)
    if start is None or goal is None:
        which = "start" if start is None else "goal"
        return PlanResult(False, f"no free voxel near the {which}", stats={"expanded": 0, "time_s": 0.0})
    if start == goal:  # within one voxel of the goal (a replan on the last leg): the straight leg, if flyable
        return _same_voxel(scenario, params, start, t0, grid_s, grid.t)
    q = grid_query(gs, scenario, start, goal, params, isaa, dijkstra, start_heading(scenario, params))
    stats = {
        "expanded": q.expanded,
        "time_s": time.perf_counter() - t0,
        "grid_s": grid_s,
        "heuristic_s": q.heuristic_s,
        "search_s": q.search_s,
        "h_start": q.h_start,
        "grid_shape": grid.shape,
    }
    if q.status != kernel.FOUND:
        return PlanResult(False, q.reason, stats=stats)
    return finish(scenario, params, grid.to_point(q.voxels), q.cost, stats, t0, grid.t)


def _same_voxel(
    scenario: Scenario,
    params: AStarParams | ISAAParams,
    voxel: tuple[int, int, int],
    t0: float,
    grid_s: float,
    t: float,
) -> PlanResult:
    """The plan when the start and the goal snap to the same voxel: the straight leg between them where the flight
    model flies it within the limits (no search: the lattice has no move inside a voxel), else no plan, saying why."""
    stats = {"expanded": 0, "time_s": time.perf_counter() - t0, "grid_s": grid_s, "heuristic_s": 0.0, "search_s": 0.0}
    leg = np.vstack([scenario.start, scenario.goal]).astype(float)
    if not np.linalg.norm(leg[1] - leg[0]) > 0.0:
        return PlanResult(False, "no path: the start and the goal are the same point", stats=stats)
    metrics = path_metrics(scenario, leg, t=t)
    if not metrics.feasible:
        why = "; ".join(metrics.violations)
        return PlanResult(
            False, f"no path: start and goal share voxel {voxel}, and the straight leg fails: {why}", stats=stats
        )
    return finish(scenario, params, leg, path_cost(scenario, leg, t=t), stats, t0, t)


def plan_astar(scenario: Scenario, params: AStarParams, rng: np.random.Generator) -> PlanResult:
    """Classic 3D A* over voxels."""
    return search_plan(scenario, params, isaa=False, dijkstra=False)


def plan_dijkstra(scenario: Scenario, params: AStarParams, rng: np.random.Generator) -> PlanResult:
    """Dijkstra over voxels (A* with h = 0)."""
    return search_plan(scenario, params, isaa=False, dijkstra=True)
