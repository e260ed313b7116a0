"""A*, Dijkstra and ISAA against an independent scipy.sparse.csgraph Dijkstra on the same graphs."""

import math

import numpy as np
import pytest
from scipy import sparse
from scipy.sparse.csgraph import dijkstra

from planners import available, plan
from planners.search.astar import VOXEL_MOVES, grid_search, heading_index
from uav_env import Scenario, Terrain, UAVLimits, WeatherCell, load_scenario, path_cost, path_metrics
from uav_env.world.flight import fly_legs
from uav_env.world.grid import HEADINGS
from uav_env.world.metrics import turn_angles
from uav_env.world.violations import Violation


def small_scenario(seed: int = 0, weights=(0.6, 0.2, 0.2), start_xy=(150.0, 150.0)) -> Scenario:
    t = Terrain.peaks(np.random.default_rng(seed), n_peaks=6, size_m=(2000.0, 2000.0), cell_m=50.0,
                      height_range_m=(100.0, 500.0), width_range_m=(150.0, 400.0))  # fmt: skip
    lim = UAVLimits(step_m=100.0, min_clearance_m=30.0, ceiling_m=800.0, max_climb_deg=25.0, max_dive_deg=25.0)
    s = (*start_xy, float(t.height_at(*start_xy)) + 120.0)
    g = (1850.0, 1750.0, float(t.height_at(1850.0, 1750.0)) + 120.0)
    return Scenario(t, s, g, lim, weather=(WeatherCell((1000.0, 1000.0), 150.0, 500.0),), weights=weights)


def _graph(scn, isaa, heading0=0):
    """Independent directed graph over free voxels (or voxel x heading), each edge priced by the flight model itself
    (``fly_legs``, as ``uav_env.world.metrics.move_cost``), the edges the wind forbids left out."""
    grid = grid_search(scn).grid
    free = np.argwhere(grid.free)
    nh = 8 if isaa else 1
    rows, cols, vals = [], [], []
    for h in range(nh):
        if isaa:
            moves = [(*HEADINGS[(h + dh) % 8], dk) for dh in (-1, 0, 1) for dk in (-1, 0, 1)]
            heads = [(h + dh) % 8 for dh in (-1, 0, 1) for dk in (-1, 0, 1)]
        else:
            moves, heads = VOXEL_MOVES.tolist(), [0] * len(VOXEL_MOVES)
        for (di, dj, dk), h2 in zip(moves, heads, strict=True):
            q = free + np.array([di, dj, dk])
            ok = grid.move_ok(free, q)
            p, q = free[ok], q[ok]
            flight = fly_legs(scn, grid.to_point(p), grid.to_point(q), grid.t)
            fine = (flight.code != Violation.WIND) & np.isfinite(flight.cost)
            rows.append(np.ravel_multi_index(p[fine].T, grid.shape) * nh + h)
            cols.append(np.ravel_multi_index(q[fine].T, grid.shape) * nh + h2)
            vals.append(flight.cost[fine])
    n = grid.free.size * nh
    return grid, sparse.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("heuristic", ["bestcost", "euclidean", "zero"])
def test_astar_cost_equals_independent_dijkstra(seed, heuristic):
    scn = small_scenario(seed)
    grid, graph = _graph(scn, isaa=False)
    a, b = grid.nearest_free(scn.start), grid.nearest_free(scn.goal)
    ref = dijkstra(graph, indices=np.ravel_multi_index(a, grid.shape))[np.ravel_multi_index(b, grid.shape)]
    r = plan("astar", scn, heuristic=heuristic)
    assert r.success
    assert r.cost == pytest.approx(ref, rel=1e-9)
    assert r.cost == pytest.approx(path_cost(scn, r.waypoints), rel=1e-12)
    assert plan("dijkstra", scn).cost == pytest.approx(ref, rel=1e-9)
    np.testing.assert_allclose(r.waypoints[0], grid.to_point(a))
    np.testing.assert_allclose(r.waypoints[-1], grid.to_point(b))


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("heuristic", ["bestcost", "euclidean"])
def test_exact_isaa_equals_dijkstra_over_voxel_heading_states(seed, heuristic):
    scn = small_scenario(seed)
    grid, graph = _graph(scn, isaa=True)
    a, b = grid.nearest_free(scn.start), grid.nearest_free(scn.goal)
    d = scn.goal - scn.start
    h0 = heading_index(math.atan2(d[1], d[0]))
    dist = dijkstra(graph, indices=np.ravel_multi_index(a, grid.shape) * 8 + h0)
    ref = dist[np.ravel_multi_index(b, grid.shape) * 8 + np.arange(8)].min()
    r = plan("isaa", scn, heuristic=heuristic)
    assert r.success and r.cost == pytest.approx(ref, rel=1e-9)
    # the UAV's limits hold at every waypoint, and the pruned graph cannot beat the superset graph of A*
    assert turn_angles(r.waypoints).max() <= 45.0 + 1e-9
    assert r.metrics.max_climb_deg <= scn.limits.max_climb_deg + 1e-9
    assert r.metrics.max_dive_deg <= scn.limits.max_dive_deg + 1e-9
    assert r.cost >= plan("astar", scn).cost - 1e-9
    voxel = plan("isaa", scn, heuristic=heuristic, close_on="voxel")
    assert voxel.success and voxel.cost >= r.cost - 1e-9


@pytest.mark.parametrize("seed", [0, 1])
def test_exact_isaa_when_the_turn_limit_binds(seed):
    """Starting with the heading pointing away from the goal forces a U-turn: the turn limit binds. (From the
    corner, heading south-west, no U-turn fits inside the area: ISAA then rightly finds no path.)"""
    assert not plan("isaa", small_scenario(seed), start_heading_deg=225.0).success
    scn = small_scenario(seed, start_xy=(700.0, 700.0))
    grid, graph = _graph(scn, isaa=True)
    a, b = grid.nearest_free(scn.start), grid.nearest_free(scn.goal)
    dist = dijkstra(graph, indices=np.ravel_multi_index(a, grid.shape) * 8 + 5)  # heading 225 deg: south-west
    ref = dist[np.ravel_multi_index(b, grid.shape) * 8 + np.arange(8)].min()
    r = plan("isaa", scn, start_heading_deg=225.0)
    assert r.success and r.cost == pytest.approx(ref, rel=1e-9)
    assert r.cost > plan("astar", scn).cost + 1.0
    voxel = plan("isaa", scn, start_heading_deg=225.0, close_on="voxel")
    assert not voxel.success or voxel.cost >= r.cost - 1e-9


def test_jacksboro_isaa_and_astar_succeed_with_feasible_paths():
    scn = load_scenario("jacksboro")
    for name in ("isaa", "astar"):
        r = plan(name, scn)
        assert r.success, r.reason
        assert r.stats["smoothing"]["ok"], r.stats["smoothing"]
        assert r.metrics.feasible, r.metrics.violations  # the smoothed path
        assert r.metrics.min_clearance_m >= scn.limits.min_clearance_m - 1e-6
        assert path_metrics(scn, r.waypoints).feasible  # and the search's own nodes
    isaa = plan("isaa", scn)
    assert isaa.stats["expanded"] < 1_000_000  # the best-cost heuristic keeps the exact search small


def test_unreachable_goal_fails_with_a_reason_inside_the_budget():
    t = Terrain.from_array(np.zeros((41, 41)), 50.0)
    lim = UAVLimits(step_m=100.0, min_clearance_m=30.0, ceiling_m=500.0)
    ring = tuple(
        WeatherCell((1000.0 + 500.0 * math.cos(a), 1000.0 + 500.0 * math.sin(a)), 160.0, 300.0)
        for a in np.linspace(0, 2 * math.pi, 24, endpoint=False)
    )
    scn = Scenario(t, (200.0, 200.0, 200.0), (1000.0, 1000.0, 200.0), lim, weather=ring)
    for name in ("isaa", "astar", "dijkstra"):
        r = plan(name, scn)
        assert not r.success and "unreachable" in r.reason
        assert r.cost == math.inf and r.metrics is None
        # refused by the connectivity check before the search, not by exhausting the search
        assert "different components" in r.reason and r.stats["expanded"] == 0
    r = plan("isaa", small_scenario(0), heuristic="zero", max_expanded=50)
    assert not r.success and r.reason.startswith("budget") and r.stats["expanded"] == 51


def test_enclosed_goal_on_jacksboro_is_refused_before_searching():
    scn = load_scenario("jacksboro")
    gx, gy = scn.goal[:2]
    ring = tuple(
        WeatherCell((gx + 2500.0 * math.cos(a), gy + 2500.0 * math.sin(a)), 700.0, 1400.0)
        for a in np.linspace(0, 2 * math.pi, 16, endpoint=False)
    )
    enclosed = scn.replace(weather=ring)
    for name in ("isaa", "astar"):
        r = plan(name, enclosed)
        assert not r.success and "different components" in r.reason and r.stats["expanded"] == 0
    # the same check passes a reachable goal through to the search
    assert plan("isaa", scn.replace(weather=ring[:12])).success


def test_registry_and_parameter_errors():
    assert {"astar", "dijkstra", "isaa"} <= set(available())
    scn = small_scenario(0)
    with pytest.raises(ValueError, match=r"unknown planner 'rrt'; valid names: \["):
        plan("rrt", scn)
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['alpha'\] for planner 'isaa'; valid parameters"):
        plan("isaa", scn, alpha=0.5)
    with pytest.raises(ValueError, match=r"smoothing='bezier' is not one of \['cardinal', 'natural', 'none'\]"):
        plan("astar", scn, smoothing="bezier")
    with pytest.raises(ValueError, match=r"tension=1.5 must lie in \[0, 1\]"):
        plan("isaa", scn, tension=1.5)
    with pytest.raises(ValueError, match=r"close_on='cell' is not one of \['state', 'voxel'\]"):
        plan("isaa", scn, close_on="cell")
    with pytest.raises(ValueError, match="max_expanded=0 must be a positive integer"):
        plan("astar", scn, max_expanded=0)


def test_same_query_twice_gives_the_same_plan_on_reused_work_arrays():
    scn = small_scenario(1)
    a, b = plan("isaa", scn), plan("isaa", scn)
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    assert a.cost == b.cost and a.stats["expanded"] == b.stats["expanded"]
