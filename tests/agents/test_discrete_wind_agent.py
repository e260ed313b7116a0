"""The shipped discrete agent trained in wind (``maskable-ppo-isaa-wind``) flies a wind-suite window as the benchmark
flies it: with its training options restored, ISAA's field in the forecast wind as its sensor and masks, to the
goal, and the same episode twice."""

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


def test_the_wind_trained_discrete_agent_flies_a_windy_window_to_the_goal_and_repeats_it() -> None:
    agent = load_agent("maskable-ppo-isaa-wind")
    kw = agent.env_kwargs
    assert agent.env_id == "UAVTerrainDiscrete-v0"
    assert kw["field_sensor"] == "isaa-field" and kw["dead_end_masks"] is True and kw["wind_sensor"] is True
    assert agent.config["env_kwargs"]["generator"]["wind"]["speed_mps"] == [5.0, 15.0]
    [spec] = [
        s for s in with_env_options(model_specs(MODELS_DIR), weather_options("moderate", 2.0)) if s.name == agent.name
    ]
    entry = suite("wind", n=1)[0]
    first, _ = run_episode_job(EpisodeJob(spec, entry, 0, 1.0))
    again, _ = run_episode_job(EpisodeJob(spec, entry, 0, 1.0))
    assert first.success, first.collision
    assert first.duration_s == pytest.approx(again.duration_s, rel=1e-12) and first.steps == again.steps
    assert first.planning_s > 0.05  # the field in the forecast wind, computed for the timed run
