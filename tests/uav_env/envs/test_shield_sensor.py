"""The shield sensor (``shield_sensor=True``): one last observation slot that reads 1 where the env's safety shield
checks the actions and 0 where it does not, at every step of the single and the vector env; the rest of the
observation is the one without the option."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import uav_env  # noqa: F401  (registers the envs)
from uav_env.envs.vector import UAVTerrainVectorEnv

ENV = {"scenario": "eaco-simple", "max_steps": 30}


@pytest.mark.parametrize("legs", [0, 3])
def test_the_slot_says_whether_the_shield_is_on(legs: int) -> None:
    env = gym.make("UAVTerrain-v0", shield_sensor=True, shield_legs=legs, **ENV)
    bare = gym.make("UAVTerrain-v0", shield_legs=legs, **ENV)
    space = env.observation_space
    assert space.shape[0] == bare.observation_space.shape[0] + 1
    assert (space.low[-1], space.high[-1]) == (0.0, 1.0)
    obs, _ = env.reset(seed=2)
    ref, _ = bare.reset(seed=2)
    rng = np.random.default_rng(0)
    for _ in range(25):
        assert obs[-1] == float(legs > 0)
        np.testing.assert_array_equal(obs[:-1], ref)  # the other slots are the observation without the option
        a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        obs, _, term, trunc, _ = env.step(a)
        ref, *_ = bare.step(a)
        if term or trunc:
            break


def test_the_vector_env_and_the_discrete_env() -> None:
    for legs in (0, 3):
        v = UAVTerrainVectorEnv(
            num_envs=3,
            max_episode_steps=30,
            autoreset_mode=AutoresetMode.SAME_STEP,
            shield_sensor=True,
            shield_legs=legs,
            scenario="eaco-simple",
        )
        obs, _ = v.reset(seed=1)
        for _ in range(5):
            assert (obs[:, -1] == float(legs > 0)).all()
            obs, *_ = v.step(np.zeros((3, 2), dtype=np.float32))
    d = gym.make("UAVTerrainDiscrete-v0", shield_sensor=True, **ENV)
    obs, _ = d.reset(seed=0)
    assert obs[-1] == 0.0  # no shield in the discrete env


def test_a_non_bool_is_refused_naming_it() -> None:
    with pytest.raises(ValueError, match=r"shield_sensor=1 .*True or False"):
        gym.make("UAVTerrain-v0", shield_sensor=1, **ENV)
