"""Stable-Baselines3 over the native vector env: a ``VecEnv`` whose one ``step`` is one compiled kernel call for all
envs, instead of ``DummyVecEnv``'s Python loop over single envs and wrappers.

Gymnasium's vector API and SB3's differ in the autoreset: the native env runs in ``AutoresetMode.SAME_STEP`` here,
so an ended env is reset in the step that ended it and its last observation goes into
``infos[i]["terminal_observation"]``, with ``infos[i]["TimeLimit.truncated"]`` for a truncation (SB3 bootstraps on
it), exactly as ``DummyVecEnv`` over single envs gives (``tests/test_sb3_vec.py`` checks it step by step). Episode
returns and lengths go into ``infos[i]["episode"]`` as ``VecMonitor`` reports them, ``is_success`` with them, and
``action_masks()`` (through ``env_method``) serves sb3-contrib's MaskablePPO.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from agents.training.shield_penalty import ShieldPenalty
from uav_env.envs.vector import UAVTerrainVectorEnv


class NativeVecEnv(VecEnv):
    """SB3's ``VecEnv`` over a :class:`uav_env.envs.vector.UAVTerrainVectorEnv` (either id) made with
    ``autoreset_mode=AutoresetMode.SAME_STEP``. ``seed(s)`` then ``reset()`` seeds env i with ``s + i``, as
    ``DummyVecEnv`` does with its single envs. With ``penalty`` (:class:`agents.training.shield_penalty.ShieldPenalty`)
    each leg whose action fails the safety shield's test loses ``penalty.penalty`` reward; ``flagged`` and
    ``checked`` count those legs and all legs since the counters were last read
    (:func:`agents.training.shield_penalty.shield_flag_rate`)."""

    def __init__(self, venv: UAVTerrainVectorEnv, penalty: ShieldPenalty | None = None) -> None:
        if not isinstance(venv, UAVTerrainVectorEnv):
            raise ValueError(
                f"NativeVecEnv needs a uav_env UAVTerrainVectorEnv (or its discrete twin), got {type(venv).__name__}; "
                "wrap other gymnasium vector envs with SB3's own adapters"
            )
        if venv.autoreset_mode != AutoresetMode.SAME_STEP:
            raise ValueError(
                f"NativeVecEnv needs the vector env made with autoreset_mode=SAME_STEP, got {venv.autoreset_mode}"
            )
        if penalty is not None and venv.config.shield_legs:
            raise ValueError("the shield penalty is for envs that fly without the shield (shield_legs=0)")
        self.venv = venv
        self.penalty = penalty
        self.flagged = 0
        self.checked = 0
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self._actions: np.ndarray | None = None
        self._ep_return = np.zeros(self.num_envs)
        self._ep_length = np.zeros(self.num_envs, dtype=np.int64)
        self._t0 = time.time()
        self.episodes = 0  # episodes ended since construction (the pool's refresh clock)

    # ------------------------------------------------------------------ stepping
    def reset(self) -> VecEnvObs:
        seeds = self._seeds
        seed = None if all(s is None for s in seeds) else [s for s in seeds]
        obs, _ = self.venv.reset(seed=seed)
        self._reset_seeds()
        self._reset_options()
        self._ep_return[:] = 0.0
        self._ep_length[:] = 0
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        assert self._actions is not None
        flagged = None if self.penalty is None else self.penalty.flags(self.venv, self._actions)
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        self._actions = None
        if flagged is not None:
            rewards = rewards - self.penalty.penalty * flagged
            self.flagged += int(flagged.sum())
            self.checked += self.num_envs
        dones = terminated | truncated
        self._ep_return += rewards
        self._ep_length += 1
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        if dones.any():
            final = info["final_obs"]
            success = info["is_success"]
            now = round(time.time() - self._t0, 6)
            for i in np.flatnonzero(dones):
                infos[i] = {
                    "terminal_observation": final[i],
                    "TimeLimit.truncated": bool(truncated[i] and not terminated[i]),
                    "is_success": bool(success[i]),
                    "episode": {"r": float(self._ep_return[i]), "l": int(self._ep_length[i]), "t": now},
                }
            self._ep_return[dones] = 0.0
            self._ep_length[dones] = 0
            self.episodes += int(dones.sum())
        return obs, rewards.astype(np.float32), dones, infos

    def action_masks(self) -> np.ndarray:
        """(num_envs, 9) bool allowed moves (all True for continuous actions)."""
        return self.venv.action_masks()

    def get_state(self) -> dict[str, Any]:
        """The vector env's state and the episode statistics (a checkpoint's; see ``agents.training.run_state``)."""
        return {
            "venv": self.venv.get_state(),
            "ep_return": self._ep_return.copy(),
            "ep_length": self._ep_length.copy(),
            "episodes": self.episodes,
            "flags": np.array([self.flagged, self.checked], dtype=np.int64),
        }

    def set_state(self, state: dict[str, Any]) -> None:
        self.venv.set_state(state["venv"])
        self._ep_return[:] = state["ep_return"]
        self._ep_length[:] = state["ep_length"]
        self.episodes = int(state["episodes"])
        self.flagged, self.checked = (int(v) for v in state.get("flags", (0, 0)))
        self._reset_seeds()

    # ------------------------------------------------------------------ the rest of SB3's VecEnv API
    def close(self) -> None:
        self.venv.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        frames = self.venv.render() if self.venv.render_mode == "rgb_array" else None
        return [frames[0] if frames and i == 0 else None for i in range(self.num_envs)]

    def _indices(self, indices: VecEnvIndices) -> list[int]:
        return list(self._get_indices(indices))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        if attr_name == "render_mode":
            return [self.venv.render_mode for _ in self._indices(indices)]
        if not hasattr(self.venv, attr_name):
            raise AttributeError(f"the native vector env has no attribute {attr_name!r}")
        value = getattr(self.venv, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        raise AttributeError(f"set_attr({attr_name!r}): the native vector env's envs share their attributes")

    def env_method(self, method_name: str, *args: Any, indices: VecEnvIndices = None, **kwargs: Any) -> list[Any]:
        idx = self._indices(indices)
        if method_name == "action_masks":
            masks = self.venv.action_masks()
            return [masks[i] for i in idx]
        raise AttributeError(f"env_method({method_name!r}): the native vector env has only 'action_masks'")

    def has_attr(self, attr_name: str) -> bool:
        return attr_name == "action_masks" or hasattr(self.venv, attr_name)

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._indices(indices)]

    def seeds(self) -> Iterable[int | None]:
        return list(self._seeds)
