"""Validation during a training run: the run's validation scenarios (never a test window), a batch evaluation of
the model in the native vector env, and the callbacks that evaluate, checkpoint and refresh the pool at rollout
boundaries (and draw a progress bar)."""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback

import agents.shaping  # noqa: F401  (registers the planner fields of field_sensor)
from agents.benchmark.suites import SuiteEntry, suite
from agents.training.config import TrainConfig
from agents.training.mixed_vec import NATIVE_LAYOUTS
from agents.training.outputs import save_checkpoint, write_curve
from agents.training.run_state import capture
from agents.training.shield_penalty import shield_flag_rate
from uav_env.envs.env import EnvConfig
from uav_env.envs.pool import WorldPool
from uav_env.envs.vector import UAVTerrainDiscreteVectorEnv, UAVTerrainVectorEnv
from uav_env.io.atomic import atomic_path
from uav_env.io.dem_paths import resolve_dem
from uav_env.world.generator import GeneratorConfig


class ValidationCallback(BaseCallback):
    """Evaluates the model on the first scenarios of the validation suite every ``eval_freq`` steps, appends
    (timesteps, wall seconds, mean return, success rate; with ``shield_share`` each window flown plain and
    shielded, their pooled rate and each one's) to the learning curve, writes checkpoints atomically and
    refreshes the scenario pool. All of it at rollout boundaries, after the update (``_on_rollout_start`` comes
    after ``train()``), so a checkpoint holds the model of its step count and a curve point the model it names."""

    def __init__(
        self, cfg: TrainConfig, out_dir: Path, curve: list[dict[str, float]], pool: Any = None, wall0: float = 0.0
    ) -> None:
        super().__init__()
        self.cfg, self.out_dir, self.curve, self.pool = cfg, out_dir, curve, pool
        self._next_eval = cfg.eval_freq or math.inf
        self._next_ckpt = cfg.checkpoint_freq
        self.best: tuple[float, float] | None = None
        self._entries: list | None = None  # the validation scenarios, drawn once per run
        self._t0 = time.perf_counter() - wall0  # wall clock of the run (resumed runs continue theirs)
        self._rollouts = 0
        self._threads = int(cfg.resolved().get("torch_threads", 1))
        self._ambient_threads = torch.get_num_threads()
        self.anchor: Any = None  # the run's ShieldAnchorCallback (its last step goes into the curve), or None

    def wall_s(self) -> float:
        return time.perf_counter() - self._t0

    def _on_training_start(self) -> None:
        self._ambient_threads = torch.get_num_threads()
        done = self.model.num_timesteps
        while self._next_eval <= done:
            self._next_eval += self.cfg.eval_freq
        while self._next_ckpt <= done:
            self._next_ckpt += self.cfg.checkpoint_freq

    # Threads: the rollout's small batches on one torch thread, the update's big ones on torch_threads; the
    # count the caller had is restored at the end, so a run's numbers do not depend on it.
    def _on_rollout_end(self) -> None:
        torch.set_num_threads(self._threads)

    def _on_training_end(self) -> None:
        torch.set_num_threads(self._ambient_threads)

    def _on_rollout_start(self) -> None:
        torch.set_num_threads(1)
        self._rollouts += 1
        if self._rollouts == 1:
            return  # the first rollout of learn(): nothing was updated since the last boundary
        steps = self.model.num_timesteps
        if steps >= self._next_eval:
            while self._next_eval <= steps:
                self._next_eval += self.cfg.eval_freq
            self.evaluate()
        if self.pool is not None:
            self.pool.refresh()
        if steps >= self._next_ckpt:
            while self._next_ckpt <= steps:
                self._next_ckpt += self.cfg.checkpoint_freq
            save_checkpoint(self.model, self.out_dir, self.curve, self.wall_s(), run_state=self._run_state())

    def _on_step(self) -> bool:
        return True

    def boundary_state(self) -> dict[str, Any] | None:
        """The run state of the end of training, as the next rollout boundary would checkpoint it (the pool
        refreshed first), so that a longer run resumed from it equals one that never stopped."""
        if self.pool is not None and isinstance(self.model.get_env(), NATIVE_LAYOUTS):
            self.pool.refresh()
        return self._run_state()

    def _run_state(self) -> dict[str, Any] | None:
        """What an exact resume needs beside the model (the native layout only)."""
        venv = self.model.get_env()
        if not isinstance(venv, NATIVE_LAYOUTS):
            return None

        return capture(self.model, venv, self.pool, self)

    def get_state(self) -> dict[str, Any]:
        return {"next_eval": self._next_eval, "next_ckpt": self._next_ckpt, "best": self.best}

    def set_state(self, state: dict[str, Any]) -> None:
        self._next_eval, self._next_ckpt, self.best = state["next_eval"], state["next_ckpt"], state["best"]

    def evaluate(self) -> None:

        if self._entries is None:
            self._entries = validation_entries(self.cfg)
        scenarios = [e.scenario for e in self._entries]
        mixed = bool(self.cfg.resolved().get("shield_share"))
        # a shield mix validates both ways it flies (each window plain, then shielded), and is scored on both
        returns, success = evaluate_batch(self.model, scenarios, self.cfg, shield_legs=0 if mixed else None)
        extra: dict[str, float] = {}
        if mixed:
            returns_s, success_s = evaluate_batch(self.model, scenarios, self.cfg)
            extra = {"success_plain": float(np.mean(success)), "success_shielded": float(np.mean(success_s))}
            returns, success = np.concatenate([returns, returns_s]), np.concatenate([success, success_s])
        if self.anchor is not None and not math.isnan(self.anchor.last[0]):
            extra["anchor_mse"] = self.anchor.last[0]
        rate = shield_flag_rate(self.model.get_env())
        if rate is not None and not math.isnan(rate):  # nan: no leg flown since the last row (the first row)
            extra["shield_flags_plain"] = rate
        row = {
            "timesteps": float(self.model.num_timesteps),
            "wall_s": round(self.wall_s(), 3),
            "mean_return": float(np.mean(returns)),
            "success_rate": float(np.mean(success)),
            **extra,
        }
        self.curve.append(row)
        write_curve(self.out_dir, self.curve)
        score = (row["success_rate"], row["mean_return"])
        if self.best is None or score > self.best:  # the best validation model so far, as rl-zoo keeps it
            self.best = score
            with atomic_path(self.out_dir / "best_model.zip") as tmp, open(tmp, "wb") as f:
                self.model.save(f)


class TqdmCallback(BaseCallback):
    """A tqdm progress bar over the run's timesteps (SB3's own bar needs ``rich``)."""

    def __init__(self, total: int) -> None:
        super().__init__()
        self.total = total
        self.bar: Any = None

    def _on_training_start(self) -> None:
        from tqdm import tqdm

        self.bar = tqdm(total=self.total, initial=self.model.num_timesteps, unit="step", desc="train")

    def _on_step(self) -> bool:
        self.bar.update(self.model.num_timesteps - self.bar.n)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()


VALIDATION_WIND_SEED = 1_001  # validation window k's wind: WindDraw.draw(default_rng([VALIDATION_WIND_SEED, k]))


def validation_entries(cfg: TrainConfig) -> list[Any]:
    """The run's validation scenarios: ``eval_scenarios`` windows of the validation suite, pooled over the run's
    DEMs (an equal share of each, the first windows of each DEM's suite): selection never sees a test window. A run
    whose pool draws a wind or sets an objective (``generator``'s ``wind``, ``objective``) validates in the same
    weather: :func:`with_run_weather`."""
    dem = cfg.env_kwargs.get("dem", "jacksboro")
    dems = [dem] if isinstance(dem, str | Path) else list(dem)
    if cfg.env_kwargs.get("scenario", "random") != "random" or dems == ["jacksboro"]:
        return with_run_weather(suite("validation", n=cfg.eval_scenarios), cfg)
    share = -(-cfg.eval_scenarios // len(dems))
    pooled = [suite("validation", dem=resolve_dem(d), n=share) for d in dems]
    entries = [e for k in range(share) for entries in pooled for e in entries[k : k + 1]][: cfg.eval_scenarios]
    return with_run_weather(entries, cfg)


def with_run_weather(entries: list[SuiteEntry], cfg: TrainConfig) -> list[SuiteEntry]:
    """The validation windows in the run's weather: with a ``generator`` wind draw, window k gets the wind
    ``wind.draw(default_rng([VALIDATION_WIND_SEED, k]))`` (seeds the pool never draws); with a ``generator``
    objective, it flies under it (the turbulence, gusts and sensors are env options, which validation flies with
    already). Without either, the entries as they are."""
    gen = GeneratorConfig(**dict(cfg.env_kwargs.get("generator") or {}))
    if gen.wind is None and gen.objective is None:
        return entries
    out = []
    for k, e in enumerate(entries):
        s = e.scenario
        if gen.wind is not None:
            s = s.replace(fields=(*s.fields, *gen.wind.draw(np.random.default_rng([VALIDATION_WIND_SEED, k]))))
        if gen.objective is not None:
            s = s.replace(objective=gen.objective)
        out.append(SuiteEntry(e.id, s))
    return out


def _eval_kwargs(cfg: TrainConfig) -> dict[str, Any]:
    return {k: v for k, v in cfg.env_kwargs.items() if k not in ("scenario", "dem", "generator")}


def evaluate_batch(
    model: Any, scenarios: list[Any], cfg: TrainConfig, shield_legs: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(returns, success) of one deterministic episode per scenario, all stepped together in the native vector
    env (env i pinned to scenario i, the run's observation options, no shaping: the env's own reward).
    ``shield_legs``: the safety shield flown (None: the run's ``env_kwargs``; 0: off)."""
    from gymnasium.vector import AutoresetMode

    discrete = cfg.env_id == "UAVTerrainDiscrete-v0"
    kwargs = _eval_kwargs(cfg)
    if shield_legs is not None:
        kwargs["shield_legs"] = shield_legs
    max_steps = int(kwargs.pop("max_steps", 1000))
    cls = UAVTerrainDiscreteVectorEnv if discrete else UAVTerrainVectorEnv
    sensing = EnvConfig.from_kwargs({**kwargs, "max_steps": max_steps})  # the run's observation (its sensor too)
    pool = WorldPool([sensing.sensed_world(s, discrete) for s in scenarios], discrete)
    n = len(scenarios)
    venv = cls(
        num_envs=n,
        max_episode_steps=max_steps,
        pool=pool,
        pool_pinned=True,
        shape_rewards=False,
        autoreset_mode=AutoresetMode.NEXT_STEP,
        **kwargs,
    )
    obs, _ = venv.reset(seed=0)
    returns, success = np.zeros(n), np.zeros(n, dtype=bool)
    running = np.ones(n, dtype=bool)
    masked = type(model).__name__ == "MaskablePPO"
    while running.any():
        if masked:
            action, _ = model.predict(obs, deterministic=True, action_masks=venv.action_masks())
        else:
            action, _ = model.predict(obs, deterministic=True)
        obs, rew, term, trunc, info = venv.step(action)
        returns[running] += rew[running]
        success |= running & info["is_success"]
        running &= ~(term | trunc)
    venv.close()
    return returns, success
