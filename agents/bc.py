"""Behaviour cloning: pre-train an SB3 policy on demonstrations by maximising the log-likelihood of the
demonstrated actions (``policy.evaluate_actions`` for PPO / MaskablePPO; the actor's squashed Gaussian for SAC;
regression of the deterministic actor for TD3; a softmax over Q-values for DQN).

The ``imitation`` library pins gymnasium 0.29 and SB3 2.2 and cannot be installed beside current versions, so
this small loop is ours.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm

from agents.demos import Demonstrations


@dataclass(frozen=True)
class BCResult:
    """Mean loss of the first and the last epoch, and the epochs run."""

    first_loss: float
    last_loss: float
    epochs: int


def _loss(model: BaseAlgorithm, obs: th.Tensor, act: th.Tensor) -> th.Tensor:
    name = type(model).__name__
    policy = model.policy
    if name in ("PPO", "A2C", "MaskablePPO"):
        _values, log_prob, _entropy = policy.evaluate_actions(obs, act)
        return -log_prob.mean()
    if name == "SAC":
        mean, log_std, kwargs = policy.actor.get_action_dist_params(obs)
        dist = policy.actor.action_dist.proba_distribution(mean, log_std, **kwargs)
        return -dist.log_prob(act.clamp(-1 + 1e-6, 1 - 1e-6)).mean()
    if name == "TD3":
        return th.nn.functional.mse_loss(policy.actor(obs), act)
    if name == "DQN":
        return th.nn.functional.cross_entropy(policy.q_net(obs), act.long().reshape(-1))
    raise ValueError(f"behaviour cloning does not know the algorithm {name!r}")


def _params(model: BaseAlgorithm) -> list[th.nn.Parameter]:
    name = type(model).__name__
    if name in ("SAC", "TD3"):
        return list(model.policy.actor.parameters())
    if name == "DQN":
        return list(model.policy.q_net.parameters())
    return list(model.policy.parameters())


def behaviour_clone(
    model: BaseAlgorithm, demos: Demonstrations, epochs: int = 10, batch_size: int = 256, lr: float = 1e-3
) -> BCResult:
    """Pre-train ``model``'s policy on ``demos`` (minibatches shuffled by a generator seeded from the model's
    seed); target networks are synchronised afterwards."""
    if len(demos) == 0:
        raise ValueError("demos is empty")
    params = _params(model)
    opt = th.optim.Adam(params, lr=lr)
    obs = th.as_tensor(demos.observations, dtype=th.float32)
    act = th.as_tensor(demos.actions, dtype=th.float32 if demos.actions.dtype.kind == "f" else th.int64)
    rng = np.random.default_rng(model.seed)
    model.policy.set_training_mode(True)
    losses = []
    for _ in range(epochs):
        order = rng.permutation(len(obs))
        total, n = 0.0, 0
        for start in range(0, len(order), batch_size):
            idx = th.as_tensor(order[start : start + batch_size])
            loss = _loss(model, obs[idx], act[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(idx)
            n += len(idx)
        losses.append(total / n)
    model.policy.set_training_mode(False)
    _sync_targets(model)
    return BCResult(losses[0], losses[-1], epochs)


def _sync_targets(model: BaseAlgorithm) -> None:
    name = type(model).__name__
    if name == "TD3":
        model.policy.actor_target.load_state_dict(model.policy.actor.state_dict())
    if name == "DQN":
        model.policy.q_net_target.load_state_dict(model.policy.q_net.state_dict())


def pretrain_from_planner(model: BaseAlgorithm, cfg: Any, planner: str) -> BCResult:
    """Record ``cfg.bc_episodes`` demonstrations of ``PlannerPolicy(planner)`` in the run's env and clone them."""
    from agents.demos import record_demonstrations
    from agents.reference import PlannerPolicy

    demos = record_demonstrations(
        PlannerPolicy(planner), cfg.env_id, cfg.bc_episodes, seed=cfg.seed + 10_000, env_kwargs=cfg.env_kwargs
    )
    return behaviour_clone(model, demos)
