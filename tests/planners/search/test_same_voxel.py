"""A start and a goal that snap to the same voxel of the planning grid (a replan on the last leg): the searches
return the straight leg between them, priced and measured by the world model, and say why when there is none."""

from __future__ import annotations

import numpy as np
import pytest

from planners import plan
from planners.search.astar import grid_search
from tests.planners.search.test_astar import small_scenario
from tests.planners.search.test_search_in_wind import _windy
from uav_env.world.metrics import path_cost

CELL = 400.0  # metres: a voxel four legs wide


def _goal_in_start_voxel(scn, climb_deg: float):
    """``scn`` with its goal moved into the start's voxel of the CELL grid, at least 150 m from the start and
    ``climb_deg`` above it as seen from the start."""
    grid = grid_search(scn, CELL).grid
    v = grid.nearest_free(scn.start)
    centre = grid.to_point(np.array([v]))[0]
    for dx, dy in ((150.0, 150.0), (-150.0, 150.0), (150.0, -150.0), (-150.0, -150.0), (150.0, 0.0), (-150.0, 0.0)):
        run = np.hypot(centre[0] + dx - scn.start[0], centre[1] + dy - scn.start[1])
        goal = np.array([centre[0] + dx, centre[1] + dy, scn.start[2] + run * np.tan(np.radians(climb_deg))])
        inside = bool(scn.terrain.contains(goal[0], goal[1]))
        if inside and np.linalg.norm(goal[:2] - np.asarray(scn.start)[:2]) >= 150.0 and grid.nearest_free(goal) == v:
            return scn.replace(goal=tuple(goal)), v
    raise AssertionError("no goal found in the start's voxel")


@pytest.mark.parametrize("planner", ["isaa", "astar", "dijkstra"])
@pytest.mark.parametrize("windy", [False, True])
def test_a_goal_in_the_start_voxel_is_the_straight_leg(planner: str, windy: bool) -> None:
    scn = small_scenario(0, start_xy=(620.0, 580.0))
    if windy:
        scn = scn.replace(fields=_windy(0, "sheared", "time").fields, objective=_windy(0, "sheared", "time").objective)
    near, _ = _goal_in_start_voxel(scn, 5.0)
    r = plan(planner, near, cell_m=CELL)
    assert r.success, r.reason
    np.testing.assert_allclose(r.path[[0, -1]], [near.start, near.goal])
    assert r.cost == pytest.approx(path_cost(near, r.waypoints), rel=1e-12)
    assert r.metrics.feasible
    assert r.metrics.length_m == pytest.approx(np.linalg.norm(np.subtract(near.goal, near.start)))
    assert r.stats["expanded"] == 0


def test_a_goal_in_the_start_voxel_beyond_the_climb_limit_is_refused_with_the_reason() -> None:
    near, v = _goal_in_start_voxel(small_scenario(0, start_xy=(620.0, 580.0)), 28.0)  # the limit is 25 deg
    r = plan("isaa", near, cell_m=CELL)
    assert not r.success
    assert r.reason.startswith(f"no path: start and goal share voxel {v}, and the straight leg fails: "), r.reason
    assert "climb" in r.reason
