"""The shield anchor (run key ``shield_anchor``): in a shield mix (``shield_share``) that starts from another policy
(``init_from``), the actions the policy takes on the shielded envs' observations are pulled back toward the actions
of the policy it started from, so that the shielded mode keeps its start while the plain envs teach the policy to
fly without the shield.

After each rollout (before PPO's update on it), ``n_epochs`` passes over the rollout's shielded observations (told
apart by the ``shield_sensor`` slot, the observation's last) minimise ``w * mean((mu(s) - mu0(s))**2)``, ``mu`` the
policy's deterministic action (the Gaussian's mean, before clipping to the action box) and ``mu0`` the start
policy's, with the policy's own optimiser (at the learning rate of the last update). The start policy is the
``init_from`` source fitted to the run (widened by the sensor's slot,
:func:`agents.training.init_from.source_policy_state`), rebuilt from the source on a resume (refused when the
source's ``model.zip`` is no longer the one the run started from). The minibatches follow the rollout order, so
nothing here draws a random number and a resumed run equals one that never stopped.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback

from agents.fingerprint import file_digest
from agents.training.init_from import read_source, source_policy_state
from agents.training.run_state import global_rng_kept


def start_policy(
    model: BaseAlgorithm,
    algo: str,
    init_from: str,
    env_kwargs: dict[str, Any],
    run_dir: Path,
    source: tuple[Any, Path, dict[str, Any]] | None = None,
) -> Any:
    """A frozen copy of ``model``'s policy holding the weights the run started from (``init_from`` fitted to the
    run; ``source``: what :func:`agents.training.init_from.read_source` gave for it, read here when None). Raises
    ValueError when the source's ``model.zip`` differs from the digest in the run's ``init_from.json`` (the run
    would be anchored to another policy than it started from)."""
    if source is None:
        with global_rng_kept():  # loading the source re-seeds the global generators; a resume has restored them
            source = read_source(init_from)
    state, path = source_policy_state(model, algo, init_from, source, env_kwargs)
    record = run_dir / "init_from.json"
    if record.is_file():
        started = json.loads(record.read_text())["model_sha256"]
        now = file_digest(path / "model.zip")
        if started != now:
            raise ValueError(
                f"shield_anchor: init_from={init_from!r} ({path / 'model.zip'}) is {now}, the run started from "
                f"{started}; restore that model or start a new run"
            )
    teacher = copy.deepcopy(model.policy)
    teacher.load_state_dict(state)
    teacher.set_training_mode(False)
    for p in teacher.parameters():
        p.requires_grad_(False)
    return teacher


def shielded_observations(observations: np.ndarray) -> np.ndarray:
    """The rows of a rollout's observations (shape ``(n_steps, n_envs, n_obs)`` or ``(n, n_obs)``) flown with the
    shield: those whose last slot (the ``shield_sensor``) is 1. Shape ``(m, n_obs)``."""
    flat = observations.reshape(-1, observations.shape[-1])
    return flat[flat[:, -1] > 0.5]


def mean_action(policy: Any, obs: th.Tensor) -> th.Tensor:
    """The policy's deterministic action before clipping (its Gaussian's mean), shape ``(n, n_act)``."""
    return policy.get_distribution(obs).mode()


def anchor_step(
    policy: Any, teacher: Any, observations: np.ndarray, weight: float, epochs: int, batch_size: int
) -> tuple[float, float]:
    """``epochs`` passes of minibatches of ``batch_size`` rows (in order) minimising
    ``weight * mean((mean_action(policy) - mean_action(teacher))**2)`` over ``observations`` (shape
    ``(m, n_obs)``) with the policy's optimiser. Returns the mean squared difference before and after (nan, nan
    when there are no rows)."""
    if len(observations) == 0:
        return math.nan, math.nan
    obs = th.as_tensor(observations, dtype=th.float32, device=policy.device)
    with th.no_grad():
        target = mean_action(teacher, obs)
        before = float(((mean_action(policy, obs) - target) ** 2).mean())
    policy.set_training_mode(True)
    for _ in range(epochs):
        for start in range(0, len(obs), batch_size):
            part = slice(start, start + batch_size)
            loss = weight * ((mean_action(policy, obs[part]) - target[part]) ** 2).mean()
            policy.optimizer.zero_grad()
            loss.backward()
            policy.optimizer.step()
    policy.set_training_mode(False)
    with th.no_grad():
        after = float(((mean_action(policy, obs) - target) ** 2).mean())
    return before, after


class ShieldAnchorCallback(BaseCallback):
    """Runs :func:`anchor_step` on each rollout's shielded observations at the rollout's end (before the update;
    the run's validation callback has set the update's torch threads). ``last`` holds the mean squared difference
    before and after the last anchor step, for the learning curve (``anchor_mse``: how far the shielded actions
    were from the start policy's when the step began)."""

    def __init__(self, teacher: Any, weight: float, epochs: int, batch_size: int) -> None:
        super().__init__()
        self.teacher, self.weight, self.epochs, self.batch_size = teacher, weight, epochs, batch_size
        self.last: tuple[float, float] = (math.nan, math.nan)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        obs = shielded_observations(np.asarray(self.model.rollout_buffer.observations))
        self.last = anchor_step(self.model.policy, self.teacher, obs, self.weight, self.epochs, self.batch_size)
