"""The ``shield_mode`` features (``policy_kwargs`` ``features_extractor_class: shield_mode``): one first-layer block
per shield mode. The features are ``[x (1 - s), x s, s]``; a run widened from a source without the sensor flies both
ways as the source; a loss on plain rows never reaches the shielded block; the safe loader rebuilds the extractor
from the config by name; settings that cannot work are refused naming them."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

from agents.loader import load_model
from agents.mode_features import ShieldModeFeatures
from agents.training.anchor import mean_action
from agents.training.build import build_model, build_vec_env
from agents.training.init_from import initialise_from
from agents.training.outputs import export_run
from agents.training.run import train
from tests.agents.training.test_shield_share import FIXED, config

SENSED = {**FIXED, "shield_sensor": True}
MODES = {"shield_share": 0.5, "policy_kwargs": {"net_arch": [32, 32], "features_extractor_class": "shield_mode"}}


@pytest.fixture(scope="module")
def source(tmp_path_factory) -> str:
    """A small trained model without the shield sensor (net_arch [32, 32]), exported as a model directory."""
    root = tmp_path_factory.mktemp("mode-source")
    cfg = config({**FIXED, "shield_legs": 0}, seed=4, hyperparams={"policy_kwargs": {"net_arch": [32, 32]}})
    train(cfg, root / "run")
    export_run(root / "run", root / "model", "final")
    return str(root / "model")


def test_the_features_split_the_observation_by_the_sensor() -> None:
    f = ShieldModeFeatures(gym.spaces.Box(-1, 1, (4,)))
    assert f.features_dim == 7
    obs = torch.tensor([[1.0, 2.0, 3.0, 0.0], [4.0, 5.0, 6.0, 1.0]])
    np.testing.assert_array_equal(f(obs).numpy(), [[1, 2, 3, 0, 0, 0, 0], [0, 0, 0, 4, 5, 6, 1]])
    assert list(f.parameters()) == []
    with pytest.raises(ValueError, match=r"needs a flat Box observation with the shield sensor as its last slot"):
        ShieldModeFeatures(gym.spaces.Box(-1, 1, (1,)))
    with pytest.raises(ValueError, match=r"shield_mode"):
        ShieldModeFeatures(gym.spaces.Discrete(3))


def _obs(cfg) -> np.ndarray:
    venv = build_vec_env(cfg)
    rng = np.random.default_rng(1)
    out = [venv.reset()]
    for _ in range(10):
        venv.step_async(rng.uniform(-1, 1, (venv.num_envs, *venv.action_space.shape)).astype(np.float32))
        out.append(venv.step_wait()[0])
    return np.concatenate(out)


def test_a_widened_run_flies_both_ways_as_its_source(source) -> None:
    cfg = config(SENSED, init_from=source, hyperparams=MODES)
    model = build_model(cfg, build_vec_env(cfg))
    initialise_from(model, "ppo", source, env_kwargs=SENSED)
    obs = _obs(cfg)
    assert set(obs[:, -1]) == {0.0, 1.0}  # plain and shielded rows
    src, _ = load_model(Path(source))
    with torch.no_grad():
        mine = mean_action(model.policy, torch.as_tensor(obs)).numpy()
        theirs = mean_action(src.policy, torch.as_tensor(obs[:, :-1])).numpy()
        v_mine = model.policy.predict_values(torch.as_tensor(obs)).numpy()
        v_theirs = src.policy.predict_values(torch.as_tensor(obs[:, :-1])).numpy()
    np.testing.assert_allclose(mine, theirs, atol=1e-5)
    np.testing.assert_allclose(v_mine, v_theirs, atol=1e-4)


def test_a_loss_on_plain_rows_never_reaches_the_shielded_block(source) -> None:
    cfg = config(SENSED, init_from=source, hyperparams=MODES)
    model = build_model(cfg, build_vec_env(cfg))
    obs = _obs(cfg)
    n = obs.shape[1] - 1  # the observation without the sensor
    plain = torch.as_tensor(obs[obs[:, -1] == 0.0])
    mean_action(model.policy, plain).pow(2).sum().backward()
    grad = model.policy.mlp_extractor.policy_net[0].weight.grad
    assert grad.shape[1] == 2 * n + 1
    assert grad[:, :n].abs().sum() > 0
    assert torch.all(grad[:, n:] == 0)


def test_a_run_with_the_features_is_saved_and_loaded_safely(source, tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("UAV_POOL_CACHE", str(tmp_path / "cache"))
    cfg = config(SENSED, init_from=source, hyperparams=MODES | {"shield_anchor": 1.0})
    final = train(cfg, tmp_path / "run")
    loaded, _ = load_model(final.parent)
    assert isinstance(loaded.policy.features_extractor, ShieldModeFeatures)
    obs = _obs(cfg)
    again = train(cfg, tmp_path / "again")  # deterministic
    a, _ = loaded.predict(obs, deterministic=True)
    b, _ = load_model(again.parent)[0].predict(obs, deterministic=True)
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    ("env_kwargs", "hyper", "message"),
    [
        (FIXED, MODES, r"features_extractor_class='shield_mode' splits .* needs --env-kwarg shield_sensor=True"),
        (
            SENSED,
            {"policy_kwargs": {"net_arch": [32], "features_extractor_class": "wide"}},
            r"features_extractor_class='wide' is not one of \['shield_mode'\]",
        ),
    ],
)
def test_settings_that_cannot_work_are_refused_naming_them(env_kwargs, hyper, message) -> None:
    with pytest.raises(ValueError, match=message):
        config(env_kwargs, hyperparams=hyper)
