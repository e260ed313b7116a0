"""The climb sensor: the climb the terrain ahead demands along five bearings, against the climb limit, equal to a
reference computed from the world model (``Terrain.height_at``, the clearance, the climb limit) in both envs."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import uav_env  # noqa: F401  (registers the envs)

IDS = ["UAVTerrain-v0", "UAVTerrainDiscrete-v0"]
BEARINGS = np.array([-0.5, -0.25, 0.0, 0.25, 0.5]) * np.pi


def _reference(env: gym.Env) -> np.ndarray:
    s = env.unwrapped.scenario
    x, y, z, psi = env.unwrapped._state.fst[0, :4]
    lim = s.limits
    d = 0.5 * lim.step_m * np.arange(1, 17)
    out = np.empty(5)
    for b, rel in enumerate(BEARINGS):
        px, py = x + d * np.cos(psi + rel), y + d * np.sin(psi + rel)
        demand = (s.terrain.height_at(px, py) + lim.min_clearance_m - z) / d / np.tan(lim.max_climb)
        out[b] = np.clip(demand.max(), -2.0, 2.0) if s.terrain.contains(px, py).all() else 2.0  # outside: a wall
    return out


def _check_flights(env: gym.Env, episodes: int) -> tuple[int, bool]:
    """(observations checked against the reference, whether one read a climb beyond the limit)."""
    steep, checked = False, 0
    for seed in range(episodes):
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        for _ in range(40):
            got = obs[-5:]
            np.testing.assert_allclose(got, _reference(env), rtol=1e-5, atol=1e-5)
            assert np.all((got >= -2.0) & (got <= 2.0))
            steep |= bool(np.any((got > 1.0) & (got < 2.0)))
            checked += 1
            obs, _, term, trunc, _ = env.step(env.action_space.sample())
            if term or trunc:
                break
    return checked, steep


@pytest.mark.parametrize("env_id", IDS)
def test_the_climb_sensor_reads_the_terrain_ahead_against_the_climb_limit(env_id: str) -> None:
    checked, _ = _check_flights(gym.make(env_id, scenario="jacksboro", climb_sensor=True), 8)
    assert checked > 100


def test_the_climb_sensor_sees_the_alps_slopes_beyond_the_climb_limit(dem_file: Callable[[str], Path]) -> None:
    env = gym.make("UAVTerrain-v0", dem=str(dem_file("N46E008.tif")), climb_sensor=True)
    checked, steep = _check_flights(env, 6)
    assert checked > 50
    assert steep, "no state where the terrain demanded more than the climb limit"


def test_the_climb_sensor_reads_a_wall_beyond_the_area() -> None:
    env = gym.make("UAVTerrain-v0", scenario="jacksboro", climb_sensor=True)
    env.reset(seed=0)
    st = env.unwrapped._state
    s = env.unwrapped.scenario
    w, _ = s.terrain.extent
    st.fst[0, 0] = w - 0.6 * s.limits.step_m  # half a leg from the east edge, heading east: the second sample is out
    st.fst[0, 3] = 0.0
    u = env.unwrapped
    u.obs_type.observe(u._table, u._cfg, st, u._active, u._out.obs)
    obs = u._out.obs[0]
    assert obs[-3] == 2.0
    np.testing.assert_allclose(obs[-5:], _reference(env), rtol=1e-5, atol=1e-5)


def test_the_climb_sensor_is_off_by_default_and_checks_its_value() -> None:
    plain = gym.make("UAVTerrain-v0", scenario="jacksboro")
    on = gym.make("UAVTerrain-v0", scenario="jacksboro", climb_sensor=True)
    assert on.observation_space.shape[0] == plain.observation_space.shape[0] + 5
    with pytest.raises(ValueError, match=r"climb_sensor=1 must be True or False"):
        gym.make("UAVTerrain-v0", climb_sensor=1)
