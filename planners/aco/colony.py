"""The ant colony of paper 001 ("Enhanced 3D Path Planning for China UAVs"): one vectorised implementation, five
registered presets.

| name | alpha, beta (eq. 2) | rho (eqs. 10, 13) | smoothing |
|---|---|---|---|
| ``taco`` | constant alpha = 2, beta = 9 | constant 0.1 | no |
| ``ihaco`` | schedules | constant 0.1 | no |
| ``ihvcaco`` | schedules | eq. 13 held constant per iteration | no |
| ``eaco`` | schedules | eq. 13 per node (normal distribution) | no |
| ``eaco-csi`` | schedules | eq. 13 per node | natural cubic spline (``planners.smoothing``) |

The presets differ only in the defaults of the flags ``schedule``, ``rho_mode`` and ``smooth``; any preset takes
any flag (``plan("eaco", s, smooth=True)`` is ``eaco-csi``). The search space is ``planners.aco.layers``: f layer
planes across the start-goal axis, each ant picks one free node per layer, so a path is start, f nodes, goal.
All m ants step a layer at once (``planners.aco._kernel.ant_step``); heuristic values (eqs. 3-8,
``planners.aco.heuristic``) are computed once per edge and plan; pheromone lives on the nodes
(``planners.aco.pheromone``, eqs. 9-13).

Choices where the paper is silent or inconsistent are documented where they are made: the schedules
(``aco_heuristic.alpha_schedule``), the angle of eq. 7 (``aco_heuristic.spatial_angle``), x of eq. 13
(``aco_pheromone``), IHVCACO's "constant" rho (``_rho``). Further choices: every ant that reached the goal
deposits C / L_k (eq. 11; the flow's step 5 says "typically" only the best); the local update (eq. 9) is applied
after the whole colony has stepped a layer, as many times as ants entered the node (closed form), so the ants of
one step see the same tau; with ``turn_lookahead`` an ant is offered only edges after which the goal stays
reachable within the turn limit (the paper does not say what an ant does at a dead end). Note that omega (eq. 8)
multiplies the heuristic of every candidate of a step alike, so it cancels in eq. 1: omega0 has no effect on the
search (the Table 2 sweep shows identical runs). The ants' objective is the path length (m), as in the paper's
tables; ``PlanResult.cost`` is the world model's ``path_cost`` of the waypoints.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, fields

import numpy as np

from planners.aco import _kernel as kernel
from planners.aco.heuristic import SCHEDULES, alpha_schedule, angle_coefficient, angle_factor, beta_schedule, heuristic
from planners.aco.layers import LayerGraph, cached_layers, goal_distance
from planners.aco.pheromone import best_path_distance, deposits, global_update, local_update, normal_volatilisation
from planners.air import cost_unit, in_air
from planners.base import PlanResult
from uav_env.world.metrics import path_cost, path_metrics
from uav_env.world.scenario import Scenario

RHO_MODES = ("constant", "iteration", "normal")


@dataclass(frozen=True)
class ACOParams:
    """Parameters of the colony; defaults are the paper's (section 5.1) with EACO's flags.

    n_ants m, n_iterations R_max, n_layers f, tau0 initial pheromone; a, b, theta of eq. 2 (the paper selects
    a = 3, b = 5 although its own Table 2 gives "optimal ranges" 1.5-2.5 and 8-10; we keep the selected values);
    omega0 of eq. 8; psi, sigma, mu of eq. 13; c the deposit C of eq. 12; varsigma the local update of eq. 9.
    Flags: ``schedule`` "described" (alpha rises, beta falls: the paper's text), "literal" (its printed eq. 2)
    or "constant" (``alpha``, ``beta``); ``rho_mode`` "constant" (``rho``), "iteration" or "normal";
    ``smooth`` natural cubic spline with collision refinement (``max_refinements``).
    Layout: ``lateral_step_m`` / ``vertical_step_m`` node spacing in a layer (default: the UAV's leg step_m),
    ``max_heading_offset_deg`` largest angle of a leg to the start-goal axis. ``turn_lookahead`` offers an ant only
    the nodes from which the goal stays reachable within the turn limit (False: ants that meet a dead end die,
    the paper's silent default). ``patience`` stops after that many
    iterations without improvement (None: run all R_max)."""

    n_ants: int = 100
    n_iterations: int = 100
    n_layers: int = 10
    tau0: float = 1.2
    a: float = 3.0
    b: float = 5.0
    theta: float = 1.36
    omega0: float = 0.25
    psi: float = 0.5
    sigma: float = 1.0
    mu: float = 0.0
    c: float = 300.0
    varsigma: float = 0.1
    schedule: str = "described"
    alpha: float = 2.0
    beta: float = 9.0
    rho_mode: str = "normal"
    rho: float = 0.1
    smooth: bool = False
    max_refinements: int = 40
    lateral_step_m: float | None = None
    vertical_step_m: float | None = None
    max_heading_offset_deg: float = 45.0
    turn_lookahead: bool = True
    patience: int | None = None

    def __post_init__(self) -> None:
        for name in ("n_ants", "n_iterations", "n_layers"):
            _check_int(name, getattr(self, name), 1)
        _check_int("max_refinements", self.max_refinements, 0)
        if self.patience is not None:
            _check_int("patience", self.patience, 1)
        for name in ("tau0", "theta", "sigma", "c", "psi", "lateral_step_m", "vertical_step_m"):
            if not (getattr(self, name) is None and name.endswith("_m")):
                _check_real(name, getattr(self, name), "> 0", lambda v: v > 0)
        for name in ("a", "b", "alpha", "beta"):
            _check_real(name, getattr(self, name), ">= 0", lambda v: v >= 0)
        _check_real("mu", self.mu, "(any sign)", lambda v: True)
        for name in ("varsigma", "rho"):
            _check_real(name, getattr(self, name), "in (0, 1)", lambda v: 0 < v < 1)
        _check_real("omega0", self.omega0, "in [0, 1]", lambda v: 0 <= v <= 1)
        _check_real("max_heading_offset_deg", self.max_heading_offset_deg, "in (0, 90)", lambda v: 0 < v < 90)
        if self.psi / (math.sqrt(2 * math.pi) * self.sigma) >= 1:
            raise ValueError(
                f"psi={self.psi!r} with sigma={self.sigma!r} makes rho of eq. 13 >= 1 (need psi < 2.5 sigma)"
            )
        if self.schedule not in SCHEDULES:
            raise ValueError(f"schedule={self.schedule!r} is not one of {list(SCHEDULES)}")
        if self.rho_mode not in RHO_MODES:
            raise ValueError(f"rho_mode={self.rho_mode!r} is not one of {list(RHO_MODES)}")
        for name in ("smooth", "turn_lookahead"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name}={getattr(self, name)!r} must be a bool")


def _check_int(name: str, v: object, low: int) -> None:
    if not isinstance(v, int) or isinstance(v, bool) or v < low:
        raise ValueError(f"{name}={v!r} must be an integer >= {low}")


def _check_real(name: str, v: object, what: str, ok: Callable[[float], bool]) -> None:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or not ok(float(v)):
        raise ValueError(f"{name}={v!r} must be a finite number {what}")


@dataclass(frozen=True)
class TACOParams(ACOParams):
    """``taco``: traditional ACO, constant alpha = 2, beta = 9, rho = 0.1."""

    schedule: str = "constant"
    rho_mode: str = "constant"


@dataclass(frozen=True)
class IHACOParams(ACOParams):
    """``ihaco``: the schedules of eq. 2 with a constant rho = 0.1."""

    rho_mode: str = "constant"


@dataclass(frozen=True)
class IHVCACOParams(ACOParams):
    """``ihvcaco``: the schedules with rho from eq. 13 held constant per iteration."""

    rho_mode: str = "iteration"


@dataclass(frozen=True)
class EACOCSIParams(ACOParams):
    """``eaco-csi``: EACO followed by the natural cubic spline and its collision refinement."""

    smooth: bool = True


def schedule_values(p: ACOParams, r: int) -> tuple[float, float]:
    """(alpha, beta) at iteration r (1..R_max)."""
    if p.schedule == "constant":
        return p.alpha, p.beta
    return (
        float(alpha_schedule(r, p.n_iterations, p.a, p.theta, p.schedule)),
        float(beta_schedule(r, p.n_iterations, p.b, p.theta, p.schedule)),
    )


def _log_eta(graph: LayerGraph, goal: np.ndarray, p: ACOParams) -> list[np.ndarray]:
    """log eta (eqs. 3-8) per edge of each layer pair (the final legs to the goal are not chosen: zeros)."""
    f = p.n_layers
    out = []
    for g, e in enumerate(graph.edges):
        if g == f:
            out.append(np.zeros(len(e.target)))
            continue
        src = np.repeat(np.arange(len(e.indptr) - 1), np.diff(e.indptr))
        q = goal_distance(graph.layers[g + 1], goal)[e.target]
        x = angle_factor(e.theta, e.theta_mean[src], angle_coefficient(g + 1, f, p.omega0))
        out.append(np.log(heuristic(np.ones(len(q), dtype=bool), np.maximum(e.cost, 1e-9), np.maximum(q, 1e-9), x)))
    return out


def node_rho(p: ACOParams, graph: LayerGraph, best: np.ndarray | None) -> list[np.ndarray]:
    """rho of eq. 13 for every node of layers 1..f, with x = distance to the best path's node in the layer over
    the layer's width (before any best path exists, x = mu everywhere: the peak of eq. 13)."""
    out = []
    for g in range(p.n_layers):
        layer = graph.layers[g + 1]
        if best is None:
            x = np.full(len(layer.points), p.mu)
        else:
            x = best_path_distance(layer.points, layer.points[best[g]], layer.width)
        out.append(normal_volatilisation(x, p.psi, p.sigma, p.mu))
    return out


def _rho(p: ACOParams, per_node: list[np.ndarray], nodes: np.ndarray, alive: np.ndarray) -> list:
    """Volatilisation per layer 1..f: a scalar (constant, iteration) or per node (normal).

    "iteration" (IHVCACO, "rho by eq. 13 treated as constant per iteration"): one rho per iteration, the mean of
    eq. 13 over the nodes the iteration's successful ants visited, so it grows as the colony closes in on the best
    path."""
    if p.rho_mode == "constant":
        return [p.rho] * p.n_layers
    if p.rho_mode == "normal":
        return per_node
    if not alive.any():
        return [float(normal_volatilisation(p.mu, p.psi, p.sigma, p.mu))] * p.n_layers
    visited = np.concatenate([per_node[g][nodes[g, alive]] for g in range(p.n_layers)])
    return [float(visited.mean())] * p.n_layers


def _polyline(scenario: Scenario, graph: LayerGraph, nodes: np.ndarray) -> np.ndarray:
    """(f + 2, 3) start, the chosen node of each layer, goal."""
    pts = [graph.layers[g + 1].points[n] for g, n in enumerate(nodes)]
    return np.vstack([scenario.start, *pts, scenario.goal])


def _ban_bad_legs(scenario: Scenario, graph: LayerGraph, nodes: np.ndarray, logeta: list, phi_goal: np.ndarray) -> int:
    """The scenario's own check rejected this path: ban its unclear legs for the rest of the plan."""
    poly = _polyline(scenario, graph, nodes)
    chain = np.concatenate([[0], nodes])
    banned = 0
    for g in range(len(poly) - 1):
        if scenario.segment_clear(poly[g], poly[g + 1]):
            continue
        banned += 1
        if g == len(nodes):
            phi_goal[nodes[-1]] = np.nan
            continue
        e = graph.edges[g]
        lo, hi = e.indptr[chain[g]], e.indptr[chain[g] + 1]
        logeta[g][lo + np.flatnonzero(e.target[lo:hi] == chain[g + 1])] = -np.inf
    return banned


@dataclass
class ColonyRun:
    """What one colony run found: best node per layer (None: no ant reached the goal), its length (m; in the air its
    cost over ``cost_unit``), the best-so-far of it per iteration, the iteration of the best, the edges evaluated
    and ants that arrived."""

    best: np.ndarray | None
    best_length: float
    history: np.ndarray
    best_iteration: int
    evaluated: int
    arrived: np.ndarray
    banned: int


def run_colony(scenario: Scenario, graph: LayerGraph, p: ACOParams, rng: np.random.Generator) -> ColonyRun:
    """Iterate the colony on a layer graph (randomness only from ``rng``)."""
    f, m = p.n_layers, p.n_ants
    max_turn = scenario.limits.max_turn + 1e-9
    logeta = _log_eta(graph, scenario.goal, p)
    if p.turn_lookahead:
        for g in range(f):
            logeta[g][~graph.edges[g].turn_ok] = -np.inf
    last = graph.edges[f]  # the legs of layer f's nodes to the goal: one per viable node
    has_leg = np.diff(last.indptr) > 0
    phi_goal = np.full(len(has_leg), np.nan)
    len_goal = np.full(len(has_leg), np.inf)
    phi_goal[has_leg] = last.phi[last.indptr[:-1][has_leg]]
    len_goal[has_leg] = last.cost[last.indptr[:-1][has_leg]]
    tau = [np.full(len(graph.layers[g + 1].points), p.tau0) for g in range(f)]
    scratch = np.empty(max(int(np.diff(e.indptr).max(initial=0)) for e in graph.edges) + 1)
    out_node, out_phi, out_len = np.empty(m, dtype=np.int64), np.empty(m), np.empty(m)
    history, arrived = np.full(p.n_iterations, np.inf), np.zeros(p.n_iterations, dtype=np.int64)
    best, best_len, best_it, evaluated, banned, stale = None, math.inf, 0, 0, 0, 0
    per_node: list[np.ndarray] = []
    rho_best_it = -1
    for r in range(1, p.n_iterations + 1):
        alpha, beta = schedule_values(p, r)
        cur = np.zeros(m, dtype=np.int64)
        prev = np.full(m, np.nan)
        length = np.zeros(m)
        nodes = np.empty((f, m), dtype=np.int64)
        for g in range(f):
            e = graph.edges[g]
            alpha_logtau = alpha * np.log(np.maximum(tau[g], 1e-300))
            u = rng.random(m)
            evaluated += kernel.ant_step(
                cur, prev, e.indptr, e.target, logeta[g], e.phi, e.cost, alpha_logtau, beta, u, max_turn,
                g == f - 1, phi_goal, out_node, out_phi, out_len, scratch,
            )  # fmt: skip
            cur, prev = out_node.copy(), out_phi.copy()
            ok = cur >= 0
            length += np.where(ok, out_len, 0.0)
            nodes[g] = cur
            tau[g] = local_update(tau[g], np.bincount(cur[ok], minlength=len(tau[g])), p.varsigma, p.tau0)
        ok = cur >= 0
        length = np.where(ok, length + len_goal[np.where(ok, cur, 0)], np.inf)
        arrived[r - 1] = int(np.count_nonzero(np.isfinite(length)))
        for k in np.argsort(length, kind="stable")[:5]:  # the best ant of the iteration, re-checked by the scenario
            if not length[k] < best_len:
                break
            if scenario.first_violation(_polyline(scenario, graph, nodes[:, k]))[1] is None:
                best, best_len, best_it, stale = nodes[:, k].copy(), float(length[k]), r, -1
                break
            banned += _ban_bad_legs(scenario, graph, nodes[:, k], logeta, phi_goal)
            length[k] = np.inf
        stale += 1
        history[r - 1] = best_len
        alive = np.isfinite(length)
        if p.rho_mode != "constant" and rho_best_it != best_it:
            per_node, rho_best_it = node_rho(p, graph, best), best_it
        rho = _rho(p, per_node, nodes, alive)
        for g in range(f):
            tau[g] = global_update(tau[g], deposits(len(tau[g]), nodes[g], np.maximum(length, 1e-9), p.c), rho[g])
        if p.patience is not None and stale >= p.patience:
            history, arrived = history[:r], arrived[:r]
            break
    return ColonyRun(best, best_len, history, best_it, evaluated, arrived, banned)


def plan_colony(scenario: Scenario, p: ACOParams, rng: np.random.Generator) -> PlanResult:
    """The layer-graph ant colony with the options of ``p`` (one of :data:`PRESETS`' parameter classes: TACO,
    IHACO, IHVCACO, EACO, EACO-CSI), then its smoothing and the world model's metrics; ``rng`` drives the ants."""
    t0 = time.perf_counter()
    lim = scenario.limits
    gap = float(np.linalg.norm(scenario.goal[:2] - scenario.start[:2]))
    if gap < lim.step_m:
        reason = f"no path: start and goal are {gap:.1f} m apart horizontally; the layer planes need >= step_m"
        return PlanResult(False, reason, stats={"expanded": 0, "time_s": time.perf_counter() - t0, "iterations": 0})
    key = (p.n_layers, p.lateral_step_m or lim.step_m, p.vertical_step_m or lim.step_m, p.max_heading_offset_deg)
    graph, cached = cached_layers(scenario, *key)
    t_build = time.perf_counter() - t0
    stats: dict = {
        "expanded": 0, "time_s": 0.0, "iterations": 0, "history": np.zeros(0), "best_iteration": 0,
        "graph_s": t_build, "graph_cached": cached, "n_nodes": sum(len(x.points) for x in graph.layers[1:-1]),
        "n_edges": graph.n_edges, "params": asdict(p),
    }  # fmt: skip
    wind = _wind_note(scenario, graph)
    if graph.wind_closed:
        stats["wind_closed_edges"] = graph.wind_closed
    if not graph.reachable:
        stats["time_s"] = time.perf_counter() - t0
        why = f"no path: {wind}, and " if graph.wind_blocked else "no path: "
        return PlanResult(False, why + "no chain of clear, climb-limited legs joins start and goal through the "
                          f"{p.n_layers} layers", stats=stats)  # fmt: skip
    if p.turn_lookahead and not graph.turn_reachable:
        stats["time_s"] = time.perf_counter() - t0
        return PlanResult(False, "no path: every chain of clear legs through the layers breaks the turn limit "
                          f"({lim.max_turn_deg:g} deg)" + (f"; {wind}" if wind else ""), stats=stats)  # fmt: skip
    run = run_colony(scenario, graph, p, rng)
    unit = cost_unit(scenario) if in_air(scenario) else 1.0  # the colony's costs in the objective's units
    stats.update(
        expanded=run.evaluated, iterations=len(run.history), history=run.history * unit,
        best_iteration=run.best_iteration, arrived=run.arrived, banned_edges=run.banned,
        colony_s=time.perf_counter() - t0 - t_build, colony_cost=run.best_length * unit,
    )  # fmt: skip
    if run.best is None:
        stats["time_s"] = time.perf_counter() - t0
        reason = f"no path: no ant reached the goal within the turn limit in {len(run.history)} iterations"
        return PlanResult(False, reason, stats=stats)
    waypoints = _polyline(scenario, graph, run.best)
    path = waypoints
    if p.smooth:
        from planners.smoothing import smooth

        sm = smooth(scenario, waypoints, method="natural", max_refinements=p.max_refinements)
        path = sm.path
        stats["smoothing"] = sm.as_stats()
    metrics = path_metrics(scenario, path)
    stats["time_s"] = time.perf_counter() - t0
    reason = "" if metrics.feasible else "path not feasible: " + "; ".join(metrics.violations)
    return PlanResult(metrics.feasible, reason, waypoints, path, path_cost(scenario, waypoints), metrics, stats)


def _wind_note(scenario: Scenario, graph: LayerGraph) -> str:
    """What the wind closed in the layer graph ("" when nothing)."""
    if not graph.wind_closed:
        return ""
    lim = scenario.limits
    return (
        f"the wind closes {graph.wind_closed} clear leg(s) (a crosswind >= the airspeed {lim.speed_mps:g} m/s or a "
        f"ground speed under min_ground_speed_mps={lim.min_ground_speed_mps:g})"
    )


PRESETS: dict[str, type[ACOParams]] = {
    "taco": TACOParams,
    "ihaco": IHACOParams,
    "ihvcaco": IHVCACOParams,
    "eaco": ACOParams,
    "eaco-csi": EACOCSIParams,
}


def preset_flags(name: str) -> dict[str, object]:
    """The flags in which preset ``name`` differs from ``eaco`` (for reports)."""
    base, cls = ACOParams(), PRESETS[name]()
    return {f.name: getattr(cls, f.name) for f in fields(ACOParams) if getattr(cls, f.name) != getattr(base, f.name)}
