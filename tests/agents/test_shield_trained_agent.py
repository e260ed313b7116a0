"""The shipped continuous agent trained with the safety shield on (``ppo-wind-col-shielded``): ``load_agent``
restores its shield, the benchmark flies it plain and shielded, and on a wind-suite window where the plain policy
hits the terrain the shielded one reaches the goal, the same episode twice."""

from __future__ import annotations

import pytest

from agents.benchmark.compare import (
    MODELS_DIR,
    EpisodeJob,
    model_specs,
    run_episode_job,
    weather_options,
    with_env_options,
)
from agents.benchmark.suites import suite
from agents.loader import load_agent


def test_the_shield_trained_agent_flies_with_its_shield_and_needs_it() -> None:
    agent = load_agent("ppo-wind-col-shielded")
    assert agent.env_id == "UAVTerrain-v0"
    assert agent.config["env_kwargs"]["shield_legs"] == 3 and agent.config["init_from"] == "ppo-wind-col-strong"
    env = agent.make_env()
    assert env.unwrapped.config.shield_legs == 3  # flown as trained: shielded
    env.close()
    specs = with_env_options(model_specs(MODELS_DIR, shield_legs=3), weather_options("moderate", 2.0))
    plain, shielded = (next(s for s in specs if s.name == name) for name in (agent.name, f"{agent.name}+shield"))
    assert "shield_legs" not in plain.env_kwargs and shielded.env_kwargs["shield_legs"] == 3
    entry = suite("wind", n=2)[1]
    bare, _ = run_episode_job(EpisodeJob(plain, entry, 1, 1.0))
    first, _ = run_episode_job(EpisodeJob(shielded, entry, 1, 1.0))
    again, _ = run_episode_job(EpisodeJob(shielded, entry, 1, 1.0))
    assert not bare.success and bare.collision == "terrain"
    assert first.success, first.collision
    assert first.duration_s == pytest.approx(again.duration_s, rel=1e-12) and first.steps == again.steps
