"""The generator's windy draws keep the planning grid their connectivity check built (the objective and the wind do
not change it), rebound to the scenario returned; a scenario whose obstacles differ gets none."""

from __future__ import annotations

import numpy as np

from uav_env.world.generator import generate_scenario
from uav_env.world.grid import PlanningGrid, carry_planning_grid, planning_grid
from uav_env.world.weather import WeatherCell
from uav_env.world.wind import WindDraw

KEY = ("planning_grid", None, 0.0)


def test_a_windy_draw_returns_its_connectivity_grid_rebound_and_equal_to_a_fresh_one() -> None:
    s = generate_scenario(np.random.default_rng(3), wind=WindDraw(speed_mps=(5.0, 10.0)), objective="time")
    assert s.wind_fields
    grid = s.derived(KEY)
    assert grid is not None and grid.scenario is s
    fresh = PlanningGrid.from_scenario(s)
    for name in ("free", "threat", "ground", "layer_ok"):
        np.testing.assert_array_equal(getattr(grid, name), getattr(fresh, name))
    assert (grid.origin, grid.cell) == (fresh.origin, fresh.cell)
    assert planning_grid(s) is grid


def test_a_scenario_with_other_obstacles_gets_no_grid() -> None:
    s = generate_scenario(np.random.default_rng(3))
    planning_grid(s)
    cell = WeatherCell((5000.0, 5000.0), 800.0, 3000.0)
    other = s.replace(weather=(*s.weather, cell))
    assert not carry_planning_grid(s, other)
    assert other.derived(KEY) is None
    renamed = s.replace(name="renamed")
    assert carry_planning_grid(s, renamed)
    assert renamed.derived(KEY).scenario is renamed
    assert not carry_planning_grid(s, renamed)  # it has one already
