"""Fine-tuning: a run that starts from another model's policy weights (``uav-train --init-from``) instead of a
fresh policy or behaviour cloning. The source is read with the safe loader (nothing unpickled); its algorithm and
its spaces must be the run's."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
from stable_baselines3.common.base_class import BaseAlgorithm

from agents.fingerprint import file_digest
from agents.loader import _space_facts, agent_dir, load_model


def read_source(init_from: str) -> tuple[Any, Path, dict[str, Any]]:
    """(model, directory, config record) of ``init_from``: a shipped agent's name or a model directory (a
    ``model.zip`` with its ``config.yaml``, e.g. a run exported with ``--export``). A missing or corrupt one raises
    ValueError naming it."""
    path = agent_dir(init_from)
    model, cfg = load_model(path)
    return model, path, cfg


def _describe(space: gym.Space) -> str:
    n = getattr(space, "n", None)
    return f"{type(space).__name__}({n})" if n is not None else f"{type(space).__name__} of shape {space.shape}"


def initialise_from(
    model: BaseAlgorithm, algo: str, init_from: str, source: tuple[Any, Path, dict[str, Any]] | None = None
) -> dict[str, str]:
    """Copy the policy weights (actor, critic and, for PPO, the action log-std) of ``init_from`` into ``model``;
    the optimiser, the step count and the schedules stay the new run's. Returns what the run started from (the
    source as given, and ``sha256:<16 hex>`` of its ``model.zip``), for the run directory's ``init_from.json``.
    Raises ValueError naming the source when its algorithm or its observation or action space is not the run's
    (another env option changes the observation: the message names both shapes). ``source``: what
    :func:`read_source` gave for ``init_from`` (read here when None)."""
    src, path, cfg = source if source is not None else read_source(init_from)
    if cfg["algo"] != algo:
        raise ValueError(f"init_from={init_from!r}: {path} was trained with algo={cfg['algo']!r}, the run is {algo!r}")
    for what, mine, theirs in (
        ("observation", model.observation_space, src.observation_space),
        ("action", model.action_space, src.action_space),
    ):
        if _space_facts(mine) != _space_facts(theirs):
            raise ValueError(
                f"init_from={init_from!r}: its {what} space is {_describe(theirs)}, the run's is {_describe(mine)} "
                f"(the env options that shape the {what}, such as coarse_size or wind_sensor, must be the source's: "
                "see its config.yaml)"
            )
    try:
        model.policy.load_state_dict(src.policy.state_dict())
    except RuntimeError as exc:  # other layer widths (policy_kwargs net_arch)
        raise ValueError(
            f"init_from={init_from!r}: its policy network does not fit the run's (policy_kwargs must be the "
            f"source's {cfg['resolved_hyperparams'].get('policy_kwargs')!r}): {exc}"
        ) from None
    return {"init_from": init_from, "model_sha256": file_digest(path / "model.zip")}
