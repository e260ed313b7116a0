"""The planning problem OMPL sees, built from a Scenario, and one solve of it (``planners.ompl.adapter`` uses it).

- **State space:** R^3, the scenario's box: x in [0, width], y in [0, height] (the terrain's extent, metres),
  z from the lowest terrain + clearance up to the ceiling (metres above sea level), its top lowered to what can
  matter (:func:`state_bounds`; no solution and no optimum is lost).
- **States** are valid when ``Scenario.is_free`` says so (the one feasibility check).
- **Motions** (straight segments) are valid when their flight-path angle lies within the climb and dive limits
  of ``scenario.limits`` (checked first, it is cheap), ``Scenario.segment_clear`` holds (dense samples) and, in a
  forecast wind, the flight model can fly them (``fly_legs``: not ``Violation.WIND``, a crosswind at least the
  airspeed or a ground speed under the minimum). This replaces OMPL's own discretised motion check, so no
  feasibility rule is re-implemented here.
- **Objective:** the flight model's ``move_cost`` (length + climb + threat, ``uav_env.world.flight.leg_cost``) in a
  form OMPL's informed planners can bound: the motion cost is ``c(p, q) = (move_cost(p, q) + move_cost(q, p)) / (2
  k1)``, which is ``(move_cost(p, q) - k2 (z_q - z_p) / 2) / k1``. Over any start-to-goal path ``k1 * sum(c) + k2
  (z_goal - z_start) / 2`` is exactly its ``path_cost``, so paths rank the same; the cost is symmetric (RRT* relies on
  that when it rewires); and it is at least the length, so OMPL's path-length heuristics (the distance to the goal,
  the prolate hyperspheroid of InformedRRT* and BIT*) stay admissible. With k1 = 0 the planners get a plain objective
  with no cost-to-go heuristic. The threat of a state is computed once, by ``Scenario.threat_at``. The ISAA cost
  does not depend on the wind, so in a wind it stays this objective (the wind closes motions only).
- **Objective under "time", "energy" or "mix":** the flight model's directed cost ``c(p, q) = fly_legs(p, q).cost /
  lam`` (in the wind, c(p, q) != c(q, p)), with lam = ``planners.air.cost_per_metre_bound``, a proven lower bound of
  the cost per metre: 1 / (airspeed + the strongest forecast wind) under "time", so c is at least the length and
  OMPL's path-length heuristics (the cost-to-go distance / (airspeed + w_max) seconds, the informed sets) stay
  admissible. Under "energy" lam = 0 (a glide spends nothing): a plain objective whose cost-to-go heuristic is zero.
  OMPL's Python bindings do not let an objective override ``isSymmetric`` (tested: the override is never called),
  so RRT* and InformedRRT* rewire a neighbour with the cost of the reverse motion; their trees' costs are then
  approximate, the path they return is costed in its own direction (``path_cost``). BIT* costs every edge in its
  own direction.
- **Termination:** a wall-clock deadline and, optionally, an iteration budget (:class:`Stop`).
- **Seed:** ``ompl.util.RNG.setSeed`` is called before the space, its samplers and the planner exist, so the same
  seed draws the same samples. The seed and OMPL's log handler are process-wide: one OMPL solve at a time per
  process (separate processes are fine).

Python callbacks are what costs here (a motion check is one vectorised dense ``segment_clear``, a few hundred
microseconds; a motion cost a few microseconds), so the cheap tests come first and the threat is cached.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from planners.air import cost_per_metre_bound
from uav_env.world.flight import fly_legs, leg_cost
from uav_env.world.metrics import move_cost
from uav_env.world.scenario import Scenario
from uav_env.world.violations import Violation


def state_bounds(scenario: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """(low (3,), high (3,)) metres of the box OMPL samples: the terrain's extent in x and y; z from the lowest
    terrain + clearance (nothing lower is flyable) up to the ceiling, or lower where nothing above can help.

    The top is ``min(ceiling, max(highest terrain + clearance, start z, goal z, every finite top of a sphere,
    no-fly zone or weather cell + 1 m))``. Above it there is nothing to fly over, so a path that goes higher stays
    feasible with its altitude clamped to the top (terrain + clearance, obstacles and cores below it, climbs and
    dives no steeper, headings unchanged) and costs no more (shorter, less climb, no threat above a cell's top):
    the cut loses no solution and no optimum. It matters because a motion steeper than the climb or dive limit
    is rejected, and a tall box makes most random motions steep."""
    w, h = scenario.terrain.extent
    lim = scenario.limits
    low = scenario.terrain.min_height + lim.min_clearance_m
    tops = [scenario.terrain.max_height + lim.min_clearance_m, float(scenario.start[2]), float(scenario.goal[2])]
    tops += [sp.center[2] + sp.radius + 1.0 for sp in scenario.spheres]
    tops += [z.top + 1.0 for z in scenario.no_fly if math.isfinite(z.top)]
    tops += [c.top + 1.0 for c in scenario.weather if c.top is not None]
    high = max(min(lim.ceiling_m, max(tops)), low + 1e-3)
    return np.array([0.0, 0.0, low]), np.array([w, h, high])


def symmetric_cost(scenario: Scenario, p: np.ndarray, q: np.ndarray) -> np.ndarray | float:
    """``(move_cost(p, q) + move_cost(q, p)) / 2`` for (3,) or (N, 3) points (metres): k1 times the cost the
    planners optimise; over a path it sums to ``path_cost - k2 (z_end - z_start) / 2``."""
    return 0.5 * (move_cost(scenario, p, q) + move_cost(scenario, q, p))


class Counts:
    """What the callbacks did: states checked, motions checked, motions too steep, motions blocked, motions that
    cannot be flown in the wind (found by the check or by their infinite cost), cost calls."""

    def __init__(self) -> None:
        self.states = self.motions = self.steep = self.blocked = self.windy = self.costs = 0


class MotionValidator(ob.MotionValidator):
    """A straight motion is valid when it climbs and dives within the limits, ``segment_clear`` holds and, in a
    wind, the flight model can fly it."""

    def __init__(self, si: ob.SpaceInformation, scenario: Scenario, counts: Counts) -> None:
        super().__init__(si)
        self.scenario = scenario
        self.counts = counts
        self.max_climb = scenario.limits.max_climb_deg
        self.max_dive = scenario.limits.max_dive_deg
        self.wind = bool(scenario.wind_fields)

    def checkMotion(self, s1: Any, s2: Any) -> bool:  # OMPL's name
        c = self.counts
        c.motions += 1
        p, q = (s1[0], s1[1], s1[2]), (s2[0], s2[1], s2[2])
        gamma = math.degrees(math.atan2(q[2] - p[2], math.hypot(q[0] - p[0], q[1] - p[1])))
        if gamma > self.max_climb or -gamma > self.max_dive:
            c.steep += 1
            return False
        if self.wind and fly_legs(self.scenario, np.array(p), np.array(q)).code[0] == Violation.WIND:
            c.windy += 1
            return False
        if not self.scenario.segment_clear(np.array(p), np.array(q)):
            c.blocked += 1
            return False
        return True


def _objective_class(base: type) -> type:
    """The move-cost objective on top of an OMPL objective class (see the module docstring)."""

    class MoveCostObjective(base):  # type: ignore[misc, valid-type]
        """c(p, q) = (k1 L + k2 |dz| / 2 + k3 L (W(p) + W(q)) / 2) / scale, scale = k1 (1 when k1 = 0); tested
        equal to :func:`symmetric_cost` / scale."""

        def __init__(self, si: ob.SpaceInformation, scenario: Scenario, counts: Counts) -> None:
            super().__init__(si)
            k1, k2, k3 = scenario.weights
            self.scale = k1 if k1 > 0 else 1.0
            self.a, self.b = k1 / self.scale, 0.5 * k2 / self.scale
            self.c = 0.5 * k3 / self.scale if scenario.has_threat else 0.0
            self.terms = (self.a, self.b, 2.0 * self.c)  # weights of flight.leg_cost on (L, |dz|, W_p, W_q)
            self.scenario = scenario
            self.counts = counts
            self.threat: dict[tuple[float, float, float], float] = {}

        def _w(self, p: tuple[float, float, float]) -> float:
            w = self.threat.get(p)
            if w is None:
                w = self.threat[p] = float(self.scenario.threat_at(np.array(p))[0])
            return w

        def stateCost(self, s: Any) -> ob.Cost:  # OMPL's name
            return ob.Cost(0.0)  # the cost lies in the motions alone

        def motionCost(self, s1: Any, s2: Any) -> ob.Cost:  # OMPL's name
            self.counts.costs += 1
            p, q = (s1[0], s1[1], s1[2]), (s2[0], s2[1], s2[2])
            length = math.dist(p, q)
            if self.c:  # the flight model's leg cost over the symmetric terms (the threat looked up once per state)
                return ob.Cost(leg_cost(self.terms, length, abs(q[2] - p[2]), self._w(p), self._w(q)))
            return ob.Cost(leg_cost(self.terms, length, abs(q[2] - p[2])))

        def motionCostHeuristic(self, s1: Any, s2: Any) -> ob.Cost:  # OMPL's name
            """A lower bound of the cost of any path between two states: the threat term left out (W >= 0)."""
            p, q = (s1[0], s1[1], s1[2]), (s2[0], s2[1], s2[2])
            return ob.Cost(self.a * math.dist(p, q) + self.b * abs(q[2] - p[2]))

    return MoveCostObjective


PATH_LENGTH_OBJECTIVE = _objective_class(ob.PathLengthOptimizationObjective)
PLAIN_OBJECTIVE = _objective_class(ob.OptimizationObjective)


def _flight_objective_class(base: type) -> type:
    """The flight model's directed cost under the scenario's objective on top of an OMPL objective class (see the
    module docstring)."""

    class FlightCostObjective(base):  # type: ignore[misc, valid-type]
        """c(p, q) = fly_legs(p, q).cost / scale, directed; scale = the cost-per-metre bound lam (1 when lam = 0),
        so that ``motionCostHeuristic`` = lam |q - p| / scale never overestimates."""

        def __init__(self, si: ob.SpaceInformation, scenario: Scenario, counts: Counts) -> None:
            super().__init__(si)
            self.bound = cost_per_metre_bound(scenario)
            self.scale = self.bound if self.bound > 0 else 1.0
            self.scenario = scenario
            self.counts = counts

        def stateCost(self, s: Any) -> ob.Cost:  # OMPL's name
            return ob.Cost(0.0)

        def motionCost(self, s1: Any, s2: Any) -> ob.Cost:  # OMPL's name
            self.counts.costs += 1
            p, q = np.array((s1[0], s1[1], s1[2])), np.array((s2[0], s2[1], s2[2]))
            cost = float(fly_legs(self.scenario, p, q).cost[0])
            if not math.isfinite(cost):  # a motion that cannot be flown in the wind costs inf
                self.counts.windy += 1
            return ob.Cost(cost / self.scale)

        def motionCostHeuristic(self, s1: Any, s2: Any) -> ob.Cost:  # OMPL's name
            """lam |q - p| / scale: a lower bound of the cost of any path between two states."""
            p, q = (s1[0], s1[1], s1[2]), (s2[0], s2[1], s2[2])
            return ob.Cost(self.bound * math.dist(p, q) / self.scale)

    return FlightCostObjective


FLIGHT_BOUNDED_OBJECTIVE = _flight_objective_class(ob.PathLengthOptimizationObjective)
FLIGHT_PLAIN_OBJECTIVE = _flight_objective_class(ob.OptimizationObjective)


def make_objective(si: ob.SpaceInformation, scenario: Scenario, counts: Counts) -> Any:
    """The objective OMPL optimises for ``scenario``: the symmetric move cost under "isaa" (:func:`symmetric_cost`),
    else the flight model's directed cost, bounded by the path length where ``cost_per_metre_bound`` > 0."""
    if scenario.objective.kind == "isaa":
        return (PATH_LENGTH_OBJECTIVE if scenario.weights[0] > 0 else PLAIN_OBJECTIVE)(si, scenario, counts)
    bounded = cost_per_metre_bound(scenario) > 0
    return (FLIGHT_BOUNDED_OBJECTIVE if bounded else FLIGHT_PLAIN_OBJECTIVE)(si, scenario, counts)


def objective_path_cost(objective: Any, scenario: Scenario, value: float, waypoints: np.ndarray) -> float:
    """OMPL's ``value`` of a path in ``path_cost`` units: times the objective's scale, plus ``k2 (z_end - z_start)
    / 2`` for the symmetric move cost."""
    cost = value * objective.scale
    if scenario.objective.kind == "isaa":
        cost += 0.5 * scenario.weights[1] * float(waypoints[-1, 2] - waypoints[0, 2])
    return cost


class Stop:
    """The termination condition: the wall-clock deadline or the iteration budget, whichever comes first.
    ``iterations`` counts the checks answered "go on" (one per iteration of the planner's main loop)."""

    def __init__(self, time_limit_s: float, max_iterations: int | None) -> None:
        self.deadline = time.perf_counter() + time_limit_s
        self.max_iterations = max_iterations
        self.iterations = 0
        self.why = ""

    def __call__(self) -> bool:
        if self.max_iterations is not None and self.iterations >= self.max_iterations:
            self.why = self.why or "iterations"
            return True
        if time.perf_counter() >= self.deadline:
            self.why = self.why or "time"
            return True
        self.iterations += 1
        return False


def _quiet_ompl(fn: Callable[..., dict[str, Any]]) -> Callable[..., dict[str, Any]]:
    """``fn`` with OMPL's console output off while it runs (OMPL logs to the console; planners do not print)."""

    @functools.wraps(fn)
    def quiet(*args: Any, **kwargs: Any) -> dict[str, Any]:
        ou.noOutputHandler()
        try:
            return fn(*args, **kwargs)
        finally:
            ou.restorePreviousOutputHandler()

    return quiet


@_quiet_ompl
def solve(
    scenario: Scenario,
    planner_cls: str,
    configure: Callable[[Any], None],
    time_limit_s: float,
    max_iterations: int | None,
    seed: int,
) -> dict[str, Any]:
    """One OMPL solve of ``scenario`` with planner ``ompl.geometric.<planner_cls>`` (``configure(planner)`` sets
    its parameters), seeded with ``seed`` (1 <= seed < 2**31). OMPL's console output is off while it runs.

    Returns a dict: setup_s, solve_s (seconds), status (OMPL's), termination ("time", "iterations" or "solved"),
    iterations, exact (bool), counts (:class:`Counts`), and, when OMPL has a path, waypoints ((N, 3) metres) and
    objective_cost (OMPL's cost of it, in ``path_cost`` units). OMPL's objects do not outlive the call
    (``ompl.base.PlannerData`` is not used: its binding keeps the space information, and with it the scenario,
    alive for ever)."""
    t0 = time.perf_counter()
    ou.RNG.setSeed(seed)  # before the space, its samplers and the planner draw their own seeds
    space = ob.RealVectorStateSpace(3)
    bounds = ob.RealVectorBounds(3)
    low, high = state_bounds(scenario)
    for k in range(3):
        bounds.setLow(k, float(low[k]))
        bounds.setHigh(k, float(high[k]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    counts = Counts()

    def valid(state: Any) -> bool:
        counts.states += 1
        return bool(scenario.is_free(np.array((state[0], state[1], state[2])))[0])

    si.setStateValidityChecker(valid)
    si.setMotionValidator(MotionValidator(si, scenario, counts))
    si.setup()
    start, goal = si.allocState(), si.allocState()
    for k in range(3):
        start[k] = float(scenario.start[k])
        goal[k] = float(scenario.goal[k])
    pdef = ob.ProblemDefinition(si)
    pdef.setStartAndGoalStates(start, goal)
    objective = make_objective(si, scenario, counts)
    pdef.setOptimizationObjective(objective)
    planner = getattr(og, planner_cls)(si)
    configure(planner)
    planner.setProblemDefinition(pdef)
    planner.setup()
    setup_s = time.perf_counter() - t0
    stop = Stop(time_limit_s, max_iterations)
    t_solve = time.perf_counter()
    status = planner.solve(ob.PlannerTerminationCondition(stop))
    out: dict[str, Any] = {
        "setup_s": setup_s,
        "solve_s": time.perf_counter() - t_solve,
        "status": status.asString(),
        "termination": stop.why or "solved",
        "iterations": stop.iterations,
        "exact": bool(pdef.hasExactSolution()),
        "counts": counts,
    }
    if pdef.hasSolution():
        path = pdef.getSolutionPath()
        out["waypoints"] = np.array(
            [(s[0], s[1], s[2]) for s in (path.getState(i) for i in range(path.getStateCount()))]
        )
        value = float(path.cost(objective).value())
        out["objective_cost"] = objective_path_cost(objective, scenario, value, out["waypoints"])
    return out
