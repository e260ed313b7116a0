"""The observation's slot table (uav_env.envs.slots): the size, the Box, the kernels' cfg layout and the docs tables
all come from it and equal what the envs produce, and with every option on the observations, rewards and offsets
equal those of the hand-written layout it replaced (pinned from the commit before it)."""

from __future__ import annotations

import dataclasses
import itertools
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import agents  # noqa: F401  (registers the planner fields)
import uav_env  # noqa: F401
from agents.shaping import potential_arrays
from uav_env.envs import _env_kernels as K
from uav_env.envs import slots
from uav_env.envs.env import EnvConfig
from uav_env.envs.observation import EgocentricObservation
from uav_env.envs.reward import RewardConfig
from uav_env.envs.vector import UAVTerrainDiscreteVectorEnv, UAVTerrainVectorEnv
from uav_env.world.presets import load_scenario

ROOT = Path(__file__).resolve().parents[3]

# The cfg indices before the table (numba's cache bakes them into compiled kernels: they never move).
OLD_INDICES = {
    "C_BONUS": 0,
    "C_PENALTY": 1,
    "C_ALT": 2,
    "C_DIST": 3,
    "C_K": 4,
    "C_GAMMA": 5,
    "C_CK": 6,
    "C_CSTRIDE": 7,
    "C_LAST": 8,
    "C_SHAPE": 9,
    "C_SENSOR": 10,
    "C_SHIELD": 11,
    "C_MOVES": 12,
    "C_DEAD": 13,
}
ENV_KWARGS = [  # the public env kwargs, in order (the error for an unknown one lists them so)
    "scenario",
    "dem",
    "generator",
    "patch_size",
    "alt_scale_m",
    "dist_scale_m",
    "coarse_size",
    "coarse_stride",
    "last_action",
    "field_sensor",
    "move_sensor",
    "wind_sensor",
    "wind_patch",
    "wind_column",
    "climb_sensor",
    "shield_sensor",
    "dead_end_masks",
    "shield_legs",
    "goal_bonus",
    "crash_penalty",
    "max_steps",
    "render_size",
    "render_3d",
    "wind",
    "turbulence",
    "gusts",
    "gust_box_m",
]


def _hand_written_layout(k: int, c: int, last: bool, sensor: bool, moves: bool):
    """The layout as it was written by hand before the table: (size, low, high, {group: first slot})."""
    kk, cc = k * k, c * c
    na = 2 if last else 0
    ns = (2 if sensor else 0) + (9 if moves else 0)
    size = 9 + 2 * kk + cc + na + ns
    low = np.concatenate(
        [
            [-10, -10, -1, -1, -1, 0, -1, -1, -1],
            np.full(kk, -10.0),
            np.zeros(kk),
            np.full(cc, -10.0),
            -np.ones(na),
            np.full(ns, -2.0),
        ]
    )
    high = np.concatenate(
        [
            [10, 10, 1, 1, 1, 10, 1, 1, 1],
            np.full(kk, 10.0),
            np.ones(kk),
            np.full(cc, 10.0),
            np.ones(na),
            np.full(ns, 2.0),
        ]
    )
    end = 9 + 2 * kk
    at = {"C_COARSE": end if c else 0}
    end += cc
    at["C_LAST"] = end if last else 0
    end += na
    at["C_SENSOR"] = end if sensor else 0
    end += 2 if sensor else 0
    at["C_MOVES"] = end if moves else 0
    at["C_OPTIONS"] = size - (9 + 2 * kk)
    return size, low.astype(np.float32), high.astype(np.float32), at


COMBOS = list(itertools.product((1, 3, 11), (0, 3, 5), (False, True), (False, True), (False, True)))


@pytest.mark.parametrize(("k", "c", "last", "sensor", "moves"), COMBOS)
def test_size_bounds_and_offsets_equal_the_hand_written_layout(k, c, last, sensor, moves) -> None:
    obs = EgocentricObservation(patch_size=k, coarse_size=c, last_action=last, field_sensor=sensor, move_sensor=moves)
    size, low, high, at = _hand_written_layout(k, c, last, sensor, moves)
    space = obs.space()
    assert obs.size == size == space.shape[0] and space.dtype == np.float32
    np.testing.assert_array_equal(space.low, low)
    np.testing.assert_array_equal(space.high, high)
    cfg = obs.cfg(100.0, 50.0, 0.9, True)
    for name, want in at.items():
        assert cfg[slots.CFG_INDEX[name]] == want, name
    assert (cfg[K.C_K], cfg[K.C_CK], cfg[K.C_ALT], cfg[K.C_DIST], cfg[K.C_CSTRIDE]) == (k, c, 1000.0, 10_000.0, 4.0)
    assert (cfg[K.C_BONUS], cfg[K.C_PENALTY], cfg[K.C_GAMMA], cfg[K.C_SHAPE]) == (100.0, 50.0, 0.9, 1.0)
    assert cfg[K.C_SHIELD] == cfg[K.C_DEAD] == 0.0


def test_cfg_indices_are_the_old_ones_and_module_level_ints() -> None:
    for name, i in OLD_INDICES.items():
        assert getattr(K, name) == i and type(getattr(K, name)) is int, name
    assert slots.CFG_LAYOUT[: len(OLD_INDICES)] == tuple(OLD_INDICES)  # new entries are appended
    assert {n: getattr(K, n) for n in slots.CFG_LAYOUT} == slots.CFG_INDEX
    assert K.N_CFG == len(slots.CFG_LAYOUT) and K.N_OWN == 9


def test_the_option_fields_come_from_the_rows_and_the_env_kwargs_are_unchanged() -> None:
    names = [o.name for o in slots.OPTIONS]
    assert [f.name for f in dataclasses.fields(EgocentricObservation)] == names
    assert [f.name for f in dataclasses.fields(EnvConfig)] == ENV_KWARGS
    defaults = {f.name: f.default for f in dataclasses.fields(EnvConfig)}
    assert defaults["field_sensor"] is None and defaults["patch_size"] == 11 and defaults["goal_bonus"] == 100.0
    with pytest.raises(ValueError, match=r"unknown env option\(s\) \['patch'\]; valid options: \['scenario', 'dem'"):
        gym.make("UAVTerrain-v0", patch=3)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"patch_size": 4}, r"patch_size=4 must be an odd integer >= 1"),
        ({"coarse_size": 2}, r"coarse_size=2 must be 0 \(none\) or an odd integer >= 3"),
        ({"coarse_stride": 0}, r"coarse_stride=0 must be a positive number of legs"),
        ({"last_action": 1}, r"last_action=1 must be True or False"),
        ({"alt_scale_m": -1.0}, r"alt_scale_m=-1.0 must be a positive finite length in metres"),
        ({"field_sensor": "nope"}, r"field_sensor='nope' is not a registered potential"),
        ({"move_sensor": True}, r"move_sensor=True needs a field_sensor \(the potential whose change it reads\)"),
        ({"goal_bonus": -1.0}, r"goal_bonus=-1.0 must be a finite number >= 0"),
        ({"crash_penalty": float("nan")}, r"crash_penalty=nan must be a finite number >= 0"),
    ],
)
def test_bad_options_are_named(kwargs, message) -> None:
    with pytest.raises(ValueError, match=message):
        gym.make("UAVTerrainDiscrete-v0", scenario="jacksboro", **kwargs)


def test_the_reward_terms_are_their_own_config() -> None:
    config = EnvConfig(goal_bonus=5.0, crash_penalty=7.0)
    assert config.reward() == RewardConfig(5.0, 7.0, 1.0, False)
    assert config.reward(0.9, True) == RewardConfig(goal_bonus=5.0, crash_penalty=7.0, shaping_gamma=0.9, shaping=True)
    cfg = np.zeros(K.N_CFG)
    config.reward(0.9, True).write_cfg(cfg)
    assert (cfg[K.C_BONUS], cfg[K.C_PENALTY], cfg[K.C_GAMMA], cfg[K.C_SHAPE]) == (5.0, 7.0, 0.9, 1.0)
    assert not {f.name for f in dataclasses.fields(RewardConfig)} & {o.name for o in slots.OPTIONS}
    with pytest.raises(ValueError, match=r"shaping_gamma=0 must lie in \(0, 1\]"):
        RewardConfig(shaping_gamma=0)
    with pytest.raises(ValueError, match=r"shaping_gamma=1.5 must lie in \(0, 1\]"):
        UAVTerrainVectorEnv(num_envs=1, scenario="jacksboro", shaping_gamma=1.5)


@pytest.fixture(scope="module")
def jacksboro():
    return load_scenario("jacksboro")  # one Scenario: its sensor potential is computed once


ENV_COMBOS = [
    (env_id, c, last, sensor, moves)
    for env_id in ("UAVTerrain-v0", "UAVTerrainDiscrete-v0")
    for c, last, sensor, moves in itertools.product((0, 3), (False, True), (False, True), (False, True))
    if not (moves and (not sensor or env_id == "UAVTerrain-v0"))
]


@pytest.mark.parametrize(("env_id", "c", "last", "sensor", "moves"), ENV_COMBOS)
def test_the_env_produces_the_tables_size_and_bounds(jacksboro, env_id, c, last, sensor, moves) -> None:
    kw = {"coarse_size": c, "last_action": last, "move_sensor": moves, "patch_size": 5, "max_steps": 20}
    if sensor:
        kw["field_sensor"] = "bestcost-field"
    env = gym.make(env_id, scenario=jacksboro, **kw)
    obs_type = env.unwrapped.obs_type
    size, low, high, at = _hand_written_layout(5, c, last, sensor, moves)
    assert env.observation_space == gym.spaces.Box(low, high, dtype=np.float32) and obs_type.size == size
    obs, _ = env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(6):
        assert obs.shape == (size,) and env.observation_space.contains(obs)
        action = env.action_space.sample()
        obs, _, term, trunc, _ = env.step(action)
        if last and not (term or trunc):  # the last-action slots sit where the table puts them
            want = [action // 3 - 1, action % 3 - 1] if env_id == "UAVTerrainDiscrete-v0" else action
            np.testing.assert_array_equal(obs[at["C_LAST"] : at["C_LAST"] + 2], np.asarray(want, np.float32))
        if term or trunc:
            obs, _ = env.reset()


# Digests of the observations and rewards with every option on (coarse patch, last action, field sensor and, in the
# discrete env, move sensor; the vector envs with in-kernel shaping and other reward terms), recorded on the commit
# before the slot table: (weighted sum of the observations, with weights drawn per slot so that a moved slot changes
# it; sum of their absolute values; sum of the rewards). The tolerance allows for the last bits a numba recompile
# on another CPU may change; on the machine that recorded them the arrays are equal bit for bit.
PINNED = {
    "single:UAVTerrain-v0:fluid-paper": (-523.7540747200236, 40609.791026416235, -460.0),
    "single:UAVTerrain-v0:jacksboro": (-122.10884713783422, 2372.663124277653, -162.3272018019243),
    "single:UAVTerrainDiscrete-v0:fluid-paper": (399.945026584203, 39328.16128509387, -579.2060269972674),
    "single:UAVTerrainDiscrete-v0:jacksboro": (-125.86515331249306, 2518.9674400626272, -277.2255516931958),
    "vector:UAVTerrainDiscreteVectorEnv": (-391.8124687459888, 8338.050902295938, 4397.181173615317),
    "vector:UAVTerrainVectorEnv": (-292.68949582698986, 5787.376119165861, 2887.177729771305),
}
OPTS = {"coarse_size": 5, "coarse_stride": 3.0, "last_action": True, "field_sensor": "bestcost-field"}
STEPS = 60


def _digest(obs: list, rewards: list) -> tuple[float, float, float]:
    o = np.asarray(obs, dtype=np.float64)
    w = np.random.default_rng(12345).standard_normal(o.shape[-1])
    return float((o * w).sum()), float(np.abs(o).sum()), float(np.asarray(rewards, dtype=np.float64).sum())


def _single(env_id: str, scenario: str) -> tuple[float, float, float]:
    extra = {"move_sensor": True} if env_id == "UAVTerrainDiscrete-v0" else {}
    env = gym.make(env_id, scenario=scenario, **OPTS, **extra)
    env.action_space.seed(0)
    obs, _ = env.reset(seed=0)
    obs_l, rew_l = [obs], []
    base = env.unwrapped
    rng = np.random.default_rng(1)
    for i in range(STEPS):
        action = int(rng.choice(np.flatnonzero(base.action_masks()))) if base.discrete and i % 2 else None
        obs, r, term, trunc, _ = env.step(env.action_space.sample() if action is None else action)
        obs_l.append(obs)
        rew_l.append(r)
        if term or trunc:
            obs, _ = env.reset()
            obs_l.append(obs)
    return _digest(obs_l, rew_l)


def _vector(cls: type) -> tuple[float, float, float]:
    extra = {"move_sensor": True} if cls.discrete else {}
    venv = cls(
        num_envs=3,
        scenario="jacksboro",
        shaping_gamma=0.97,
        potential=lambda s: potential_arrays(s, "bestcost-field"),
        goal_bonus=50.0,
        crash_penalty=7.5,
        **OPTS,
        **extra,
    )
    venv.action_space.seed(0)
    obs, _ = venv.reset(seed=0)
    obs_l, rew_l = [obs], []
    for _ in range(STEPS):
        obs, r, _, _, _ = venv.step(venv.action_space.sample())
        obs_l.append(obs)
        rew_l.append(r)
    return _digest(obs_l, rew_l)


@pytest.mark.parametrize("key", sorted(PINNED))
def test_observations_with_every_option_equal_the_hand_written_layouts(key) -> None:
    kind, name, *rest = key.split(":")
    if kind == "single":
        got = _single(name, rest[0])
    else:
        got = _vector(
            {"UAVTerrainVectorEnv": UAVTerrainVectorEnv, "UAVTerrainDiscreteVectorEnv": UAVTerrainDiscreteVectorEnv}[
                name
            ]
        )
    np.testing.assert_allclose(got, PINNED[key], rtol=1e-7, atol=1e-3)


def test_the_docs_tables_are_the_generated_ones() -> None:
    sys.path.insert(0, str(ROOT / "docs" / "hooks"))
    try:
        import pages
    finally:
        sys.path.pop(0)
    text = (ROOT / "docs" / "envs.md").read_text(encoding="utf-8")
    assert pages.SLOTS_START in text and pages._with_slots(text) == text, "run: python docs/hooks/pages.py"
    for o in slots.OPTIONS:
        assert f"| `{o.name}` |" in text
