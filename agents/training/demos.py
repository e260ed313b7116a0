"""Demonstrations: planner rollouts in the env recorded as (observation, action) pairs, for behaviour cloning.

``collect`` is the one rollout loop: the expert labels every visited state, and either the expert acts
(plain demonstrations) or, with probability ``1 - beta`` per step, a learner does (DAgger's rollouts).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

import uav_env  # noqa: F401  (registers the env ids)
from agents.benchmark.evaluate import predict_action
from uav_env.world.scenario import Scenario


@dataclass(frozen=True, eq=False)
class Demonstrations:
    """Recorded steps: observations (N, obs_dim) float32, the expert's actions (N,) int64 or (N, 2) float32, the
    episode of each step (N,), per episode whether it reached the goal, and (when recorded with ``gamma``) the
    discounted return-to-go of each step (N,) float32 under the env's reward, for a critic."""

    observations: np.ndarray
    actions: np.ndarray
    episode: np.ndarray
    success: np.ndarray
    returns: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.observations)

    def __add__(self, other: Demonstrations) -> Demonstrations:
        """Both sets of steps (episode numbers of ``other`` shifted past this one's)."""
        shift = int(self.episode.max()) + 1 if len(self) else 0
        returns = None
        if self.returns is not None and other.returns is not None:
            returns = np.concatenate([self.returns, other.returns])
        return Demonstrations(
            np.concatenate([self.observations, other.observations]),
            np.concatenate([self.actions, other.actions]),
            np.concatenate([self.episode, other.episode + shift]),
            np.concatenate([self.success, other.success]),
            returns,
        )


def collect(
    expert: Any,
    make_env: Callable[[], gym.Env],
    episodes: int,
    seed: int = 0,
    learner: Any = None,
    beta: float = 1.0,
    rng: np.random.Generator | None = None,
    gamma: float | None = None,
    successful_only: bool = False,
    scenarios: Sequence[Scenario] = (),
) -> Demonstrations:
    """Run ``episodes`` episodes (episode k reset with seed ``seed + k``) in ``make_env()``, labelling each state
    with ``expert``'s action (``reset(env)`` + SB3 ``predict``, e.g. a ``PlannerPolicy``). Each step the expert
    acts with probability ``beta`` (drawn from ``rng``), else ``learner`` does (deterministically). With
    ``gamma``, also the discounted return-to-go of each step under the env's reward (wrappers included). With
    ``scenarios``, episode k flies ``scenarios[k % len(scenarios)]`` (the same objects, so what an expert caches on
    a scenario, a cost-to-go field, is computed once), else the env's own draw."""
    if episodes < 1:
        raise ValueError(f"episodes={episodes} must be >= 1")
    if not 0.0 <= beta <= 1.0:
        raise ValueError(f"beta={beta} must lie in [0, 1]")
    if beta < 1.0 and (learner is None or rng is None):
        raise ValueError(f"beta={beta} < 1 needs a learner and an rng")
    env = make_env()
    obs_l, act_l, ep_l, ret_l, ok_l = [], [], [], [], []
    try:
        for k in range(episodes):
            options = {"scenario": scenarios[k % len(scenarios)]} if scenarios else None
            obs, _ = env.reset(seed=seed + k, options=options)
            expert.reset(env)
            ep_obs, ep_act, ep_rew = [], [], []
            done, info = False, {}
            while not done:
                label, _ = expert.predict(obs, deterministic=True)
                action = label if beta >= 1.0 or rng.random() < beta else predict_action(learner, obs, env)
                ep_obs.append(obs)
                ep_act.append(np.asarray(label))
                if isinstance(env.action_space, gym.spaces.Discrete):
                    action = int(np.asarray(action).reshape(()))
                obs, reward, terminated, truncated, info = env.step(action)
                ep_rew.append(float(reward))
                done = terminated or truncated
            success = bool(info.get("is_success", False))
            ok_l.append(success)
            if success or not successful_only:
                obs_l += ep_obs
                act_l += ep_act
                ep_l += [k] * len(ep_obs)
                if gamma is not None:
                    g, rtg = 0.0, []
                    for r in reversed(ep_rew):
                        g = r + gamma * g
                        rtg.append(g)
                    ret_l += rtg[::-1]
    finally:
        env.close()
    if not obs_l:
        raise RuntimeError(f"no demonstration kept out of {episodes} episodes (none reached the goal)")
    return Demonstrations(
        np.asarray(obs_l, dtype=np.float32),
        np.asarray(act_l),
        np.asarray(ep_l),
        np.asarray(ok_l, dtype=bool),
        np.asarray(ret_l, dtype=np.float32) if gamma is not None else None,
    )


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
    return collect(
        policy, lambda: gym.make(env_id, **(env_kwargs or {})), episodes, seed=seed, successful_only=successful_only
    )
