"""The run key ``learning_rate_final``: a linear decay of the learning rate over the run, checked, trained with,
saved, loaded back without unpickling (and without a warning), and resumed with the same decay."""

from __future__ import annotations

import warnings

import pytest
import yaml

from agents.loader import load_sb3
from agents.training.build import build_model, build_vec_env
from agents.training.config import TrainConfig
from agents.training.run import train

HYPER = {"n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1, "learning_rate": 1e-3}


def config(timesteps: int = 256, **hyper: float) -> TrainConfig:
    return TrainConfig(
        algo="ppo",
        env_id="UAVTerrain-v0",
        timesteps=timesteps,
        env_kwargs={"scenario": "eaco-simple", "max_steps": 40},
        eval_freq=0,
        eval_scenarios=1,
        checkpoint_freq=128,
        hyperparams={**HYPER, **hyper},
    )


@pytest.mark.parametrize("bad", [-1e-4, 2e-3, "0.0", True])
def test_a_final_rate_outside_zero_to_the_rate_is_refused_naming_both(bad):
    with pytest.raises(ValueError, match=r"learning_rate_final=.* must be a number in \[0, learning_rate=0.001\]"):
        config(learning_rate_final=bad)


def test_the_final_rate_is_checked_against_the_yaml_rate_when_only_it_is_given():
    cfg = TrainConfig(algo="ppo", env_id="UAVTerrain-v0", timesteps=8, hyperparams={"learning_rate_final": 1e-4})
    assert cfg.resolved()["learning_rate"] == pytest.approx(3e-4)  # agents/configs/ppo.yaml
    with pytest.raises(ValueError, match=r"learning_rate=0.0003\]"):
        TrainConfig(algo="ppo", env_id="UAVTerrain-v0", timesteps=8, hyperparams={"learning_rate_final": 4e-4})


def test_the_model_decays_linearly_from_the_rate_to_the_final_one():
    cfg = config(learning_rate_final=1e-4)
    model = build_model(cfg, build_vec_env(cfg))
    assert model.lr_schedule(1.0) == pytest.approx(1e-3)  # SB3's progress remaining: 1 at the first step
    assert model.lr_schedule(0.5) == pytest.approx(5.5e-4)
    assert model.lr_schedule(0.0) == pytest.approx(1e-4)
    plain = config()
    assert build_model(plain, build_vec_env(plain)).lr_schedule(0.0) == pytest.approx(1e-3)


def test_trained_saved_loaded_and_resumed_with_its_decay(tmp_path):
    final = train(config(learning_rate_final=1e-4), tmp_path)
    saved = yaml.safe_load((tmp_path / "config.yaml").read_text())
    hyper = saved["resolved_hyperparams"]
    assert hyper["learning_rate_final"] == 1e-4
    venv = build_vec_env(config(learning_rate_final=1e-4))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a rebuilt schedule, not the "not a constant" warning
        model = load_sb3("ppo", final, hyper, venv.observation_space, venv.action_space)
    assert model.lr_schedule(1.0) == pytest.approx(1e-3) and model.lr_schedule(0.0) == pytest.approx(1e-4)
    # SB3 sets the rate after each rollout from the progress: the last update ran at the final rate (a constant
    # schedule would have left 1e-3)
    assert model.policy.optimizer.param_groups[0]["lr"] == pytest.approx(1e-4)
    # a resume to 512 steps decays over the extended run and ends at the final rate again
    resumed = train(config(timesteps=512, learning_rate_final=1e-4), tmp_path, resume=True)
    again = load_sb3("ppo", resumed, hyper, venv.observation_space, venv.action_space)
    assert again.num_timesteps == 512
    assert again.policy.optimizer.param_groups[0]["lr"] == pytest.approx(1e-4)
