"""What a training run is built from: its envs (the native vector env over a scenario pool, or SB3's
``DummyVecEnv`` of single envs with Python shaping wrappers), its scenario pool and its SB3 model."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from agents.algorithms import action_noise, algorithms, learning_rate, policy_kwargs
from agents.shaping import potential_arrays, shaping_wrapper
from agents.training.config import RUN_KEYS, TrainConfig, shielded_envs
from agents.training.mixed_vec import ShieldMixVecEnv
from agents.training.pool import PoolConfig, ScenarioPool, usable_cache_dir
from agents.training.sb3_vec import NativeVecEnv
from agents.training.shield_penalty import ShieldPenalty
from uav_env.envs.vector import UAVTerrainDiscreteVectorEnv, UAVTerrainVectorEnv


def env_factory(cfg: TrainConfig, rank: int) -> Callable[[], gym.Env]:
    """A thunk making env ``rank`` of the run (with its shaping wrapper), for SB3's vec envs."""
    gamma = float(cfg.resolved().get("gamma", 0.99))  # the agent's discount, read once

    def make() -> gym.Env:
        from stable_baselines3.common.monitor import Monitor

        env = gym.make(cfg.env_id, **cfg.env_kwargs)
        if cfg.shaping is not None:
            env = shaping_wrapper(env, cfg.shaping, gamma=gamma)
        return Monitor(env)

    return make


def build_vec_env(cfg: TrainConfig, pool: Any = None) -> VecEnv:
    """``n_envs`` envs, env k seeded with ``seed + k``: the native vector env over ``pool`` (or over the fixed
    scenario of ``env_kwargs``) for ``vec="native"`` (with the run key ``shield_share``, the last
    ``round(n_envs * shield_share)`` of them with the shield and the others without:
    :class:`agents.training.mixed_vec.ShieldMixVecEnv`; with ``shield_penalty`` on the plain ones,
    :mod:`agents.training.shield_penalty`), else a DummyVecEnv of single envs."""
    hp = cfg.resolved()
    n = int(hp.get("n_envs", 1))
    if cfg.vec == "dummy":
        venv = DummyVecEnv([env_factory(cfg, k) for k in range(n)])
        venv.seed(cfg.seed)
        return venv
    share = hp.get("shield_share")
    if share is None:
        venv: VecEnv = _native(cfg, pool, n, dict(cfg.env_kwargs))
    else:
        k = shielded_envs(n, share)
        judge = None
        if hp.get("shield_penalty") is not None:  # its look-ahead: its own, or the shielded half's
            legs = hp.get("shield_penalty_legs") or cfg.env_kwargs["shield_legs"]
            judge = ShieldPenalty(float(hp["shield_penalty"]), int(legs))
        plain = _native(cfg, pool, n - k, {**cfg.env_kwargs, "shield_legs": 0}, judge)
        venv = ShieldMixVecEnv(plain, _native(cfg, pool, k, dict(cfg.env_kwargs)))
    venv.seed(cfg.seed)
    return venv


def _native(
    cfg: TrainConfig, pool: Any, n: int, kwargs: dict[str, Any], penalty: ShieldPenalty | None = None
) -> NativeVecEnv:
    """The native vector env of ``n`` envs with the env options ``kwargs`` (over ``pool`` where there is one), with
    the shield ``penalty`` on its legs where given."""
    from gymnasium.vector import AutoresetMode

    hp = cfg.resolved()
    max_steps = int(kwargs.pop("max_steps", 1000))
    cls = UAVTerrainDiscreteVectorEnv if cfg.env_id == "UAVTerrainDiscrete-v0" else UAVTerrainVectorEnv
    gamma = float(hp.get("gamma", 0.99))
    extra: dict[str, Any] = {}
    if pool is not None:
        for key in ("scenario", "dem", "generator"):
            kwargs.pop(key, None)
        extra["pool"] = pool.world_pool
        extra["shape_rewards"] = cfg.shaping is not None
    elif cfg.shaping is not None:
        kind = cfg.shaping
        extra["potential"] = lambda s: potential_arrays(s, kind)
    v = cls(
        num_envs=n,
        max_episode_steps=max_steps,
        autoreset_mode=AutoresetMode.SAME_STEP,
        shaping_gamma=gamma,
        **extra,
        **kwargs,
    )
    return NativeVecEnv(v, penalty)


def build_pool(cfg: TrainConfig, progress: bool = False) -> Any:
    """The run's scenario pool (None when the env flies a fixed scenario or the layout is ``dummy``): ``pool_size``
    random scenarios over the run's DEMs, seeded by the run's seed, cached on disk."""
    if cfg.vec != "native" or cfg.env_kwargs.get("scenario", "random") != "random":
        return None
    hp = cfg.resolved()
    dem = cfg.env_kwargs.get("dem", "jacksboro")
    dems = (dem,) if isinstance(dem, str | Path) else tuple(dem)
    pcfg = PoolConfig(
        size=int(hp.get("pool_size", 256)),
        seed=cfg.seed,
        dem=tuple(str(d) for d in dems),
        generator=dict(cfg.env_kwargs.get("generator", {})),
        shaping=cfg.shaping,
        discrete=cfg.env_id == "UAVTerrainDiscrete-v0",
        refresh=int(hp.get("pool_refresh", 0)),
        sensor=cfg.env_kwargs.get("field_sensor"),
    )
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=pcfg.size, unit="scenario", desc="pool")
    try:
        return ScenarioPool(pcfg, cache_dir=usable_cache_dir(), progress=(lambda d, n: bar.update(1)) if bar else None)
    finally:
        if bar is not None:
            bar.close()


def resolve_device(device: str) -> str:
    """The torch device a run trains on: ``"auto"`` is CUDA where torch sees one, else the CPU; ``"cuda"``
    without one is a ValueError (SB3 would fall back to the CPU while the run's config said CUDA)."""
    if device == "cpu":
        return device
    has_cuda = torch.cuda.is_available()
    if device == "auto":
        return "cuda" if has_cuda else "cpu"
    if device == "cuda" and not has_cuda:
        raise ValueError(
            "device='cuda': torch sees no CUDA device here (torch.cuda.is_available() is False); use --device cpu, "
            "or --device auto (CUDA where there is one)"
        )
    return device


def check_buffer_memory(cfg: TrainConfig, venv: VecEnv) -> None:
    """:class:`uav_env.world.memory.MemoryBudgetError` before SB3 allocates its rollout buffer (on-policy:
    ``n_steps x n_envs`` rows) or replay buffer (off-policy: ``buffer_size`` rows, observations twice) beyond the
    memory budget, naming the hyperparameters to lower."""
    from uav_env.world.memory import check_allocation

    hp = cfg.resolved()
    obs = int(np.prod(venv.observation_space.shape))
    act = int(np.prod(venv.action_space.shape or (1,)))
    if cfg.algo in ("ppo", "maskable_ppo"):
        rows = int(hp.get("n_steps", 2048)) * venv.num_envs
        per = 4 * (obs + act + 6 + (9 if cfg.algo == "maskable_ppo" else 0))  # float32 columns SB3 keeps per row
        check_allocation("SB3 rollout buffer (n_steps x n_envs rows)", (rows,), per, "lower n_steps or n_envs")
    else:
        rows = int(hp.get("buffer_size", 1_000_000))
        per = 4 * (2 * obs + act + 3)
        check_allocation("SB3 replay buffer (buffer_size rows)", (rows,), per, "lower buffer_size")


def build_model(cfg: TrainConfig, venv: VecEnv) -> BaseAlgorithm:
    """The SB3 model of the run on ``venv`` (its buffers checked against the memory budget first)."""
    check_buffer_memory(cfg, venv)
    hp = cfg.resolved()
    if "learning_rate_final" in hp:
        hp["learning_rate"] = learning_rate(hp)
    for key in RUN_KEYS:
        if key not in ("policy", "action_noise"):
            hp.pop(key, None)
    policy = hp.pop("policy", "MlpPolicy")
    noise = action_noise(hp.pop("action_noise", None), venv.action_space)
    if noise is not None:
        hp["action_noise"] = noise
    if "policy_kwargs" in hp:
        hp["policy_kwargs"] = policy_kwargs(hp["policy_kwargs"])
    device = resolve_device(cfg.device)
    return algorithms()[cfg.algo](policy, venv, seed=cfg.seed, verbose=0, device=device, **hp)
