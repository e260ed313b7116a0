"""Native vector envs: ``num_envs`` UAVs stepped as arrays by one compiled kernel call per step (no Python loop
over envs, except to draw new random scenarios for the envs that reset), with Gymnasium's next-step autoreset.

Env i behaves exactly as a single :class:`uav_env.envs.env.UAVTerrainEnv` reset with ``seed + i`` (the same kernels
and world tables), which ``tests/test_vector_env.py`` checks env by env.

For training: ``pool=`` (a :class:`uav_env.envs.pool.WorldPool`) makes each reset draw one of the pool's packed
worlds with the env's generator (microseconds, instead of a new random scenario); worlds that carry a shaping
potential (:func:`uav_env.envs.world_table.with_potential`) add F = gamma Phi(s') - Phi(s) to the reward inside the
compiled step (``shaping_gamma``); ``autoreset_mode=AutoresetMode.SAME_STEP`` resets an ended env in the step that
ended it (``info["final_obs"]``), as Stable-Baselines3's vec envs do.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from uav_env.envs import _env_kernels as K
from uav_env.envs import _step_kernels as S
from uav_env.envs.env import (
    EnvConfig,
    action_space,
    check_dead_ends,
    draw_scenario,
    options_switch_scenario,
    resolve_scenario,
    stuck_envs,
)
from uav_env.envs.pool import WorldPool
from uav_env.envs.potentials import PotentialFn
from uav_env.envs.reward import check_shaping_gamma
from uav_env.envs.world_table import State, StepOut, World, WorldTable, reset_states, with_potential, world_of
from uav_env.world.memory import check_allocation
from uav_env.world.metrics import path_metrics
from uav_env.world.scenario import Scenario

VECTOR_BYTES_PER_ENV = 3500
"""Bytes per env of the vector env beside its observations (its generator, state and step arrays; measured 3.2 kB),
plus 16 bytes per observation slot (the observation buffers and the batches handed out): 6.2 kB per env measured
with 251 slots after a step, 7.5 kB estimated."""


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
        pool: draw each reset's world from this pool (with the env's generator) instead of ``scenario``/``dem``.
        pool_pinned: env i flies pool world ``i % pool.size`` at every reset (an evaluation over fixed scenarios).
        potential: for fresh scenarios (no pool), ``scenario -> (values, palt_legs[, dead_below])`` of the shaping
            potential (:func:`uav_env.envs.world_table.with_potential`), built at each draw; pool worlds carry their
            own.
        shaping_gamma: the discount of the in-kernel shaping (the agent's gamma), in (0, 1].
        shape_rewards: whether worlds that carry a potential add its shaping to the reward (default: when
            ``potential=`` or a pool is given; a potential that only feeds ``field_sensor`` does not shape).
        autoreset_mode: ``AutoresetMode.NEXT_STEP`` (Gymnasium's default) or ``AutoresetMode.SAME_STEP``.
        **config: the single env's options (:class:`uav_env.envs.env.EnvConfig`, ``max_steps`` excluded).

    Step infos (arrays over envs, each with its ``_key`` mask of the envs that stepped): ``is_success``,
    ``collision_code`` (index into ``uav_env.envs.env.COLLISIONS``), ``threat``, ``reward_terms`` (``cost``,
    ``goal``, ``crash``, and ``shaping`` for shaped worlds), ``step``, ``time_s`` (each env's simulated flight
    time, as the single env's), ``leg`` (``duration_s`` and ``energy_j`` of each env's leg); with SAME_STEP,
    ``final_obs`` ((n, size) array, rows of the envs that ended); ``no_move_left`` (discrete env with
    ``dead_end_masks``, only in a step where it happens: the envs whose masks left no move, truncated there with
    nothing flown: the goal is unreachable from their state).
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
        pool: WorldPool | None = None,
        pool_pinned: bool = False,
        potential: PotentialFn | None = None,
        shaping_gamma: float = 1.0,
        shape_rewards: bool | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        **config: Any,
    ) -> None:
        if not (isinstance(num_envs, int | np.integer) and not isinstance(num_envs, bool) and num_envs >= 1):
            raise ValueError(f"num_envs={num_envs!r} must be an integer >= 1")
        if not (
            isinstance(max_episode_steps, int | np.integer)
            and not isinstance(max_episode_steps, bool)
            and max_episode_steps >= 1
        ):
            raise ValueError(f"max_episode_steps={max_episode_steps!r} must be an integer >= 1")
        if "max_steps" in config:
            raise ValueError("pass max_episode_steps to the vector env, not max_steps")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r} must be None or 'rgb_array'")
        modes = (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)
        mode = next((m for m in modes if autoreset_mode in (m, m.value)), None)
        if mode is None:
            raise ValueError(f"autoreset_mode={autoreset_mode!r} must be one of {[m.value for m in modes]}")
        check_shaping_gamma(shaping_gamma)
        if pool is not None and not isinstance(pool, WorldPool):
            raise ValueError(f"pool={pool!r} must be a uav_env.envs.pool.WorldPool")
        if pool is not None and pool.discrete != self.discrete:
            raise ValueError(f"pool has discrete={pool.discrete} worlds; {type(self).__name__} needs {self.discrete}")
        if pool is not None and potential is not None:
            raise ValueError("give potential= only without a pool (pool worlds carry their own potentials)")
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.autoreset_mode = mode
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.final_metrics = bool(final_metrics)
        self.pool = pool
        self.pool_pinned = bool(pool_pinned)
        self.config = EnvConfig.from_kwargs({**config, "max_steps": int(max_episode_steps)})
        self._shape = bool(shape_rewards) if shape_rewards is not None else (potential is not None or pool is not None)
        self.potential = potential
        self.max_episode_steps = self.config.max_steps
        self.obs_type = self.config.observation_type()
        self.config.check_env_kind(self.discrete)
        check_allocation(  # each env's generator, state, spaces and observation buffers: before they are made
            "vector env envs (num_envs)",
            (self.num_envs,),
            VECTOR_BYTES_PER_ENV + 16 * self.obs_type.size,
            "lower num_envs",
        )
        self.single_observation_space = self.obs_type.space()
        self.single_action_space = action_space(self.discrete)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = action_space(self.discrete, self.num_envs)  # what batch_space gives, fast sampling
        if pool is not None:
            check_dead_ends(self.config, pool.worlds)
        self._fixed = resolve_scenario(self.config.scenario, self.config.wind_fields()) if pool is None else None
        if self._fixed is not None:
            self._world(self._fixed)
        self._cfg = self.obs_type.kernel_cfg(self.config.reward(float(shaping_gamma), self._shape))
        self.config.set_action_options(self._cfg)
        self._cfg = self.config.with_weather(self._cfg)
        n = self.num_envs
        self._weather_rng = seeding.np_random(None)[0]  # the turbulence's draws, all envs at once (seeded at reset)
        self._rngs: list[np.random.Generator] = [seeding.np_random(None)[0] for _ in range(n)]
        self._state = State.zeros(n)
        self._out = StepOut.zeros(n, self.obs_type.size)
        self._act_f = np.zeros((n, 2))
        self._act_i = np.zeros(n, dtype=np.int64)
        self._autoreset = np.zeros(n, dtype=np.bool_)
        self._world_ids = np.zeros(n, dtype=np.int64)
        self._scenarios: list[Scenario | None] = []
        self._pool_version = -1
        self._table: WorldTable | None = None
        self._paths = None
        if self.final_metrics:  # the flown paths, for path_metrics at each episode's end: bounded memory first
            shape = (n, self.max_episode_steps + 1, 3)
            check_allocation(
                "vector env trajectory buffers (num_envs, max_episode_steps + 1, 3)",
                shape,
                np.float64,
                "lower max_episode_steps or num_envs, or final_metrics=False",
            )
            self._paths = np.zeros(shape)
        self._renderer: Any = None
        self._parallel = bool(threads)
        self._step_fn = S.step_par if self._parallel else S.step

    # ------------------------------------------------------------------ scenarios
    @property
    def scenarios(self) -> list[Scenario]:
        """The scenario each env flies now."""
        if self.pool is not None and self._table is not None:
            return [self._table.worlds[w].scenario for w in self._world_ids]
        return list(self._scenarios)  # type: ignore[arg-type]

    def _world(self, s: Scenario) -> World:
        """The packed world of a scenario (with its potential when ``potential`` is set), cached on it."""
        if self.potential is None:  # the plain world, or the field_sensor's (the single env's own cached world)
            return self.config.sensed_world(s, self.discrete)
        fn = self.potential
        out = s.cached(
            ("env_world_shaped", self.discrete, fn), lambda: with_potential(world_of(s, self.discrete), *fn(s))
        )
        check_dead_ends(self.config, [out])
        return out

    def _draw(self, envs: Sequence[int] | np.ndarray) -> None:
        """New scenarios for ``envs`` (random draws from their own generators, or the fixed one) and the table."""
        if self.pool is not None:
            self._draw_from_pool(np.asarray(envs, dtype=np.int64))
            return
        for i in envs:
            old = self._scenarios[i]
            if old is not None and old is not self._fixed:  # a random draw of ours: free its grids now
                old.clear_cache()
            self._scenarios[i] = draw_scenario(self.config, self._fixed, self._rngs[i])
        worlds = [self._world(s) for s in self._scenarios]  # type: ignore[arg-type]
        if self._table is None or len(self._table.worlds) != 1 or any(w is not self._table.worlds[0] for w in worlds):
            self._table = WorldTable(worlds)
        self._world_ids = np.array([self._table.index[id(w)] for w in worlds], dtype=np.int64)

    def _draw_from_pool(self, envs: np.ndarray) -> None:
        """Each env of ``envs`` draws a pool slot with its own generator; the table follows the pool's contents."""
        pool = self.pool
        assert pool is not None
        if self._table is None or self._pool_version != pool.version:
            # worlds still flown by envs that are not resetting stay in the table (after the pool's slots)
            resetting = np.zeros(self.num_envs, dtype=np.bool_)
            resetting[envs] = True
            flying = [] if self._table is None else [self._table.worlds[w] for w in self._world_ids]
            kept = [w for i, w in enumerate(flying) if not resetting[i]]
            worlds = pool.worlds + kept  # the new table copies only the worlds it does not hold yet
            self._table = WorldTable(worlds, spare=1.0) if self._table is None else self._table.updated(worlds)
            if flying:  # the envs that go on flying keep their worlds, under their new ids
                ids = [0 if resetting[i] else self._table.index[id(w)] for i, w in enumerate(flying)]
                self._world_ids = np.array(ids, dtype=np.int64)
                self._state.ist[:, K.IS_WORLD] = self._world_ids
            self._pool_version = pool.version
        size = pool.size
        if self.pool_pinned:
            self._world_ids[envs] = envs % size
            return
        for i in envs:
            self._world_ids[i] = self._rngs[i].integers(size)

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
            if self.pool is not None:
                raise ValueError("reset(options={'scenario': ...}) switches the scenario of an env without a pool")
            self._fixed = resolve_scenario(options["scenario"], self.config.wind_fields())  # type: ignore[index]
        if self.pool is not None:
            self._draw(np.arange(n))
        elif self._fixed is None or len(self._scenarios) != n or any(s is not self._fixed for s in self._scenarios):
            self._scenarios = [self._fixed] * n if self._fixed is not None else [None] * n
            self._draw(range(n))
        everyone = np.ones(n, dtype=np.bool_)
        assert self._table is not None
        reset_states(self._table, self._world_ids, self.discrete, self._state, everyone)
        if self.config.turbulence is not None or self.config.gusts is not None:  # seeded from env 0's generator
            self._weather_rng = np.random.default_rng(int(self._rngs[0].integers(2**63)))
            self._start_weather(everyone)
        self.obs_type.observe(self._table, self._cfg, self._state, everyone, self._out.obs, self._parallel)
        if self._paths is not None:
            self._paths[:, 0] = self._state.fst[:, :3]
        self._autoreset[:] = False
        return self._out.obs.copy(), {}

    # ------------------------------------------------------------------ stepping
    def _set_actions(self, actions: Any) -> None:
        n = self.num_envs
        if self.discrete:
            a = np.asarray(actions)
            if a.shape != (n,) or a.dtype.kind not in "iu":
                raise ValueError(f"actions must be ({n},) integers in [0, 9), got shape {a.shape} dtype {a.dtype}")
            bad = np.flatnonzero((a < 0) | (a > 8))
            if bad.size:
                raise ValueError(f"actions must be integers in [0, 9): env {bad[0]} has {a[bad[0]].item()!r}")
            self._act_i[:] = a
            return
        try:
            a = np.asarray(actions, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"actions must be ({n}, 2) numbers in [-1, 1], got {actions!r:.80}") from None
        if a.shape != (n, 2):
            raise ValueError(f"actions must have shape ({n}, 2), got shape {a.shape}")
        if not np.abs(a).max() <= 1.0:  # NaN fails the comparison too
            e = int(np.flatnonzero(~(np.abs(a) <= 1.0).all(axis=1))[0])
            raise ValueError(f"actions must be finite numbers in [-1, 1]: env {e} has {a[e].tolist()}")
        self._act_f[:] = a

    def _reset_envs(self, mask: np.ndarray, obs: np.ndarray) -> None:
        """Start new episodes in the envs of the bool ``mask``, writing their observations into ``obs``."""
        idx = np.flatnonzero(mask)
        if self._fixed is None:
            self._draw(idx)
        assert self._table is not None
        reset_states(self._table, self._world_ids, self.discrete, self._state, idx)
        self._start_weather(mask)
        self.obs_type.observe(self._table, self._cfg, self._state, mask, obs, self._parallel)
        if self._paths is not None:
            self._paths[idx, 0] = self._state.fst[idx, :3]

    def _start_weather(self, mask: np.ndarray) -> None:
        """New weather for the envs of ``mask`` at the start of their episodes: no gusts yet, and a turbulence state
        drawn from the stationary law (nothing to do in calm air)."""
        if self.config.turbulence is None and self.config.gusts is None:
            return
        idx = np.flatnonzero(mask)
        wst = self._state.wst[idx]
        self.config.start_weather(wst, self._weather_rng)  # and each episode's severity, when there are several
        self._state.wst[idx] = wst

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if self._table is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        self._set_actions(actions)
        # A fresh array each step (every row is written below: stepped or reset), instead of copying a buffer.
        previous = self._out.obs
        out = self._out = StepOut(np.empty_like(previous), self._out.outf, self._out.outi)
        resetting = self._autoreset
        if resetting.any():
            self._reset_envs(resetting, out.obs)
        active = ~resetting
        stuck = self._stuck(active)  # no move left: these envs end here, nothing flown
        if self.config.turbulence is not None:  # the normals of every env's turbulence step
            self._state.wst[:, K.WS_N0 : K.WS_N0 + 5] = self._weather_rng.standard_normal((self.num_envs, 5))
        if self.config.gusts is not None:  # the uniforms of every env's gust arrival and shape
            self._state.wst[:, K.WS_GU : K.WS_GU + 12] = self._weather_rng.random((self.num_envs, 12))
        flown = active & ~stuck if stuck is not None else active
        self._step_fn(self.discrete, self._act_f, self._act_i, flown, self._table.tables, self._cfg, self._state, out)
        outf, outi, fst = out.outf, out.outi, self._state.fst
        if stuck is not None:
            outf[stuck], outi[stuck], out.obs[stuck] = 0.0, 0, previous[stuck]
        success = active & (outi[:, K.O_SUCCESS] != 0)
        terminated = active & (success | (outi[:, K.O_CODE] != 0))
        steps = self._state.ist[:, K.IS_STEP]
        truncated = active & ~terminated & (steps >= self.max_episode_steps)
        if stuck is not None:
            truncated |= stuck
        rewards = np.where(active, outf[:, K.O_REWARD], 0.0)
        terms = {"cost": outf[:, K.O_COST].copy(), "goal": outf[:, K.O_GOAL].copy(), "crash": outf[:, K.O_CRASH].copy()}
        if self._shape:
            terms["shaping"] = outf[:, K.O_SHAPING].copy()
        infos: dict[str, Any] = {
            "is_success": success,
            "_is_success": active,
            "collision_code": np.where(active, outi[:, K.O_CODE], 0),
            "_collision_code": active,
            "threat": outf[:, K.O_THREAT].copy(),
            "_threat": active,
            "reward_terms": terms,
            "_reward_terms": active,
            "step": steps.copy(),
            "_step": active,
            "time_s": fst[:, K.FS_T].copy(),
            "_time_s": active,
            "leg": {"duration_s": outf[:, K.O_DURATION].copy(), "energy_j": outf[:, K.O_ENERGY].copy()},
            "_leg": active,
        }
        if stuck is not None and stuck.any():
            infos["no_move_left"], infos["_no_move_left"] = stuck, stuck.copy()
        done = terminated | truncated
        if self._paths is not None:
            idx = np.flatnonzero(active)
            self._paths[idx, steps[idx]] = fst[idx, :3]
            flew = done & (steps > 0)  # (an env whose first step found no move left has no path)
            if flew.any():
                metrics = np.full(self.num_envs, None, dtype=object)
                scenarios = self.scenarios
                for i in np.flatnonzero(flew):
                    metrics[i] = path_metrics(scenarios[i], self._paths[i, : steps[i] + 1]).as_dict()
                infos["path_metrics"], infos["_path_metrics"] = metrics, flew
        if self.autoreset_mode == AutoresetMode.SAME_STEP:
            if done.any():
                infos["final_obs"], infos["_final_obs"] = out.obs.copy(), done
                self._reset_envs(done, out.obs)
            self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        else:
            self._autoreset = done
        return out.obs, rewards, terminated, truncated, infos

    def get_state(self) -> dict[str, Any]:
        """The envs' state (a checkpoint of a pool-driven training run; fixed and pool worlds only, whose worlds
        the caller restores first): states, worlds, generators, pending resets and the last observations."""
        if self._table is None:
            raise gym.error.ResetNeeded("call reset() before get_state()")
        worlds = self._table.worlds
        return {
            "fst": self._state.fst.copy(),
            "ist": self._state.ist.copy(),
            "wst": self._state.wst.copy(),
            "world_ids": self._world_ids.copy(),
            "rngs": [r.bit_generator.state for r in self._rngs],
            "weather_rng": self._weather_rng.bit_generator.state,
            "autoreset": self._autoreset.copy(),
            "obs": self._out.obs.copy(),
            "worlds": [worlds[w] for w in self._world_ids],
            "pool_version": self._pool_version,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Restore :meth:`get_state` (after the pool, when there is one, got its worlds back from the same
        pickle, so that the envs' worlds are the pool's own objects)."""
        n = self.num_envs
        if len(state["rngs"]) != n:
            raise ValueError(f"the state has {len(state['rngs'])} envs; this vector env has num_envs={n}")
        if self.pool is not None:  # the envs' worlds: the pool's, or retired ones still flown (pickled with it)
            worlds = state["worlds"]
            kept = [w for w in worlds if not any(w is p for p in self.pool.worlds)]
            self._table = WorldTable(list(self.pool.worlds) + kept)
            self._world_ids = np.array([self._table.index[id(w)] for w in worlds], dtype=np.int64)
            self._pool_version = self.pool.version
        else:
            self.reset()
            self._world_ids = np.asarray(state["world_ids"], dtype=np.int64).copy()
        self._state.fst[:] = state["fst"]
        self._state.ist[:] = state["ist"]
        if "wst" in state:  # (states saved before the weather state have none; or before its severity column)
            wst = np.asarray(state["wst"])
            self._state.wst[:, : wst.shape[1]] = wst
        self._state.ist[:, K.IS_WORLD] = self._world_ids
        for r, s in zip(self._rngs, state["rngs"], strict=True):
            r.bit_generator.state = s
        if "weather_rng" in state:  # (states saved before the turbulence have none)
            self._weather_rng.bit_generator.state = state["weather_rng"]
        self._autoreset = np.asarray(state["autoreset"], dtype=np.bool_).copy()
        self._out = StepOut(np.asarray(state["obs"]).copy(), self._out.outf, self._out.outi)

    def action_masks(self) -> np.ndarray:
        """(num_envs, 9) bool allowed discrete moves (all True for continuous actions); an env whose dead-end masks
        leave no move (the goal is unreachable from its state) has every move masked, and the next :meth:`step`
        ends its episode there (truncated, ``infos["no_move_left"]``), as the single env does."""
        if self._table is None:
            raise gym.error.ResetNeeded("call reset() before action_masks()")
        out = np.ones((self.num_envs, 9), dtype=np.bool_)
        if self.discrete:
            S.masks(self._table.tables, self._cfg, self._state, out)
        return out

    def _stuck(self, active: np.ndarray) -> np.ndarray | None:
        """(num_envs,) bool: the ``active`` envs whose dead-end masks leave no move; None without dead-end masks
        (the discrete env's option), so that the step costs nothing more then."""
        if not (self.discrete and self.config.dead_end_masks):
            return None
        return active & stuck_envs(self.config, self.action_masks())

    def render(self) -> tuple[np.ndarray, ...] | None:
        """A tuple with env 0's frame (``rgb_array``): its scenario, weather and the current position."""
        if self.render_mode is None or self._table is None:
            return None
        from uav_env.viz.env_render import FrameRenderer

        if self._renderer is None:
            self._renderer = FrameRenderer("rgb_array", self.config.render_size, self.config.render_3d)
        s = self.scenarios[0]
        steps = int(self._state.ist[0, K.IS_STEP])
        path = self._paths[0, : steps + 1] if self._paths is not None else self._state.fst[:1, :3]
        t = float(self._state.fst[0, K.FS_T])
        return (self._renderer.draw(s, path, t, f"env 0 of {self.num_envs}: step {steps}"),)

    def close_extras(self, **kwargs: Any) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class UAVTerrainDiscreteVectorEnv(UAVTerrainVectorEnv):
    """``num_envs`` copies of ``UAVTerrainDiscrete-v0`` ((num_envs,) int actions in [0, 9)); see
    :class:`UAVTerrainVectorEnv` and ``action_masks``."""

    discrete: ClassVar[bool] = True
