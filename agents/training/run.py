"""Train Stable-Baselines3 agents in the UAV envs from YAML hyperparameters (rl-baselines3-zoo style).

``train(config, out_dir)`` writes into ``out_dir``: ``config.yaml`` (the resolved config, seed and library
versions), ``learning_curve.csv`` (validation-suite return and success rate over training, against steps and wall
time), checkpoints under ``checkpoints/`` (written atomically at rollout boundaries, after the update, the newest
kept with the step count in ``state.json``) and the final ``model.zip``. ``resume=True`` continues from the newest
checkpoint.

Two layouts (``vec``): ``"native"`` (the default) steps ``n_envs`` envs in one compiled kernel call through
:class:`agents.training.sb3_vec.NativeVecEnv`, resets draw from a :class:`agents.training.pool.ScenarioPool` of
random scenarios refreshed between rollouts, and the field shapings run inside the kernel; ``"dummy"`` is the old
layout, SB3's ``DummyVecEnv`` over single envs with Python shaping wrappers (needed for the ``*-path`` shapings).

This module is the run loop (``train``: build, clone, learn, checkpoint, resume); the config is
``agents.training.config``, what the run is built from ``agents.training.build``, its validation and callbacks
``agents.training.validation`` and what it writes ``agents.training.outputs``.
"""

from __future__ import annotations

import csv
import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

import yaml
from stable_baselines3.common.callbacks import BaseCallback

import uav_env  # noqa: F401  (registers the env ids)
from agents.loader import load_sb3
from agents.run_lock import run_lock
from agents.training.anchor import ShieldAnchorCallback, start_policy
from agents.training.bc import pretrain_from_planner
from agents.training.build import build_model, build_pool, build_vec_env, env_factory, resolve_device
from agents.training.config import TrainConfig, config_differences
from agents.training.init_from import initialise_from, read_source
from agents.training.outputs import read_buffer, save_checkpoint, write_config
from agents.training.run_state import read, restore
from agents.training.validation import TqdmCallback, ValidationCallback
from uav_env.io.atomic import atomic_path


def _check_run_dir(cfg: TrainConfig, out: Path, resume: bool) -> dict[str, Any] | None:
    """Refuse to overwrite a run of another config, and to resume a run with other settings, naming the fields;
    refuse a resume whose ``timesteps`` is below its checkpoint's, or whose checkpoint is missing. Returns the
    run's ``state.json`` on a resume that has one."""
    path = out / "config.yaml"
    if resume and not path.is_file():
        raise ValueError(f"--resume: no run to resume in {out} (config.yaml is missing)")
    if not path.is_file():
        return None
    try:
        saved = yaml.safe_load(path.read_text())["config"]
        if not isinstance(saved, dict):
            raise TypeError("no config mapping")
    except Exception as exc:
        raise ValueError(f"{path}: not a run's config.yaml ({type(exc).__name__}: {exc})") from None
    diff = config_differences(saved, cfg, ignore=("timesteps",) if resume else ())
    if diff:
        fields = ", ".join(f"{k}: {saved.get(k)!r} there, {getattr(cfg, k)!r} here" for k in diff)
        what = "resume it with the same settings" if resume else "use another --out, or --resume with its settings"
        raise ValueError(f"{out} holds a run of another config ({fields}); {what}")
    state_file = out / "state.json"
    if not (resume and state_file.is_file()):
        return None
    try:
        state = json.loads(state_file.read_text())
        done = int(state["timesteps"])
        ckpt = out / "checkpoints" / str(state["checkpoint"])
    except Exception as exc:
        raise ValueError(f"{state_file}: not a run's state.json ({type(exc).__name__}: {exc})") from None
    if cfg.timesteps < done:
        raise ValueError(
            f"--timesteps {cfg.timesteps} is below the {done} steps of the checkpoint in {out} (its config.yaml says "
            f"timesteps={saved.get('timesteps')}): give --timesteps {done} or more to resume it"
        )
    if not ckpt.is_file():
        raise ValueError(
            f"{state_file} names the checkpoint {ckpt}, which is missing: restore it, or start the run afresh "
            "in another --out"
        )
    return state


def train(cfg: TrainConfig, out_dir: str | Path, resume: bool = False, progress_bar: bool = False) -> Path:
    """Run (or continue) a training run; returns the path of the final ``model.zip``. One run at a time writes a
    run directory (its lock, :func:`agents.run_lock.run_lock`, names the holder; a stale one is taken over). A
    run directory that holds a run of another config is refused (naming the differing fields), as is a resume
    with other settings or with ``timesteps`` below its checkpoint's. A resume with a larger ``timesteps``
    extends the run (``config.yaml`` says so); the config's hyperparameters are the ones trained with."""
    out = Path(out_dir)
    device = resolve_device(cfg.device)  # a device that is not there: refused before anything is written
    out.mkdir(parents=True, exist_ok=True)
    with run_lock(out, "uav-train"):
        state = _check_run_dir(cfg, out, resume)
        # a missing or corrupt fine-tuning source: refused before the pool is built (and read once)
        source = read_source(cfg.init_from) if state is None and cfg.init_from is not None else None
        pool = build_pool(cfg, progress=progress_bar)
        try:
            return _train(cfg, out, state, progress_bar, pool, device, source)
        finally:
            if pool is not None:
                pool.close()


def _train(
    cfg: TrainConfig,
    out: Path,
    state: dict[str, Any] | None,
    progress_bar: bool,
    pool: Any,
    device: str,
    source: Any = None,
) -> Path:
    venv = build_vec_env(cfg, pool)
    curve: list[dict[str, float]] = []
    wall0 = 0.0
    if state is not None:  # a resume: the checkpoint's model, trained on with the config's hyperparameters
        ckpt = out / "checkpoints" / state["checkpoint"]
        spaces = venv.observation_space, venv.action_space
        model = load_sb3(cfg.algo, ckpt, cfg.resolved(), *spaces, env=venv, device=device, config_wins=True)
        write_config(cfg, out, device)  # its timesteps (an extended run) and the device it continues on
        if state.get("buffer"):
            read_buffer(out / "checkpoints" / state["buffer"], model.replay_buffer)
        wall0 = float(state.get("wall_s", 0.0))
        if (out / "learning_curve.csv").is_file():
            with open(out / "learning_curve.csv") as f:
                curve = [{k: float(v) for k, v in row.items() if v not in (None, "")} for row in csv.DictReader(f)]
    callback = ValidationCallback(cfg, out, curve, pool=pool, wall0=wall0)
    if state is not None and state.get("run_state"):  # an exact resume: the run's state too
        restore(read(out / "checkpoints" / state["run_state"]), model, venv, pool, callback)
    if state is None:
        model = build_model(cfg, venv)
        if cfg.init_from is not None:  # fine-tuning: the source's weights, checked against the run's spaces first
            started = initialise_from(model, cfg.algo, cfg.init_from, source, cfg.env_kwargs)
            with atomic_path(out / "init_from.json") as tmp:
                tmp.write_text(json.dumps(started, indent=1))
        write_config(cfg, out, device)
        if cfg.bc is not None:
            gamma = float(cfg.resolved().get("gamma", 0.99))
            log = pretrain_from_planner(
                model,
                env_factory(cfg, 0),
                cfg.bc,
                cfg.bc_episodes,
                cfg.dagger_rounds,
                seed=cfg.seed + 10_000,
                gamma=gamma,
                expert=cfg.bc_expert,
                epochs=cfg.bc_epochs,
                n_scenarios=cfg.bc_scenarios,
            )
            with atomic_path(out / "bc.json") as tmp:
                tmp.write_text(json.dumps([asdict(r) for r in log], indent=1))
        if cfg.eval_freq:  # the curve starts before any RL step (what cloning alone achieves)
            callback.init_callback(model)
            callback.evaluate()
    anchor = _anchor(cfg, model, out, source)
    callback.anchor = anchor
    remaining = cfg.timesteps - model.num_timesteps
    if remaining > 0:
        callbacks: list[BaseCallback] = [callback] + ([anchor] if anchor is not None else [])
        callbacks += [TqdmCallback(cfg.timesteps)] if progress_bar else []
        model.learn(remaining, callback=callbacks, reset_num_timesteps=False)
    callback.init_callback(model)
    if not curve or curve[-1]["timesteps"] < model.num_timesteps:
        callback.evaluate()
    # the final checkpoint holds the run state too (taken as at the next rollout boundary), so that a finished run
    # extended with a larger --timesteps resumes exactly
    save_checkpoint(model, out, curve, callback.wall_s(), run_state=callback.boundary_state())
    final = out / "model.zip"
    with atomic_path(final) as tmp, open(tmp, "wb") as f:
        model.save(f)
    venv.close()
    return final


def _anchor(cfg: TrainConfig, model: Any, out: Path, source: Any = None) -> ShieldAnchorCallback | None:
    """The run's shield anchor (run key ``shield_anchor``), or None; ``source``: the ``init_from`` source already
    read (a fresh run), or None (a resume reads it)."""
    hp = cfg.resolved()
    weight = hp.get("shield_anchor")
    if weight is None:
        return None
    assert cfg.init_from is not None  # checked with the config
    teacher = start_policy(model, cfg.algo, cfg.init_from, cfg.env_kwargs, out, source)
    return ShieldAnchorCallback(teacher, float(weight), int(hp.get("n_epochs", 10)), int(hp.get("batch_size", 64)))
