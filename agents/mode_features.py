"""Features that give the shield's two modes their own first layer (``policy_kwargs``
``features_extractor_class: shield_mode``): for an observation whose last slot is the shield sensor ``s`` (1 where
the env's shield checks the actions, 0 where it flies plain; the env option ``shield_sensor``), the features are
``[x * (1 - s), x * s, s]`` with ``x`` the observation without that slot. The network's first layers (actor and
critic) then hold one weight matrix per mode, and only the deeper layers are shared: training one mode no longer
moves the other's first layer, where a single sensor input can only shift it by a bias.

A run started from a policy trained without the sensor (``--init-from``) copies the source's first-layer weights
into both modes' columns (:func:`agents.training.init_from.source_policy_state`), so it starts flying both ways as
the source flies.
"""

from __future__ import annotations

import gymnasium as gym
import torch as th
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor


class ShieldModeFeatures(BaseFeaturesExtractor):
    """``obs`` of shape ``(batch, n)`` (its last slot the shield sensor, 0 or 1) to ``[x (1 - s), x s, s]`` of shape
    ``(batch, 2 n - 1)``. No parameters."""

    def __init__(self, observation_space: gym.spaces.Box) -> None:
        shape = getattr(observation_space, "shape", None)
        if not isinstance(observation_space, gym.spaces.Box) or shape is None or len(shape) != 1 or shape[0] < 2:
            raise ValueError(
                f"features_extractor_class='shield_mode' needs a flat Box observation with the shield sensor as its "
                f"last slot; got {observation_space!r}"
            )
        super().__init__(observation_space, features_dim=2 * int(shape[0]) - 1)

    def forward(self, observations: th.Tensor) -> th.Tensor:
        x, s = observations[:, :-1], observations[:, -1:]
        return th.cat([x * (1.0 - s), x * s, s], dim=1)
