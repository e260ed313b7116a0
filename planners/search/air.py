"""The tables that make the A* / ISAA search plan in the forecast wind under the scenario's objective.

The edge cost is the flight model's (``planners.search._air_kernel``: the forecast wind at each edge's midpoint at
the plan's departure time, the wind triangle, the objective's cost of the duration and energy). The heuristics stay
admissible under every objective, as sums of lower bounds of the objective's terms
(cost = c_isaa ISAA + c_time duration + c_energy energy, :func:`objective_coefficients`):

- the ISAA cost's bound: today's (best-cost grid, climb bound or k1 x distance), times c_isaa;
- the flight time's: an edge's horizontal progress along heading d is at most w_h . u_d + sqrt(V_a^2 - (w_h .
  n_d)^2) in the wind w met at its midpoint (the wind triangle, with the air speed V_a). Per column and heading
  the midpoint is one horizontal point and the sampler is linear in the height between packed levels, so the
  fastest progress S_d(c) of any edge leaving column c is bounded exactly over the heights its edges can reach
  (``_air_kernel.column_speeds``); a 2D backward Dijkstra over the columns, each move of horizontal length L
  priced L / S_d(c) (``_kernel.best_cost_field`` with per-column prices), bounds the time to the goal. With the
  "euclidean" heuristic: the distance over the fastest progress anywhere in the window (:func:`progress_speeds`);
- the energy's: every leg spends max(T, 0) V / eta per second with T = t0 + kv cos^2 + W sin >= t0 + W sin of the
  air-relative slope, and the air-relative climb of a leg is its climb over ground less the rising wind's lift
  (w_z tau <= w_z+ tau), so the energy to the goal is at least
  max(0, ((t0 V - W w_z+) tau_min + W (z_goal - z)) / eta) when t0 V >= W w_z+ (else 0), with tau_min the time
  bound above.

Tested: no heuristic ever exceeds the exact cost-to-go on random states (``tests/planners/search``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planners.air import in_air
from planners.search import _air_kernel as ak
from planners.search import _kernel as kernel
from uav_env.world.grid import PlanningGrid
from uav_env.world.move_rule import HEADINGS
from uav_env.world.objective import KIND_CODE
from uav_env.world.scenario import Scenario


@dataclass(frozen=True, eq=False)
class AirTables:
    """What the search reads in moving air or under a non-default objective: ``air`` (the ``_air_kernel.A_*``
    entries), ``hmid`` ((2 nx - 1, 2 ny - 1) terrain heights at the midpoints of the grid's columns, metres) and
    ``wflat`` (the packed forecast, ``WindGrid.flat()``)."""

    air: np.ndarray
    hmid: np.ndarray
    wflat: np.ndarray

    @property
    def windy(self) -> bool:
        """True when the search samples a forecast wind."""
        return bool(self.air[ak.A_WINDY])

    @property
    def on(self) -> bool:
        """True when the search flies the flight model (else the still-air ISAA cost, today's kernel)."""
        return bool(self.air[ak.A_ON])


OFF = AirTables(np.zeros(ak.AIR_SIZE), np.zeros((1, 1)), np.zeros(1))
"""The still-air, ISAA-cost tables: the search runs today's arithmetic."""


def air_tables(scenario: Scenario, grid: PlanningGrid) -> AirTables:
    """The air tables of ``grid`` (a grid of ``scenario``), cached on the scenario; :data:`OFF` in still air under
    the ISAA cost."""
    if not in_air(scenario):
        return OFF
    return scenario.cached(("air_tables", grid.cell, grid.t, grid.origin, grid.shape), lambda: _build(scenario, grid))


def leg_table(scenario: Scenario, t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(air, wflat): the air table's entries of the flight model (``_air_kernel.A_*``: all but the lattice's origin),
    for legs departing at time t seconds, and the packed forecast (``WindGrid.flat()``; (1,) zeros in still air)."""
    lim, frame = scenario.limits, scenario.airframe
    va = lim.speed_mps
    air = np.zeros(ak.AIR_SIZE)
    air[ak.A_ON] = 1.0
    air[ak.A_KIND] = KIND_CODE[scenario.objective.kind]
    air[[ak.A_W0, ak.A_W1, ak.A_W2]] = scenario.objective.weights
    air[ak.A_VA], air[ak.A_VMIN] = va, lim.min_ground_speed_mps
    air[[ak.A_T0, ak.A_KV, ak.A_W, ak.A_VETA]] = frame.at_airspeed(va)
    air[ak.A_LEVEL] = frame.level_energy_per_m(va)
    air[ak.A_T] = t
    wflat = np.zeros(1)
    if scenario.wind_fields:
        wg = scenario.wind_grid()
        nt, wnx, wny, wnz, _ = wg.values.shape
        air[ak.A_WINDY] = 1.0
        air[[ak.A_WDX, ak.A_WDY]] = wg.dx, wg.dy
        air[[ak.A_WNX, ak.A_WNY, ak.A_WNZ, ak.A_WNT]] = wnx, wny, wnz, nt
        wflat = wg.flat()
    return air, wflat


def _build(scenario: Scenario, grid: PlanningGrid) -> AirTables:
    air, wflat = leg_table(scenario, grid.t)
    air[[ak.A_OX, ak.A_OY, ak.A_OZ]] = grid.origin
    hmid = np.zeros((1, 1))
    if scenario.wind_fields:
        nx, ny, _ = grid.shape
        xs = grid.origin[0] + 0.5 * grid.cell[0] * np.arange(2 * nx - 1)
        ys = grid.origin[1] + 0.5 * grid.cell[1] * np.arange(2 * ny - 1)
        hmid = scenario.terrain.height_at(xs[:, None], ys[None, :])
    return AirTables(air, np.ascontiguousarray(hmid, dtype=float), wflat)


def wind_reason(scenario: Scenario, expanded: int) -> str:
    """Why a search in the forecast wind found no path (``expanded`` states): the wind forbids every move out of
    the start, or every way to the goal."""
    lim = scenario.limits
    why = (
        f"a crosswind of at least the airspeed {lim.speed_mps:g} m/s, or a ground speed under "
        f"min_ground_speed_mps={lim.min_ground_speed_mps:g}"
    )
    if expanded <= 1:
        return f"no path: the forecast wind forbids every move out of the start ({why})"
    return f"no path: the goal is unreachable in the forecast wind (every way is closed by obstacles or by {why})"


def objective_coefficients(scenario: Scenario) -> tuple[float, float, float]:
    """(c_isaa, c_time, c_energy): the objective's cost of a leg is c_isaa ISAA + c_time seconds + c_energy joules
    (``uav_env.world.objective``)."""
    obj = scenario.objective
    if obj.kind != "mix":
        return obj.mix_weights()
    a, b, c = obj.weights
    va = scenario.limits.speed_mps
    return a, b * va, c / scenario.airframe.level_energy_per_m(va)


def progress_speeds(scenario: Scenario, grid: PlanningGrid, tables: AirTables) -> tuple[np.ndarray, float]:
    """((8,) the fastest horizontal progress S_d m/s along each lattice heading d that any wind the grid's edges
    can meet allows, the strongest rising wind w_z+ m/s >= 0); still air: (V_a each, 0).

    An edge's wind is a convex combination of packed nodes at the levels bracketing its midpoint's height above
    ground, which lies between the lowest and the highest any edge between free voxels reaches; over those nodes
    ``S_d = max(w . u_d) + sqrt(V_a^2 - c_d^2)``, with c_d the smallest crosswind |w . n_d| when all the nodes'
    crosswinds have one sign (else 0), bounds V_g = w . u + sqrt(V_a^2 - |w_perp|^2)."""
    va = scenario.limits.speed_mps
    if not tables.windy:
        return np.full(8, va), 0.0
    wg = scenario.wind_grid()
    levels = np.asarray(wg.levels)
    lo, hi = _edge_heights(grid, tables.hmid)
    k_lo = max(0, int(np.searchsorted(levels, lo, side="right")) - 1)  # the level at or below the lowest midpoint
    k_hi = int(np.searchsorted(levels, hi, side="left"))  # the first level at or above the highest
    w = wg.values[:, :, :, k_lo : min(k_hi, len(levels) - 1) + 1, :].reshape(-1, 3)
    steps = HEADINGS * np.asarray(grid.cell[:2])
    units = steps / np.linalg.norm(steps, axis=1, keepdims=True)
    normals = np.stack([-units[:, 1], units[:, 0]], axis=1)
    along = (w[:, :2] @ units.T).max(axis=0)
    cross = w[:, :2] @ normals.T
    one_sign = (cross.min(axis=0) > 0) | (cross.max(axis=0) < 0)
    c = np.where(one_sign, np.abs(cross).min(axis=0), 0.0)
    speeds = along + np.sqrt(np.maximum(va * va - c * c, 0.0))
    return speeds, max(0.0, float(w[:, 2].max()))


def _column_altitudes(grid: PlanningGrid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(open, z_low, z_high): (nx, ny) whether a column has a free voxel, and the altitudes (metres) of its lowest
    and highest free voxel (the bottom layer's where it has none)."""
    free_cols = grid.free.any(axis=2)
    nz = grid.shape[2]
    z_low = grid.origin[2] + grid.cell[2] * np.argmax(grid.free, axis=2)
    z_high = grid.origin[2] + grid.cell[2] * (nz - 1 - np.argmax(grid.free[:, :, ::-1], axis=2))
    return free_cols, z_low, z_high


def _lowest_layer_ok(grid: PlanningGrid) -> np.ndarray:
    """(nx, ny) altitude (metres) of each column's lowest ``layer_ok`` voxel, the lowest a dive can leave from or
    a climb end in (inf where the column has none)."""
    ok = grid.layer_ok.any(axis=2)
    z = grid.origin[2] + grid.cell[2] * np.argmax(grid.layer_ok, axis=2)
    return np.where(ok, z, np.inf)


def _edge_heights(grid: PlanningGrid, hmid: np.ndarray) -> tuple[float, float]:
    """(lowest, highest) height above ground, metres, of the midpoint of any edge between free voxels: an edge
    leaves a free voxel at altitude z by at most one layer, so its midpoint is within dz / 2 of z, above one of the
    column midpoints around it."""
    free_cols, z_low, z_high = _column_altitudes(grid)
    padded = np.pad(hmid, 1, mode="edge")  # column (i, j) sits at hmid[2 i, 2 j], its edges' midpoints around it
    nx2, ny2 = hmid.shape
    around = np.stack(
        [padded[1 + a : 1 + a + nx2 : 2, 1 + b : 1 + b + ny2 : 2] for a in (-1, 0, 1) for b in (-1, 0, 1)]
    )
    if not free_cols.any():
        return 0.0, 0.0
    half = 0.5 * grid.cell[2]
    lo = float((z_low - half - around.max(axis=0))[free_cols].min())
    hi = float((z_high + half - around.min(axis=0))[free_cols].max())
    return max(lo, 0.0), max(hi, 0.0)


def flight_time_bound(grid: PlanningGrid, goal: tuple[int, int, int], tables: AirTables, va: float) -> np.ndarray:
    """(nx, ny) seconds: a lower bound on the flight time from each column to the goal's (inf where cut off): a 2D
    backward Dijkstra over the columns, each move of horizontal length L priced L / S over the fastest progress S
    any edge leaving the column along that heading can make in the forecast wind
    (``_air_kernel.column_speeds``; V_a everywhere in still air)."""
    open_col, z_low, z_high = _column_altitudes(grid)
    if tables.windy:
        cell = np.asarray(grid.cell, dtype=float)
        z_ok = _lowest_layer_ok(grid)
        speeds = ak.column_speeds(open_col, z_low, z_high, z_ok, cell, tables.hmid, tables.air, tables.wflat)
    else:
        speeds = np.full((1, 1, 8), va)
    inv = np.divide(1.0, speeds, out=np.full(speeds.shape, math.inf), where=speeds > 0.0)
    zero = np.zeros(open_col.shape)  # no threat
    return kernel.best_cost_field(open_col, zero, grid.cell[0], grid.cell[1], 1.0, 0.0, inv, goal[0], goal[1])


def heuristic_tables(
    scenario: Scenario, grid: PlanningGrid, goal: tuple[int, int, int], tables: AirTables, use_hgrid: bool, zero: bool
) -> tuple[np.ndarray, np.ndarray]:
    """(tgrid, heur): the flight-time bound per column ((nx, ny) seconds; (1, 1) when unused) and the heuristic's
    parameters (``_air_kernel.H_*``) of the objective; all zero for Dijkstra (``zero``)."""
    heur = np.zeros(ak.HEUR_SIZE)
    if zero or not tables.on:
        return np.zeros((1, 1)), heur
    c_isaa, c_time, c_energy = objective_coefficients(scenario)
    heur[ak.H_ISAA], heur[ak.H_TIME], heur[ak.H_ENERGY] = c_isaa, c_time, c_energy
    tgrid = np.zeros((1, 1))
    if c_time or c_energy:
        va = scenario.limits.speed_mps
        if c_energy or not use_hgrid:  # the window's fastest progress and rising wind (not used by time alone)
            speeds, wz_up = progress_speeds(scenario, grid, tables)
            t0, _, weight, v_eta = scenario.airframe.at_airspeed(va)
            inv_eta = v_eta / va
            heur[ak.H_EC] = (t0 * va - weight * wz_up) * inv_eta
            heur[ak.H_EW] = weight * inv_eta
            heur[ak.H_ZG] = grid.origin[2] + grid.cell[2] * goal[2]
            heur[ak.H_SMAX] = max(0.0, float(speeds.max()))
        if use_hgrid:
            tgrid = flight_time_bound(grid, goal, tables, va)
    return tgrid, heur
