"""The compiled best-cost grid equals the csgraph reference and is a lower bound of the true cost to go."""

import numpy as np
import pytest
from test_astar import small_scenario

from planners.search.astar import grid_search
from planners.search.cost_to_go import cost_to_go
from planners.search.heuristics import best_cost_grid, best_cost_grid_csgraph


@pytest.mark.parametrize("seed", [0, 2])
def test_compiled_best_cost_grid_equals_csgraph_and_bounds_the_cost_to_go(seed):
    scn = small_scenario(seed)
    grid = grid_search(scn).grid
    goal = grid.nearest_free(scn.goal)
    fast, ref = best_cost_grid(grid, goal, scn.weights), best_cost_grid_csgraph(grid, goal, scn.weights)
    np.testing.assert_allclose(fast, ref, rtol=1e-12)
    assert fast[goal[0], goal[1]] == 0.0
    exact = cost_to_go(scn, "astar").values.min(axis=2)  # best layer per column
    finite = np.isfinite(exact)
    assert np.all(fast[finite] <= exact[finite] + 1e-9)
