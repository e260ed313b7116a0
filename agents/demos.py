"""Demonstrations: planner rollouts in the env recorded as (observation, action) pairs, for behaviour cloning."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

import uav_env  # noqa: F401  (registers the env ids)


@dataclass(frozen=True, eq=False)
class Demonstrations:
    """Recorded steps: observations (N, obs_dim) float32, actions (N,) int64 or (N, 2) float32, the episode of
    each step (N,), and per episode whether it reached the goal."""

    observations: np.ndarray
    actions: np.ndarray
    episode: np.ndarray
    success: np.ndarray

    def __len__(self) -> int:
        return len(self.observations)


def record_demonstrations(
    policy: Any,
    env_id: str,
    episodes: int,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    successful_only: bool = True,
) -> Demonstrations:
    """Run ``policy`` (with ``reset(env)`` and SB3's ``predict``, e.g. a ``PlannerPolicy``) for ``episodes``
    episodes, episode k reset with seed ``seed + k``; keep only those that reach the goal unless told not to."""
    if episodes < 1:
        raise ValueError(f"episodes={episodes} must be >= 1")
    env = gym.make(env_id, **(env_kwargs or {}))
    obs_l, act_l, ep_l, ok_l = [], [], [], []
    try:
        for k in range(episodes):
            obs, _ = env.reset(seed=seed + k)
            policy.reset(env)
            ep_obs, ep_act = [], []
            done, info = False, {}
            while not done:
                action, _ = policy.predict(obs, deterministic=True)
                ep_obs.append(obs)
                ep_act.append(np.asarray(action))
                if isinstance(env.action_space, gym.spaces.Discrete):
                    action = int(np.asarray(action).reshape(()))
                obs, _r, terminated, truncated, info = env.step(action)
                done = terminated or truncated
            success = bool(info.get("is_success", False))
            ok_l.append(success)
            if success or not successful_only:
                obs_l += ep_obs
                act_l += ep_act
                ep_l += [k] * len(ep_obs)
    finally:
        env.close()
    if not obs_l:
        raise RuntimeError(f"no demonstration kept out of {episodes} episodes (none reached the goal)")
    return Demonstrations(
        np.asarray(obs_l, dtype=np.float32), np.asarray(act_l), np.asarray(ep_l), np.asarray(ok_l, dtype=bool)
    )
