"""The EACO paper's experiments redone (paper 001, section 5): timing, the comparison of Tables 3-4, the parameter
sweep of Table 2 and the convergence curves. Library functions that return plain data; ``scripts/bench_aco.py``
parses arguments, prints and writes files.

A record is one ``plan`` call: planner, scenario, seed, success, ``length_m`` (the returned path: the smoothed one
for eaco-csi, the waypoints for the other ACO variants, the voxel path for A*), ``raw_length_m`` (the colony's
best waypoint polyline; A*: its path), ``best_iteration``, ``max_turn_deg``, ``max_curvature`` (1/m), ``time_s``
``arrived`` (mean share of the ants that reached the goal per iteration; the others met no allowed node, mostly
by the turn limit) and ``history`` (best-so-far raw length per iteration, m).
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
from scipy import stats

from planners.aco.layers import LayerGraph, cached_layers
from planners.base import plan
from uav_env.world.presets import load_scenario
from uav_env.world.scenario import Scenario

ACO_VARIANTS = ("taco", "ihaco", "ihvcaco", "eaco", "eaco-csi")
COMPARED = ("taco", "ihaco", "ihvcaco", "eaco-csi", "astar")
PAPER = {  # Tables 3-4: (length m, iteration of the best)
    "eaco-simple": {"taco": (1806.75, 57), "ihaco": (1609.70, 42), "ihvcaco": (1606.32, 24), "eaco-csi": (1605.06, 17),
                    "astar": (1631.92, None)},
    "eaco-complex": {"taco": (1959.83, 60), "ihaco": (1784.63, 40), "ihvcaco": (1744.04, 32), "eaco-csi": (1725.53, 28),
                     "astar": (1754.71, None)},
}  # fmt: skip
SWEEP = {  # Table 2's parameters, one at a time around the selected values (marked by the defaults)
    "a": (1.5, 2.0, 2.5, 3.0, 4.0),
    "b": (3.0, 5.0, 8.0, 9.0, 10.0),
    "varsigma": (0.05, 0.1, 0.2, 0.3),
    "omega0": (0.1, 0.25, 0.5, 0.75),
    "psi": (0.3, 0.4, 0.5, 0.6, 1.0),
    "c": (300.0, 3000.0, 30000.0),  # not in Table 2: the deposit scale C / L_k against tau0 (see the README)
}
PLANNER_PARAMS: dict[str, dict[str, Any]] = {"astar": {"smoothing": "none"}}  # the paper's CA*: the raw voxel path


def record(planner: str, scenario: Scenario, seed: int, **params: Any) -> dict[str, Any]:
    """One ``plan`` call as a flat record (see the module docstring)."""
    r = plan(planner, scenario, seed=seed, **params)
    hist = np.asarray(r.stats.get("history", np.zeros(0)), dtype=float)
    m = r.metrics
    raw = float(np.sum(np.linalg.norm(np.diff(r.waypoints, axis=0), axis=1))) if len(r.waypoints) > 1 else math.nan
    return {
        "planner": planner,
        "scenario": scenario.name,
        "seed": seed,
        "params": params,
        "success": bool(r.success),
        "reason": r.reason,
        "length_m": m.length_m if m else math.nan,
        "raw_length_m": raw,
        "best_iteration": int(r.stats["best_iteration"]) if "best_iteration" in r.stats else None,
        "max_turn_deg": m.max_turn_deg if m else math.nan,
        "max_curvature": m.max_curvature if m else math.nan,
        "time_s": float(r.stats["time_s"]),
        "arrived": float(np.mean(r.stats["arrived"])) / params.get("n_ants", 100) if "arrived" in r.stats else None,
        "smoothing": r.stats.get("smoothing"),
        "history": [float(v) for v in hist],
    }


def compare(
    scenarios: Sequence[str],
    seeds: Sequence[int],
    planners: Sequence[str] = COMPARED,
    progress: Callable | None = None,
    aco_params: dict[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """Every planner on every scenario and seed (A* is deterministic: run once per scenario); ``aco_params`` go to
    every ACO variant (an ablation, e.g. ``{"turn_lookahead": False}``)."""
    jobs = [(s, p, k) for s in scenarios for p in planners for k in (seeds if p != "astar" else seeds[:1])]
    worlds = {s: load_scenario(s) for s in scenarios}
    out = []
    for s, p, k in progress(jobs) if progress else jobs:
        params = PLANNER_PARAMS.get(p, {}) if p not in ACO_VARIANTS else dict(aco_params or {})
        out.append(record(p, worlds[s], k, **params))
    return out


def mean_ci(values: Iterable[float], level: float = 0.95) -> tuple[float, float, float]:
    """(mean, low, high): the t interval of the mean (NaN bounds for fewer than two finite values)."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if v.size == 0:
        return math.nan, math.nan, math.nan
    mean = float(v.mean())
    if v.size < 2 or np.all(v == v[0]):
        return mean, (mean if v.size > 1 else math.nan), (mean if v.size > 1 else math.nan)
    lo, hi = stats.t.interval(level, v.size - 1, loc=mean, scale=stats.sem(v))
    return mean, float(lo), float(hi)


def summarize(records: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (scenario, planner): runs, success rate, mean and 95 % CI of length and iteration of best,
    mean raw length, max turn, max curvature and time; the paper's numbers beside them."""
    rows = []
    keys = sorted({(r["scenario"], r["planner"]) for r in records}, key=lambda k: (k[0], COMPARED.index(k[1])
                  if k[1] in COMPARED else 99))  # fmt: skip
    for scen, planner in keys:
        rs = [r for r in records if r["scenario"] == scen and r["planner"] == planner]
        ok = [r for r in rs if r["success"]]
        length = mean_ci(r["length_m"] for r in ok)
        it = mean_ci(r["best_iteration"] for r in ok)
        paper = PAPER.get(scen, {}).get(planner, (None, None))
        rows.append({
            "scenario": scen, "planner": planner, "runs": len(rs), "success": len(ok) / len(rs),
            "length_m": length[0], "length_lo": length[1], "length_hi": length[2],
            "raw_length_m": mean_ci(r["raw_length_m"] for r in ok)[0],
            "best_iteration": it[0], "best_iteration_lo": it[1], "best_iteration_hi": it[2],
            "max_turn_deg": mean_ci(r["max_turn_deg"] for r in ok)[0],
            "max_curvature": mean_ci(r["max_curvature"] for r in ok)[0],
            "time_s": mean_ci(r["time_s"] for r in rs)[0],
            "arrived": mean_ci(r["arrived"] for r in rs)[0],
            "paper_length_m": paper[0], "paper_best_iteration": paper[1],
        })  # fmt: skip
    return rows


def sweep(
    scenario: str,
    seeds: Sequence[int],
    grid: dict[str, Sequence[float]] = SWEEP,
    planner: str = "eaco-csi",
    progress: Callable | None = None,
) -> list[dict[str, Any]]:
    """Table 2 by the control-variable method: each parameter of ``grid`` varied alone, the others at their
    defaults; one row per (parameter, value) with mean length (returned path, with its 95 % CI, and raw), mean
    iteration of the best and success rate over ``seeds`` (the same seeds for every value: paired runs)."""
    world = load_scenario(scenario)
    jobs = [(name, v) for name, values in grid.items() for v in values]
    rows = []
    for name, v in progress(jobs) if progress else jobs:
        rs = [record(planner, world, k, **{name: v}) for k in seeds]
        ok = [r for r in rs if r["success"]]
        length = mean_ci(r["length_m"] for r in ok)
        rows.append({
            "scenario": scenario, "planner": planner, "param": name, "value": v, "runs": len(rs),
            "success": len(ok) / len(rs), "length_m": length[0], "length_lo": length[1], "length_hi": length[2],
            "raw_length_m": mean_ci(r["raw_length_m"] for r in ok)[0],
            "best_iteration": mean_ci(r["best_iteration"] for r in ok)[0],
        })  # fmt: skip
    return rows


def timing(scenario: str, planners: Sequence[str] = ACO_VARIANTS, repeat: int = 3, seed: int = 0) -> list[dict]:
    """Seconds of whole ``plan`` calls with the paper's 100 ants x 100 iterations: ``cold_s`` on a freshly loaded
    scenario (layer graph built inside the call; kernels already compiled by a warm-up), ``warm_s`` the median of
    ``repeat`` calls with the graph cached, and the graph and colony parts."""
    plan("eaco", load_scenario(scenario), seed=seed, n_ants=2, n_iterations=1)  # compile the kernels
    rows = []
    for p in planners:
        fresh = load_scenario(scenario)
        t0 = time.perf_counter()
        first = plan(p, fresh, seed=seed)
        cold = time.perf_counter() - t0
        warm, colony = [], []
        for k in range(repeat):
            t0 = time.perf_counter()
            r = plan(p, fresh, seed=seed + 1 + k)
            warm.append(time.perf_counter() - t0)
            colony.append(r.stats["colony_s"])
        rows.append({
            "scenario": scenario, "planner": p, "cold_s": cold, "graph_s": first.stats["graph_s"],
            "warm_s": statistics.median(warm), "colony_s": statistics.median(colony),
            "expanded": int(r.stats["expanded"]), "n_nodes": int(r.stats["n_nodes"]),
            "n_edges": int(r.stats["n_edges"]),
        })  # fmt: skip
    return rows


def graph_optimum(scenario: Scenario, n_layers: int = 10, step: float | None = None, offset_deg: float = 45.0) -> float:
    """Shortest start-goal length (m) through the default layer graph ignoring the turn limit: a lower bound on
    what any colony on that graph can find (dynamic programming over the layers)."""
    s = scenario.limits.step_m if step is None else step
    graph: LayerGraph = cached_layers(scenario, n_layers, s, s, offset_deg)[0]
    dist = np.zeros(1)
    for g, e in enumerate(graph.edges):
        src = np.repeat(np.arange(len(e.indptr) - 1), np.diff(e.indptr))
        nxt = np.full(len(graph.layers[g + 1].points), np.inf)
        np.minimum.at(nxt, e.target, dist[src] + e.length)
        dist = nxt
    return float(dist[0])
