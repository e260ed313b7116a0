"""The planner interface: ``plan(name, scenario, *, seed=None, **params) -> PlanResult`` and its registry.

Each planner is a function ``(scenario, params, rng) -> PlanResult`` with a frozen dataclass of its parameters.
The registry is a table of entry-point strings, as Gymnasium's: ``name -> "module:function"`` and
``"module:ParamsClass"``, imported on first use, so ``import planners`` stays light and adding a planner is its
module plus one line in :data:`PLANNERS`. ``plan`` validates the parameter names against the dataclass (unknown
names are an error listing the valid ones), passes a ``numpy.random.Generator`` seeded from ``seed`` and writes
``stats["time_s"]``, the wall time of the call, for every planner. Planners never print or plot, and they return
``success=False`` with a reason, within their budget, when they find no path.

The :func:`register` decorator still works (a planner defined outside this table registers itself on import).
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

from uav_env.world.metrics import PathMetrics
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


@dataclass(frozen=True)
class PlannerSpec:
    """One row of the registry, as strings until first use.

    Attributes:
        entry_point: ``"module:function"``, the planner function.
        params: ``"module:Class"``, the frozen dataclass of its parameters.
        kwargs: extra keyword arguments of the function; with any, it is called as
            ``fn(scenario, params=..., rng=..., **kwargs)`` (one function serving several names).
        requires: modules that must import for the planner to exist (an optional extra); without them the name
            is absent from :func:`available`.
    """

    entry_point: str
    params: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    requires: tuple[str, ...] = ()


def _spec(module: str, fn: str, params: str, **kwargs: Any) -> PlannerSpec:
    return PlannerSpec(f"{module}:{fn}", f"{module}:{params}", MappingProxyType(kwargs))


def _ompl(name: str, params: str) -> PlannerSpec:
    mod = "planners.ompl.adapter"
    return PlannerSpec(f"{mod}:plan_ompl", f"{mod}:{params}", MappingProxyType({"name": name}), _OMPL)


_SEARCH, _ACO, _FLUID = "planners.search.astar", "planners.aco.colony", "planners.fluid.planner"

PLANNERS: dict[str, PlannerSpec] = {
    "astar": _spec(_SEARCH, "plan_astar", "AStarParams"),
    "dijkstra": _spec(_SEARCH, "plan_dijkstra", "AStarParams"),
    "isaa": _spec(_SEARCH, "plan_isaa", "ISAAParams"),
    "taco": _spec(_ACO, "plan_colony", "TACOParams"),
    "ihaco": _spec(_ACO, "plan_colony", "IHACOParams"),
    "ihvcaco": _spec(_ACO, "plan_colony", "IHVCACOParams"),
    "eaco": _spec(_ACO, "plan_colony", "ACOParams"),
    "eaco-csi": _spec(_ACO, "plan_colony", "EACOCSIParams"),
    "fluid": _spec(_FLUID, "plan_fluid", "FluidParams"),
    "ompl-rrtstar": _ompl("ompl-rrtstar", "RRTstarParams"),
    "ompl-informedrrtstar": _ompl("ompl-informedrrtstar", "RRTstarParams"),
    "ompl-bitstar": _ompl("ompl-bitstar", "BITstarParams"),
    "ompl-rrtconnect": _ompl("ompl-rrtconnect", "RRTConnectParams"),
}
"""The built-in planners: name -> where its function and its parameters live (imported on first use)."""

_REGISTRY: dict[str, tuple[PlannerFn, type]] = {}  # planners registered by decorator
_RESOLVED: dict[str, tuple[PlannerFn, type]] = {}  # rows of PLANNERS, once imported


def register(name: str, params: type) -> Callable[[PlannerFn], PlannerFn]:
    """Decorator: register ``fn`` under ``name`` with the frozen dataclass ``params`` of its parameters.

    Kept for planners outside :data:`PLANNERS` (and for the built-in modules, whose decorators register the same
    functions the table names)."""
    if not dataclasses.is_dataclass(params):
        raise TypeError(f"params of planner {name!r} must be a dataclass type")

    def deco(fn: PlannerFn) -> PlannerFn:
        _REGISTRY[name] = (fn, params)
        return fn

    return deco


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
    spec = PLANNERS.get(name) if isinstance(name, str) else None
    if spec is not None and _importable(spec.requires):
        if name not in _RESOLVED:
            fn, params = _load(spec.entry_point), _load(spec.params)
            _RESOLVED[name] = (_bind(fn, spec.kwargs) if spec.kwargs else fn, params)
        return _RESOLVED[name]
    if isinstance(name, str) and name in _REGISTRY and name not in PLANNERS:
        return _REGISTRY[name]
    raise ValueError(f"unknown planner {name!r}; valid names: {list(available())}")


def _bind(fn: Callable[..., PlanResult], kwargs: Mapping[str, Any]) -> PlannerFn:
    def bound(scenario: Scenario, params: Any, rng: np.random.Generator) -> PlanResult:
        return fn(scenario, params=params, rng=rng, **kwargs)

    bound.__doc__, bound.__name__ = fn.__doc__, getattr(fn, "__name__", "planner")
    return bound


def available() -> tuple[str, ...]:
    """Names of the registered planners (those of an optional extra only where it imports), sorted."""
    names = {n for n, s in PLANNERS.items() if _importable(s.requires)}
    names |= {n for n in _REGISTRY if n not in PLANNERS}
    return tuple(sorted(names))


def parameters(name: str) -> type:
    """The parameter dataclass of planner ``name``."""
    return _resolve(name)[1]


def _check_seed(seed: object) -> int | None:
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or int(seed) < 0:
        raise ValueError(f"seed must be None or a non-negative integer, got {seed!r}")
    return int(seed)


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
    result = fn(scenario, cls(**params), rng)
    result.stats["time_s"] = time.perf_counter() - t0
    return result
