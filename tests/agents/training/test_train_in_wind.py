"""Training in wind: a pool that draws wind, turbulence of a severity drawn per episode, discrete gusts, the wind
sensor and the flight-time objective, from ``uav-train``'s flags; recorded in ``config.yaml``, restored by
``load_agent(...).make_env()``, validated in the same weather, and the same seed trains the same weights."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from agents.loader import algorithms, load_agent
from agents.training.cli import main as uav_train
from agents.training.config import TrainConfig
from agents.training.run import train
from agents.training.validation import validation_entries

WINDY = {
    "max_steps": 40,
    "generator": {"size_m": (4000.0, 4000.0), "wind": {"speed_mps": (0.0, 15.0)}, "objective": "time"},
    "turbulence": ("light", "moderate", "severe"),
    "gusts": {"rate_per_min": 2.0, "amplitude_mps": (2.0, 6.0)},
    "wind_sensor": True,
}
HYPER = {"n_envs": 4, "n_steps": 32, "batch_size": 64, "n_epochs": 2, "pool_size": 3, "pool_refresh": 1}


def windy(seed: int = 0, **kw: object) -> TrainConfig:
    return TrainConfig(
        algo="ppo",
        env_id="UAVTerrain-v0",
        timesteps=256,
        seed=seed,
        env_kwargs=WINDY,
        shaping="bestcost-field",
        eval_freq=128,
        eval_scenarios=2,
        checkpoint_freq=10**6,
        hyperparams=HYPER,
        **kw,  # type: ignore[arg-type]
    )


def _params(model) -> np.ndarray:
    return np.concatenate([p.detach().numpy().ravel() for p in model.policy.parameters()])


@pytest.fixture(autouse=True)
def _pool_cache(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("UAV_POOL_CACHE", str(tmp_path / "pools"))


def test_a_short_run_in_wind_gives_the_same_weights_twice(tmp_path) -> None:
    a = algorithms()["ppo"].load(train(windy(), tmp_path / "a"))
    b = algorithms()["ppo"].load(train(windy(), tmp_path / "b"))
    c = algorithms()["ppo"].load(train(windy(seed=1), tmp_path / "c"))
    np.testing.assert_array_equal(_params(a), _params(b))
    assert not np.array_equal(_params(a), _params(c))
    curve_a = (tmp_path / "a" / "learning_curve.csv").read_text().splitlines()[1:]
    curve_b = (tmp_path / "b" / "learning_curve.csv").read_text().splitlines()[1:]
    assert [r.split(",")[2:] for r in curve_a] == [r.split(",")[2:] for r in curve_b]  # same validation returns


def test_the_run_records_and_the_agent_restores_its_weather(tmp_path) -> None:
    out = tmp_path / "run"
    flags = "--algo ppo --env UAVTerrain-v0 --timesteps 128 --no-progress --eval-freq 0 --eval-scenarios 1"
    weather = "--wind 0-15 --turbulence light,moderate,severe --objective time --env-kwarg wind_sensor=True"
    kwargs = ["gusts={'rate_per_min':2.0}", "generator={'size_m':(4000,4000)}", "max_steps=30"]
    rc = uav_train(
        [*flags.split(), *weather.split(), "--out", str(out)]
        + [f"--env-kwarg={kw}" for kw in kwargs]
        + [f"--hyper={k}={v}" for k, v in HYPER.items()]
    )
    assert rc == 0
    saved = yaml.safe_load((out / "config.yaml").read_text())["config"]["env_kwargs"]
    assert saved["generator"] == {"size_m": [4000, 4000], "wind": {"speed_mps": [0.0, 15.0]}, "objective": "time"}
    assert saved["turbulence"] == ["light", "moderate", "severe"] and saved["wind_sensor"] is True
    agent = load_agent(out)
    env = agent.make_env()
    cfg = env.unwrapped.config
    assert cfg.generator == {"wind": {"speed_mps": [0.0, 15.0]}, "objective": "time"}  # the weather, not the window
    assert list(cfg.turbulence) == ["light", "moderate", "severe"] and cfg.gusts == {"rate_per_min": 2.0}
    obs, _ = env.reset(seed=0)
    assert env.unwrapped.scenario.objective.kind == "time" and env.unwrapped.scenario.wind_fields
    env.step(agent.predict(obs))


def test_validation_flies_in_the_runs_weather() -> None:
    entries = validation_entries(windy())
    assert len(entries) == 2
    for e in entries:
        assert e.scenario.wind_fields and e.scenario.objective.kind == "time"
    again = validation_entries(windy())
    w = [e.scenario.forecast_wind(np.array([e.scenario.start]))[0] for e in entries]
    np.testing.assert_array_equal(w, [e.scenario.forecast_wind(np.array([e.scenario.start]))[0] for e in again])
    still = validation_entries(windy().__class__(algo="ppo", env_id="UAVTerrain-v0", timesteps=10, eval_scenarios=2))
    assert not any(e.scenario.wind_fields for e in still) and all(e.scenario.objective.kind == "isaa" for e in still)


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--wind", "fast"], r"--wind 'fast' must be LOW-HIGH m/s"),
        (["--objective", "quick"], r"GeneratorConfig.objective='quick' must be one of \['isaa', 'time'"),
        (["--turbulence", "gale"], r"turbulence='gale' must be one of"),
        (["--wind", "0-15", "--env-kwarg", "generator={'wind': {}}"], r"--wind and --env-kwarg generator"),
    ],
)
def test_bad_weather_flags_are_named(tmp_path, capsys, flags: list[str], message: str) -> None:
    args = ["--algo", "ppo", "--env", "UAVTerrain-v0", "--timesteps", "64", "--out", str(tmp_path / "r"), *flags]
    assert uav_train(args) == 2
    assert pytest.importorskip("re").search(message, capsys.readouterr().err)


def test_a_fixed_wind_option_over_the_pool_is_refused() -> None:
    fixed = {"wind": {"speed_mps": 8.0, "from_deg": 90.0}}
    with pytest.raises(ValueError, match=r"env_kwargs wind=\{'speed_mps': 8.0, 'from_deg': 90.0\}: the native layout"):
        TrainConfig(algo="ppo", env_id="UAVTerrain-v0", timesteps=10, env_kwargs=fixed)
    TrainConfig(algo="ppo", env_id="UAVTerrain-v0", timesteps=10, env_kwargs=fixed, vec="dummy")
