"""The planner interface: ``plan(name, scenario, *, seed=None, **params) -> PlanResult`` and its registry.

Each planner is a function ``(scenario, params, rng) -> PlanResult`` registered with a frozen dataclass of its
parameters; ``plan`` validates the parameter names against that dataclass (unknown names are an error listing the
valid ones) and passes a ``numpy.random.Generator`` seeded from ``seed``. Planners never print or plot, and they
return ``success=False`` with a reason, within their budget, when they find no path.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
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
        stats: at least ``expanded`` and ``time_s``; iterations or history where they apply.
    """

    success: bool
    reason: str = ""
    waypoints: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    path: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    cost: float = float("inf")
    metrics: PathMetrics | None = None
    stats: dict[str, Any] = field(default_factory=dict)


PlannerFn = Callable[[Scenario, Any, np.random.Generator], PlanResult]
_REGISTRY: dict[str, tuple[PlannerFn, type]] = {}


def register(name: str, params: type) -> Callable[[PlannerFn], PlannerFn]:
    """Decorator: register ``fn`` under ``name`` with the frozen dataclass ``params`` of its parameters."""
    if not dataclasses.is_dataclass(params):
        raise TypeError(f"params of planner {name!r} must be a dataclass type")

    def deco(fn: PlannerFn) -> PlannerFn:
        _REGISTRY[name] = (fn, params)
        return fn

    return deco


def available() -> tuple[str, ...]:
    """Names of the registered planners."""
    _load_builtin()
    return tuple(sorted(_REGISTRY))


def parameters(name: str) -> type:
    """The parameter dataclass of planner ``name``."""
    _load_builtin()
    if name not in _REGISTRY:
        raise ValueError(f"unknown planner {name!r}; valid names: {sorted(_REGISTRY)}")
    return _REGISTRY[name][1]


def plan(name: str, scenario: Scenario, *, seed: int | None = None, **params: Any) -> PlanResult:
    """Run planner ``name`` on ``scenario``; ``params`` are the planner's parameters (see ``parameters(name)``)."""
    cls = parameters(name)
    valid = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(params) - set(valid))
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} for planner {name!r}; valid parameters: {valid}")
    fn = _REGISTRY[name][0]
    return fn(scenario, cls(**params), np.random.default_rng(seed))


def _load_builtin() -> None:
    """Import the planner modules that register themselves (kept lazy so ``planners.base`` stays light)."""
    import planners.aco.colony
    import planners.fluid.planner
    import planners.search.astar

    try:  # the optional extra "ompl": its planners exist only where OMPL imports
        from ompl import base, geometric, util  # noqa: F401
    except ImportError:
        return
    import planners.ompl.adapter  # noqa: F401
