"""The wind sensor reads the wind the UAV meets: the forecast at the UAV plus the episode's turbulence gust and the
discrete gusts that have begun (what an air-data system measures), in the UAV's frame over its airspeed; the wind
patch stays the forecast. The turbulence's severity may be drawn per episode (seeded)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import uav_env  # noqa: F401  (registers the envs)
from uav_env.envs import _env_kernels as K
from uav_env.envs.vector import UAVTerrainVectorEnv
from uav_env.world.dryden import SEVERITIES, DrydenTurbulence, track_to_enu
from uav_env.world.gusts import rows_velocity

WIND = {"speed_mps": 8.0, "from_deg": 60.0}
GUSTS = {"rate_per_min": 30.0, "amplitude_mps": (5.0, 9.0)}


def _frame(w: np.ndarray, psi: float, airspeed: float) -> np.ndarray:
    """(along the heading, to the left, up) / airspeed of an east-north-up wind."""
    c, s = np.cos(psi), np.sin(psi)
    return np.array([w[0] * c + w[1] * s, w[1] * c - w[0] * s, w[2]]) / airspeed


def _met(env: gym.Env, severity: str | None) -> np.ndarray:
    """The wind the UAV meets now, from the world model: forecast + Dryden gust + discrete gusts."""
    u = env.unwrapped
    s, st = u.scenario, u._state
    x, y, z, psi, t = st.fst[0, 0], st.fst[0, 1], st.fst[0, 2], st.fst[0, 3], st.fst[0, K.FS_T]
    p = np.array([[x, y, z]])
    w = s.forecast_wind(p, t)[0].copy()
    if severity is not None:
        h = z - float(s.terrain.height_at(x, y))
        uvw = DrydenTurbulence(severity).gust(st.wst[:1, K.WS_D0 : K.WS_D0 + 5], max(h, 0.0))
        w += track_to_enu(uvw, psi)[0]
    rows = st.wst[0, K.WS_G0 : K.WS_G0 + K.N_GUST_SLOTS * 12].reshape(K.N_GUST_SLOTS, 12)
    with np.errstate(divide="ignore", invalid="ignore"):  # the empty slots' rows (all zeros)
        w += rows_velocity(rows, p, t)[0]
    return _frame(w, psi, s.limits.speed_mps)


@pytest.mark.parametrize(
    "weather", [{"turbulence": "severe"}, {"gusts": GUSTS}, {"turbulence": "light", "gusts": GUSTS}]
)
def test_the_sensor_reads_forecast_plus_turbulence_plus_gusts(weather: dict) -> None:
    env = gym.make("UAVTerrain-v0", scenario="jacksboro", wind=WIND, wind_sensor=True, **weather)
    obs, _ = env.reset(seed=2)
    severity = weather.get("turbulence")
    np.testing.assert_allclose(obs[-3:], _met(env, severity), atol=2e-6)
    forecast_only = []
    for _ in range(30):
        obs, _, term, trunc, _ = env.step(np.array([0.1, 0.0]))
        np.testing.assert_allclose(obs[-3:], _met(env, severity), atol=2e-6)
        u = env.unwrapped
        st = u._state
        p = st.fst[:1, :3]
        fc = _frame(u.scenario.forecast_wind(p, st.fst[0, K.FS_T])[0], st.fst[0, 3], u.scenario.limits.speed_mps)
        forecast_only.append(np.abs(obs[-3:] - fc).max())
        if term or trunc:
            break
    assert max(forecast_only) > 0.02  # the gusts show: the sensor is not the forecast


def test_calm_air_reads_the_forecast_as_before() -> None:
    env = gym.make("UAVTerrain-v0", scenario="jacksboro", wind=WIND, wind_sensor=True)
    obs, _ = env.reset(seed=0)
    for _ in range(5):
        np.testing.assert_allclose(obs[-3:], _met(env, None), atol=2e-6)
        obs = env.step(np.array([0.0, 0.1]))[0]
    still = gym.make("UAVTerrain-v0", scenario="jacksboro", wind_sensor=True, turbulence="moderate")
    assert np.any(still.reset(seed=0)[0][-3:] != 0.0)  # still air with turbulence: the gust alone


def test_the_wind_patch_stays_the_forecast() -> None:
    kw = {"scenario": "jacksboro", "wind": WIND, "wind_patch": 3, "coarse_stride": 5.0}
    calm = gym.make("UAVTerrain-v0", **kw)
    rough = gym.make("UAVTerrain-v0", turbulence="severe", gusts=GUSTS, **kw)
    a, b = calm.reset(seed=4)[0], rough.reset(seed=4)[0]
    np.testing.assert_array_equal(a[-18:], b[-18:])  # same start, same forecast: the gusts are not in the patch


def test_the_severity_is_drawn_per_episode_and_seeded() -> None:
    kw = {"scenario": "jacksboro", "wind": WIND, "wind_sensor": True, "turbulence": ("light", "moderate", "severe")}
    env = gym.make("UAVTerrain-v0", **kw)
    drawn = []
    for seed in range(12):
        obs, _ = env.reset(seed=seed)
        sev = SEVERITIES[int(env.unwrapped._state.wst[0, K.WS_SEV])]
        drawn.append(sev)
        np.testing.assert_allclose(obs[-3:], _met(env, sev), atol=2e-6)
    assert set(drawn) == set(SEVERITIES)
    again = gym.make("UAVTerrain-v0", **kw)
    assert [SEVERITIES[int(_reset_sev(again, s))] for s in range(12)] == drawn  # same seed, same severity
    vec = UAVTerrainVectorEnv(num_envs=16, **kw)
    vec.reset(seed=0)
    sev = vec._state.wst[:, K.WS_SEV]
    assert set(sev.tolist()) == {0.0, 1.0, 2.0}
    vec.reset(seed=0)
    np.testing.assert_array_equal(vec._state.wst[:, K.WS_SEV], sev)


def _reset_sev(env: gym.Env, seed: int) -> float:
    env.reset(seed=seed)
    return float(env.unwrapped._state.wst[0, K.WS_SEV])


def test_one_severity_in_a_list_flies_as_the_string() -> None:
    a = gym.make("UAVTerrain-v0", scenario="jacksboro", wind=WIND, turbulence="moderate")
    b = gym.make("UAVTerrain-v0", scenario="jacksboro", wind=WIND, turbulence=["moderate"])
    for env in (a, b):
        env.reset(seed=1)
    for _ in range(10):
        ra, rb = a.step(np.array([0.2, 0.0])), b.step(np.array([0.2, 0.0]))
        np.testing.assert_array_equal(ra[0], rb[0])
        assert ra[4]["leg"] == rb[4]["leg"]


@pytest.mark.parametrize(
    "value",
    ["gale", (), ("light", "light"), ("light", "gale"), 3],
)
def test_bad_severities_are_named(value: object) -> None:
    with pytest.raises(ValueError, match=r"turbulence=.* must be"):
        gym.make("UAVTerrain-v0", turbulence=value)
