"""The fluid-flow streamline planner ``fluid`` (Liang, Wang, Li, Liu: "Three-dimensional Path Planning for UAVs
Based on Fluid Flow"): ideal flow past spheres (seed eq. 4), blended over several obstacles (eqs. 5-6, weights
normalised to sum 1), virtual obstacles (``planners.fluid.obstacles``), a bundle of streamlines from a small
start disc (``planners.fluid.bundle``) graded by the G-FCNN (``planners.fluid.gfcnn``).

The free stream at a point is the unit vector towards the goal (the paper's "sink flow"), so every streamline
that avoids the obstacles ends at the goal. Streamlines are integrated by a compiled fixed-step RK4 in arc
length (``planners.fluid._kernel``). The planner returns the best-graded feasible streamline (ties broken by
the shared ``path_cost``) resampled at the UAV's leg, as both its waypoints and its path: the path that was
checked, graded and costed (``cost`` is its ``path_cost``); the integrated streamline is ``stats["bundle"][chosen]``.

f1 is the energy the flight model spends on each path, the quantity the labeller grades (the paper's fuel
constraint, which it approximates by the Manhattan length). In the air (a forecast wind or an objective other than
the ISAA cost, ``planners.air``) the bundle is ranked by the scenario's objective in the forecast wind: f1 is each
path's flight-model cost under the objective (the G-FCNN and the labeller grade by it), the ties are broken by the
same cost, and paths with a leg that cannot be flown in the wind are rejected. The shipped G-FCNN weights were
trained in still air (``scripts/train_gfcnn.py``).
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any

import numpy as np

from planners.base import PlanResult
from planners.fluid._kernel import blend_weights, velocity
from planners.fluid.bundle import Bundle, Integrated, make_bundle, start_points
from planners.fluid.ifds import build_ifds_world, integrate_ifds, start_directions
from planners.fluid.labels import label_bundle
from planners.fluid.obstacles import FlowWorld, build_band_world
from planners.fluid.params import FluidParams
from uav_env.world.metrics import path_cost
from uav_env.world.scenario import Scenario

WIND_REASON = "wind: legs that cannot be flown (a crosswind >= the airspeed or a ground speed under the minimum)"


def sphere_velocity(points: np.ndarray, center: np.ndarray, radius: float, stream: np.ndarray) -> np.ndarray:
    """Eq. 4: ideal-flow velocity (N, 3) at points (N, 3) past one sphere in the uniform stream ``stream`` (3,)
    (its norm is V), frame-free: u = V [d (1 + a^3 / 2r^3) - 3 a^3 (r.d) r / 2r^5]."""
    r = np.atleast_2d(points) - np.asarray(center, dtype=float)
    v = np.asarray(stream, dtype=float)
    big_v = float(np.linalg.norm(v))
    d = v / big_v
    rn = np.linalg.norm(r, axis=1, keepdims=True)
    a3 = radius**3
    return big_v * (d * (1.0 + a3 / (2.0 * rn**3)) - 3.0 * a3 * (r @ d)[:, None] * r / (2.0 * rn**5))


def obstacle_weights(distances: np.ndarray) -> np.ndarray:
    """Eq. 6 normalised: alpha_i = prod_{j != i} b_j / (b_i + b_j) / sum_k (...), from surface distances b (m)."""
    b = np.asarray(distances, dtype=float)
    out = np.empty_like(b)
    blend_weights(b, out)
    return out


def flow_velocity(world: FlowWorld, p: np.ndarray) -> np.ndarray:
    """The blended field (3,) at a flow-frame point p (3,) with the unit stream towards ``world.goal``."""
    n = len(world.sphere_radii) + len(world.cyl_radii)
    out = np.empty(3)
    velocity(
        np.asarray(p, dtype=float),
        world.goal,
        world.sphere_centers,
        world.sphere_radii,
        world.cyl_centers,
        world.cyl_radii,
        np.empty(n),
        np.empty(n),
        out,
    )
    return out


def build_flow_world(scenario: Scenario, params: FluidParams) -> FlowWorld:
    """The FlowWorld of a scenario under resolved FluidParams ``params``: the terrain-following band of
    ``planners.fluid.obstacles``, or with ``params.terrain == "ifds"`` the world frame and the terrain obstacle of
    ``planners.fluid.ifds``."""
    if params.terrain == "ifds":
        return build_ifds_world(scenario, params)
    return build_band_world(scenario, params)


def compute_bundle(
    scenario: Scenario, params: FluidParams, rng: np.random.Generator, world: FlowWorld | None = None
) -> tuple[FlowWorld, Bundle]:
    """The virtual obstacles and the checked, scored bundle of a scenario (``params`` resolved here); ``world``,
    when given, is ``build_flow_world(scenario, params)`` already built."""
    p = params.resolved(scenario)
    if p.terrain == "auto":  # the band first (today's paths where it works), the IFDS obstacle where it does not
        world, bundle = compute_bundle(scenario, replace(p, terrain="band"), rng)
        if not bundle.feasible.any():  # then IFDS bundles at climb_frac and at each retry share, until one works
            ifds_world = None  # the IFDS world does not depend on climb_frac: built once
            for frac in (p.climb_frac, *p.ifds_retry_climb_fracs):
                q = replace(p, terrain="ifds", climb_frac=frac)
                ifds_world, bundle = compute_bundle(scenario, q, rng, ifds_world)
                if bundle.feasible.any():
                    break
            note = f"auto: no feasible band streamline, IFDS terrain obstacle (climb_frac {frac})"
            world = replace(ifds_world, notes=(*ifds_world.notes, note))
        return world, bundle
    world = build_flow_world(scenario, p) if world is None else world
    r_acc = scenario.limits.speed_mps**2 / p.lat_accel_mps2 if p.lat_accel_mps2 else 0.0
    run = None
    if p.terrain == "ifds":
        n_back = p.n_streamlines // 2 if p.ifds_both_ways else 0
        fwd = start_directions(scenario, p, p.n_streamlines - n_back, rng)
        back = start_directions(scenario, p, n_back, rng, reverse=True)
        starts = np.vstack([fwd[0], back[0]])

        def run(lo: np.ndarray, hi: np.ndarray) -> Integrated:
            a = integrate_ifds(scenario, world, p, *fwd, lo, hi)
            if n_back == 0:
                return a
            b = integrate_ifds(scenario, world, p, *back, lo, hi, reverse=True)
            width = max(a[0].shape[1], b[0].shape[1])
            return (
                np.concatenate([a[0], b[0]])[:, :width],
                np.concatenate([a[1], b[1]]),
                np.concatenate([a[2], b[2]]),
                a[3] + b[3],
                np.concatenate([a[4], b[4]]),
            )
    else:
        starts = start_points(world, p.n_streamlines, p.disc_radius_m, p.lead_frac * p.disc_radius_m, rng)
    bundle = make_bundle(
        scenario, world, starts, p.ds_m, p.max_steps, p.safe_distance_m, p.manoeuvre_deg, p.integrator, r_acc, run
    )
    return world, bundle


def grade_bundle(bundle: Bundle, params: FluidParams) -> np.ndarray:
    """(n,) grades 1 (best) ... 5 of the feasible streamlines, -1 for the rejected ones."""
    grades = np.full(len(bundle.feasible), -1, dtype=np.int64)
    ok = bundle.feasible
    if not ok.any():
        return grades
    f = bundle.normalised()[ok]
    if params.evaluator == "labeller":  # by f1: the energy spent, in the air the objective's cost
        grades[ok] = label_bundle(bundle.raw[ok, 0], f[:, 1])
    else:
        from planners.fluid.gfcnn import load_model

        grades[ok] = load_model(params.model_path).grade(f)
    return grades


def plan_fluid(scenario: Scenario, params: FluidParams, rng: np.random.Generator) -> PlanResult:
    """Streamline bundle -> reject by ``path_metrics`` -> grade (G-FCNN) -> best-graded, cheapest path."""
    t0 = time.perf_counter()
    if params.evaluator == "gfcnn":  # a missing or bad weights file is an error up front, not after the bundle
        from planners.fluid.gfcnn import load_model

        load_model(params.model_path)
    world, bundle = compute_bundle(scenario, params, rng)
    grades = grade_bundle(bundle, params)
    stats: dict[str, Any] = {
        "expanded": bundle.steps,
        "bundle": bundle.streamlines,
        "paths": bundle.paths,
        "feasible": [bool(v) for v in bundle.feasible],
        "reasons": bundle.reasons,
        "grades": grades,
        "objectives": bundle.normalised(),
        "objectives_raw": bundle.raw,
        "energy_j": bundle.energy_j,
        "integrate_s": bundle.integrate_s,
        "world": world.notes,
        "chosen": -1,
    }
    ok = np.flatnonzero(bundle.feasible)
    if ok.size == 0:
        counts: dict[str, int] = {}
        for r in bundle.reasons:
            key = r.split(" first at")[0].split(" exceeds")[0]
            key = WIND_REASON if key.startswith("wind:") else key
            counts[key] = counts.get(key, 0) + 1
        why = ", ".join(f"{v} x {k}" for k, v in sorted(counts.items(), key=lambda kv: -kv[1]))
        stats["time_s"] = time.perf_counter() - t0
        return PlanResult(False, f"no feasible streamline out of {len(bundle.reasons)}: {why}", stats=stats)
    costs = np.array([path_cost(scenario, bundle.paths[i]) for i in ok])
    chosen = int(ok[np.lexsort((costs, grades[ok]))[0]])
    path = bundle.paths[chosen]
    stats["chosen"] = chosen
    stats["time_s"] = time.perf_counter() - t0
    return PlanResult(True, "", path, path, path_cost(scenario, path), bundle.metrics[chosen], stats)
