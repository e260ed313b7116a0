"""Replanning from the wind met (``PlannerPolicy(replan_wind_mps=...)``): the legs flown estimate a steady error of
the wind planned on, and the new plan flies the forecast corrected by it."""

import gymnasium as gym
import numpy as np
import pytest

import uav_env  # noqa: F401
from agents.benchmark.suites import suite
from agents.reference import WIND_LEGS, PlannerPolicy
from uav_env.world.wind import wind_fields, wind_vector


def _still(scn):
    return scn.replace(fields=tuple(f for f in scn.fields if not hasattr(f, "velocity")))


def test_a_forecast_that_misses_the_wind_is_estimated_and_corrected():
    scn = suite("quick", n=1)[0].scenario
    scn = scn.replace(fields=(*scn.fields, *wind_fields({"speed_mps": 7.0, "from_deg": 300.0, "profile": "uniform"})))
    env = gym.make("UAVTerrain-v0", scenario=scn)
    env.reset(seed=0)
    policy = PlannerPolicy("isaa", replan_wind_mps=2.0)
    policy.reset(env)
    tracker = policy._trackers[0]
    tracker.planned_on = _still(scn)  # as if the plan had been made on a forecast of still air
    truth = wind_vector(7.0, 300.0)[:2]
    for step in range(WIND_LEGS + 3):
        assert policy.replans == 0 or step > WIND_LEGS
        env.step(policy.predict(None)[0])
    assert policy.replans == 1  # once: the corrected plan then agrees with the wind met
    new = policy._trackers[0]
    assert new.wind_error is not None
    # along-track legs show the along-track part exactly; the ridge shrinks what a straight flight cannot see
    along = new.wind_error @ truth / np.linalg.norm(truth)
    assert along == pytest.approx(np.linalg.norm(truth), rel=0.35)
    assert len(new.planned_on.wind_fields) == len(scn.wind_fields) + 1


def test_the_forecast_itself_never_triggers_a_replan():
    scn = suite("wind", n=1)[0].scenario
    env = gym.make("UAVTerrain-v0", scenario=scn)
    env.reset(seed=0)
    policy = PlannerPolicy("isaa", replan_wind_mps=0.5)
    policy.reset(env)
    for _ in range(20):
        _, _, term, trunc, _ = env.step(policy.predict(None)[0])
        if term or trunc:
            break
    assert policy.replans == 0


def test_replan_wind_mps_is_validated():
    with pytest.raises(ValueError, match="replan_wind_mps=0"):
        PlannerPolicy("isaa", replan_wind_mps=0)
