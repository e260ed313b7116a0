"""Replanning under turbulence on a forecast that is right (the ``drift-wind`` suite's weather): the wind-error
estimate of ``PlannerPolicy(replan_wind_mps=...)`` must not read the zero-mean turbulence and gusts of nearly
straight legs as a steady error of 10-30 m/s (it did: a wind replan every WIND_LEGS legs, on a forecast corrected by
noise, most of them finding no path and keeping the stale plan, so isaa-replan flew into drifted cells)."""

import gymnasium as gym
import numpy as np

import uav_env  # noqa: F401
from agents.benchmark.suites import suite
from agents.reference import PlannerPolicy, _Tracker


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
        policy.reset(env)
        for _ in range(40):
            _, _, term, trunc, _ = env.step(policy.predict(None)[0])
            if term or trunc:
                break
        replans += policy.replans
        env.close()
    assert len(estimates) >= 20
    assert np.median(estimates) < 2.0  # m/s: the forecast is the mean wind; the estimate sees the noise's mean only
    assert replans <= 0.2 * len(estimates)
