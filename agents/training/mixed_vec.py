"""Training with the safety shield on in only part of the envs: SB3's ``VecEnv`` over two native vector envs side
by side, the first ``n - k`` envs flying plain and the last ``k`` with the continuous env's shield
(``EnvConfig.shield_legs``), stepped as one (run key ``shield_share``: ``k = round(n_envs * shield_share)``).

A policy trained only plain loops where the shield pushes it off its states; one trained only shielded leans on the
shield and flies plain into terrain. Both halves here draw from the same scenario pool, so one policy learns to fly
plain and to recover where the shield overrides it; it tells the halves apart only with the observation option
``shield_sensor`` (1 in the shielded half). Env ``i`` of the whole is env ``i`` (plain) or ``i - (n - k)`` (shielded)
of its half, seeded ``seed + i`` as in :class:`agents.training.sb3_vec.NativeVecEnv`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from agents.training.sb3_vec import NativeVecEnv


class ShieldMixVecEnv(VecEnv):
    """``plain`` and ``shielded`` (two :class:`NativeVecEnv` with the same spaces) as one ``VecEnv`` of
    ``plain.num_envs + shielded.num_envs`` envs, plain first."""

    def __init__(self, plain: NativeVecEnv, shielded: NativeVecEnv) -> None:
        for name, part in (("plain", plain), ("shielded", shielded)):
            if not isinstance(part, NativeVecEnv):
                raise ValueError(f"ShieldMixVecEnv needs two NativeVecEnv; {name} is a {type(part).__name__}")
        if plain.observation_space != shielded.observation_space or plain.action_space != shielded.action_space:
            raise ValueError(
                "ShieldMixVecEnv needs its two halves with the same spaces; got observation "
                f"{plain.observation_space} / {shielded.observation_space}, action {plain.action_space} / "
                f"{shielded.action_space}"
            )
        if plain.venv.config.shield_legs != 0 or shielded.venv.config.shield_legs < 1:
            raise ValueError(
                f"ShieldMixVecEnv needs the plain half without the shield and the other with it; got shield_legs="
                f"{plain.venv.config.shield_legs} and {shielded.venv.config.shield_legs}"
            )
        self.parts = (plain, shielded)
        self._split = plain.num_envs
        super().__init__(plain.num_envs + shielded.num_envs, plain.observation_space, plain.action_space)

    @property
    def episodes(self) -> int:
        """Episodes ended since construction, both halves."""
        return sum(p.episodes for p in self.parts)

    # ------------------------------------------------------------------ stepping
    def reset(self) -> VecEnvObs:
        seeds = list(self._seeds)
        for part, s in zip(self.parts, (seeds[: self._split], seeds[self._split :]), strict=True):
            if any(x is not None for x in s):
                part._seeds = s
        obs = np.concatenate([p.reset() for p in self.parts])
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self.parts[0].step_async(actions[: self._split])
        self.parts[1].step_async(actions[self._split :])

    def step_wait(self) -> VecEnvStepReturn:
        (o0, r0, d0, i0), (o1, r1, d1, i1) = (p.step_wait() for p in self.parts)
        return np.concatenate([o0, o1]), np.concatenate([r0, r1]), np.concatenate([d0, d1]), [*i0, *i1]

    def action_masks(self) -> np.ndarray:
        """(num_envs, 9) bool allowed moves (all True for continuous actions)."""
        return np.concatenate([p.action_masks() for p in self.parts])

    def get_state(self) -> dict[str, Any]:
        """Both halves' states (a checkpoint's; see ``agents.training.run_state``)."""
        return {"parts": [p.get_state() for p in self.parts]}

    def set_state(self, state: dict[str, Any]) -> None:
        if len(state.get("parts", ())) != 2:
            raise ValueError("this checkpoint's env state is not a shield mix's (two halves); resume it as it ran")
        for p, s in zip(self.parts, state["parts"], strict=True):
            p.set_state(s)
        self._reset_seeds()

    # ------------------------------------------------------------------ the rest of SB3's VecEnv API
    def close(self) -> None:
        for p in self.parts:
            p.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [*self.parts[0].get_images(), *(None for _ in range(self.parts[1].num_envs))]

    def _indices(self, indices: VecEnvIndices) -> list[int]:
        return list(self._get_indices(indices))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        values = [*self.parts[0].get_attr(attr_name), *self.parts[1].get_attr(attr_name)]
        return [values[i] for i in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(f"set_attr({attr_name!r}): the native vector env's envs share their attributes")

    def env_method(self, method_name: str, *args: Any, indices: VecEnvIndices = None, **kwargs: Any) -> list[Any]:
        if method_name != "action_masks":
            raise AttributeError(f"env_method({method_name!r}): the native vector env has only 'action_masks'")
        masks = self.action_masks()
        return [masks[i] for i in self._indices(indices)]

    def has_attr(self, attr_name: str) -> bool:
        return all(p.has_attr(attr_name) for p in self.parts)

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def seeds(self) -> Iterable[int | None]:
        return list(self._seeds)


NATIVE_LAYOUTS = (NativeVecEnv, ShieldMixVecEnv)  # the VecEnvs a checkpoint's run state is captured from
