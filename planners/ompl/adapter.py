"""OMPL's geometric planners as peers of ours: ``ompl-rrtstar``, ``ompl-informedrrtstar``, ``ompl-bitstar`` and
``ompl-rrtconnect``, from the optional extra ``ompl`` (``pip install -e ".[ompl]"``: OMPL 2.x and its nanobind
bindings). ``planners.base`` registers them only when ``ompl`` imports; without it they are simply absent.

OMPL plans in R^3 over the scenario's box with our feasibility and our cost (``planners.ompl.problem``): states
by ``Scenario.is_free``, straight motions by the climb and dive limits and ``Scenario.segment_clear``, the cost
of a motion from ``uav_env.world.metrics.move_cost`` (under "time", "energy" or "mix" the flight model's directed
cost in the forecast wind; motions that cannot be flown in the wind are invalid). ``PlanResult.cost`` is
``path_cost`` of OMPL's waypoints, so it compares directly with ISAA's; ``stats["ompl_cost"]`` is OMPL's own cost of
the same path in those units.

**Budget and seed.** Each run stops at ``max_iterations`` (one per pass of the planner's main loop; the default
is sized for about a second on a 30 km window) or at ``time_limit_s`` of wall clock (default 2 s), whichever
comes first; ``stats["termination"]`` says which ("solved" when RRTConnect stops at its first path). OMPL's RNG is
seeded from the passed ``numpy.random.Generator``, so with the iteration budget binding the same seed gives the
same plan, in any process. When the wall clock binds (``max_iterations=None``, or a slow or loaded machine), the
number of iterations depends on the machine, and the plan of an anytime planner (RRT*, InformedRRT*, BIT*) is
not reproducible.

**What is enforced.** OMPL's waypoints are clear of terrain + clearance, the ceiling, weather cores, no-fly zones
and spheres (dense samples on every segment) and within the climb and dive limits on every segment. R^3 paths
ignore the turn limit and the turn radius, so the waypoints are post-processed (``smoothing``): kept when they
already meet every limit ``path_metrics`` checks ("auto"), else corners that turn more than ``max_turn_deg``
are cut (each cut chord checked like any motion, :func:`cut_corners`) and the result is smoothed by
``planners.smoothing.smooth`` (shortcut, spline, dense check against every limit, refinement, fall-back).
``PlanResult.success`` is ``path_metrics(path).feasible``: a path that still breaks a limit (a sharp turn inside
a climb at the limit cannot be cut without a steeper chord) comes back with ``success=False`` and the reason.
Not enforced: the minimum leg length ``step_m`` (``path_metrics`` does not check it either; kept polylines have
legs of any length), and nothing about time (the weather is taken at t = 0, as the other planners do).

BIT*'s graph pruning is switched off: with it OMPL 2.0.1 segfaults now and then (``publishSolution`` ->
``bestPathFromGoalToStart`` after a pruning pass; ompl/ompl issues #949 and #1317).
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from planners.base import PlanResult
from planners.ompl.problem import Counts, solve
from planners.smoothing import METHODS, check_tension, smooth
from uav_env.world.flight import fly_legs
from uav_env.world.metrics import PathMetrics, leg_angles, path_cost, path_metrics
from uav_env.world.scenario import Scenario
from uav_env.world.violations import Violation

SMOOTHING = ("auto", *METHODS, "none")


def _number(name: str, value: object, lower: float, upper: float = math.inf, strict: bool = False) -> None:
    """Raise ValueError unless ``value`` is a finite real number above ``lower`` (or at it, unless ``strict``) and
    at most ``upper``."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)
    if not (ok and (value > lower if strict else value >= lower) and value <= upper):  # type: ignore[operator]
        lo = f"> {lower:g}" if strict else f">= {lower:g}"
        what = f"a finite number {lo}" if math.isinf(upper) else f"a number in [{lower:g}, {upper:g}]"
        raise ValueError(f"{name}={value!r} must be {what}")


def _positive_int(name: str, value: object, none_ok: bool = False) -> None:
    if value is None and none_ok:
        return
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"{name}={value!r} must be a positive integer" + (" or None" if none_ok else ""))


@dataclass(frozen=True)
class OMPLParams:
    """Parameters every OMPL planner takes.

    time_limit_s: wall-clock budget of OMPL's solve, seconds (> 0; setup and post-processing come on top).
    max_iterations: stop after this many planner iterations (one per pass of the planner's main loop), or None
        for the time budget alone (not reproducible). Each planner's default is sized for about a second on
        ``jacksboro``, so that it binds before the time budget and the same seed gives the same plan.
    smoothing: "auto" (keep OMPL's polyline when it already meets every limit, else cut its sharp corners and
        smooth it with a cardinal spline), "cardinal" (with ``tension`` in [0, 1]) or "natural" (cut corners, then
        always smooth), or "none" (OMPL's polyline as it is).
    """

    time_limit_s: float = 2.0
    max_iterations: int | None = None
    smoothing: str = "auto"
    tension: float = 0.0

    def __post_init__(self) -> None:
        _number("time_limit_s", self.time_limit_s, 0.0, strict=True)
        _positive_int("max_iterations", self.max_iterations, none_ok=True)
        if self.smoothing not in SMOOTHING:
            raise ValueError(f"smoothing={self.smoothing!r} is not one of {list(SMOOTHING)}")
        check_tension(self.tension)


@dataclass(frozen=True)
class RRTstarParams(OMPLParams):
    """Parameters of ``ompl-rrtstar`` and ``ompl-informedrrtstar``, besides those of :class:`OMPLParams`
    (``max_iterations`` 1000 by default).

    range_m: longest edge added to the tree, metres (None: OMPL's default, 20 % of the box's diagonal).
    goal_bias: probability in [0, 1] of sampling the goal.
    rewire_factor: scale (>= 1) of the rewiring neighbourhood.
    """

    max_iterations: int | None = 1000
    range_m: float | None = None
    goal_bias: float = 0.05
    rewire_factor: float = 1.1

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.range_m is not None:
            _number("range_m", self.range_m, 0.0, strict=True)
        _number("goal_bias", self.goal_bias, 0.0, 1.0)
        _number("rewire_factor", self.rewire_factor, 1.0)


@dataclass(frozen=True)
class RRTConnectParams(OMPLParams):
    """Parameters of ``ompl-rrtconnect``, besides those of :class:`OMPLParams` (``max_iterations`` 2000 by
    default: it stops at its first path, so the budget matters when there is none).

    range_m: longest edge added to either tree, metres (None: OMPL's default, 20 % of the box's diagonal).
    """

    max_iterations: int | None = 2000
    range_m: float | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.range_m is not None:
            _number("range_m", self.range_m, 0.0, strict=True)


@dataclass(frozen=True)
class BITstarParams(OMPLParams):
    """Parameters of ``ompl-bitstar``, besides those of :class:`OMPLParams` (``max_iterations`` 3000 by default).

    samples_per_batch: states sampled per batch (positive integer).
    rewire_factor: scale (>= 1) of the connection neighbourhood.
    """

    max_iterations: int | None = 3000
    samples_per_batch: int = 100
    rewire_factor: float = 1.1

    def __post_init__(self) -> None:
        super().__post_init__()
        _positive_int("samples_per_batch", self.samples_per_batch)
        _number("rewire_factor", self.rewire_factor, 1.0)


def _configure_rrtstar(planner: Any, p: RRTstarParams) -> None:
    if p.range_m is not None:
        planner.setRange(float(p.range_m))
    planner.setGoalBias(float(p.goal_bias))
    planner.setRewireFactor(float(p.rewire_factor))


def _configure_rrtconnect(planner: Any, p: RRTConnectParams) -> None:
    if p.range_m is not None:
        planner.setRange(float(p.range_m))


def _configure_bitstar(planner: Any, p: BITstarParams) -> None:
    planner.setSamplesPerBatch(int(p.samples_per_batch))
    planner.setRewireFactor(float(p.rewire_factor))
    planner.setPruning(False)  # see the module docstring: pruning crashes OMPL 2.0.1 now and then


@dataclass(frozen=True)
class _Spec:
    """How one registered name maps onto an OMPL planner class."""

    cls: str
    params: type
    configure: Callable[[Any, Any], None]


PLANNERS: dict[str, _Spec] = {
    "ompl-rrtstar": _Spec("RRTstar", RRTstarParams, _configure_rrtstar),
    "ompl-informedrrtstar": _Spec("InformedRRTstar", RRTstarParams, _configure_rrtstar),
    "ompl-bitstar": _Spec("BITstar", BITstarParams, _configure_bitstar),
    "ompl-rrtconnect": _Spec("RRTConnect", RRTConnectParams, _configure_rrtconnect),
}


# ---------------------------------------------------------------------------------------------- post-processing
def _sharp(scenario: Scenario, p: np.ndarray) -> np.ndarray:
    """Indices of the interior vertices of an (N, 3) polyline that turn more than ``max_turn_deg``."""
    heading, _, _ = leg_angles(p)
    turn = np.abs((np.diff(heading) + 180.0) % 360.0 - 180.0)
    return np.flatnonzero(turn > scenario.limits.max_turn_deg + 1e-6) + 1


def cut_corners(
    scenario: Scenario, path: np.ndarray, max_rounds: int = 8, share: float = 0.4
) -> tuple[np.ndarray, bool, int]:
    """Cut the corners of an (N, 3) polyline (metres) that turn more than ``max_turn_deg``.

    A corner b between a and c becomes two vertices, on the legs at the same horizontal distance d from b
    (``share`` of the shorter leg, halved up to three times until the chord works): the chord's heading bisects
    the turn, which becomes two turns of half the angle. A chord is taken only when it is within the climb and
    dive limits and ``segment_clear``; the legs left are parts of the old ones. Rounds repeat until no corner is
    too sharp. Returns (the polyline, True when no corner is left too sharp, rounds used)."""
    p = np.asarray(path, dtype=float)
    for rounds in range(max_rounds + 1):
        sharp = set(_sharp(scenario, p).tolist()) if len(p) > 2 else set()
        if not sharp:
            return p, True, rounds
        if rounds == max_rounds:
            break
        horiz = leg_angles(p)[2]
        out, cut = [p[0]], False
        for i in range(1, len(p) - 1):
            chord = _cut(scenario, p[i - 1 : i + 2], horiz[i - 1 : i + 1], share) if i in sharp else None
            out += chord if chord is not None else [p[i]]
            cut |= chord is not None
        p = np.array([*out, p[-1]])
        if not cut:
            break
    return p, False, rounds


def _cut(scenario: Scenario, abc: np.ndarray, horiz: np.ndarray, share: float) -> list[np.ndarray] | None:
    """The two vertices replacing corner b of the (3, 3) points a, b, c (legs ``horiz`` metres horizontally)."""
    lim = scenario.limits
    a, b, c = abc
    d = share * min(horiz)
    for f in (1.0, 0.5, 0.25, 0.125):
        b1 = b + (a - b) * (f * d / horiz[0])
        b2 = b + (c - b) * (f * d / horiz[1])
        gamma = math.degrees(math.atan2(b2[2] - b1[2], math.hypot(b2[0] - b1[0], b2[1] - b1[1])))
        if gamma <= lim.max_climb_deg and -gamma <= lim.max_dive_deg and scenario.segment_clear(b1, b2):
            return [b1, b2]
    return None


def post_process(
    scenario: Scenario, waypoints: np.ndarray, params: OMPLParams
) -> tuple[np.ndarray, PathMetrics, dict[str, Any]]:
    """(path (M, 3) metres, its ``path_metrics``, what happened) for OMPL's (N, 3) waypoints; see the module
    docstring. "what happened" is ``Smoothed.as_stats()`` plus ``corner_rounds`` and ``corners_ok``."""
    if params.smoothing in ("auto", "none"):
        metrics = path_metrics(scenario, waypoints)
        if params.smoothing == "none" or metrics.feasible:
            why = "smoothing off" if params.smoothing == "none" else "the waypoints already meet every limit"
            info = {
                "ok": metrics.feasible, "reason": why, "method": "none", "refinements": 0,
                "n_controls": len(waypoints), "corner_rounds": 0, "corners_ok": len(_sharp(scenario, waypoints)) == 0,
            }  # fmt: skip
            return waypoints, metrics, info
    method = "cardinal" if params.smoothing == "auto" else params.smoothing
    cut, corners_ok, rounds = cut_corners(scenario, waypoints)
    smoothed = smooth(scenario, cut, method, params.tension)
    info = {**smoothed.as_stats(), "corner_rounds": rounds, "corners_ok": corners_ok}
    return smoothed.path, path_metrics(scenario, smoothed.path), info


def wind_blocked_end(scenario: Scenario, n_headings: int = 24, n_angles: int = 5) -> str:
    """Where the forecast wind closes every leg of ``step_m`` metres out of the start or into the goal, in
    ``n_headings`` headings times ``n_angles`` flight-path angles from the dive to the climb limit (the flight model,
    ``fly_legs``): "out of the start", "into the goal", or "" (some leg can be flown, or still air)."""
    if not scenario.wind_fields:
        return ""
    lim = scenario.limits
    h = np.linspace(0.0, 2.0 * math.pi, n_headings, endpoint=False)
    g = np.linspace(-lim.max_dive, lim.max_climb, n_angles)
    hh, gg = (a.ravel() for a in np.meshgrid(h, g))
    step = lim.step_m * np.column_stack([np.cos(gg) * np.cos(hh), np.cos(gg) * np.sin(hh), np.sin(gg)])
    ends = {
        "out of the start": (scenario.start, scenario.start + step),
        "into the goal": (scenario.goal - step, scenario.goal),
    }
    for where, (p, q) in ends.items():
        if np.all(fly_legs(scenario, p, q).code == Violation.WIND):
            return where
    return ""


# ---------------------------------------------------------------------------------------------------- planning
def plan_ompl(scenario: Scenario, name: str, params: OMPLParams, rng: np.random.Generator) -> PlanResult:
    """OMPL planner ``name`` (a key of :data:`PLANNERS`) over the scenario's box with the world model's validity
    and cost, seeded from ``rng``, then the shared post-processing (corner cutting, smoothing, metrics)."""
    t0 = time.perf_counter()
    spec = PLANNERS[name]
    seed = int(rng.integers(1, 2**31 - 1))
    blocked = wind_blocked_end(scenario)
    if blocked:
        reason = f"no path: the wind closes every leg {blocked} (a crosswind >= the airspeed or a ground speed under "
        reason += f"min_ground_speed_mps={scenario.limits.min_ground_speed_mps:g})"
        return PlanResult(False, reason, stats={"expanded": 0, "time_s": time.perf_counter() - t0, "seed": seed})
    out = solve(
        scenario, spec.cls, lambda planner: spec.configure(planner, params), params.time_limit_s,
        params.max_iterations, seed,
    )  # fmt: skip
    counts: Counts = out.pop("counts")
    waypoints = out.pop("waypoints", None)
    objective_cost = out.pop("objective_cost", math.inf)
    stats: dict[str, Any] = {
        "expanded": counts.motions, "time_s": 0.0, "ompl_planner": spec.cls, "seed": seed, **out,
        "states_checked": counts.states, "motions_checked": counts.motions, "motions_too_steep": counts.steep,
        "motions_blocked": counts.blocked, "motions_windy": counts.windy, "motion_cost_calls": counts.costs,
    }  # fmt: skip
    if waypoints is None or not out["exact"]:
        stats["time_s"] = time.perf_counter() - t0
        got = "an approximate path only" if waypoints is not None else "no path"
        reason = f"no path: OMPL {spec.cls} found {got} within the budget ({out['status']}, {out['termination']})"
        if counts.windy:
            reason += f"; the wind closed {counts.windy} motion(s) checked or costed"
        return PlanResult(False, reason, stats=stats)
    stats["ompl_cost"] = objective_cost
    t_post = time.perf_counter()
    path, metrics, stats["smoothing"] = post_process(scenario, waypoints, params)
    stats["smoothing_s"] = time.perf_counter() - t_post
    stats["time_s"] = time.perf_counter() - t0
    reason = "" if metrics.feasible else "path not feasible: " + "; ".join(metrics.violations)
    return PlanResult(metrics.feasible, reason, waypoints, path, path_cost(scenario, waypoints), metrics, stats)
