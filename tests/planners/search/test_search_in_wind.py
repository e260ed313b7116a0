"""A* and ISAA in the forecast wind under the time and energy objectives: their costs equal an independent
Dijkstra (scipy.sparse.csgraph) over the same lattice priced by the flight model (``fly_legs``, directed), on
uniform, sheared and gridded winds; their heuristics never overestimate; wind-aware never slower than wind-blind;
a wind that forbids every way out fails at once with the reason."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

from planners import plan
from planners.search import _air_kernel as ak
from planners.search import _kernel as kernel
from planners.search.air import _column_altitudes, _lowest_layer_ok, air_tables
from planners.search.astar import grid_search, search_heuristic
from planners.search.cost_to_go import cost_to_go
from tests.planners.search.test_astar import _graph, small_scenario
from uav_env.world.geo import GeoReference
from uav_env.world.grid import heading_index
from uav_env.world.metrics import path_cost
from uav_env.world.move_rule import HEADINGS, grid_move_ok_many
from uav_env.world.objective import Objective
from uav_env.world.terrain import Terrain
from uav_env.world.wind import wind_fields
from uav_env.world.wind_analysis import WindAnalysis

LON0, LAT0 = -84.5, 36.4  # near Jacksboro, inside the synthetic analysis below


def _analysis() -> WindAnalysis:
    """A 3 x 3-node analysis over 86..83 W, 35..38 N on 4 levels: a westerly strengthening with height, turning
    from south-west to north-west across the window, with a little rising air."""
    lon, lat = np.array([-86.0, -84.5, -83.0]), np.array([35.0, 36.5, 38.0])
    h = np.array([0.0, 600.0, 1500.0, 4000.0])
    shape = (1, 4, 3, 3)
    hh = np.broadcast_to(h[None, :, None, None], shape)
    u = 4.0 + 3.0 * np.arange(4)[None, :, None, None] + np.zeros(shape)
    v = np.linspace(4.0, -4.0, 3)[None, None, :, None] + np.zeros(shape)
    return WindAnalysis(lon, lat, hh, u, v, 0.2 + np.zeros(shape))


def _objective(kind: str) -> Objective:
    return Objective(kind, (0.5, 0.3, 0.2)) if kind == "mix" else Objective(kind)


def _windy(seed: int, wind: str, objective: str):
    scn = small_scenario(seed)
    if wind == "gridded":
        t = scn.terrain
        terrain = Terrain.from_array(t.heights, t.cell_size[0], georef=GeoReference.local(LON0, LAT0))
        return scn.replace(terrain=terrain, fields=(*scn.fields, _analysis()), objective=_objective(objective))
    spec = {
        "uniform": {"speed_mps": 9.0, "from_deg": 250.0, "profile": "uniform", "slope": False},
        "sheared": {"speed_mps": 8.0, "from_deg": 45.0, "profile": "power", "slope": True},
    }[wind]
    return scn.replace(fields=(*scn.fields, *wind_fields(spec)), objective=_objective(objective))


def _start_state(scn, grid, isaa: bool) -> int:
    a = grid.nearest_free(scn.start)
    if not isaa:
        return int(np.ravel_multi_index(a, grid.shape))
    d = scn.goal - scn.start
    return int(np.ravel_multi_index(a, grid.shape)) * 8 + heading_index(math.atan2(d[1], d[0]))


@pytest.mark.parametrize("wind", ["uniform", "sheared", "gridded"])
@pytest.mark.parametrize("objective", ["time", "energy"])
def test_isaa_and_astar_equal_an_independent_dijkstra_in_wind(wind, objective):
    scn = _windy(0, wind, objective)
    for name, isaa in (("astar", False), ("isaa", True)):
        grid, graph = _graph(scn, isaa)
        b = int(np.ravel_multi_index(grid.nearest_free(scn.goal), grid.shape))
        dist = dijkstra(graph, directed=True, indices=_start_state(scn, grid, isaa))
        ref = dist[b * 8 + np.arange(8)].min() if isaa else dist[b]
        r = plan(name, scn)
        assert r.success, r.reason
        assert r.cost == pytest.approx(ref, rel=1e-9), (name, wind, objective)
        assert r.cost == pytest.approx(path_cost(scn, r.waypoints), rel=1e-9)
        assert 0.0 <= r.stats["h_start"] <= r.cost * (1 + 1e-9)  # the heuristic at the start, reported
        if not isaa:
            assert plan("dijkstra", scn).cost == pytest.approx(ref, rel=1e-9)


@pytest.mark.parametrize("wind", ["uniform", "sheared", "gridded"])
@pytest.mark.parametrize("objective", ["time", "energy", "isaa", "mix"])
def test_the_heuristics_never_overestimate_on_random_states(wind, objective):
    """h(state) <= the exact cost-to-go (the backward Dijkstra over the same directed costs) at 300 random states,
    for every heuristic the search offers."""
    scn = _windy(1, wind, objective)
    grid = grid_search(scn).grid
    goal = grid.nearest_free(scn.goal)
    exact = cost_to_go(scn, "astar").values  # (nx, ny, nz): the voxel lattice, the weakest move rule
    rng = np.random.default_rng(7)
    free = np.argwhere(grid.free & np.isfinite(exact))
    states = free[rng.choice(len(free), size=min(300, len(free)), replace=False)]
    goal_a, cell, air = np.asarray(goal), np.asarray(grid.cell), air_tables(scn, grid).air
    for heuristic in ("bestcost", "climb", "euclidean"):
        h = search_heuristic(scn, grid, goal, heuristic, dijkstra=False)
        for i, j, k in states:
            value = kernel._heuristic_air(i, j, k, goal_a, cell, *h.ordinary(), air, h.tgrid, h.heur)
            assert value <= exact[i, j, k] * (1 + 1e-9) + 1e-9, (heuristic, (i, j, k), value, exact[i, j, k])


def test_the_segment_bound_is_the_maximum_over_the_segment():
    """``_segment_max`` equals the largest progress a + sqrt(V^2 - c^2) over a dense sampling of the segment,
    crosswinds beyond the airspeed included (where the progress is the along-track wind alone)."""
    rng = np.random.default_rng(3)
    va = 25.0
    s = np.linspace(0.0, 1.0, 20001)
    for _ in range(400):
        a0, a1, c0, c1 = rng.uniform(-30.0, 30.0, 4)
        a, c = a0 + s * (a1 - a0), c0 + s * (c1 - c0)
        dense = float(np.max(a + np.sqrt(np.maximum(va * va - c * c, 0.0))))
        got = ak._segment_max(a0, a1, c0, c1, va)
        assert dense <= got + 1e-9 and got <= dense + 0.05, (a0, a1, c0, c1, got, dense)


@pytest.mark.parametrize("wind", ["uniform", "sheared", "gridded"])
def test_the_column_speeds_bound_every_edge_and_are_tight(wind):
    """``column_speeds`` is at least the horizontal progress of every edge leaving the column along the heading
    (its horizontal length over its duration in the forecast wind), and within 2 % of the fastest one on
    average: the per-column bound of the flight-time heuristic."""
    scn = _windy(1, wind, "time")
    grid = grid_search(scn).grid
    tables = air_tables(scn, grid)
    open_col, z_low, z_high = _column_altitudes(grid)
    cell = np.asarray(grid.cell, dtype=float)
    z_ok = _lowest_layer_ok(grid)
    speeds = ak.column_speeds(open_col, z_low, z_high, z_ok, cell, tables.hmid, tables.air, tables.wflat)
    best = np.zeros_like(speeds)
    weights = np.asarray(scn.weights)
    src = np.argwhere(grid.free)
    for h, (di, dj) in enumerate(HEADINGS):
        lh = math.hypot(di * cell[0], dj * cell[1])
        for dk in (-1, 0, 1):
            step = np.broadcast_to([di, dj, dk], src.shape)
            ok = grid_move_ok_many(grid.free, grid.layer_ok, src, step)
            for i, j, k in src[ok]:
                t = ak.air_edge_cost(i, j, k, i + di, j + dj, k + dk, cell, grid.threat, weights, *_tables(tables))
                if np.isfinite(t):
                    best[i, j, h] = max(best[i, j, h], lh / t)
                    assert lh / t <= speeds[i, j, h] * (1 + 1e-12), (wind, (i, j, k, h, dk))
    met = best > 0
    assert met.sum() > 1000
    assert float(np.mean(best[met] / speeds[met])) > 0.98, wind  # the window-wide bound: 0.88 in the shear


def _tables(tables):
    return tables.air, tables.hmid, tables.wflat


def test_the_time_heuristic_is_tight_enough_to_guide():
    """The flight-time bound is a real guide: at the start it is at least half the optimal time."""
    scn = _windy(0, "uniform", "time")
    grid = grid_search(scn).grid
    goal = grid.nearest_free(scn.goal)
    h = search_heuristic(scn, grid, goal, "bestcost", dijkstra=False)
    a = grid.nearest_free(scn.start)
    r = plan("isaa", scn)
    assert h.tgrid[a[0], a[1]] >= 0.5 * r.cost
    air = air_tables(scn, grid).air
    h0 = kernel._heuristic_air(*a, np.asarray(goal), np.asarray(grid.cell), *h.ordinary(), air, h.tgrid, h.heur)
    assert r.stats["h_start"] == pytest.approx(h0, rel=1e-12)  # the plan reports the bound it started from


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_wind_aware_isaa_is_never_slower_than_wind_blind_on_the_lattice(seed):
    """Under the time objective the wind-aware plan's waypoints take no longer in the wind than the still-air
    plan's (the same lattice, the same start heading): the wind-aware search is optimal over a superset."""
    scn = _windy(seed, "uniform", "time")
    blind = plan("isaa", scn.replace(fields=tuple(f for f in scn.fields if not hasattr(f, "velocity"))))
    aware = plan("isaa", scn)
    assert aware.success and blind.success
    blind_time = path_cost(scn, blind.waypoints)
    assert aware.cost <= blind_time + 1e-9
    assert aware.metrics.duration_s == pytest.approx(path_cost(scn, aware.path), rel=1e-9)


def test_still_air_time_objective_prefers_the_shortest_way():
    """In still air the time objective is the length over the airspeed: ISAA's time is its waypoints' length / V."""
    scn = small_scenario(0).replace(objective=Objective("time"))
    r = plan("isaa", scn)
    length = float(np.linalg.norm(np.diff(r.waypoints, axis=0), axis=1).sum())
    assert r.cost == pytest.approx(length / scn.limits.speed_mps, rel=1e-12)


def test_a_wind_stronger_than_the_airspeed_fails_at_once_with_the_reason():
    scn = small_scenario(0)
    storm = {"speed_mps": 1.5 * scn.limits.speed_mps, "from_deg": 0.0, "profile": "uniform", "slope": False}
    scn = scn.replace(fields=(*scn.fields, *wind_fields(storm)), objective=Objective("time"))
    for name in ("isaa", "astar"):
        r = plan(name, scn)
        assert not r.success
        assert "wind" in r.reason and r.stats["expanded"] < 100, r.reason  # the wind closes the way at once
        assert r.stats["time_s"] < 5.0


def test_the_wind_blind_baseline_plans_in_still_air_and_is_measured_in_the_wind():
    scn = _windy(0, "sheared", "time")
    still = scn.replace(fields=tuple(f for f in scn.fields if not hasattr(f, "velocity")))
    blind, aware, ref = plan("isaa-blind", scn), plan("isaa", scn), plan("isaa", still)
    np.testing.assert_array_equal(blind.waypoints, ref.waypoints)  # the still-air plan ...
    assert blind.cost == pytest.approx(path_cost(scn, blind.waypoints), rel=1e-12)  # ... timed in the true wind
    assert blind.stats["planned_cost"] == ref.cost and blind.metrics.duration_s == pytest.approx(
        path_cost(scn, blind.path), rel=1e-9
    )
    assert blind.stats["wind"] == "still air"
    assert aware.stats["wind"] == "forecast: shear-wind + slope-wind"
    assert aware.cost <= blind.cost + 1e-9
