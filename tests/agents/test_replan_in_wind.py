"""Replanning from the wind met (``PlannerPolicy(replan_wind_mps=...)``): the legs flown estimate a steady error of
the wind planned on, and the new plan flies the forecast corrected by it; on a forecast that is right, turbulence and
gusts on nearly straight legs are not read as an error (they were, until the estimate's ridge grew with the legs'
noise: estimates of 10-30 m/s, a wind replan every WIND_LEGS legs on drift-wind, most finding no path and keeping the
stale plan, so isaa-replan flew into drifted cells)."""

import gymnasium as gym
import numpy as np
import pytest

import uav_env  # noqa: F401
from agents.benchmark.suites import suite
from agents.reference import WIND_LEGS, PlannerPolicy, _Tracker
from uav_env.world.wind import wind_fields, wind_vector


def _fly(env, policy: PlannerPolicy, steps: int) -> None:
    """Up to ``steps`` steps of ``policy`` in ``env``, reset with the policy bound to it."""
    policy.reset(env)
    for _ in range(steps):
        _, _, term, trunc, _ = env.step(policy.predict(None)[0])
        if term or trunc:
            break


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
    _fly(env, policy, 20)
    assert policy.replans == 0


def test_turbulence_on_a_right_forecast_is_not_read_as_a_wind_error(monkeypatch):
    estimates: list[float] = []
    estimate = _Tracker.wind_error_estimate

    def recorded(self: _Tracker) -> np.ndarray | None:
        b = estimate(self)
        if b is not None:
            estimates.append(float(np.hypot(*b)))
        return b

    monkeypatch.setattr(_Tracker, "wind_error_estimate", recorded)
    replans = 0
    for k, entry in enumerate(suite("drift-wind", n=3)):
        env = gym.make("UAVTerrain-v0", scenario=entry.scenario, turbulence="moderate", gusts={"rate_per_min": 2.0})
        env.reset(seed=k)
        policy = PlannerPolicy("isaa", replan_wind_mps=2.0)
        _fly(env, policy, 40)
        replans += policy.replans
        env.close()
    assert len(estimates) >= 20
    assert np.median(estimates) < 2.0  # m/s: the forecast is the mean wind; the estimate sees the noise's mean only
    assert replans <= 0.2 * len(estimates)


def test_replan_wind_mps_is_validated():
    with pytest.raises(ValueError, match="replan_wind_mps=0"):
        PlannerPolicy("isaa", replan_wind_mps=0)
