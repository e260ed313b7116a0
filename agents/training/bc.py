"""Behaviour cloning: pre-train an SB3 policy on demonstrations by maximising the log-likelihood of the
demonstrated actions (``policy.evaluate_actions`` for PPO / MaskablePPO; the actor's squashed Gaussian for SAC;
regression of the deterministic actor for TD3; a softmax over Q-values for DQN).

The ``imitation`` library pins gymnasium 0.29 and SB3 2.2 and cannot be installed beside current versions, so
this small loop is ours.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm

from agents.reference import PlannerPolicy
from agents.training.config import check_bc_expert
from agents.training.ctg_expert import CostToGoExpert
from agents.training.ctg_expert_continuous import ContinuousCostToGoExpert
from agents.training.demos import Demonstrations, collect
from planners.base import planner_spec
from uav_env.world.scenario import Scenario


@dataclass(frozen=True)
class BCResult:
    """Mean loss of the first and the last epoch, and the epochs run."""

    first_loss: float
    last_loss: float
    epochs: int


def _loss(model: BaseAlgorithm, obs: th.Tensor, act: th.Tensor, ret: th.Tensor | None = None) -> th.Tensor:
    name = type(model).__name__
    policy = model.policy
    if name in ("PPO", "A2C", "MaskablePPO"):
        values, log_prob, _entropy = policy.evaluate_actions(obs, act)
        if ret is None:
            return -log_prob.mean()
        # the critic learns the demonstrations' returns-to-go, so that the first RL updates start from a value
        # function of a policy like the cloned one rather than from noise
        return -log_prob.mean() + 0.5 * th.nn.functional.mse_loss(values.flatten(), ret)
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
    seed); target networks are synchronised afterwards. When ``demos.returns`` is set, PPO-family critics also
    regress it (the returns-to-go); the logged losses then include that term."""
    if len(demos) == 0:
        raise ValueError("demos is empty")
    params = _params(model)
    opt = th.optim.Adam(params, lr=lr)
    obs = th.as_tensor(demos.observations, dtype=th.float32)
    act = th.as_tensor(demos.actions, dtype=th.float32 if demos.actions.dtype.kind == "f" else th.int64)
    ret = th.as_tensor(demos.returns, dtype=th.float32) if demos.returns is not None else None
    rng = np.random.default_rng(model.seed)
    model.policy.set_training_mode(True)
    losses = []
    for _ in range(epochs):
        order = rng.permutation(len(obs))
        total, n = 0.0, 0
        for start in range(0, len(order), batch_size):
            idx = th.as_tensor(order[start : start + batch_size])
            loss = _loss(model, obs[idx], act[idx], ret[idx] if ret is not None else None)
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


@dataclass(frozen=True)
class DaggerRound:
    """One round of DAgger: the expert's share of actions ``beta``, the success rate of its rollouts, the
    aggregated steps after it, and its cloning losses."""

    beta: float
    rollout_success: float
    samples: int
    bc: BCResult


def dagger(
    model: BaseAlgorithm,
    expert: Any,
    make_env: Any,
    episodes: int,
    rounds: int,
    seed: int = 0,
    gamma: float | None = None,
    epochs: int = 10,
    beta_decay: float = 0.5,
    scenarios: Sequence[Scenario] = (),
) -> tuple[Demonstrations, list[DaggerRound]]:
    """DAgger (Ross, Gordon and Bagnell 2011): clone ``episodes`` expert rollouts, then ``rounds`` times roll out
    the clone (the expert acting with probability ``beta = beta_decay**round`` per step), label every visited
    state with the expert's action, aggregate and clone again. ``rounds=0`` is plain behaviour cloning.
    Episodes of round r are reset with seeds ``seed + r * episodes + k``; the mixing draws come from a generator
    seeded with ``seed``. With ``scenarios``, every round's episode k flies ``scenarios[k % len(scenarios)]``
    (:func:`agents.training.demos.collect`). Returns the aggregated data and one ``DaggerRound`` per round (round 0
    first)."""
    if rounds < 0:
        raise ValueError(f"rounds={rounds} must be >= 0")
    if not 0.0 <= beta_decay < 1.0:
        raise ValueError(f"beta_decay={beta_decay} must lie in [0, 1)")
    rng = np.random.default_rng([seed, 1])
    data = collect(expert, make_env, episodes, seed=seed, gamma=gamma, successful_only=True, scenarios=scenarios)
    log = [DaggerRound(1.0, float(np.mean(data.success)), len(data), behaviour_clone(model, data, epochs))]
    for r in range(1, rounds + 1):
        beta = beta_decay**r
        new = collect(
            expert,
            make_env,
            episodes,
            seed=seed + r * episodes,
            learner=model,
            beta=beta,
            rng=rng,
            gamma=gamma,
            scenarios=scenarios,
        )
        data = data + new
        log.append(DaggerRound(beta, float(np.mean(new.success)), len(data), behaviour_clone(model, data, epochs)))
    return data, log


def pretrain_from_planner(
    model: BaseAlgorithm,
    make_env: Any,
    planner: str,
    episodes: int,
    rounds: int,
    seed: int,
    gamma: float,
    expert: str | None = None,
    epochs: int = 10,
    n_scenarios: int = 0,
) -> list[DaggerRound]:
    """Clone the planner's expert in ``make_env()`` (the run's env with its shaping, so the critic learns the
    returns PPO will see): ``episodes`` demonstrations, then ``rounds`` rounds of DAgger. ``expert`` says who
    labels: ``"plan"``, ``PlannerPolicy(planner)`` replanning once the UAV is 200 m (two of the generator's legs)
    off its plan (the continuous env's default); ``"cost-to-go"``, the planner's exact field from every visited
    state, for a planner whose registry entry says it has one (``PlannerSpec.exact_expert``): in the discrete env
    ``agents.training.ctg_expert.CostToGoExpert`` (the optimal move; its default there), in the continuous env
    ``agents.training.ctg_expert_continuous.ContinuousCostToGoExpert`` (the shield-accepted action of a 9 x 9
    grid minimising the leg's cost plus the field where it lands). ``epochs``: passes over the data at each cloning.
    ``n_scenarios`` > 0: the episodes cycle over that many scenarios of the env's own draw (reset seeds
    ``seed + 50_000 + i``), so that each expert field is computed once; 0: a new draw each episode."""
    import gymnasium as gym

    check_bc_expert(planner, expert)
    discrete = isinstance(model.action_space, gym.spaces.Discrete)
    if expert is None:
        expert = "cost-to-go" if discrete and planner_spec(planner).exact_expert else "plan"
    if expert == "cost-to-go":
        labeller = CostToGoExpert() if discrete else ContinuousCostToGoExpert()
    else:
        labeller = PlannerPolicy(planner, replan_off_path_m=200.0)
    scenarios = draw_scenarios(make_env, n_scenarios, seed + 50_000) if n_scenarios else ()
    _, log = dagger(
        model, labeller, make_env, episodes, rounds, seed=seed, gamma=gamma, epochs=epochs, scenarios=scenarios
    )
    return log


def draw_scenarios(make_env: Any, n: int, seed: int) -> list[Scenario]:
    """``n`` scenarios of ``make_env()``'s own random draw, reset i seeded ``seed + i``."""
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"n={n!r} must be an integer >= 1")
    env = make_env()
    try:
        out = []
        for i in range(n):
            env.reset(seed=seed + i)
            out.append(env.unwrapped.scenario)
        return out
    finally:
        env.close()
