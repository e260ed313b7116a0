"""The shield anchor (run key ``shield_anchor``): the anchor step pulls the policy's actions on the shielded
observations toward the start policy's (and only on those rows), a run with it keeps its shielded actions nearer
its source than the same run without it, is deterministic, resumes exactly, logs the distance in its curve, is
refused when its source changed under it, and every setting that cannot work is refused naming it."""

from __future__ import annotations

import csv
import json
import shutil

import numpy as np
import pytest
import torch

from agents.loader import load_model
from agents.training.anchor import anchor_step, mean_action, shielded_observations, start_policy
from agents.training.build import build_model, build_vec_env
from agents.training.outputs import export_run
from agents.training.run import train
from tests.agents.training.test_run_guards import _weights
from tests.agents.training.test_shield_share import FIXED, POOLED, config

SENSED = {**FIXED, "shield_sensor": True}
POOLED_SENSED = {**POOLED, "shield_sensor": True}
MIX = {"shield_share": 0.5}


@pytest.fixture(scope="module")
def source(tmp_path_factory) -> str:
    """A small trained model without the shield sensor, exported as a model directory (every shield-mix run here
    starts from it, widened by the sensor's slot)."""
    root = tmp_path_factory.mktemp("anchor-source")
    train(config({**FIXED, "shield_legs": 0}, seed=11), root / "run")
    export_run(root / "run", root / "model", "final")
    return str(root / "model")


def _obs(venv, steps: int = 12) -> np.ndarray:
    """Observations of ``steps`` random-action steps of ``venv``, shape (steps * n_envs, n_obs)."""
    rng = np.random.default_rng(3)
    out = [venv.reset()]
    for _ in range(steps - 1):
        venv.step_async(rng.uniform(-1, 1, (venv.num_envs, *venv.action_space.shape)).astype(np.float32))
        out.append(venv.step_wait()[0])
    return np.concatenate(out)


def _distance(model, teacher, obs: np.ndarray) -> float:
    t = torch.as_tensor(obs, dtype=torch.float32)
    with torch.no_grad():
        return float(((mean_action(model.policy, t) - mean_action(teacher, t)) ** 2).mean())


def test_shielded_rows_are_those_whose_last_slot_is_one() -> None:
    obs = np.zeros((3, 4, 5), dtype=np.float32)
    obs[:, 2:, -1] = 1.0
    obs[..., 0] = np.arange(12).reshape(3, 4)
    rows = shielded_observations(obs)
    assert rows.shape == (6, 5)
    np.testing.assert_array_equal(rows[:, 0], [2, 3, 6, 7, 10, 11])


def test_the_anchor_step_pulls_the_shielded_actions_to_the_start_policy(source, tmp_path) -> None:
    cfg = config(SENSED, init_from=source, hyperparams=MIX | {"shield_anchor": 1.0})
    venv = build_vec_env(cfg)
    model = build_model(cfg, venv)  # a fresh policy: far from the source's actions
    teacher = start_policy(model, "ppo", source, SENSED, tmp_path)
    obs = shielded_observations(_obs(venv))
    assert len(obs) > 0 and np.all(obs[:, -1] == 1.0)
    src, _ = load_model(source)
    with torch.no_grad():  # the start policy flies as the source does (the sensor's slot has a zero weight)
        np.testing.assert_allclose(
            mean_action(teacher, torch.as_tensor(obs)).numpy(),
            mean_action(src.policy, torch.as_tensor(obs[:, :-1])).numpy(),
            atol=1e-6,
        )
    before, after = anchor_step(model.policy, teacher, obs, weight=1.0, epochs=20, batch_size=16)
    assert before == pytest.approx(_distance(build_model(cfg, venv), teacher, obs), rel=1e-6)
    assert after < 0.5 * before
    assert after == pytest.approx(_distance(model, teacher, obs), rel=1e-6)
    # the start policy is frozen, and an empty set of rows changes nothing
    assert not any(p.requires_grad for p in teacher.parameters())
    state = [p.detach().clone() for p in model.policy.parameters()]
    assert all(np.isnan(anchor_step(model.policy, teacher, obs[:0], 1.0, 3, 16)))
    assert all(torch.equal(a, b) for a, b in zip(state, model.policy.parameters(), strict=True))


def test_an_anchored_run_stays_nearer_its_start_and_logs_the_distance(source, tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("UAV_POOL_CACHE", str(tmp_path / "cache"))
    common = {"timesteps": 512, "init_from": source, "eval_freq": 256, "seed": 2}
    hyper = MIX | {"learning_rate": 3e-3}
    free = train(config(SENSED, hyperparams=hyper, **common), tmp_path / "free")
    held = train(config(SENSED, hyperparams=hyper | {"shield_anchor": 10.0}, **common), tmp_path / "held")
    cfg = config(SENSED, hyperparams=hyper | {"shield_anchor": 10.0}, **common)
    venv = build_vec_env(cfg)
    teacher = start_policy(build_model(cfg, venv), "ppo", source, SENSED, tmp_path / "held")
    obs = shielded_observations(_obs(venv, 40))
    far = _distance(load_model(free.parent)[0], teacher, obs)
    near = _distance(load_model(held.parent)[0], teacher, obs)
    assert near < 0.5 * far
    with open(tmp_path / "held" / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["timesteps"]) for r in rows] == [0.0, 256.0, 512.0]
    assert rows[0]["anchor_mse"] == "" and all(float(r["anchor_mse"]) >= 0.0 for r in rows[1:])
    with open(tmp_path / "free" / "learning_curve.csv") as f:
        assert "anchor_mse" not in next(csv.reader(f))


def test_an_anchored_run_is_deterministic_and_resumes_exactly(source, tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("UAV_POOL_CACHE", str(tmp_path / "cache"))
    hyper = MIX | {"shield_anchor": 2.0, "pool_size": 3, "pool_refresh": 1}

    def cfg(steps: int):
        return config(POOLED_SENSED, timesteps=steps, shaping="bestcost-field", hyperparams=hyper, init_from=source)

    whole = train(cfg(256), tmp_path / "whole")  # two rollouts of 4 x 32 steps
    np.testing.assert_array_equal(_weights(whole), _weights(train(cfg(256), tmp_path / "again")))
    train(cfg(128), tmp_path / "ext")
    ext = train(cfg(256), tmp_path / "ext", resume=True)
    np.testing.assert_array_equal(_weights(ext), _weights(whole))
    unanchored = config(
        POOLED_SENSED,
        timesteps=256,
        shaping="bestcost-field",
        hyperparams=hyper | {"shield_anchor": None},
        init_from=source,
    )
    assert not np.array_equal(_weights(train(unanchored, tmp_path / "free")), _weights(whole))


def test_a_resume_whose_source_changed_is_refused(source, tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("UAV_POOL_CACHE", str(tmp_path / "cache"))
    moved = tmp_path / "source"
    shutil.copytree(source, moved)
    cfg = config(SENSED, timesteps=128, hyperparams=MIX | {"shield_anchor": 1.0}, init_from=str(moved))
    train(cfg, tmp_path / "run")
    started = json.loads((tmp_path / "run" / "init_from.json").read_text())["model_sha256"]
    (moved / "model.zip").write_bytes((moved / "model.zip").read_bytes() + b"\0")  # another model now
    longer = config(SENSED, timesteps=256, hyperparams=MIX | {"shield_anchor": 1.0}, init_from=str(moved))
    with pytest.raises(ValueError, match=rf"shield_anchor: init_from=.* the run started from {started}; restore"):
        train(longer, tmp_path / "run", resume=True)


@pytest.mark.parametrize(
    ("env_kwargs", "kw", "message"),
    [
        (SENSED, {"hyperparams": MIX | {"shield_anchor": 0.0}}, r"shield_anchor=0.0 \(the anchor's weight\) must be"),
        (SENSED, {"hyperparams": MIX | {"shield_anchor": float("nan")}}, r"shield_anchor=nan .* finite number > 0"),
        (SENSED, {"hyperparams": MIX | {"shield_anchor": True}}, r"shield_anchor=True .* finite number > 0"),
        (SENSED, {"hyperparams": {"shield_anchor": 1.0}}, r"it needs --hyper shield_share=F, --init-from SOURCE$"),
        (FIXED, {"hyperparams": MIX | {"shield_anchor": 1.0}, "init_from": "x"}, r"needs --env-kwarg shield_sensor"),
    ],
)
def test_settings_that_cannot_work_are_refused_naming_them(env_kwargs, kw, message) -> None:
    with pytest.raises(ValueError, match=message):
        config(env_kwargs, **kw)
