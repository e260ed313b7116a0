"""The SB3 algorithms by name and the SB3 objects a run config names in YAML (``policy_kwargs``' activation,
``action_noise``): imported on call, so that ``agents`` stays light to import; below the loader and the training
config, which both use them."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from stable_baselines3.common.base_class import BaseAlgorithm
    from stable_baselines3.common.noise import NormalActionNoise


def algorithms() -> dict[str, type[BaseAlgorithm]]:
    """The SB3 algorithm classes by name (imported on call, so that ``agents`` stays light to import)."""
    from sb3_contrib import MaskablePPO
    from stable_baselines3 import DQN, PPO, SAC, TD3

    return {"ppo": PPO, "sac": SAC, "td3": TD3, "dqn": DQN, "maskable_ppo": MaskablePPO}


def action_noise(spec: Any, action_space: Any) -> NormalActionNoise | None:
    """SB3's action noise from the YAML ``action_noise: {normal: sigma}`` (None when there is none)."""
    if not spec:
        return None
    if not (isinstance(spec, dict) and set(spec) == {"normal"} and isinstance(spec["normal"], int | float)):
        raise ValueError(f"hyperparameter action_noise={spec!r} must be a mapping {{'normal': sigma}}")
    from stable_baselines3.common.noise import NormalActionNoise

    dim = action_space.shape[0]
    return NormalActionNoise(np.zeros(dim), float(spec["normal"]) * np.ones(dim))


def learning_rate(hyper: dict[str, Any]) -> Any:
    """SB3's ``learning_rate`` of the hyperparameters: the constant ``learning_rate`` (the algorithm's default
    where there is none: None), or with the run key ``learning_rate_final`` a linear decay from ``learning_rate``
    at the run's first step to ``learning_rate_final`` at its last (SB3's ``LinearSchedule`` of the progress; the
    pair is checked by ``agents.training.config.check_learning_rate_final``)."""
    lr = hyper.get("learning_rate")
    final = hyper.get("learning_rate_final")
    if final is None:
        return lr
    from stable_baselines3.common.utils import LinearSchedule

    return LinearSchedule(float(lr), float(final), 1.0)


def activations() -> dict[str, Any]:
    """The activation functions a YAML ``policy_kwargs`` may name."""
    import torch

    return {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU, "elu": torch.nn.ELU, "leaky_relu": torch.nn.LeakyReLU}


def features_extractors() -> dict[str, Any]:
    """The features extractors a YAML ``policy_kwargs`` may name (``features_extractor_class``)."""
    from agents.mode_features import ShieldModeFeatures

    return {"shield_mode": ShieldModeFeatures}


def policy_kwargs(kw: dict[str, Any]) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` from a YAML mapping: ``activation_fn`` given by name (:func:`activations`, as
    rl-baselines3-zoo writes ``nn.ReLU``) and ``features_extractor_class`` by name (:func:`features_extractors`);
    a name it does not know is a ValueError listing them."""
    out = dict(kw)
    extractor = out.get("features_extractor_class")
    if extractor is not None:
        known = features_extractors()
        if extractor not in known:
            raise ValueError(f"policy_kwargs features_extractor_class={extractor!r} is not one of {sorted(known)}")
        out["features_extractor_class"] = known[extractor]
    table = activations()
    act = out.get("activation_fn")
    if isinstance(act, str):
        name = act.removeprefix("nn.").lower().replace("leakyrelu", "leaky_relu")
        if name not in table:
            raise ValueError(f"policy_kwargs activation_fn={act!r} is not one of {sorted(table)}")
        out["activation_fn"] = table[name]
    return out
