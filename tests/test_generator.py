"""The seeded scenario generator: determinism, invariants it promises, bad options."""

import numpy as np
import pytest

from uav_env.generator import GeneratorConfig, generate_scenario
from uav_env.grid import PlanningGrid
from uav_env.limits import UAVLimits
from uav_env.terrain import Terrain


def test_same_seed_same_scenario_other_seed_other_scenario():
    a = generate_scenario(np.random.default_rng(7))
    b = generate_scenario(np.random.default_rng(7))
    c = generate_scenario(np.random.default_rng(8))
    np.testing.assert_array_equal(a.start, b.start)
    np.testing.assert_array_equal(a.goal, b.goal)
    assert a.weather == b.weather
    np.testing.assert_array_equal(a.terrain.heights, b.terrain.heights)
    assert not np.array_equal(a.start, c.start)


@pytest.mark.parametrize("seed", range(12))
def test_generated_scenarios_keep_their_promises(seed):
    cfg = GeneratorConfig(size_m=(8000.0, 8000.0), n_weather=3)
    s = generate_scenario(np.random.default_rng(seed), config=cfg)
    w, h = s.terrain.extent
    assert w == pytest.approx(8000.0, abs=100.0) and h == pytest.approx(8000.0, abs=100.0)
    assert len(s.weather) == 3
    assert np.linalg.norm(s.goal[:2] - s.start[:2]) >= cfg.min_distance_frac * np.hypot(w, h) - 1e-6
    assert s.is_free(np.vstack([s.start, s.goal])).all()
    assert s.limits.ceiling_m >= s.terrain.max_height + cfg.ceiling_above_max_m - 1
    assert PlanningGrid.from_scenario(s).connected(s.start, s.goal)
    assert s.terrain.lonlat_bounds is not None  # windows of the real DEM keep their geo-reference


def test_windows_of_a_given_terrain_and_limits():
    t = Terrain.peaks(np.random.default_rng(0), n_peaks=8, size_m=(6000.0, 6000.0), cell_m=100.0)
    lim = UAVLimits(step_m=100.0, ceiling_m=3000.0, min_clearance_m=30.0)
    s = generate_scenario(np.random.default_rng(1), dem=t, limits=lim, size_m=(4000.0, 4000.0), n_weather=1)
    assert s.limits == lim and s.terrain.extent == (4000.0, 4000.0)


def test_impossible_requests_fail_clearly_within_the_budget():
    lim = UAVLimits(step_m=100.0, ceiling_m=250.0, min_clearance_m=50.0)
    hills = Terrain.peaks(np.random.default_rng(0), n_peaks=30, size_m=(4000.0, 4000.0), height_range_m=(150, 300))
    with pytest.raises(RuntimeError, match="no connected scenario in 5 tries"):
        generate_scenario(np.random.default_rng(0), dem=hills, limits=lim, max_tries=5)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"size_m": (0.0, 10.0)}, "size_m"),
        ({"n_weather": -1}, "n_weather"),
        ({"influence_factor": (0.5, 2.0)}, "influence_factor"),
        ({"min_distance_frac": 1.5}, "min_distance_frac"),
        ({"max_tries": 0}, "max_tries"),
        ({"wind": 3}, r"unknown generator option\(s\) \['wind'\]; valid: \['size_m'"),
    ],
)
def test_bad_generator_options(kw, match):
    with pytest.raises(ValueError, match=match):
        generate_scenario(np.random.default_rng(0), **kw)


def test_rng_must_be_a_generator():
    with pytest.raises(ValueError, match=r"numpy\.random\.Generator"):
        generate_scenario(42)
