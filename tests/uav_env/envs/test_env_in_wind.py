"""The envs in wind: each leg flown by the compiled kernel takes the time and energy the flight model gives
(path_metrics of the flown path), the single and the vector env agree, a leg the UAV cannot fly ends the episode
as a "wind" collision, and the discrete masks remove such moves."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import uav_env  # noqa: F401  (registers the envs)
from uav_env.envs.vector import UAVTerrainDiscreteVectorEnv, UAVTerrainVectorEnv
from uav_env.world.metrics import path_metrics
from uav_env.world.presets import load_scenario
from uav_env.world.wind import ShearWind, SlopeWind, UniformWind

IDS = ["UAVTerrain-v0", "UAVTerrainDiscrete-v0"]


def _windy(speed: float = 8.0, from_deg: float = 40.0):
    s = load_scenario("jacksboro")
    return s.replace(fields=(ShearWind(speed, from_deg), SlopeWind(speed, from_deg)))


def _fly(env: gym.Env, n: int, seed: int = 0) -> tuple[list[dict], bool]:
    env.reset(seed=seed)
    env.action_space.seed(seed)
    infos = []
    for _ in range(n):
        _, _, term, trunc, info = env.step(env.action_space.sample())
        infos.append(info)
        if term or trunc:
            return infos, True
    return infos, False


@pytest.mark.parametrize("env_id", IDS)
def test_the_legs_take_the_flight_models_time_and_energy(env_id: str) -> None:
    s = _windy()
    env = gym.make(env_id, scenario=s)
    infos, _ = _fly(env, 40)
    path = np.array(env.unwrapped.path)
    m = path_metrics(s, path)
    durations = [i["leg"]["duration_s"] for i in infos]
    assert sum(durations) == pytest.approx(m.duration_s, rel=1e-9)
    assert sum(i["leg"]["energy_j"] for i in infos) == pytest.approx(m.energy_j, rel=1e-9)
    still = path_metrics(load_scenario("jacksboro"), path)
    assert m.duration_s != pytest.approx(still.duration_s, rel=1e-6)  # the wind changed the clock
    assert infos[-1]["time_s"] == pytest.approx(m.duration_s, rel=1e-9)


@pytest.mark.parametrize("env_id", IDS)
def test_the_vector_env_flies_as_the_single_env(env_id: str) -> None:
    s = _windy()
    single = gym.make(env_id, scenario=s)
    cls = UAVTerrainVectorEnv if env_id == "UAVTerrain-v0" else UAVTerrainDiscreteVectorEnv
    vec = cls(num_envs=2, scenario=s)
    single.reset(seed=3)
    vec.reset(seed=3)
    rng = np.random.default_rng(3)
    for _ in range(25):
        if env_id == "UAVTerrain-v0":
            a = rng.uniform(-1, 1, 2).astype(np.float32)
            va = np.stack([a, a])
        else:
            masks = single.unwrapped.action_masks()
            a = int(rng.choice(np.flatnonzero(masks)))
            va = np.array([a, a])
        _, r, term, trunc, info = single.step(a)
        _, vr, _, _, vinfo = vec.step(va)
        assert vr[0] == r and vinfo["time_s"][0] == info["time_s"]
        assert vinfo["leg"]["energy_j"][0] == info["leg"]["energy_j"]
        if term or trunc:
            break


def test_a_leg_the_uav_cannot_fly_ends_the_episode_as_wind() -> None:
    s = load_scenario("jacksboro")
    strong = s.replace(fields=(UniformWind(s.limits.speed_mps + 5.0, 0.0),))  # stronger than the airspeed
    env = gym.make("UAVTerrain-v0", scenario=strong)
    env.reset(seed=0)
    _, _, term, _, info = env.step(np.zeros(2, dtype=np.float32))
    assert term and info["collision"] == "wind" and info["reward_terms"]["crash"] < 0
    assert info["leg"]["duration_s"] == float("inf") and np.isfinite(info["time_s"])
    disc = gym.make("UAVTerrainDiscrete-v0", scenario=strong)
    disc.reset(seed=0)
    assert not disc.unwrapped.action_masks().any()  # no lattice move can be flown


def test_still_air_fields_leave_the_env_as_it_was() -> None:
    s = load_scenario("jacksboro")
    calm = s.replace(fields=(UniformWind(0.0, 0.0),))  # a wind field of zero speed: packed, but no effect
    a, b = gym.make("UAVTerrain-v0", scenario=s), gym.make("UAVTerrain-v0", scenario=calm)
    ia, _ = _fly(a, 30)
    ib, _ = _fly(b, 30)
    assert [i["time_s"] for i in ia] == pytest.approx([i["time_s"] for i in ib], rel=1e-12)
    np.testing.assert_array_equal(np.array(a.unwrapped.path), np.array(b.unwrapped.path))


def test_gym_make_takes_a_wind_and_the_wind_sensor_reads_it() -> None:
    env = gym.make("UAVTerrain-v0", scenario="jacksboro", wind={"speed_mps": 10.0, "from_deg": 0.0}, wind_sensor=True)
    obs, _ = env.reset(seed=0)
    s = env.unwrapped.scenario
    assert [f.kind for f in s.fields] == ["shear-wind", "slope-wind"]
    x, y, z = s.start
    psi = env.unwrapped._state.fst[0, 3]
    w = s.forecast_wind(np.array([[x, y, z]]))[0] / s.limits.speed_mps
    along = w[0] * np.cos(psi) + w[1] * np.sin(psi)
    left = w[1] * np.cos(psi) - w[0] * np.sin(psi)
    np.testing.assert_allclose(obs[-3:], [along, left, w[2]], rtol=1e-5, atol=1e-6)
    still = gym.make("UAVTerrain-v0", scenario="jacksboro", wind_sensor=True)
    assert np.all(still.reset(seed=0)[0][-3:] == 0.0)


def test_the_generator_draws_a_seeded_wind_last() -> None:
    from uav_env.world.generator import generate_scenario

    a = generate_scenario(np.random.default_rng([7, 1]), wind={"speed_mps": (3.0, 12.0)})
    b = generate_scenario(np.random.default_rng([7, 1]), wind={"speed_mps": (3.0, 12.0)})
    calm = generate_scenario(np.random.default_rng([7, 1]))
    assert a.fields == b.fields and 3.0 <= a.fields[0].speed_mps <= 12.0 and calm.fields == ()
    np.testing.assert_array_equal(a.start, calm.start)  # the rest of the scenario is the still-air draw's
    assert a.weather == calm.weather and a.terrain.source == calm.terrain.source
    env = gym.make("UAVTerrain-v0", generator={"wind": {"speed_mps": (5.0, 5.0)}})
    env.reset(seed=4)
    assert env.unwrapped.scenario.fields[0].speed_mps == 5.0


@pytest.mark.parametrize(
    ("wind", "message"),
    [
        ({"speed_mps": 3.0}, r"wind: missing key\(s\) \['from_deg'\]"),
        ({"speed_mps": 3.0, "from_deg": 10.0, "gust": 1}, r"wind: unknown key\(s\) \['gust'\]"),
        ({"speed_mps": -3.0, "from_deg": 10.0}, r"ShearWind.speed_mps=-3.0 must be a finite speed >= 0"),
        ({"speed_mps": 3.0, "from_deg": 400.0}, r"from_deg=400.0 must be a direction the wind comes from"),
        ("strong", r"wind='strong' must be None, a wind field"),
    ],
)
def test_bad_winds_are_named(wind: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        gym.make("UAVTerrain-v0", wind=wind)


def _durations(env: gym.Env, seed: int, n: int = 30) -> list[float]:
    env.reset(seed=seed)
    out = []
    for _ in range(n):
        _, _, term, trunc, info = env.step(np.zeros(2, dtype=np.float32) if env.action_space.shape else 4)
        out.append(info["leg"]["duration_s"])
        if term or trunc:
            break
    return out


@pytest.mark.parametrize("env_id", IDS)
def test_a_copied_env_meets_the_same_turbulence_and_gusts(env_id: str) -> None:
    """The env takes its weather draws in blocks, written into its state through views; a pickled or deep-copied
    env mid-episode goes on with the same draws (its own views), and a reset without a seed goes on with the
    block (a reset with the same seed gives the same legs again)."""
    import copy
    import pickle

    weather = {"wind": {"speed_mps": 6.0, "from_deg": 0.0}, "turbulence": "severe", "gusts": {"rate_per_min": 6.0}}
    env = gym.make(env_id, scenario="jacksboro", **weather).unwrapped
    act = np.zeros(2, dtype=np.float32) if env_id == "UAVTerrain-v0" else 4
    first = _durations(env, seed=3, n=3)
    copies = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    legs = [[e.step(act)[4]["leg"]["duration_s"] for _ in range(5)] for e in (env, *copies)]
    assert legs[0] == legs[1] == legs[2] and len(set(legs[0])) == 5
    assert _durations(env, seed=3, n=3) == first


@pytest.mark.parametrize("env_id", IDS)
def test_turbulence_is_seeded_and_makes_the_legs_vary(env_id: str) -> None:
    kw = {"scenario": "jacksboro", "wind": {"speed_mps": 6.0, "from_deg": 0.0}}
    calm = _durations(gym.make(env_id, **kw), seed=5)
    rough = gym.make(env_id, turbulence="severe", **kw)
    a, b, c = _durations(rough, seed=5), _durations(rough, seed=5), _durations(rough, seed=6)
    assert a == b and a != c  # same seed, same gusts
    assert len(a) > 5 and np.std(np.diff(a)) > 5 * np.std(np.diff(calm))  # the gusts shake the ground speed
    vec = (UAVTerrainVectorEnv if env_id == "UAVTerrain-v0" else UAVTerrainDiscreteVectorEnv)(
        num_envs=3, turbulence="moderate", **kw
    )
    vec.reset(seed=1)
    act = np.zeros((3, 2)) if env_id == "UAVTerrain-v0" else np.full(3, 4)
    first = [vec.step(act)[4]["leg"]["duration_s"].copy() for _ in range(5)]
    vec.reset(seed=1)
    again = [vec.step(act)[4]["leg"]["duration_s"].copy() for _ in range(5)]
    np.testing.assert_array_equal(np.array(first), np.array(again))
    with pytest.raises(ValueError, match=r"turbulence='gale' must be one of \['light', 'moderate', 'severe'\]"):
        gym.make(env_id, turbulence="gale")


def test_the_wind_patch_samples_the_forecast_around_the_uav() -> None:
    kw = {"scenario": "jacksboro", "wind_sensor": True, "wind_patch": 3, "coarse_stride": 5.0}
    env = gym.make("UAVTerrain-v0", wind={"speed_mps": 10.0, "from_deg": 30.0}, **kw)
    obs, _ = env.reset(seed=0)
    sensor, patch = obs[-21:-18], obs[-18:].reshape(3, 3, 2)
    np.testing.assert_allclose(patch[1, 1], sensor[:2], rtol=1e-5)  # the centre sample is the UAV's own wind
    s = env.unwrapped.scenario
    x, y, z = s.start
    psi = env.unwrapped._state.fst[0, 3]
    d = 5.0 * s.limits.step_m  # one row ahead: coarse_stride legs
    ahead = np.array([[x + d * np.cos(psi), y + d * np.sin(psi), z]])
    w = s.forecast_wind(ahead)[0] / s.limits.speed_mps
    want = [w[0] * np.cos(psi) + w[1] * np.sin(psi), w[1] * np.cos(psi) - w[0] * np.sin(psi)]
    np.testing.assert_allclose(patch[2, 1], want, rtol=1e-5, atol=1e-6)
    calm = gym.make("UAVTerrain-v0", **kw)
    assert np.all(calm.reset(seed=0)[0][-18:] == 0.0)
    with pytest.raises(ValueError, match=r"wind_patch=4 must be 0 \(none\) or an odd integer >= 3"):
        gym.make("UAVTerrain-v0", wind_patch=4)


@pytest.mark.parametrize("env_id", IDS)
def test_the_wind_column_samples_the_forecast_above_and_below_the_uav(env_id: str) -> None:
    env = gym.make(env_id, scenario=_windy(10.0, 30.0), wind_column=True, turbulence="severe")
    obs, _ = env.reset(seed=0)
    column = obs[-8:].reshape(4, 2)
    s = env.unwrapped.scenario
    x, y, z = env.unwrapped._state.fst[0, :3]
    psi = env.unwrapped._state.fst[0, 3]
    lim = s.limits
    up, down = lim.step_m * np.sin(lim.max_climb), lim.step_m * np.sin(lim.max_dive)
    at = np.array([[x, y, z + 3 * up], [x, y, z + up], [x, y, z - down], [x, y, z - 3 * down]])
    w = s.forecast_wind(at) / lim.speed_mps
    want = np.column_stack(
        [w[:, 0] * np.cos(psi) + w[:, 1] * np.sin(psi), w[:, 1] * np.cos(psi) - w[:, 0] * np.sin(psi)]
    )
    np.testing.assert_allclose(column, want, rtol=1e-5, atol=1e-6)
    assert column[0, 0] != column[3, 0]  # the shear: the rows differ
    calm = gym.make(env_id, scenario="jacksboro", wind_column=True)
    assert np.all(calm.reset(seed=0)[0][-8:] == 0.0)
    with pytest.raises(ValueError, match=r"wind_column=1 must be True or False"):
        gym.make(env_id, wind_column=1)


@pytest.mark.parametrize("env_id", IDS)
def test_discrete_gusts_are_seeded_and_met(env_id: str) -> None:
    kw = {"scenario": "jacksboro", "gusts": {"rate_per_min": 6.0, "amplitude_mps": (4.0, 8.0)}}
    env = gym.make(env_id, **kw)
    a, b, c = _durations(env, seed=3), _durations(env, seed=3), _durations(env, seed=4)
    assert a == b and a != c  # same seed, same gusts
    still = _durations(gym.make(env_id, scenario="jacksboro"), seed=3)
    n = min(len(a), len(still))
    assert any(x != pytest.approx(y, rel=1e-9) for x, y in zip(a[:n], still[:n], strict=True))  # some leg met one
    none = _durations(gym.make(env_id, scenario="jacksboro", gusts={"rate_per_min": 0.0}), seed=3)
    assert none == still  # no gust arrives: the still-air flight
    vec = (UAVTerrainVectorEnv if env_id == "UAVTerrain-v0" else UAVTerrainDiscreteVectorEnv)(num_envs=2, **kw)
    act = np.zeros((2, 2)) if env_id == "UAVTerrain-v0" else np.full(2, 4)
    runs = []
    for _ in range(2):
        vec.reset(seed=9)
        runs.append(np.array([vec.step(act)[4]["leg"]["duration_s"] for _ in range(8)]))
    np.testing.assert_array_equal(runs[0], runs[1])


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"gusts": {"rate": 1.0}}, r"gusts: unknown key\(s\) \['rate'\]; valid keys: \['rate_per_min'"),
        ({"gusts": "strong"}, r"gusts='strong' must be None, a DiscreteGusts or a mapping of its fields"),
        ({"gusts": {"rate_per_min": -1.0}}, r"DiscreteGusts.rate_per_min=-1.0 must be a finite number >= 0"),
        ({"gust_box_m": 0.0}, r"gust_box_m=0.0 must be a finite number of metres > 0"),
    ],
)
def test_bad_gusts_are_named(kw: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        gym.make("UAVTerrain-v0", **kw)
