"""load_agent in wind: an agent trained in still air flies in a windy env, with a warning saying what it was trained
on; an observation option the model was never trained with is an error naming it; the training pool's weather
(its generator's wind draw and objective) is restored by ``make_env()``."""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import pytest
import yaml

from agents.loader import load_agent


def test_a_still_air_agent_flies_in_wind_with_a_warning() -> None:
    agent = load_agent("ppo-continuous")
    with pytest.warns(UserWarning, match=r"trained in still, calm air; it flies here in wind=.*turbulence='moderate'"):
        env = agent.make_env(scenario="jacksboro", wind={"speed_mps": 8.0, "from_deg": 200.0}, turbulence="moderate")
    obs, _ = env.reset(seed=0)
    done, steps = False, 0
    while not done:
        obs, _, te, tr, _ = env.step(agent.predict(obs, env))
        done, steps = te or tr, steps + 1
    assert steps > 1
    with pytest.warns(UserWarning, match=r"it flies here in a drawn wind \{'speed_mps': \[0, 15\]\}"):
        agent.make_env(generator={"wind": {"speed_mps": (0, 15)}})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        agent.make_env(scenario="jacksboro")  # the same (still) air: no warning


def test_an_observation_option_it_was_never_trained_with_is_named() -> None:
    agent = load_agent("ppo-continuous")
    with pytest.raises(
        ValueError,
        match=r"trained with \{'wind_sensor': False\}; make_env got \{'wind_sensor': True\}: it was never trained "
        r"with the observation option\(s\) \['wind_sensor'\]",
    ):
        agent.make_env(wind_sensor=True)
    with pytest.raises(ValueError, match=r"\['wind_patch'\]"):
        agent.make_env(wind_patch=3)
    agent.make_env(wind_sensor=False, scenario="jacksboro")  # its own (default) value is fine


def test_the_training_weather_is_restored(tmp_path: Path) -> None:
    d = tmp_path / "agent"
    shutil.copytree(Path(load_agent("ppo-continuous").path), d)
    record = yaml.safe_load((d / "config.yaml").read_text())
    gen = {"size_m": [6000, 6000], "wind": {"speed_mps": [0.0, 15.0]}, "objective": "time"}
    record["config"]["env_kwargs"].update(generator=gen, turbulence=["light", "severe"], gusts={"rate_per_min": 1.0})
    (d / "config.yaml").write_text(yaml.safe_dump(record))
    agent = load_agent(d)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = agent.make_env()
    cfg = env.unwrapped.config
    assert cfg.generator == {"wind": {"speed_mps": [0.0, 15.0]}, "objective": "time"}
    assert list(cfg.turbulence) == ["light", "severe"] and cfg.gusts == {"rate_per_min": 1.0}
    env.reset(seed=1)
    assert env.unwrapped.scenario.objective.kind == "time" and env.unwrapped.scenario.wind_fields
    mine = agent.make_env(generator={"size_m": (5000, 5000)}).unwrapped.config.generator  # the caller's window
    assert mine == {"wind": {"speed_mps": [0.0, 15.0]}, "objective": "time", "size_m": (5000, 5000)}
    with pytest.warns(UserWarning, match=r"was trained in a drawn wind .*; it flies here in still, calm air"):
        agent.make_env(generator={"wind": None}, turbulence=None, gusts=None)
