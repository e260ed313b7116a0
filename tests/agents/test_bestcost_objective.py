"""The best-cost field under the scenario's objective in its forecast wind (``agents.bestcost``): the ISAA cost's
field is ISAA's best-cost grid bit for bit; the flight time's is the seconds to the goal at the ground speed (the
airspeed in still air, faster downwind than upwind), on the reward's scale."""

from __future__ import annotations

import numpy as np
import pytest

from agents.bestcost import objective_field
from agents.shaping import potential_arrays
from planners.search.heuristics import best_cost_grid
from tests.worlds import scen
from uav_env.world.grid import planning_grid
from uav_env.world.objective import Objective
from uav_env.world.wind import UniformWind


def _field(s):
    grid = planning_grid(s)
    goal = grid.nearest_free(s.goal)
    return grid, goal, objective_field(s, grid, goal)


def test_the_isaa_potential_is_the_best_cost_grid_bit_for_bit() -> None:
    s = scen()
    grid = planning_grid(s)
    goal = grid.nearest_free(s.goal)
    values, palt, dead = potential_arrays(s, "bestcost-field")
    want = best_cost_grid(grid, goal, s.weights)
    np.testing.assert_array_equal(values, -want / (s.weights[0] * s.limits.step_m))
    assert palt == s.weights[1] * grid.cell[2] / (s.weights[0] * s.limits.step_m) and dead == -np.inf


def test_still_air_time_is_the_distance_over_the_airspeed() -> None:
    s = scen(objective=Objective("time"))
    grid, goal, h = _field(s)
    want = best_cost_grid(grid, goal, (1.0, 0.0, 0.0)) / s.limits.speed_mps
    np.testing.assert_allclose(h, want, rtol=1e-12)
    values, palt, _ = potential_arrays(s, "bestcost-field")
    scale = s.limits.step_m / s.limits.speed_mps  # one level still-air leg's seconds: the reward's unit
    np.testing.assert_allclose(values, -want / scale, rtol=1e-12)
    assert palt == 0.0  # time does not price the ISAA climb


def test_a_tailwind_shortens_and_a_headwind_lengthens_the_time_to_go() -> None:
    # goal at the east edge's middle: columns west of it fly east; a west wind (from 270) is their tailwind
    kw = {"start": (100.0, 500.0, 200.0), "goal": (900.0, 500.0, 200.0), "objective": Objective("time")}
    still = _field(scen(**kw))
    tail = _field(scen(fields=(UniformWind(5.0, 270.0),), **kw))
    head = _field(scen(fields=(UniformWind(5.0, 90.0),), **kw))
    grid, goal = still[0], still[1]
    i0 = int(grid.to_index(np.array([100.0, 500.0, 200.0]))[0])
    row = slice(i0, goal[0])
    va = grid.scenario.limits.speed_mps
    dist = (goal[0] - np.arange(grid.shape[0])[row]) * grid.cell[0]
    np.testing.assert_allclose(still[2][row, goal[1]], dist / va, rtol=1e-9)
    np.testing.assert_allclose(tail[2][row, goal[1]], dist / (va + 5.0), rtol=1e-9)  # straight east at V_a + w
    np.testing.assert_allclose(head[2][row, goal[1]], dist / (va - 5.0), rtol=1e-9)


def test_a_crosswind_above_the_airspeed_cuts_the_moves_off() -> None:
    s = scen(objective=Objective("time"))
    strong = scen(fields=(UniformWind(1.5 * s.limits.speed_mps, 0.0),), objective=Objective("time"))
    h = _field(strong)[2]
    assert np.isfinite(h).sum() < np.isfinite(_field(s)[2]).sum()  # some columns cannot reach the goal
    values = potential_arrays(strong, "bestcost-field")[0]
    assert np.all(np.isfinite(values))  # the potential gives the unreachable ones the worst finite value


@pytest.mark.parametrize("kind", ["energy", "mix"])
def test_energy_and_mix_are_priced_by_the_flight_model(kind: str) -> None:
    weights = (0.5, 0.25, 0.25) if kind == "mix" else (1.0, 0.0, 0.0)
    s = scen(objective=Objective(kind, weights))
    grid, goal, h = _field(s)
    va = s.limits.speed_mps
    p = float(s.airframe.power_w(va, 0.0))
    seconds = best_cost_grid(grid, goal, (1.0, 0.0, 0.0)) / va
    if kind == "energy":
        np.testing.assert_allclose(h, p * seconds, rtol=1e-12)
    else:  # flat, no threat: the time and energy terms of a level still-air leg are its length, the ISAA one k1 x
        per_m = weights[0] * s.weights[0] + weights[1] + weights[2]
        np.testing.assert_allclose(h, per_m * best_cost_grid(grid, goal, (1.0, 0.0, 0.0)), rtol=1e-9)


def test_the_compiled_column_speeds_are_the_world_models() -> None:
    """Each column's fastest ground speed along each move equals the maximum, over its sampled free voxels, of
    ``flight.ground_speed`` in ``Scenario.forecast_wind`` (the jacksboro window in a sheared, slope-lifted wind)."""
    from agents.bestcost import LAYER_SAMPLES, MOVES, column_ground_speeds
    from uav_env.world.flight import ground_speed
    from uav_env.world.presets import load_scenario
    from uav_env.world.wind import wind_fields

    s = load_scenario("jacksboro")
    s = s.replace(fields=wind_fields({"speed_mps": 14.0, "from_deg": 230.0}))
    grid = planning_grid(s)
    got = column_ground_speeds(s, grid)
    nx, ny, nz = grid.shape
    stride = max(1, nz // LAYER_SAMPLES)
    rng = np.random.default_rng(0)
    for i, j in zip(rng.integers(nx, size=40), rng.integers(ny, size=40), strict=True):
        ks = np.flatnonzero(grid.free[i, j])
        if ks.size == 0:
            assert np.all(got[i, j] == 0.0)
            continue
        ks = np.unique(np.r_[ks[0], ks[ks % stride == 0]])
        pts = np.column_stack([np.full(ks.size, i * grid.cell[0]), np.full(ks.size, j * grid.cell[1])])
        pts = np.column_stack([pts + grid.origin[:2], grid.origin[2] + ks * grid.cell[2]])
        wind = s.forecast_wind(pts)
        for m, (di, dj) in enumerate(MOVES):
            d = np.array([di * grid.cell[0], dj * grid.cell[1], 0.0])
            vg = ground_speed(np.tile(d / np.linalg.norm(d), (ks.size, 1)), wind, s.limits.speed_mps)
            want = np.nanmax(np.r_[vg, 0.0])
            assert got[i, j, m] == pytest.approx(want, rel=1e-9, abs=1e-9)
