"""Gymnasium envs: ``UAVTerrain-v0`` (continuous heading and flight-path angle) and ``UAVTerrainDiscrete-v0`` (the 9
ISAA moves on the planning grid), over a preset, a given or a random scenario of real terrain.

Both step through the compiled kernels of :mod:`uav_env.envs._env_kernels` (one env = a batch of one, so the native
vector env of :mod:`uav_env.envs.vector` gives the same trajectories), whose feasibility check, threat and move cost
are tested equal to :class:`Scenario` and :func:`uav_env.world.metrics.move_cost`.
"""

from __future__ import annotations

import copy
import functools
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from uav_env.envs import _env_kernels as K
from uav_env.envs import _step_kernels as S
from uav_env.envs import slots
from uav_env.envs.observation import EgocentricObservation
from uav_env.envs.potentials import potential_fn
from uav_env.envs.reward import RewardConfig
from uav_env.envs.world_table import State, StepOut, World, WorldTable, reset_states, with_potential, world_of
from uav_env.io.dem_paths import DEM_DIR_VAR, dem_dir, resolve_dem
from uav_env.io.dem_readers import SAMPLE_NAMES
from uav_env.world.dryden import SEVERITIES, DrydenTurbulence, check_severity
from uav_env.world.generator import GeneratorConfig, generate_scenario
from uav_env.world.gusts import DiscreteGusts
from uav_env.world.metrics import path_metrics
from uav_env.world.presets import available_scenarios, load_scenario
from uav_env.world.scenario import Scenario
from uav_env.world.terrain import Terrain
from uav_env.world.violations import COLLISION_LABELS
from uav_env.world.wind import wind_fields

COLLISIONS = COLLISION_LABELS  # by kernel code (uav_env.world.violations): "" = none


class LazyPathMetrics(Mapping[str, Any]):
    """The read-only mapping ``path_metrics(scenario, path).as_dict()``, computed on first access (the dense
    re-check of a path costs ~0.3 ms, which would dominate the step time of short episodes nobody inspects).
    ``dict(m)`` gives a plain dict; it pickles as one."""

    def __init__(self, scenario: Scenario, path: np.ndarray) -> None:
        self._scenario: Scenario | None = scenario
        self._path = path
        self._data: dict[str, Any] | None = None

    def _get(self) -> dict[str, Any]:
        if self._data is None:
            assert self._scenario is not None
            self._data = path_metrics(self._scenario, self._path).as_dict()
            self._scenario = None
        return self._data

    def __getitem__(self, key: str) -> Any:
        return self._get()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._get())

    def __len__(self) -> int:
        return len(self._get())

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Mapping) and self._get() == dict(other.items())

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"LazyPathMetrics({self._get()!r})"

    def __reduce__(self) -> tuple[type, tuple[dict[str, Any]]]:
        return dict, (self._get(),)


MAX_SHIELD_LEGS = 20


@functools.cache
def dryden(severity: str) -> DrydenTurbulence:
    """The Dryden turbulence of a severity, built once (every reset draws its initial state)."""
    return DrydenTurbulence(severity)  # type: ignore[arg-type]


def check_shield_legs(v: object) -> None:
    """ValueError unless ``v`` is an integer number of shield legs in [0, MAX_SHIELD_LEGS]."""
    if not (isinstance(v, int | np.integer) and not isinstance(v, bool) and 0 <= v <= MAX_SHIELD_LEGS):
        raise ValueError(f"shield_legs={v!r} must be an integer in [0, {MAX_SHIELD_LEGS}] (0: no shield)")


@dataclass(frozen=True)
@slots.with_option_fields(env=True, after="generator")
class EnvConfig:
    """Options of the envs (``gym.make(id, **config)``).

    The observation's options ``patch_size``, ``alt_scale_m``, ``dist_scale_m``, ``coarse_size``,
    ``coarse_stride``, ``last_action``, ``field_sensor`` and ``move_sensor`` are fields generated (after
    ``generator``) from the rows of the slot table :data:`uav_env.envs.slots.OPTIONS`, which says what each does and
    checks it (``field_sensor`` here is None or the name of a registered potential, ``uav_env.envs.potentials``;
    ``import agents.shaping`` registers ``"bestcost-field"`` and ``"isaa-field"``).

    Attributes:
        scenario: a preset name (``uav_env.available_scenarios()``), a Scenario, or ``"random"`` (a new
            ``generate_scenario`` draw from ``self.np_random`` at each reset).
        dem: the DEM of random scenarios: a sample name, a DEM file path or a Terrain, or a non-empty sequence of
            them (each reset draws one uniformly from ``self.np_random``, then the window; with one DEM there is no
            extra draw).
        generator: GeneratorConfig overrides of random scenarios (e.g. ``{"size_m": (8000, 8000)}``).
        dead_end_masks: with a ``field_sensor`` that knows its dead ends (``"isaa-field"``: ISAA's cost-to-go is
            infinite there), in the discrete env: :meth:`action_masks` also removes the moves into states from
            which the goal cannot be reached.
        shield_legs: the continuous action's safety shield (``uav_env.envs._shield_kernel``): an action whose leg
            is infeasible, or after which no escape of this many legs exists, is replaced by the nearest safe one
            (0: off; the discrete env has its action masks instead).
        goal_bonus, crash_penalty: the reward's terms (:class:`uav_env.envs.reward.RewardConfig`).
        max_steps: the env truncates after this many steps (``gym.make(id, max_steps=N)`` truncates at N: the ids
            are registered without a ``TimeLimit``, the env keeps its own).
        render_size: (width, height) pixels of a frame.
        render_3d: draw a 3D view beside the map.
        wind: the wind the UAV flies in (added to every scenario's fields): None (still air), a wind field or a
            sequence of them, or a mapping such as ``{"speed_mps": 8, "from_deg": 250}`` (a sheared wind with its
            slope-induced vertical part; ``uav_env.world.wind.wind_fields`` lists the keys).
        turbulence: None (calm air), or the severity of the Dryden turbulence the UAV meets ("light", "moderate",
            "severe"; MIL-F-8785C, ``uav_env.world.dryden``): each leg is flown in the forecast wind plus the gust
            of the episode's turbulence state, which the kernel advances by the leg's duration with normals drawn
            from the env's generator (same seed, same gusts). A sequence of distinct severities (e.g.
            ``("light", "moderate", "severe")``) draws one uniformly for each episode at its reset, from the env's
            generator (one integer draw after the turbulence's state; a single severity draws nothing). The masks,
            the shield and the planners know the forecast only.
        gusts: None, or the discrete gusts the UAV meets (``uav_env.world.gusts.DiscreteGusts`` or a mapping of its
            fields, e.g. ``{"rate_per_min": 2, "amplitude_mps": (3, 8)}``): the 1 - cos gusts of MIL-F-8785C arriving
            as a Poisson process in time, each centred within ``gust_box_m`` of the UAV when it arrives (up to 4 at
            once), drawn from the env's generator; the masks, the shield and the planners do not know them.
        gust_box_m: the half-size of the box around the UAV a new gust is centred in, metres.
    """

    scenario: str | Scenario = "random"
    dem: str | Path | Terrain | Sequence[str | Path | Terrain] = "jacksboro"
    generator: Mapping[str, Any] = field(default_factory=dict)
    # here: the observation's options (slots.OPTIONS)
    dead_end_masks: bool = False
    shield_legs: int = 0
    goal_bonus: float = RewardConfig.goal_bonus
    crash_penalty: float = RewardConfig.crash_penalty
    max_steps: int = 1000
    render_size: tuple[int, int] = (720, 640)
    render_3d: bool = False
    wind: Any = None
    turbulence: str | Sequence[str] | None = None
    gusts: Any = None
    gust_box_m: float = 150.0

    def __post_init__(self) -> None:
        check_scenario_spec(self.scenario)
        self.wind_fields()
        self.severities()
        self.discrete_gusts()
        g = self.gust_box_m
        if isinstance(g, bool) or not isinstance(g, int | float) or not (math.isfinite(g) and g > 0):
            raise ValueError(f"gust_box_m={g!r} must be a finite number of metres > 0")
        for name in ("goal_bonus", "crash_penalty"):  # True is not a number of reward (it would be 1.0)
            v = getattr(self, name)
            if not (isinstance(v, int | float | np.integer | np.floating) and not isinstance(v, bool | np.bool_)):
                raise ValueError(f"{name}={v!r} must be a number")
        self.reward()
        check_shield_legs(self.shield_legs)
        if not (
            isinstance(self.max_steps, int | np.integer)
            and not isinstance(self.max_steps, bool | np.bool_)
            and self.max_steps >= 1
        ):
            raise ValueError(f"max_steps={self.max_steps!r} must be an integer >= 1")
        if not isinstance(self.render_3d, bool | np.bool_):  # the string 'False' is true
            raise ValueError(f"render_3d={self.render_3d!r} must be True or False")
        if len(self.render_size) != 2 or min(self.render_size) < 64:
            raise ValueError(f"render_size={self.render_size!r} must be (width, height) pixels, each >= 64")
        dems = self.dems()
        if not dems or not all(isinstance(d, str | Path | Terrain) for d in dems):
            raise ValueError(
                f"dem={self.dem!r} must be a sample name, a DEM file path, a Terrain or a non-empty sequence of them"
            )
        missing = [str(d) for d in dems if not isinstance(d, Terrain) and _resolved(d) is None]
        if missing:  # now, not at the reset that first draws it
            raise ValueError(
                f"dem: no such DEM file {missing}; a DEM is a sample name {list(SAMPLE_NAMES)}, a file (a bare file "
                f"name is looked up in the DEM folder {str(dem_dir())!r}, ${DEM_DIR_VAR}) or a Terrain"
            )
        for option in slots.OPTIONS:
            option.check_env(getattr(self, option.name))  # field_sensor: registered, or the registered ones named
        slots.check_option_rules(self._options())
        if self.dead_end_masks is True and self.field_sensor is None:
            raise ValueError("dead_end_masks=True needs a field_sensor that knows its dead ends ('isaa-field')")
        if not isinstance(self.dead_end_masks, bool | np.bool_):
            raise ValueError(f"dead_end_masks={self.dead_end_masks!r} must be True or False")
        if not isinstance(self.generator, Mapping):
            raise ValueError(f"generator={self.generator!r} must be a mapping of GeneratorConfig overrides")
        unknown = sorted(set(self.generator) - {f.name for f in fields(GeneratorConfig)})
        if unknown:
            raise ValueError(
                f"generator: unknown option(s) {unknown}; valid: {[f.name for f in fields(GeneratorConfig)]}"
            )
        GeneratorConfig(**self.generator)  # its values (a wind draw, an objective) checked now, naming the field

    @classmethod
    def from_kwargs(cls, config: Mapping[str, Any]) -> EnvConfig:
        """Validated config; an unknown key is an error listing the valid ones."""
        valid = [f.name for f in fields(cls)]
        unknown = sorted(set(config) - set(valid))
        if unknown:
            raise ValueError(f"unknown env option(s) {unknown}; valid options: {valid}")
        return cls(**config)

    def wind_fields(self) -> tuple[Any, ...]:
        """The wind fields of the ``wind`` option (``uav_env.world.wind.wind_fields``)."""
        return wind_fields(self.wind)

    def dems(self) -> tuple[Any, ...]:
        """The DEMs random scenarios are drawn over (one or more), as given."""
        if isinstance(self.dem, str | Path | Terrain):
            return (self.dem,)
        return tuple(self.dem) if isinstance(self.dem, Sequence) else (self.dem,)

    def resolved_dems(self) -> tuple[Any, ...]:
        """:meth:`dems` with file names resolved in the DEM folder (``uav_env.io.dem_paths.resolve_dem``)."""
        return tuple(d if isinstance(d, Terrain) else _resolved(d) for d in self.dems())

    def _options(self) -> dict[str, Any]:
        return {o.name: getattr(self, o.name) for o in slots.OPTIONS}

    def observation_type(self) -> EgocentricObservation:
        """The observation these options give (each option's env value as the observation's field)."""
        return EgocentricObservation(**{o.name: o.obs_value(getattr(self, o.name)) for o in slots.OPTIONS})

    def reward(self, shaping_gamma: float = 1.0, shaping: bool = False) -> RewardConfig:
        """The reward's terms (the vector env adds its shaping's discount and switch)."""
        return RewardConfig(self.goal_bonus, self.crash_penalty, shaping_gamma, shaping)

    def check_env_kind(self, discrete: bool) -> None:
        """ValueError when an option of the discrete env's lattice is set for the continuous env."""
        slots.check_option_rules(self._options(), discrete)
        if self.shield_legs and discrete:
            raise ValueError(
                f"shield_legs={self.shield_legs} is an option of UAVTerrain-v0 (the continuous action's shield), not "
                "of UAVTerrainDiscrete-v0, whose action masks (action_masks()) remove the unsafe moves: leave it out"
            )
        if self.dead_end_masks and not discrete:
            raise ValueError("dead_end_masks=True is for UAVTerrainDiscrete-v0 (its action masks), not this env")

    def severities(self) -> tuple[str, ...]:
        """The ``turbulence`` option as a tuple of severities (empty in calm air); ValueError naming the value
        unless it is None, a severity or a non-empty sequence of distinct severities."""
        t = self.turbulence
        if t is None:
            return ()
        if isinstance(t, str):
            return (check_severity(t, "turbulence"),)
        allowed = f"None, one of {list(SEVERITIES)} or a non-empty sequence of distinct ones (one drawn per episode)"
        if not isinstance(t, Sequence) or not t:
            raise ValueError(f"turbulence={t!r} must be {allowed}")
        out = tuple(t)
        if not all(isinstance(v, str) and v in SEVERITIES for v in out) or len(set(out)) != len(out):
            raise ValueError(f"turbulence={t!r} must be {allowed}")
        return out

    def severity_draw(self, rng: np.random.Generator, n: int) -> np.ndarray | None:
        """(n,) indices into :meth:`severities` of n new episodes' turbulence, drawn from ``rng`` (None, and no
        draw, with at most one severity)."""
        k = len(self.severities())
        return rng.integers(k, size=n).astype(float) if k > 1 else None

    def start_weather(self, wst: np.ndarray, rng: np.random.Generator) -> None:
        """The weather state ``wst`` (rows of new episodes) reset: no gusts yet, a turbulence state from the
        stationary law and the episode's severity, drawn from ``rng`` in that order."""
        wst[:] = 0.0
        n = len(wst)
        turb = self.turbulence_state(rng, n)
        if turb is not None:
            wst[:, K.WS_D0 : K.WS_D0 + 5] = turb
        sev = self.severity_draw(rng, n)
        if sev is not None:
            wst[:, K.WS_SEV] = sev

    def with_weather(self, cfg: np.ndarray) -> np.ndarray:
        """``cfg`` with the turbulence's and the gusts' blocks appended after the named entries (``cfg[C_TURB]``,
        ``cfg[C_GUST]`` their starts; the same array when there are neither); one turbulence block per severity,
        in the order of :meth:`severities`."""
        out = cfg
        severities = self.severities()
        if severities:
            blocks = [np.concatenate(dryden(s).pack()) for s in severities]
            out = np.concatenate([out, *blocks])
            out[K.C_TURB] = len(cfg)
        gusts = self.discrete_gusts()
        if gusts is not None:
            start = len(out)
            out = np.concatenate([out, gusts.pack(), [float(self.gust_box_m)]])
            out[K.C_GUST] = start
        return out

    def discrete_gusts(self) -> DiscreteGusts | None:
        """The ``gusts`` option as a :class:`DiscreteGusts` (None without gusts)."""
        if self.gusts is None or isinstance(self.gusts, DiscreteGusts):
            return self.gusts
        if isinstance(self.gusts, Mapping):
            valid = [f.name for f in fields(DiscreteGusts)]
            unknown = sorted(set(self.gusts) - set(valid))
            if unknown:
                raise ValueError(f"gusts: unknown key(s) {unknown}; valid keys: {valid}")
            return DiscreteGusts(**self.gusts)
        raise ValueError(f"gusts={self.gusts!r} must be None, a DiscreteGusts or a mapping of its fields")

    def turbulence_state(self, rng: np.random.Generator, n: int) -> np.ndarray | None:
        """(n, 5) Dryden states drawn from ``rng`` (the stationary law; None without turbulence)."""
        severities = self.severities()  # the stationary law of the state does not depend on the severity
        return dryden(severities[0]).initial_state(rng, n) if severities else None

    def set_action_options(self, cfg: np.ndarray) -> None:
        """Write the options of the actions (the shield's legs, the dead-end masks) into the kernels' ``cfg``."""
        cfg[K.C_SHIELD] = self.shield_legs
        cfg[K.C_DEAD] = float(self.dead_end_masks)

    def sensed_world(self, scenario: Scenario, discrete: bool) -> World:
        """The packed world of ``scenario``, with the ``field_sensor`` potential when there is one (cached)."""
        world = world_of(scenario, discrete)
        if self.field_sensor is None:
            return world
        fn, kind = potential_fn(self.field_sensor), self.field_sensor
        out = scenario.cached(("env_world_sensor", discrete, kind), lambda: with_potential(world, *fn(scenario)))
        check_dead_ends(self, [out])
        return out


def check_dead_ends(config: EnvConfig, worlds: Sequence[World]) -> None:
    """``dead_end_masks=True`` needs worlds whose potential knows its dead ends; ValueError otherwise."""
    if config.dead_end_masks and not all(math.isfinite(w.fpar[K.F_PDEAD]) for w in worlds):
        raise ValueError(
            f"dead_end_masks=True: the potential {config.field_sensor!r} does not know its dead ends; use "
            "field_sensor='isaa-field' (ISAA's cost-to-go)"
        )


def stuck_envs(config: EnvConfig, masks: np.ndarray) -> np.ndarray:
    """(n,) bool: the envs whose dead-end masks (``masks`` (n, 9), with ``dead_end_masks=True``) leave no move:
    every move leads where ISAA's cost-to-go is infinite or is not allowed, so the goal is unreachable from there
    (e.g. ringed by no-fly zones or weather cores). Their episode ends at the next step (truncated, nothing flown,
    ``info["no_move_left"]``) instead of flying a masked move; all False without dead-end masks."""
    if not config.dead_end_masks:
        return np.zeros(len(masks), dtype=np.bool_)
    return ~masks.any(axis=1)


def _resolved(dem: str | Path) -> str | Path | None:
    try:
        return resolve_dem(dem)
    except ValueError:
        return None


class UnitBox(spaces.Box):
    """``Box([-1, 1]^shape, float32)`` whose ``sample`` draws the same uniform distribution as ``Box.sample`` does
    for a bounded box, in one call (Box's general-purpose sampler costs about 30 us, three times an env step).
    ``shape`` is an int (one env's actions) or a tuple (a batch: the vector env's ``action_space``)."""

    def __init__(self, shape: int | tuple[int, ...], seed: int | np.random.Generator | None = None) -> None:
        super().__init__(-1.0, 1.0, (shape,) if isinstance(shape, int) else tuple(shape), dtype=np.float32, seed=seed)

    def sample(self, mask: None = None, probability: None = None) -> np.ndarray:
        if mask is not None or probability is not None:
            return super().sample(mask, probability)
        return self.np_random.uniform(-1.0, 1.0, self.shape).astype(np.float32)

    def __reduce__(self) -> tuple[type, tuple[tuple[int, ...]]]:
        return (UnitBox, (self.shape,))


def action_space(discrete: bool, num_envs: int | None = None) -> spaces.Space:
    """The action space of one env (``num_envs`` None) or of a batch: Discrete(9) / MultiDiscrete, or UnitBox."""
    if discrete:
        single = spaces.Discrete(9)
        return single if num_envs is None else spaces.MultiDiscrete(np.full(num_envs, 9))
    return UnitBox(2) if num_envs is None else UnitBox((num_envs, 2))


def check_scenario_spec(spec: object) -> None:
    """Raise ValueError unless ``spec`` is ``"random"``, a preset name or a Scenario."""
    if isinstance(spec, Scenario) or spec == "random" or (isinstance(spec, str) and spec in available_scenarios()):
        return
    raise ValueError(f"scenario={spec!r} must be 'random', a Scenario or one of {list(available_scenarios())}")


def options_switch_scenario(options: dict[str, Any] | None) -> bool:
    """Whether ``reset(options=...)`` switches the scenario; any option but ``"scenario"`` is an error."""
    if not options:
        return False
    if not isinstance(options, Mapping):
        raise ValueError(
            f"reset options={options!r} must be a dict such as {{'scenario': 'jacksboro'}}; valid options: ['scenario']"
        )
    unknown = sorted(set(options) - {"scenario"})
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; valid options: ['scenario']")
    return "scenario" in options


def resolve_scenario(spec: str | Scenario, wind: tuple[Any, ...] = ()) -> Scenario | None:
    """The fixed Scenario of a spec (None for ``"random"``), with the wind fields ``wind`` added."""
    check_scenario_spec(spec)
    if isinstance(spec, Scenario):
        return with_wind(spec, wind)
    return None if spec == "random" else with_wind(load_scenario(spec), wind)


def with_wind(scenario: Scenario, wind: tuple[Any, ...]) -> Scenario:
    """``scenario`` with the wind fields ``wind`` added (itself when there are none)."""
    return scenario.replace(fields=(*scenario.fields, *wind)) if wind else scenario


def draw_scenario(config: EnvConfig, fixed: Scenario | None, rng: np.random.Generator) -> Scenario:
    """The episode's scenario: the fixed one (its wind added once, by :func:`resolve_scenario`), or a random draw
    from ``rng`` with the config's wind."""
    if fixed is not None:
        return fixed
    dems = config.resolved_dems()
    dem = dems[0] if len(dems) == 1 else dems[int(rng.integers(len(dems)))]
    return with_wind(generate_scenario(rng, dem=dem, **dict(config.generator)), config.wind_fields())


class UAVTerrainEnv(gym.Env[np.ndarray, np.ndarray]):
    """A kinematic UAV flying legs of ``limits.step_m`` over real terrain toward a goal.

    Action (continuous, ``Box([-1, 1]^2, float32)``): a[0] scales the heading change to [-max_turn, +max_turn]
    (positive = counter-clockwise), a[1] the flight-path angle to [-max_dive, +max_climb] (0 = level, linear on
    each side); the UAV then flies one leg of ``step_m`` along the new direction, so the limits hold by
    construction. A NaN or out-of-range action raises ValueError.

    Observation: the flat float32 vector of :class:`uav_env.envs.observation.EgocentricObservation`: own state and
    the goal in the body frame, k x k egocentric terrain and threat patches one leg apart, rotated with the heading
    (row = ahead, column = left), and the optional slots; slot by slot in the slot table of
    :mod:`uav_env.envs.slots` (shown on the docs page "The Gymnasium environments").

    Reward: -move_cost(previous, new) / (k1 * step_m) (the world model's cost: the threat of the leg's start at the
    departure time t, of its end at the arrival time, so a return is the negative scaled ``path_cost`` of the flown
    path),
    + ``goal_bonus`` on success, - ``crash_penalty`` on a collision; the terms are in ``info["reward_terms"]``.

    Terminated: the goal is within one leg (3D), or the leg hits something (the dense check of
    :meth:`Scenario.first_violation`: outside the area, terrain + clearance, ceiling, a weather core at the
    departure time, a no-fly zone, a sphere). Truncated: ``max_steps``, or (discrete env with ``dead_end_masks``) no
    move is left: the goal is unreachable from the UAV's state, and the step flies nothing and says so in
    ``info["no_move_left"]`` (True; the key is absent otherwise). ``info``: ``is_success``, ``collision``
    ("" or what was hit), ``threat`` (at the new point, current time), ``reward_terms``, ``step``, ``time_s``
    (the simulated flight time t, also ``env.unwrapped.time_s``: the sum of the legs' durations from the flight
    model, :mod:`uav_env.world.flight`; in still air a continuous leg takes step_m / speed_mps, a lattice move its
    own length / speed_mps), ``leg`` (this leg's ``duration_s`` and ``energy_j``), and at the episode's end
    ``path_metrics`` (``uav_env.world.metrics.path_metrics(...).as_dict()`` of the flown path, weather at t = 0, as a
    :class:`LazyPathMetrics` mapping evaluated on first access).
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 10}
    discrete: ClassVar[bool] = False

    def __init__(self, render_mode: str | None = None, **config: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r} must be None or one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self.config = EnvConfig.from_kwargs(config)
        self.obs_type = self.config.observation_type()
        self.config.check_env_kind(self.discrete)
        self.observation_space = self.obs_type.space()
        self.action_space = action_space(self.discrete)
        self._fixed = resolve_scenario(self.config.scenario, self.config.wind_fields())
        if self._fixed is not None:
            self.config.sensed_world(self._fixed, self.discrete)  # validate (and cache) now, not at the first reset
        self._cfg = self.obs_type.kernel_cfg(self.config.reward())
        self.config.set_action_options(self._cfg)
        self._cfg = self.config.with_weather(self._cfg)
        self._state = State.zeros(1)
        self._weather_draws = (np.zeros((0, 5)), np.zeros((0, 12)))  # a block of draws: normals, uniforms
        self._weather_at = 0
        self._stochastic = self.config.turbulence is not None or self.config.gusts is not None  # draws per step
        self._weather_slots: tuple[np.ndarray | None, np.ndarray | None] | None = None  # views into the state
        self._out = StepOut.zeros(1, self.obs_type.size)
        self._act_f = np.zeros((1, 2))
        self._act_i = np.zeros(1, dtype=np.int64)
        self._active = np.ones(1, dtype=np.bool_)
        self._zero_ids = np.zeros(1, dtype=np.int64)
        self._table: WorldTable | None = None
        self.scenario: Scenario | None = None
        self._drawn = False
        self._path: list[tuple[float, float, float]] = []
        self._done: tuple[bool, bool] | None = None
        self._last: tuple[np.ndarray, dict[str, Any]] | None = None
        self._renderer: Any = None

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        if options_switch_scenario(options):
            self._fixed = resolve_scenario(options["scenario"], self.config.wind_fields())  # type: ignore[index]
        if self.scenario is not None and self._drawn:  # a random draw of ours: free its grids now (see clear_cache)
            self.scenario.clear_cache()
        self._drawn = self._fixed is None
        scenario = draw_scenario(self.config, self._fixed, self.np_random)
        world = self.config.sensed_world(scenario, self.discrete)
        if self._table is None or self._table.worlds[0] is not world:
            self._table = WorldTable([world])
        self.scenario = scenario
        reset_states(self._table, self._zero_ids, self.discrete, self._state, self._active)
        if seed is not None:  # a new generator: the block drawn from the old one is dropped
            self._weather_draws, self._weather_at = (np.zeros((0, 5)), np.zeros((0, 12))), 0
        self.config.start_weather(self._state.wst, self.np_random)  # no gusts yet, the turbulence's state and severity
        self.obs_type.observe(self._table, self._cfg, self._state, self._active, self._out.obs)
        self._path = [tuple(self._state.fst[0, :3].tolist())]
        self._done = None
        if self.render_mode == "human":
            self.render()
        return self._out.obs[0].copy(), {"scenario": scenario.name}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._table is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        self._set_action(action)
        if self._done is not None:
            gym.logger.warn("step() called after the episode ended (terminated or truncated); call reset() first")
            obs, info = self._last  # type: ignore[misc]
            return obs.copy(), 0.0, self._done[0], self._done[1], copy.deepcopy(info)
        stuck = self.discrete and self.config.dead_end_masks and not self._masks().any()
        if stuck:  # no move is left (the goal is unreachable): the episode ends here, nothing flown
            self._out.outf[0], self._out.outi[0] = 0.0, 0
        else:
            self._fly()
        outf, outi = self._out.outf[0], self._out.outi[0]
        code, steps, success = int(outi[K.O_CODE]), int(self._state.ist[0, K.IS_STEP]), bool(outi[K.O_SUCCESS])
        terminated = success or code != 0
        truncated = not terminated and (stuck or steps >= self.config.max_steps)
        info: dict[str, Any] = {
            "is_success": success,
            "collision": COLLISIONS[code],
            "threat": float(outf[K.O_THREAT]),
            "reward_terms": {
                "cost": float(outf[K.O_COST]),
                "goal": float(outf[K.O_GOAL]),
                "crash": float(outf[K.O_CRASH]),
            },
            "step": steps,
            "time_s": self.time_s,
            "leg": {"duration_s": float(outf[K.O_DURATION]), "energy_j": float(outf[K.O_ENERGY])},
        }
        if stuck:
            info["no_move_left"] = True
        obs = self._out.obs[0].copy()
        if (terminated or truncated) and len(self._path) > 1:  # (none when nothing was flown: no move was left)
            info["path_metrics"] = LazyPathMetrics(self.scenario, self.path)  # type: ignore[arg-type]
        if terminated or truncated:
            self._done = (terminated, truncated)
            self._last = (obs, info)
        if self.render_mode == "human":
            self.render()
        return obs, float(outf[K.O_REWARD]), terminated, truncated, info

    def _fly(self) -> None:
        """Fly the set action: this step's weather draws, the compiled step, the new point on the path."""
        if self._stochastic:
            self._draw_weather()
        tables = self._table.tables  # type: ignore[union-attr]
        S.step(self.discrete, self._act_f, self._act_i, self._active, tables, self._cfg, self._state, self._out)
        self._path.append(tuple(self._state.fst[0, :3].tolist()))

    def _masks(self) -> np.ndarray:
        """(9,) bool: the discrete moves allowed from the current state (the compiled mask)."""
        out = np.zeros((1, 9), dtype=np.bool_)
        S.masks(self._table.tables, self._cfg, self._state, out)  # type: ignore[union-attr]
        return out[0]

    def _draw_weather(self) -> None:
        """The draws of this step's weather from the env's generator: the turbulence's normals and a gust's
        uniforms, taken from blocks of 64 steps (one generator call per model and block; a reset with a seed
        drops the rest of the block, a reset without one goes on with it), copied into the state's slots of the
        models the env has (through views made once: this runs every step)."""
        at = self._weather_at
        if at >= len(self._weather_draws[0]):
            n = 64
            normals = self.np_random.standard_normal((n, 5)) if self.config.turbulence is not None else np.zeros((n, 5))
            uniforms = self.np_random.random((n, 12)) if self.config.gusts is not None else np.zeros((n, 12))
            self._weather_draws = (normals, uniforms)
            at = 0
        slots = self._weather_slots
        if slots is None:  # (made again after unpickling: a view does not survive a copy)
            wst = self._state.wst[0]
            slots = self._weather_slots = (
                wst[K.WS_N0 : K.WS_N0 + 5] if self.config.turbulence is not None else None,
                wst[K.WS_GU : K.WS_GU + 12] if self.config.gusts is not None else None,
            )
        self._weather_at = at + 1
        if slots[0] is not None:
            slots[0][:] = self._weather_draws[0][at]
        if slots[1] is not None:
            slots[1][:] = self._weather_draws[1][at]

    def _set_action(self, action: Any) -> None:
        if self.discrete:
            ok = isinstance(action, int | np.integer) and not isinstance(action, bool)
            if not ok and isinstance(action, np.ndarray) and action.shape in ((), (1,)) and action.dtype.kind in "iu":
                action, ok = action.reshape(()).item(), True
            if not ok or not 0 <= int(action) < 9:
                raise ValueError(f"action={action!r} must be an integer in [0, 9) (the ISAA move: 3 * turn + climb)")
            self._act_i[0] = int(action)
            return
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            a = np.zeros(0)
        if a.shape != (2,) or not (-1.0 <= a[0] <= 1.0 and -1.0 <= a[1] <= 1.0):
            raise ValueError(
                f"action={action!r} must be two finite numbers in [-1, 1] (heading change, flight-path angle)"
            )
        self._act_f[0] = a

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        if self.scenario is None:
            raise gym.error.ResetNeeded("call reset() before render()")
        if self._renderer is None:
            from uav_env.viz.env_render import FrameRenderer

            self._renderer = FrameRenderer(self.render_mode, self.config.render_size, self.config.render_3d)
        steps, t = int(self._state.ist[0, K.IS_STEP]), self.time_s
        return self._renderer.draw(self.scenario, self.path, t, f"{self.scenario.name}: step {steps}, t = {t:.0f} s")

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------ extras
    @property
    def path(self) -> np.ndarray:
        """(N, 3) metres: the points flown so far, the start first."""
        return np.array(self._path, dtype=float)

    @property
    def time_s(self) -> float:
        """Simulated flight time, seconds: the flown path's length / ``speed_mps`` (the weather's clock)."""
        return float(self._state.fst[0, K.FS_T])

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None  # figures do not pickle; a copy draws its own
        state["_weather_slots"] = None  # views into the state: the copy makes its own
        return state


class UAVTerrainDiscreteEnv(UAVTerrainEnv):
    """The same UAV on the planning grid with ISAA's 9 moves: action m turns the lattice heading h to
    h' = (h + m // 3 - 1) mod 8 (right 45 deg, straight, left 45 deg), moves ``grid.HEADINGS[h']`` cells in
    (x, y) (a diagonal moves one cell in x and in y) and m % 3 - 1 layers (down, level, up). Start: the free voxel
    nearest the scenario's start, heading the lattice heading nearest the bearing to the goal (as ISAA); success:
    reaching the goal's voxel. A move is a collision exactly when ``PlanningGrid.move_ok`` forbids it (code
    "grid" when the centre of the target voxel is itself free but the grid's footprint or layer rule is not met),
    or when a drifting weather core covers the target voxel's centre at the departure time.
    :meth:`action_masks` gives the allowed moves (sb3-contrib MaskablePPO). Observation, reward and info as
    :class:`UAVTerrainEnv`; a replayed ISAA plan returns -(ISAA cost) / (k1 * step_m) + goal_bonus.
    """

    discrete: ClassVar[bool] = True

    def action_masks(self) -> np.ndarray:
        """(9,) bool: the moves allowed from the current voxel and heading. With ``dead_end_masks``, a state from
        which no move is left (the goal is unreachable from it) has every move masked, and the next :meth:`step`
        ends the episode there (truncated, ``info["no_move_left"]``) instead of flying the action."""
        if self._table is None:
            raise gym.error.ResetNeeded("call reset() before action_masks()")
        return self._masks()
