"""The cost-to-go field: the exact cost from every grid state to the goal, by a backward Dijkstra from the goal
over the same moves and the same ``uav_env.world.metrics.move_cost`` as A* ("astar": voxels) or ISAA ("isaa":
(voxel, heading) states). The env's reward shaping and the agents read it as a potential.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from planners.search import _kernel as kernel
from planners.search.air import OFF, AirTables, air_tables
from planners.search.astar import VOXEL_MOVES, grid_search
from uav_env.world.grid import PlanningGrid, heading_index
from uav_env.world.memory import check_allocation
from uav_env.world.scenario import Scenario, as_points

PLANNERS = ("isaa", "astar")


@dataclass(frozen=True, eq=False)
class CostToGo:
    """A cost-to-go field.

    Attributes:
        values: (nx, ny, nz) for "astar", (nx, ny, nz, 8) for "isaa" (the last axis is the heading of the move
            that reached the voxel, ``uav_env.world.grid.HEADINGS``): cost to the goal voxel, inf where unreachable.
        grid: the PlanningGrid it lives on.
        goal: the goal voxel (i, j, k).
        planner: "isaa" or "astar".
        settled: states whose cost was settled.
        time_s: seconds to compute.
    """

    values: np.ndarray
    grid: PlanningGrid
    goal: tuple[int, int, int]
    planner: str
    settled: int
    time_s: float

    def at(self, points: np.ndarray, heading_rad: np.ndarray | float | None = None) -> np.ndarray:
        """(N,) cost to go from the voxels nearest to (N, 3) points; for "isaa" at the lattice heading nearest to
        ``heading_rad`` (counter-clockwise from east), or the best heading when None."""
        idx = self.grid.to_index(as_points(points))
        v = self.values[idx[:, 0], idx[:, 1], idx[:, 2]]
        if self.values.ndim == 3:
            return v
        if heading_rad is None:
            return v.min(axis=1)
        h = np.array([heading_index(float(a)) for a in np.broadcast_to(heading_rad, (len(idx),))])
        return v[np.arange(len(idx)), h]


def cost_to_go(
    scenario: Scenario,
    planner: str = "isaa",
    cell_m: float | None = None,
    max_cost: float = math.inf,
    max_memory_gb: float | None = None,
) -> CostToGo:
    """The cost-to-go field of ``scenario``'s goal on its planning grid (``cell_m`` as the planners take it).

    The search stops at ``max_cost`` (states costlier than that are left at inf), which bounds its time: the
    whole jacksboro grid takes seconds, a band around the optimal path a fraction of that. Memory: 8 bytes per
    state, so 8 x (nx ny nz) x 8 bytes for "isaa" (330 MB for the whole jacksboro grid); above the memory budget
    (``max_memory_gb``, ``uav_env.world.memory``) it raises ValueError before allocating."""
    if planner not in PLANNERS:
        raise ValueError(f"planner={planner!r} is not one of {list(PLANNERS)}")
    if not max_cost > 0:
        raise ValueError(f"max_cost={max_cost} must be > 0")
    t0 = time.perf_counter()
    grid = grid_search(scenario, cell_m, max_memory_gb).grid
    goal = grid.nearest_free(scenario.goal)
    if goal is None:
        raise ValueError(f"no free voxel near the goal {tuple(scenario.goal)} on the planning grid")
    isaa = planner == "isaa"
    nh = 8 if isaa else 1
    check_allocation(
        "cost-to-go table (nx, ny, nz" + (", 8 headings)" if isaa else ")"),
        (*grid.shape, nh),
        np.float64,
        f"raise cell_m (now {grid.cell[0]:g} m) or plan over a smaller window"
        + ("; planner='astar' needs 8 x less" if isaa else ""),
        max_memory_gb=max_memory_gb,
    )
    out = np.empty(grid.free.size * nh)
    turn_steps = math.floor(scenario.limits.max_turn_deg / 45.0 + 1e-9)
    air = air_tables(scenario, grid)
    weights, goal_idx = np.asarray(scenario.weights), np.asarray(goal)
    settled = _backward_field(grid, weights, goal_idx, isaa, turn_steps, max_cost, out, air)
    shape = (*grid.shape, 8) if isaa else grid.shape
    return CostToGo(out.reshape(shape), grid, goal, planner, int(settled), time.perf_counter() - t0)


def scenario_cost_to_go(scenario: Scenario, planner: str = "isaa") -> CostToGo:
    """:func:`cost_to_go` of ``scenario`` with the default grid, computed once and cached on the scenario (the
    field shaping and the discrete env's exact expert read the same one)."""
    return scenario.cached(("cost_to_go", planner), lambda: cost_to_go(scenario, planner))


def _bucket_ring(grid: PlanningGrid, weights: np.ndarray, length: np.ndarray, climb: np.ndarray) -> tuple[float, int]:
    """(width, n_buckets) of the bucket queue: half the cheapest move's cost as the width, a ring that spans the
    dearest move (bounds from the threat's range; the kernel checks every move against them); (0, 0) when no
    width fits (a move that may cost nothing, a non-finite threat, a ring over 4096 buckets)."""
    w_lo, w_hi = float(grid.threat.min(initial=0.0)), float(grid.threat.max(initial=0.0))
    k1, k2, k3 = (float(w) for w in weights)
    cheapest = float((k1 * length + k3 * length * w_lo).min())
    dearest = float((k1 * length + k2 * climb + k3 * length * w_hi).max())
    if not (math.isfinite(cheapest) and math.isfinite(dearest) and cheapest > 0.0):
        return 0.0, 0
    width = 0.5 * cheapest
    n_buckets = 1 << max(1, math.ceil(math.log2(dearest / width + 2.0)))
    return (width, n_buckets) if n_buckets <= 4096 else (0.0, 0)


def _first_cap(n_states: int, n_buckets: int) -> int:
    """States a bucket holds at first: a quarter of the states over the ring (the busiest bucket of a Jacksboro
    test window holds about 1 % of them)."""
    return max(1024, n_states // (4 * n_buckets))


def _backward_field(
    grid: PlanningGrid,
    weights: np.ndarray,
    goal: np.ndarray,
    isaa: bool,
    turn_steps: int,
    max_cost: float,
    out: np.ndarray,
    air: AirTables = OFF,
) -> int:
    """Fill ``out`` with the backward Dijkstra's costs; the number of states settled. The bucket kernel when its
    ring fits the grid's move costs (it says when one does not), else the binary heap; the same values either way.
    In moving air or under another objective (``air``, ``planners.search.air``) the binary heap, over the flight
    model's directed costs.
    The bucket ring holds about 2 bytes per state (``cap`` states a bucket, doubled and run again when one fills)."""
    grid_arrays = (grid.free, grid.layer_ok, grid.threat)
    steps, length, climb = kernel.move_tables(np.asarray(grid.cell), isaa, VOXEL_MOVES)
    width, n_buckets = _bucket_ring(grid, weights, length, climb)
    nx, ny, nz = grid.shape
    packs = nx < 1 << 23 and ny < 1 << 20 and nz < 1 << 17  # a queued state packs (i, j, k, h) in 64 bits
    if n_buckets and not air.on and packs:
        moves = (weights, goal, isaa, turn_steps, steps, length, climb, float(max_cost), width, n_buckets)
        cap = _first_cap(out.size, n_buckets)
        settled = kernel.backward_dijkstra_buckets(*grid_arrays, *moves, cap, out)
        while settled == -2:
            cap *= 2
            settled = kernel.backward_dijkstra_buckets(*grid_arrays, *moves, cap, out)
        if settled >= 0:
            return int(settled)
    cell = np.asarray(grid.cell)
    args = (cell, weights, goal, isaa, turn_steps, VOXEL_MOVES, float(max_cost), out, air.air, air.hmid, air.wflat)
    return int(kernel.backward_dijkstra(*grid_arrays, *args))
