"""Fine-tuning (``init_from``): a run starts from another model's policy weights, read with the safe loader; a
source of another algorithm, spaces or network, a missing one, and one combined with cloning are refused naming
them, before anything is trained."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.loader import load_model
from agents.training.build import build_model, build_vec_env
from agents.training.config import TrainConfig
from agents.training.init_from import initialise_from
from agents.training.outputs import export_run
from agents.training.run import train

HYPER = {"n_envs": 2, "n_steps": 64, "batch_size": 64, "n_epochs": 1}
ENV = {"scenario": "eaco-simple", "max_steps": 40}


def config(env_id: str = "UAVTerrain-v0", env_kwargs: dict | None = None, **kw) -> TrainConfig:
    hyper = {**HYPER, **kw.pop("hyperparams", {})}
    return TrainConfig(
        algo=kw.pop("algo", "ppo"),
        env_id=env_id,
        timesteps=kw.pop("timesteps", 128),
        seed=kw.pop("seed", 0),
        env_kwargs=env_kwargs or ENV,
        eval_freq=0,
        eval_scenarios=1,
        checkpoint_freq=128,
        hyperparams=hyper,
        **kw,
    )


def _params(model) -> np.ndarray:
    return np.concatenate([p.detach().numpy().ravel() for p in model.policy.parameters()])


@pytest.fixture(scope="module")
def source(tmp_path_factory) -> str:
    """A small trained continuous model, exported as a model directory."""
    root = tmp_path_factory.mktemp("source")
    train(config(seed=7), root / "run")
    export_run(root / "run", root / "model", "final")
    return str(root / "model")


def test_the_run_starts_from_the_source_weights(source, tmp_path):
    src, _ = load_model(source)
    cfg = config(init_from=source)
    model = build_model(cfg, build_vec_env(cfg))
    assert not np.allclose(_params(model), _params(src))  # a fresh policy first
    initialise_from(model, "ppo", source)
    np.testing.assert_array_equal(_params(model), _params(src))
    # trained on at a vanishing rate, the weights stay the source's; at the YAML's rate they move from there
    still = train(config(init_from=source, hyperparams={"learning_rate": 1e-12}), tmp_path / "still")
    np.testing.assert_allclose(_params(load_model_zip(still)), _params(src), atol=1e-6)
    moved = load_model_zip(train(config(init_from=source), tmp_path / "moved"))
    assert 0 < np.abs(_params(moved) - _params(src)).max() < 1.0


def load_model_zip(path):
    from agents.loader import algorithms

    return algorithms()["ppo"].load(path, device="cpu")


def test_the_fine_tuned_run_records_its_source_and_is_deterministic(source, tmp_path):
    a = load_model_zip(train(config(init_from=source), tmp_path / "a"))
    b = load_model_zip(train(config(init_from=source), tmp_path / "b"))
    np.testing.assert_array_equal(_params(a), _params(b))
    saved = yaml.safe_load((tmp_path / "a" / "config.yaml").read_text())
    assert saved["config"]["init_from"] == source
    started = json.loads((tmp_path / "a" / "init_from.json").read_text())
    digest = hashlib.sha256((Path(source) / "model.zip").read_bytes()).hexdigest()[:16]
    assert started == {"init_from": source, "model_sha256": f"sha256:{digest}"}


def test_cloning_and_init_from_together_are_refused():
    with pytest.raises(ValueError, match=r"init_from='x' with bc='isaa': cloning would overwrite"):
        config(init_from="x", bc="isaa")
    with pytest.raises(ValueError, match=r"init_from='' must be a shipped agent's name or a model directory"):
        config(init_from="")


def test_a_missing_source_is_refused_before_the_run_is_built(tmp_path):
    with pytest.raises(ValueError, match="no such model directory"):
        train(config(init_from=str(tmp_path / "nowhere")), tmp_path / "run")
    assert not (tmp_path / "run" / "config.yaml").exists()


def test_a_source_of_other_spaces_or_network_or_algorithm_is_refused_naming_it(source, tmp_path):
    other_obs = config(env_kwargs={**ENV, "last_action": True}, init_from=source)
    with pytest.raises(
        ValueError,
        match=r"its observation space is Box of shape \(251,\), the run's is Box of shape \(253,\) \(the env options",
    ):
        initialise_from(build_model(other_obs, build_vec_env(other_obs)), "ppo", source)
    with pytest.raises(ValueError, match=r"trained with algo='ppo', the run is 'sac'"):
        initialise_from(None, "sac", source)  # type: ignore[arg-type]
    wide = config(hyperparams={"policy_kwargs": {"net_arch": [32]}}, init_from=source)
    with pytest.raises(ValueError, match=r"its policy network does not fit the run's"):
        initialise_from(build_model(wide, build_vec_env(wide)), "ppo", source)
    discrete = config("UAVTerrainDiscrete-v0", init_from=source)
    with pytest.raises(ValueError, match=r"its observation space|its action space"):
        initialise_from(build_model(discrete, build_vec_env(discrete)), "ppo", source)


def test_a_source_without_the_shield_sensor_is_widened_and_flies_as_before(source):
    sensed = {**ENV, "shield_sensor": True, "shield_legs": 3}
    cfg = config(env_kwargs=sensed, init_from=source)
    model = build_model(cfg, build_vec_env(cfg))
    initialise_from(model, "ppo", source, env_kwargs=sensed)
    src, _ = load_model(source)
    rng = np.random.default_rng(3)
    obs = rng.uniform(-1, 1, (16, src.observation_space.shape[0])).astype(np.float32)
    for flag in (0.0, 1.0):  # a zero weight on the new slot: the same actions and values whatever it reads
        wide = np.concatenate([obs, np.full((16, 1), flag, np.float32)], axis=1)
        a_new, a_src = model.predict(wide, deterministic=True)[0], src.predict(obs, deterministic=True)[0]
        np.testing.assert_allclose(a_new, a_src, rtol=1e-5, atol=1e-7)  # float sums of 252 and 251 terms
        v_new = model.policy.predict_values(model.policy.obs_to_tensor(wide)[0]).detach().numpy()
        v_src = src.policy.predict_values(src.policy.obs_to_tensor(obs)[0]).detach().numpy()
        np.testing.assert_allclose(v_new, v_src, rtol=1e-5, atol=1e-7)
    # the sensor together with another new option is not a widening: the observation spaces are compared
    both = {**sensed, "last_action": True}
    other = config(env_kwargs=both, init_from=source)
    with pytest.raises(ValueError, match=r"its observation space is Box of shape \(251,\), the run's is Box of shape"):
        initialise_from(build_model(other, build_vec_env(other)), "ppo", source, env_kwargs=both)
