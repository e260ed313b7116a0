"""The planner interface: ``plan(name, scenario, *, seed=None, **params) -> PlanResult`` and its registry.

Each planner is a function ``(scenario, params, rng) -> PlanResult`` with a frozen dataclass of its parameters.
The registry is a table of entry-point strings, as Gymnasium's: ``name -> "module:function"`` and
``"module:ParamsClass"``, imported on first use, so ``import planners`` stays light and adding a planner is its
module plus one row in :data:`PLANNERS` (a :class:`PlannerSpec`, which also says how the planner flies in the
env: lattice replay or pursuit, whether it replans under drift, whether the benchmark flies it). ``plan``
validates the parameter names against the dataclass (unknown names are an error listing the valid ones), passes
a ``numpy.random.Generator`` seeded from ``seed`` and writes ``stats["time_s"]``, the wall time of the call, for
every planner. Planners never print or plot, and they return ``success=False`` with a reason, within their
budget, when they find no path.

A planner defined outside the package registers the same way: ``register(name, PlannerSpec(...))`` adds its row.
"""

from __future__ import annotations

import dataclasses
import importlib
import numbers
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from uav_env.world.metrics import PathMetrics, path_cost, path_metrics
from uav_env.world.scenario import Scenario


@dataclass(frozen=True, eq=False)
class PlanResult:
    """What a planner returns.

    Attributes:
        success: a path was found (and checked, when the planner checks).
        reason: why not, when not ("" on success).
        waypoints: (N, 3) metres, the search's own nodes (start and goal snapped to their voxels).
        path: (M, 3) metres, the smoothed, checked path (the waypoints when smoothing is off or failed).
        cost: the search's cost of ``waypoints`` under ``uav_env.world.metrics.move_cost`` (inf when it failed).
        metrics: ``path_metrics`` of ``path`` (None when there is no path).
        stats: at least ``expanded`` and ``time_s`` (the wall time of the ``plan`` call); iterations or history
            where they apply.
    """

    success: bool
    reason: str = ""
    waypoints: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    cost: float = float("inf")
    metrics: PathMetrics | None = None
    stats: dict[str, Any] = field(default_factory=dict)


PlannerFn = Callable[[Scenario, Any, np.random.Generator], PlanResult]

_OMPL = ("ompl", "ompl.base", "ompl.geometric", "ompl.util")  # the optional extra "ompl"

FLIGHTS: Mapping[str, str] = MappingProxyType({"replay": "UAVTerrainDiscrete-v0", "pursuit": "UAVTerrain-v0"})
"""How a plan flies in the env -> the env id it flies in: ``"replay"``, move by move on the discrete env's lattice
(the nine ISAA moves; a plan off the lattice is tracked by the nearest allowed move); ``"pursuit"``, pure pursuit
of the planned path on the continuous env (``agents.reference.PlannerPolicy`` does both)."""

ENV_KINDS: Mapping[str, str] = MappingProxyType({"replay": "discrete", "pursuit": "continuous"})
"""How a plan flies -> the env kind it serves."""


@dataclass(frozen=True)
class PlannerSpec:
    """One row of the registry: where the planner lives (strings until first use) and the facts about how it
    flies in the env, which the benchmark, the reference policies and behaviour cloning read.

    Attributes:
        entry_point: ``"module:function"``, the planner function ``(scenario, params, rng) -> PlanResult``.
        params: ``"module:Class"``, the frozen dataclass of its parameters.
        kwargs: extra keyword arguments of the function; with any, it is called as
            ``fn(scenario, params=..., rng=..., **kwargs)`` (one function serving several names).
        requires: modules that must import for the planner to exist (an optional extra); without them the name
            is absent from :func:`available`.
        flies: how its plans fly in the env, first its own (a key of :data:`FLIGHTS`: ``"replay"`` on the discrete
            env's lattice, ``"pursuit"`` of the path on the continuous env); the env kinds it serves follow
            (:attr:`env_kinds`). ``uav-compare`` flies it under its name in the first and as ``<name>-<flight>``
            in the others.
        replans: plans again from where the UAV is when the weather drifts (``uav-compare`` adds
            ``<name>-replan``, pursued, on a suite whose weather drifts); needs ``"pursuit"`` in ``flies``.
        benchmark: ``uav-compare`` flies it (the papers' baselines and variants are left out: False).
        heading_param: the parameter through which a plan made in flight starts on the UAV's heading, in degrees
            (None: the planner takes no start heading).
        exact_expert: its plans are optimal on the discrete env's own lattice, so the lattice's cost-to-go
            (``planners.search.cost_to_go``) is its exact expert from every state (used by behaviour cloning).
        blind: the wind-blind baseline of the planner at ``entry_point``: it plans in still air (the scenario
            without its wind fields, under the same objective) and its plan is measured, and flown, in the true
            wind; ``uav-compare`` lists it on a suite with wind (:data:`BLIND_SUFFIX`).
    """

    entry_point: str
    params: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    requires: tuple[str, ...] = ()
    flies: tuple[str, ...] = ("pursuit",)
    replans: bool = False
    benchmark: bool = True
    heading_param: str | None = None
    exact_expert: bool = False
    blind: bool = False

    def __post_init__(self) -> None:
        for ref, what in ((self.entry_point, "entry_point"), (self.params, "params")):
            if not isinstance(ref, str) or ref.count(":") != 1 or not all(ref.split(":")):
                raise ValueError(f"{what}={ref!r} must be a 'module:attribute' string")
        bad = [f for f in self.flies if f not in FLIGHTS]
        if not self.flies or bad or len(set(self.flies)) != len(self.flies):
            raise ValueError(f"flies={self.flies!r} must name each of {list(FLIGHTS)} at most once, at least one")
        if self.replans and "pursuit" not in self.flies:
            raise ValueError("replans=True needs 'pursuit' in flies (a replanning plan is pursued)")
        if self.exact_expert and "replay" not in self.flies:
            raise ValueError("exact_expert=True needs 'replay' in flies (the expert is the discrete env's)")
        for name in ("replans", "benchmark", "exact_expert", "blind"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name}={getattr(self, name)!r} must be a bool")
        if self.heading_param is not None and not (isinstance(self.heading_param, str) and self.heading_param):
            raise ValueError(f"heading_param={self.heading_param!r} must be a parameter name or None")

    @property
    def env_kinds(self) -> tuple[str, ...]:
        """The env kinds it serves (``"discrete"``, ``"continuous"``), in the order of :attr:`flies`."""
        return tuple(ENV_KINDS[f] for f in self.flies)


def _spec(module: str, fn: str, params: str, params_module: str | None = None, **facts: Any) -> PlannerSpec:
    return PlannerSpec(f"{module}:{fn}", f"{params_module or module}:{params}", **facts)


def _aco(params: str, benchmark: bool = False) -> PlannerSpec:
    return _spec("planners.aco.colony", "plan_colony", params, benchmark=benchmark)


def _ompl(name: str, params: str) -> PlannerSpec:
    mod = "planners.ompl.adapter"
    return PlannerSpec(f"{mod}:plan_ompl", f"{mod}:{params}", MappingProxyType({"name": name}), _OMPL)


_ASTAR, _FLUID = "planners.search.astar", "planners.fluid.planner"

PLANNERS: dict[str, PlannerSpec] = {
    "isaa": _spec(
        "planners.search.isaa",
        "plan_isaa",
        "ISAAParams",
        _ASTAR,
        flies=("replay", "pursuit"),
        replans=True,
        heading_param="start_heading_deg",
        exact_expert=True,
    ),
    "astar": _spec(_ASTAR, "plan_astar", "AStarParams", flies=("replay",)),
    "dijkstra": _spec(_ASTAR, "plan_dijkstra", "AStarParams", flies=("replay",), benchmark=False),
    "taco": _aco("TACOParams"),
    "ihaco": _aco("IHACOParams"),
    "ihvcaco": _aco("IHVCACOParams"),
    "eaco": _aco("ACOParams"),
    "eaco-csi": _aco("EACOCSIParams", benchmark=True),
    "fluid": _spec(_FLUID, "plan_fluid", "FluidParams", "planners.fluid.params", replans=True),
    "ompl-bitstar": _ompl("ompl-bitstar", "BITstarParams"),
    "ompl-informedrrtstar": _ompl("ompl-informedrrtstar", "RRTstarParams"),
    "ompl-rrtconnect": _ompl("ompl-rrtconnect", "RRTConnectParams"),
    "ompl-rrtstar": _ompl("ompl-rrtstar", "RRTstarParams"),
}
"""The planners: name -> where its function and its parameters live (imported on first use) and how it flies in
the env. The one way to register a planner is a row here (:func:`register` adds one from outside the package);
the benchmark lists them in this order."""

BLIND_SUFFIX = "-blind"
"""``<name>-blind``: planner ``name`` planning in still air (``PlannerSpec.blind``), for each planner the benchmark
flies: what knowing the wind is worth."""

for _name in [n for n, s in PLANNERS.items() if s.benchmark]:
    PLANNERS[_name + BLIND_SUFFIX] = dataclasses.replace(PLANNERS[_name], blind=True, exact_expert=False)
del _name

_RESOLVED: dict[str, tuple[PlannerFn, type]] = {}  # rows of PLANNERS, once imported


def register(name: str, spec: PlannerSpec) -> None:
    """Add planner ``name`` to :data:`PLANNERS` (a planner defined outside this package; its module is imported
    on first use, as the built-in ones). A name already registered is an error."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"planner name {name!r} must be a non-empty string")
    if not isinstance(spec, PlannerSpec):
        raise TypeError(f"spec of planner {name!r} must be a PlannerSpec, got {type(spec).__name__}")
    if name in PLANNERS:
        raise ValueError(f"planner {name!r} is registered already")
    PLANNERS[name] = spec


def planner_spec(name: str) -> PlannerSpec:
    """The registry row of planner ``name`` (an available one; else ValueError listing the valid names)."""
    spec = PLANNERS.get(name) if isinstance(name, str) else None
    if spec is None or not _importable(spec.requires):
        raise ValueError(f"unknown planner {name!r}; valid names: {list(available())}")
    return spec


def _importable(modules: tuple[str, ...]) -> bool:
    try:
        for m in modules:
            importlib.import_module(m)
    except ImportError:
        return False
    return True


def _load(ref: str) -> Any:
    module, _, attr = ref.partition(":")
    return getattr(importlib.import_module(module), attr)


def _resolve(name: str) -> tuple[PlannerFn, type]:
    spec = planner_spec(name)
    if name not in _RESOLVED:
        fn, params = _load(spec.entry_point), _load(spec.params)
        if not dataclasses.is_dataclass(params):
            raise TypeError(f"params of planner {name!r} must be a dataclass type, got {spec.params!r}")
        _RESOLVED[name] = (_bind(fn, spec.kwargs) if spec.kwargs else fn, params)
    return _RESOLVED[name]


def _bind(fn: Callable[..., PlanResult], kwargs: Mapping[str, Any]) -> PlannerFn:
    def bound(scenario: Scenario, params: Any, rng: np.random.Generator) -> PlanResult:
        return fn(scenario, params=params, rng=rng, **kwargs)

    bound.__doc__, bound.__name__ = fn.__doc__, getattr(fn, "__name__", "planner")
    return bound


def available() -> tuple[str, ...]:
    """Names of the registered planners (those of an optional extra only where it imports), sorted."""
    return tuple(sorted(n for n, s in PLANNERS.items() if _importable(s.requires)))


def parameters(name: str) -> type:
    """The parameter dataclass of planner ``name``."""
    return _resolve(name)[1]


def _check_seed(seed: object) -> int | None:
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or int(seed) < 0:
        raise ValueError(f"seed must be None or a non-negative integer, got {seed!r}")
    return int(seed)


def planned_on(scenario: Scenario) -> str:
    """Which wind a plan was made on (``PlanResult.stats["wind"]``): ``"still air"``, or the forecast's fields by
    kind (``"forecast: shear-wind + slope-wind"``)."""
    winds = scenario.wind_fields
    return "still air" if not winds else "forecast: " + " + ".join(getattr(f, "kind", type(f).__name__) for f in winds)


def _blind(fn: PlannerFn, scenario: Scenario, params: Any, rng: np.random.Generator) -> PlanResult:
    """A wind-blind plan: ``fn`` plans on ``scenario`` without its wind fields; its cost and metrics are those of
    the true wind (the path flown), the still-air ones kept in ``stats["planned_cost"]``."""
    still = scenario.replace(fields=tuple(f for f in scenario.fields if not hasattr(f, "velocity")))
    result = fn(still, params, rng)
    result.stats["wind"] = planned_on(still)
    if not result.success or not scenario.wind_fields:
        return result
    result.stats["planned_cost"] = result.cost
    return dataclasses.replace(
        result, cost=path_cost(scenario, result.waypoints), metrics=path_metrics(scenario, result.path)
    )


def plan(name: str, scenario: Scenario, *, seed: int | None = None, **params: Any) -> PlanResult:
    """Run planner ``name`` on ``scenario``; ``params`` are the planner's parameters (see ``parameters(name)``).

    Raises ``ValueError`` for an unknown name or parameter (listing the valid ones), a ``scenario`` that is not a
    :class:`~uav_env.world.scenario.Scenario` and a ``seed`` that is not None or a non-negative integer. Sets
    ``stats["time_s"]`` of the result to the wall time of the call."""
    t0 = time.perf_counter()
    fn, cls = _resolve(name)
    valid = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(params) - set(valid))
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} for planner {name!r}; valid parameters: {valid}")
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a Scenario (see uav_env.load_scenario), got {scenario!r}")
    rng = np.random.default_rng(_check_seed(seed))
    if PLANNERS[name].blind:
        result = _blind(fn, scenario, cls(**params), rng)
    else:
        result = fn(scenario, cls(**params), rng)
        result.stats["wind"] = planned_on(scenario)
    result.stats["time_s"] = time.perf_counter() - t0
    return result
