"""Native vector envs: ``num_envs`` UAVs stepped as arrays by one compiled kernel call per step (no Python loop
over envs, except to draw new random scenarios for the envs that reset), with Gymnasium's next-step autoreset.

Env i behaves exactly as a single :class:`uav_env.envs.env.UAVTerrainEnv` reset with ``seed + i`` (the same kernels
and world tables), which ``tests/test_vector_env.py`` checks env by env.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from uav_env.envs import _env_kernels as K
from uav_env.envs import _step_kernels as S
from uav_env.envs.env import EnvConfig, action_space, draw_scenario, options_switch_scenario, resolve_scenario
from uav_env.envs.world_table import WorldTable, reset_states, world_of
from uav_env.world.metrics import path_metrics
from uav_env.world.scenario import Scenario


class UAVTerrainVectorEnv(VectorEnv):
    """``num_envs`` copies of ``UAVTerrain-v0`` (continuous actions, (num_envs, 2) float32) stepped together.

    Args:
        num_envs: number of envs.
        max_episode_steps: truncation limit of every env (``make_vec`` passes the registered value).
        render_mode: None or ``"rgb_array"`` (``render()`` returns a tuple with env 0's frame).
        final_metrics: add ``info["path_metrics"]`` (dicts, for the envs whose episode ended) at a Python cost per
            ended episode; off by default so that stepping stays array-only.
        threads: spread the envs over numba's threads (same results; pays off only on idle cores: on a busy
            machine the threads' barrier costs more than it saves).
        **config: the single env's options (:class:`uav_env.envs.env.EnvConfig`, ``max_steps`` excluded).

    Step infos (arrays over envs, each with its ``_key`` mask of the envs that stepped): ``is_success``,
    ``collision_code`` (index into ``uav_env.envs.env.COLLISIONS``), ``threat``, ``reward_terms`` (``cost``,
    ``goal``, ``crash``), ``step``, ``time_s`` (each env's simulated flight time, as the single env's).
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["rgb_array"],
        "render_fps": 10,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }
    discrete: ClassVar[bool] = False

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int = 1000,
        render_mode: str | None = None,
        final_metrics: bool = False,
        threads: bool = False,
        **config: Any,
    ) -> None:
        if not (isinstance(num_envs, int | np.integer) and num_envs >= 1):
            raise ValueError(f"num_envs={num_envs!r} must be an integer >= 1")
        if "max_steps" in config:
            raise ValueError("pass max_episode_steps to the vector env, not max_steps")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r} must be None or 'rgb_array'")
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.final_metrics = bool(final_metrics)
        self.config = EnvConfig.from_kwargs({**config, "max_steps": int(max_episode_steps)})
        self.max_episode_steps = self.config.max_steps
        self.obs_type = self.config.observation_type()
        self.single_observation_space = self.obs_type.space()
        self.single_action_space = action_space(self.discrete)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = action_space(self.discrete, self.num_envs)  # what batch_space gives, fast sampling
        self._fixed = resolve_scenario(self.config.scenario)
        if self._fixed is not None:
            world_of(self._fixed, self.discrete)
        self._cfg = self.obs_type.cfg(self.config.goal_bonus, self.config.crash_penalty)
        n = self.num_envs
        self._rngs: list[np.random.Generator] = [seeding.np_random(None)[0] for _ in range(n)]
        self._fst = np.zeros((n, K.N_FST))
        self._ist = np.zeros((n, 6), dtype=np.int64)
        self._obs = np.zeros((n, self.obs_type.size), dtype=np.float32)
        self._outf = np.zeros((n, 5))
        self._outi = np.zeros((n, 2), dtype=np.int64)
        self._act_f = np.zeros((n, 2))
        self._act_i = np.zeros(n, dtype=np.int64)
        self._autoreset = np.zeros(n, dtype=np.bool_)
        self._world_ids = np.zeros(n, dtype=np.int64)
        self.scenarios: list[Scenario] = []
        self._table: WorldTable | None = None
        self._paths = np.zeros((n, self.max_episode_steps + 1, 3)) if self.final_metrics else None
        self._renderer: Any = None
        self._parallel = bool(threads)
        self._step_fn = S.step_par if self._parallel else S.step

    # ------------------------------------------------------------------ scenarios
    def _draw(self, envs: Sequence[int] | np.ndarray) -> None:
        """New scenarios for ``envs`` (random draws from their own generators, or the fixed one) and the table."""
        for i in envs:
            old = self.scenarios[i]
            if old is not None and old is not self._fixed:  # a random draw of ours: free its grids now
                old.clear_cache()
            self.scenarios[i] = draw_scenario(self.config, self._fixed, self._rngs[i])
        worlds = [world_of(s, self.discrete) for s in self.scenarios]
        if self._table is None or len(self._table.worlds) != 1 or any(w is not self._table.worlds[0] for w in worlds):
            self._table = WorldTable(worlds)
        self._world_ids = np.array([self._table.index[id(w)] for w in worlds], dtype=np.int64)

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every env; an int ``seed`` seeds env i with ``seed + i`` (as SyncVectorEnv), a list one each."""
        n = self.num_envs
        seeds: list[int | None] = [None] * n
        if isinstance(seed, int | np.integer):
            seeds = [int(seed) + i for i in range(n)]
        elif seed is not None:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed has {len(seeds)} entries; it must have num_envs={n}")
        for i, s in enumerate(seeds):
            if s is not None:
                self._rngs[i] = seeding.np_random(s)[0]
        if options_switch_scenario(options):
            self._fixed = resolve_scenario(options["scenario"])  # type: ignore[index]
        if self._fixed is None or len(self.scenarios) != n or any(s is not self._fixed for s in self.scenarios):
            self.scenarios = [self._fixed] * n if self._fixed is not None else [None] * n  # type: ignore[list-item]
            self._draw(range(n))
        everyone = np.ones(n, dtype=np.bool_)
        assert self._table is not None
        reset_states(self._table, self._world_ids, self.discrete, self._fst, self._ist, everyone)
        self.obs_type.observe(self._table, self._cfg, self._fst, self._ist, everyone, self._obs, self._parallel)
        if self._paths is not None:
            self._paths[:, 0] = self._fst[:, :3]
        self._autoreset[:] = False
        return self._obs.copy(), {}

    # ------------------------------------------------------------------ stepping
    def _set_actions(self, actions: Any) -> None:
        n = self.num_envs
        if self.discrete:
            a = np.asarray(actions)
            if a.shape != (n,) or a.dtype.kind not in "iu" or a.min() < 0 or a.max() > 8:
                raise ValueError(f"actions must be {n} integers in [0, 9), got shape {a.shape} dtype {a.dtype}")
            self._act_i[:] = a
            return
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (n, 2) or not np.abs(a).max() <= 1.0:  # NaN fails the comparison too
            raise ValueError(f"actions must be ({n}, 2) finite numbers in [-1, 1] (NaN or out of range found)")
        self._act_f[:] = a

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self._table is None:
            raise RuntimeError("call reset() before step()")
        self._set_actions(actions)
        # A fresh array each step (every row is written below: stepped or reset), instead of copying a buffer.
        self._obs = np.empty_like(self._obs)
        resetting = self._autoreset
        if resetting.any():
            idx = np.flatnonzero(resetting)
            if self._fixed is None:
                self._draw(idx)
            reset_states(self._table, self._world_ids, self.discrete, self._fst, self._ist, idx)
            self.obs_type.observe(self._table, self._cfg, self._fst, self._ist, resetting, self._obs, self._parallel)
            if self._paths is not None:
                self._paths[idx, 0] = self._fst[idx, :3]
        active = ~resetting
        fpar, ipar, heights, objs, gbits = self._table.args()
        self._step_fn(self.discrete, self._act_f, self._act_i, active, fpar, ipar, heights, objs, gbits, self._cfg,
               self._fst, self._ist, self._obs, self._outf, self._outi)  # fmt: skip
        outf, outi = self._outf, self._outi
        success = active & (outi[:, 1] != 0)
        terminated = active & (success | (outi[:, 0] != 0))
        steps = self._ist[:, 4]
        truncated = active & ~terminated & (steps >= self.max_episode_steps)
        rewards = np.where(active, outf[:, 0], 0.0)
        infos: dict[str, Any] = {
            "is_success": success,
            "_is_success": active,
            "collision_code": np.where(active, outi[:, 0], 0),
            "_collision_code": active,
            "threat": outf[:, 4].copy(),
            "_threat": active,
            "reward_terms": {"cost": outf[:, 1].copy(), "goal": outf[:, 2].copy(), "crash": outf[:, 3].copy()},
            "_reward_terms": active,
            "step": steps.copy(),
            "_step": active,
            "time_s": self._fst[:, 5].copy(),
            "_time_s": active,
        }
        done = terminated | truncated
        if self._paths is not None:
            idx = np.flatnonzero(active)
            self._paths[idx, steps[idx]] = self._fst[idx, :3]
            if done.any():
                metrics = np.full(self.num_envs, None, dtype=object)
                for i in np.flatnonzero(done):
                    metrics[i] = path_metrics(self.scenarios[i], self._paths[i, : steps[i] + 1]).as_dict()
                infos["path_metrics"], infos["_path_metrics"] = metrics, done.copy()
        self._autoreset = done
        return self._obs, rewards, terminated, truncated, infos

    def action_masks(self) -> np.ndarray:
        """(num_envs, 9) bool allowed discrete moves (all True for continuous actions)."""
        out = np.ones((self.num_envs, 9), dtype=np.bool_)
        if self.discrete and self._table is not None:
            fpar, ipar, heights, objs, gbits = self._table.args()
            S.masks(fpar, ipar, heights, objs, gbits, self._fst, self._ist, out)
        return out

    def render(self) -> tuple[np.ndarray, ...] | None:
        """A tuple with env 0's frame (``rgb_array``): its scenario, weather and the current position."""
        if self.render_mode is None or self._table is None:
            return None
        from uav_env.viz.env_render import FrameRenderer

        if self._renderer is None:
            self._renderer = FrameRenderer("rgb_array", self.config.render_size, self.config.render_3d)
        s = self.scenarios[0]
        steps = int(self._ist[0, 4])
        path = self._paths[0, : steps + 1] if self._paths is not None else self._fst[:1, :3]
        t = float(self._fst[0, 5])
        return (self._renderer.draw(s, path, t, f"env 0 of {self.num_envs}: step {steps}"),)

    def close_extras(self, **kwargs: Any) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class UAVTerrainDiscreteVectorEnv(UAVTerrainVectorEnv):
    """``num_envs`` copies of ``UAVTerrainDiscrete-v0`` ((num_envs,) int actions in [0, 9)); see
    :class:`UAVTerrainVectorEnv` and ``action_masks``."""

    discrete: ClassVar[bool] = True
