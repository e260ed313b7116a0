"""Training with the shield on in part of the envs (run key ``shield_share``): the mix steps exactly as its two
halves would alone (plain first, then shielded, seeds ``seed + i`` across both), the halves draw from one pool,
a run trains, is deterministic and resumes exactly, and every setting that cannot work is refused naming it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents.training.build import build_pool, build_vec_env
from agents.training.config import TrainConfig
from agents.training.mixed_vec import ShieldMixVecEnv
from agents.training.run import train
from agents.training.sb3_vec import NativeVecEnv
from tests.agents.training.test_run_guards import _weights

HYPER = {"n_envs": 4, "n_steps": 32, "batch_size": 64, "n_epochs": 1}
FIXED = {"scenario": "eaco-simple", "max_steps": 30, "shield_legs": 3}
POOLED = {"max_steps": 25, "shield_legs": 3, "generator": {"size_m": (4000.0, 4000.0)}}


def config(env_kwargs: dict, **kw) -> TrainConfig:
    return TrainConfig(
        algo="ppo",
        env_id=kw.pop("env_id", "UAVTerrain-v0"),
        timesteps=kw.pop("timesteps", 256),
        seed=kw.pop("seed", 5),
        env_kwargs=env_kwargs,
        shaping=kw.pop("shaping", None),
        eval_freq=kw.pop("eval_freq", 0),
        eval_scenarios=kw.pop("eval_scenarios", 1),
        checkpoint_freq=128,
        hyperparams={**HYPER, **kw.pop("hyperparams", {})},
        **kw,
    )


def _roll(venv, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    venv.reset()
    obs, rew, done = [], [], []
    for a in actions:
        venv.step_async(a)
        o, r, d, _ = venv.step_wait()
        obs.append(o)
        rew.append(r)
        done.append(d)
    return np.array(obs), np.array(rew), np.array(done)


def test_the_mix_steps_as_its_two_halves_would_alone() -> None:
    mix = build_vec_env(config(FIXED, hyperparams={"shield_share": 0.25}))
    assert isinstance(mix, ShieldMixVecEnv) and mix.num_envs == 4
    plain, shielded = mix.parts
    assert (plain.num_envs, shielded.num_envs) == (3, 1)
    assert (plain.venv.config.shield_legs, shielded.venv.config.shield_legs) == (0, 3)
    actions = np.random.default_rng(0).uniform(-1, 1, (60, 4, *mix.action_space.shape)).astype(np.float32)
    obs, rew, done = _roll(mix, actions)
    alone_plain = build_vec_env(config({**FIXED, "shield_legs": 0}, hyperparams={"n_envs": 3}))
    alone_shielded = build_vec_env(config(FIXED, seed=5 + 3, hyperparams={"n_envs": 1}))
    assert isinstance(alone_plain, NativeVecEnv) and isinstance(alone_shielded, NativeVecEnv)
    o0, r0, d0 = _roll(alone_plain, actions[:, :3])
    o1, r1, d1 = _roll(alone_shielded, actions[:, 3:])
    np.testing.assert_array_equal(obs, np.concatenate([o0, o1], axis=1))
    np.testing.assert_array_equal(rew, np.concatenate([r0, r1], axis=1))
    np.testing.assert_array_equal(done, np.concatenate([d0, d1], axis=1))
    assert done.any()  # episodes ended (and were reset) inside the roll
    # the shield changes what the same actions do: the shielded half alone without it flies otherwise
    unshielded = build_vec_env(config({**FIXED, "shield_legs": 0}, seed=5 + 3, hyperparams={"n_envs": 1}))
    assert not np.array_equal(_roll(unshielded, actions[:, 3:])[0], o1)
    assert mix.action_masks().shape == (4, 9) and len(mix.env_method("action_masks", indices=[1, 3])) == 2


def test_both_halves_fly_the_one_pool(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("UAV_POOL_CACHE", str(tmp_path / "cache"))
    cfg = config(POOLED, hyperparams={"shield_share": 0.5, "pool_size": 3, "pool_refresh": 1})
    pool = build_pool(cfg)
    mix = build_vec_env(cfg, pool)
    assert all(p.venv.pool is pool.world_pool for p in mix.parts)


def test_a_mixed_run_is_deterministic_and_resumes_exactly(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("UAV_POOL_CACHE", str(tmp_path / "cache"))
    hyper = {"shield_share": 0.5, "pool_size": 3, "pool_refresh": 1}
    # two rollouts of 4 x 32 steps, the resume after the first
    whole = train(config(POOLED, timesteps=256, shaping="bestcost-field", hyperparams=hyper), tmp_path / "whole")
    again = train(config(POOLED, timesteps=256, shaping="bestcost-field", hyperparams=hyper), tmp_path / "again")
    np.testing.assert_array_equal(_weights(whole), _weights(again))
    train(config(POOLED, timesteps=128, shaping="bestcost-field", hyperparams=hyper), tmp_path / "ext")
    assert json.loads((tmp_path / "ext" / "state.json").read_text())["run_state"]
    ext = train(
        config(POOLED, timesteps=256, shaping="bestcost-field", hyperparams=hyper), tmp_path / "ext", resume=True
    )
    np.testing.assert_array_equal(_weights(ext), _weights(whole))
    # the share is what was trained with: all envs shielded, the same seed gives other weights
    alls = train(
        config(POOLED, timesteps=256, shaping="bestcost-field", hyperparams=hyper | {"shield_share": None}),
        tmp_path / "all",
    )
    assert not np.array_equal(_weights(alls), _weights(whole))


@pytest.mark.parametrize(
    ("env_kwargs", "kw", "message"),
    [
        (FIXED, {"hyperparams": {"shield_share": 1.0}}, r"shield_share=1.0 \(the share of envs with the shield\) must"),
        (FIXED, {"hyperparams": {"shield_share": True}}, r"shield_share=True .* must be in \(0, 1\)"),
        ({**FIXED, "shield_legs": 0}, {"hyperparams": {"shield_share": 0.5}}, r"shield_legs >= 1 \(got 0\)"),
        (FIXED, {"hyperparams": {"shield_share": 0.5}, "vec": "dummy"}, r"native layout \(got vec='dummy'\)"),
        (FIXED, {"hyperparams": {"shield_share": 0.1}}, r"n_envs=4 gives 0 shielded envs; it must leave at least one"),
        (FIXED, {"hyperparams": {"shield_share": 0.9}}, r"n_envs=4 gives 4 shielded envs"),
    ],
)
def test_settings_that_cannot_work_are_refused_naming_them(env_kwargs, kw, message) -> None:
    with pytest.raises(ValueError, match=message):
        config(env_kwargs, **kw)


def test_the_discrete_env_is_refused() -> None:
    env = {"scenario": "eaco-simple", "max_steps": 30}
    with pytest.raises(ValueError, match=r"needs the continuous env \(UAVTerrain-v0, got 'UAVTerrainDiscrete-v0'\)"):
        TrainConfig(
            algo="ppo",
            env_id="UAVTerrainDiscrete-v0",
            timesteps=64,
            env_kwargs=env,
            hyperparams={**HYPER, "shield_share": 0.5},
        )


def test_a_checkpoint_of_one_layout_is_not_restored_into_the_other() -> None:
    mix = build_vec_env(config(FIXED, hyperparams={"shield_share": 0.5}))
    single = build_vec_env(config({**FIXED, "shield_legs": 0}))
    single.reset()
    with pytest.raises(ValueError, match=r"not a shield mix.s"):
        mix.set_state(single.get_state())


def test_a_mixed_run_validates_both_ways_it_flies(tmp_path, monkeypatch) -> None:
    import csv

    from agents.training.validation import evaluate_batch, validation_entries

    monkeypatch.setenv("UAV_POOL_CACHE", str(tmp_path / "cache"))
    hyper = {"shield_share": 0.5, "pool_size": 3, "pool_refresh": 1}
    # with the shield sensor the policy sees which way it flies, so the two modes fly apart even where the shield
    # would not override an action
    cfg = config(POOLED | {"shield_sensor": True}, timesteps=256, hyperparams=hyper, eval_freq=128, eval_scenarios=3)
    train(cfg, tmp_path / "mix")
    with open(tmp_path / "mix" / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    assert rows and all(set(r) >= {"success_plain", "success_shielded"} for r in rows)
    for r in rows:  # each of the 3 windows flown plain and shielded: the rate is the mean of the two
        plain, shielded = float(r["success_plain"]), float(r["success_shielded"])
        assert float(r["success_rate"]) == pytest.approx((plain + shielded) / 2)
        assert {3 * plain, 3 * shielded} <= {0.0, 1.0, 2.0, 3.0}
    # the two modes are the env's shield off and on (evaluate_batch's override), not two runs of one
    model = _model(tmp_path / "mix")
    scenarios = [e.scenario for e in validation_entries(cfg)]
    off, on = evaluate_batch(model, scenarios, cfg, shield_legs=0), evaluate_batch(model, scenarios, cfg)
    assert float(rows[-1]["success_plain"]) == pytest.approx(off[1].mean())
    assert float(rows[-1]["success_shielded"]) == pytest.approx(on[1].mean())
    assert not np.array_equal(off[0], on[0])  # two ways of flying, not one flown twice
    assert float(rows[-1]["mean_return"]) == pytest.approx(np.concatenate([off[0], on[0]]).mean())
    # a run without the mix keeps the four columns
    one = config(POOLED, timesteps=256, hyperparams={"pool_size": 3, "pool_refresh": 1}, eval_freq=128)
    train(one, tmp_path / "one")
    with open(tmp_path / "one" / "learning_curve.csv") as f:
        assert next(csv.reader(f)) == ["timesteps", "wall_s", "mean_return", "success_rate"]


def _model(run):
    from stable_baselines3 import PPO

    return PPO.load(run / "model.zip", device="cpu")
