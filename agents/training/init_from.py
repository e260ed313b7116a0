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
    model: BaseAlgorithm,
    algo: str,
    init_from: str,
    source: tuple[Any, Path, dict[str, Any]] | None = None,
    env_kwargs: dict[str, Any] | None = None,
) -> dict[str, str]:
    """Copy the policy weights (actor, critic and, for PPO, the action log-std) of ``init_from`` into ``model``;
    the optimiser, the step count and the schedules stay the new run's. Returns what the run started from (the
    source as given, and ``sha256:<16 hex>`` of its ``model.zip``), for the run directory's ``init_from.json``.
    Raises ValueError naming the source when its algorithm or its observation or action space is not the run's
    (another env option changes the observation: the message names both shapes). ``source``: what
    :func:`read_source` gave for ``init_from`` (read here when None). ``env_kwargs``: the run's env options; where
    they are the source's observation options plus ``shield_sensor=True`` (its slot is the observation's last), the
    source's weights are copied with a zero weight on the new slot, so the run starts as the source flies."""
    source = source if source is not None else read_source(init_from)
    state, path = source_policy_state(model, algo, init_from, source, env_kwargs)
    try:
        model.policy.load_state_dict(state)
    except RuntimeError as exc:  # other layer widths (policy_kwargs net_arch)
        cfg = source[2]
        raise ValueError(
            f"init_from={init_from!r}: its policy network does not fit the run's (policy_kwargs must be the "
            f"source's {cfg['resolved_hyperparams'].get('policy_kwargs')!r}): {exc}"
        ) from None
    return {"init_from": init_from, "model_sha256": file_digest(path / "model.zip")}


def source_policy_state(
    model: BaseAlgorithm,
    algo: str,
    init_from: str,
    source: tuple[Any, Path, dict[str, Any]] | None = None,
    env_kwargs: dict[str, Any] | None = None,
) -> tuple[dict[str, Any], Path]:
    """(policy state dict, source directory) of ``init_from`` fitted to ``model``'s policy: the checks and the
    widening of :func:`initialise_from`, without loading it (the run's ``shield_anchor`` rebuilds its start policy
    from it)."""
    src, path, cfg = source if source is not None else read_source(init_from)
    if cfg["algo"] != algo:
        raise ValueError(f"init_from={init_from!r}: {path} was trained with algo={cfg['algo']!r}, the run is {algo!r}")
    widened = adds_shield_sensor(cfg.get("env_kwargs", {}), env_kwargs)
    spaces = [("action", model.action_space, src.action_space)]
    if not widened:
        spaces.insert(0, ("observation", model.observation_space, src.observation_space))
    for what, mine, theirs in spaces:
        if _space_facts(mine) != _space_facts(theirs):
            raise ValueError(
                f"init_from={init_from!r}: its {what} space is {_describe(theirs)}, the run's is {_describe(mine)} "
                f"(the env options that shape the {what}, such as coarse_size or wind_sensor, must be the source's: "
                "see its config.yaml)"
            )
    state = src.policy.state_dict()
    if widened:
        state = _widened(state, model.policy.state_dict(), int(src.observation_space.shape[0]))
    return state, path


def adds_shield_sensor(source: dict[str, Any], run: dict[str, Any] | None) -> bool:
    """Whether the run's env options ``run`` give the observation of the source's options ``source`` plus the
    shield sensor's slot (every other observation option equal)."""
    if run is None or not run.get("shield_sensor") or source.get("shield_sensor"):
        return False
    from uav_env.envs.slots import OPTIONS

    def value(kw: dict[str, Any], o: Any) -> Any:
        return kw.get(o.name, o.env_default if o.env_type is not None else o.default)

    return all(value(source, o) == value(run, o) for o in OPTIONS if o.name != "shield_sensor")


def _widened(state: dict[str, Any], target: dict[str, Any], n_obs: int) -> dict[str, Any]:
    """``state`` fitted to the shield sensor's new last slot: every input layer (a weight of ``n_obs`` columns)
    gets a zero column for the slot where ``target``'s has ``n_obs + 1`` (the plain MLP), and its columns twice
    then a zero one where ``target``'s has ``2 n_obs + 1`` (the ``shield_mode`` features, one block per mode:
    :mod:`agents.mode_features`)."""
    import torch

    out = dict(state)
    for key, w in state.items():
        t = target.get(key)
        if t is None or w.ndim != 2 or w.shape[1] != n_obs or t.shape[0] != w.shape[0]:
            continue
        zero = torch.zeros(w.shape[0], 1, dtype=w.dtype)
        if t.shape[1] == n_obs + 1:
            out[key] = torch.cat([w, zero], dim=1)
        elif t.shape[1] == 2 * n_obs + 1:
            out[key] = torch.cat([w, w, zero], dim=1)
    return out
