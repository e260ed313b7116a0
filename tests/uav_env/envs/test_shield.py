"""The continuous env's safety shield (EnvConfig.shield_legs): it keeps safe actions, replaces unsafe ones by a safe
neighbour, and a policy that always dives never hits the terrain with it (and does without)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import uav_env  # noqa: F401

DIVE = np.array([0.0, -1.0])


def _fly(shield_legs: int, action_of, steps: int = 200, seed: int = 3):
    env = gym.make("UAVTerrain-v0", scenario="jacksboro", shield_legs=shield_legs)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    states, codes = [], []
    for _ in range(steps):
        _, _, term, trunc, info = env.step(action_of(rng))
        states.append(env.unwrapped._state.fst[0, :5].copy())
        codes.append(info["collision"])
        if term or trunc:
            break
    env.close()
    return np.array(states), codes


def test_always_diving_crashes_without_the_shield_and_not_with_it() -> None:
    _, codes = _fly(0, lambda rng: DIVE)
    assert codes[-1] == "terrain" and len(codes) < 30
    states, codes = _fly(3, lambda rng: DIVE, steps=120)
    assert all(c in ("", None) for c in codes), codes
    dz = np.diff(states[:, 2])
    assert len(codes) == 120 and dz[0] < -30.0  # the dive is flown while it is safe, then replaced
    assert (dz > -30.0).sum() > 60


def test_safe_actions_are_kept() -> None:
    """Climbing gently with random turns over Jacksboro is safe: the shielded flight equals the unshielded one."""

    def gentle(rng: np.random.Generator) -> np.ndarray:
        return np.array([rng.uniform(-0.3, 0.3), 0.05])

    a, _ = _fly(0, gentle, steps=40)
    b, _ = _fly(3, gentle, steps=40)
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("bad", [-1, 21, 2.5, True])
def test_bad_shield_legs_are_named(bad) -> None:
    with pytest.raises(ValueError, match=r"shield_legs=.* must be an integer in \[0, 20\]"):
        gym.make("UAVTerrain-v0", scenario="jacksboro", shield_legs=bad)


def test_the_shield_flies_the_gust_met_now() -> None:
    """In a headwind, the leg straight ahead is safe in the forecast; with a gust already blowing against it (what
    the wind sensor reads) it cannot be flown, so the shield replaces it by a safe neighbour; no gust: kept."""
    from uav_env import load_scenario
    from uav_env.envs import _shield_kernel as sk
    from uav_env.envs.world_table import WorldTable, world_of
    from uav_env.world.wind import wind_fields

    scn = load_scenario("jacksboro")
    d = scn.goal - scn.start
    psi = float(np.arctan2(d[1], d[0]))
    from_deg = float(np.degrees(np.pi / 2 - psi)) % 360.0  # the wind blows from the goal: a headwind
    scn = scn.replace(
        fields=wind_fields({"speed_mps": 8.0, "from_deg": from_deg, "profile": "uniform", "slope": False})
    )
    table = WorldTable([world_of(scn, False)])
    fpar, ipar, heights, objs, _ = table.args()
    x, y, z = scn.start
    ahead = (0.0, 0.0)
    gust = 15.2 * np.array([-np.cos(psi), -np.sin(psi), 0.0])  # 8 + 15.2 m/s against 25 m/s: 1.8 m/s over ground
    legs = 3
    assert sk._safe(fpar, ipar, heights, objs, 0, x, y, z, psi, 0.0, *ahead, legs, 0.0, 0.0, 0.0)
    assert not sk._safe(fpar, ipar, heights, objs, 0, x, y, z, psi, 0.0, *ahead, legs, *gust)
    assert sk.shield_action(fpar, ipar, heights, objs, 0, x, y, z, psi, 0.0, *ahead, legs, 0.0, 0.0, 0.0) == ahead
    b0, b1 = sk.shield_action(fpar, ipar, heights, objs, 0, x, y, z, psi, 0.0, *ahead, legs, *gust)
    assert (b0, b1) != ahead  # a turn of 45 deg out of the gust flies at 2.4 m/s over ground
    assert sk._safe(fpar, ipar, heights, objs, 0, x, y, z, psi, 0.0, b0, b1, legs, *gust)
