"""The fluid-flow streamline planner ``fluid`` (Liang, Wang, Li, Liu: "Three-dimensional Path Planning for UAVs
Based on Fluid Flow"): ideal flow past spheres (seed eq. 4), blended over several obstacles (eqs. 5-6, weights
normalised to sum 1), virtual obstacles (``planners.fluid.obstacles``), a bundle of streamlines from a small
start disc (``planners.fluid.bundle``) graded by the G-FCNN (``planners.fluid.gfcnn``).

The free stream at a point is the unit vector towards the goal (the paper's "sink flow"), so every streamline
that avoids the obstacles ends at the goal. Streamlines are integrated by a compiled fixed-step RK4 in arc
length (``planners.fluid._kernel``). The planner returns the best-graded feasible streamline (ties broken by
the shared ``path_cost``).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from planners.base import PlanResult, register
from planners.fluid.bundle import Bundle, Integrated, make_bundle, start_points
from planners.fluid.labels import label_bundle
from planners.fluid.obstacles import FlowWorld, build_flow_world
from uav_env.world.metrics import path_cost
from uav_env.world.scenario import Scenario

EVALUATORS = ("gfcnn", "labeller")
TERRAIN_MODELS = ("auto", "ifds", "band")


@dataclass(frozen=True)
class FluidParams:
    """Parameters of ``fluid`` (metres, seconds, m/s^2).

    n_streamlines: bundle size (the paper shows 34). disc_radius_m: radius of the start disc (default
    min(5 % of the start-goal distance, 4 legs)); lead_frac: the disc lies lead_frac * radius ahead of the start.
    ds_m: integration step (default step_m / 5); max_steps: step budget per streamline (default 4 x distance / ds).
    lat_accel_mps2 / lon_accel_mps2: lateral / longitudinal accelerations for R = v0^2 / a (None: from the limits);
    with lat_accel_mps2 a path turning tighter than v0^2 / a_lat is rejected too.
    sphere_margin_m, cylinder_margin_frac, floor_margin_m, floor_slope_frac, ceiling_margin_m, r0_frac: the
    virtual obstacles (``planners.fluid.obstacles``). safe_distance_m: Ds of f2. manoeuvre_deg: alpha_s of
    f3/f4. evaluator: "gfcnn" (the network, weights ``model_path`` or the shipped ones) or "labeller".
    integrator: "rk4" (compiled fixed step, the default) or "solve_ivp" (scipy RK45 with a terminal goal event);
    the band model only.
    terrain: "ifds" (the terrain as an obstacle of the flow in the world frame, ``planners.fluid.ifds``, with the
    limits in the flow), "band" (the terrain-following band with cylinders for the ridges above it) or "auto" (the
    default: the band's bundle, and the IFDS bundle when no band streamline is feasible).
    ifds_scale_m, ifds_rho, ifds_tangent: the terrain obstacle's Gamma length scale (m), repulsive reaction
    coefficient rho and tangential gain. climb_frac: the flight-path angle saturates at this share of the climb
    and dive limits; turn_frac: the heading turns at most this share of max_turn per step_m; spread_deg: initial
    heading offsets of the bundle (ifds); ifds_both_ways: half the bundle runs from the goal to the start
    (reversed), so that a goal deep in a valley is reached as a start is left. ifds_retry_climb_fracs: with
    terrain "auto", when the IFDS bundle at climb_frac has no feasible streamline, new IFDS bundles at these
    shares of the climb and dive limits, in turn, until one has (a ridge steeper than the saturated climb).
    pitch_rate_deg: the IFDS flight-path angle changes by at most this many degrees per step_m (0: any change;
    not within the goal's fade zone), so that a crest is rounded as a tracker flies it, not cut (pure pursuit of a
    sharp crest flies below it).
    """

    n_streamlines: int = 34
    disc_radius_m: float | None = None
    lead_frac: float = 2.0
    ds_m: float | None = None
    max_steps: int | None = None
    lat_accel_mps2: float | None = None
    lon_accel_mps2: float | None = None
    sphere_margin_m: float = 15.0
    cylinder_margin_frac: float = 0.03
    floor_margin_m: float = 20.0
    floor_slope_frac: float = 0.5
    ceiling_margin_m: float = 30.0
    r0_frac: float = 0.1
    safe_distance_m: float = 200.0
    manoeuvre_deg: float = 1.0
    evaluator: str = "gfcnn"
    model_path: str | None = None
    integrator: str = "rk4"
    terrain: str = "auto"
    ifds_scale_m: float = 100.0
    ifds_rho: float = 2.0
    ifds_tangent: float = 0.5
    climb_frac: float = 0.8
    turn_frac: float = 0.7
    spread_deg: float = 45.0
    ifds_both_ways: bool = True
    ifds_retry_climb_fracs: tuple[float, ...] = (0.9, 0.95)
    pitch_rate_deg: float = 8.0

    def __post_init__(self) -> None:
        if not isinstance(self.n_streamlines, int) or self.n_streamlines < 1:
            raise ValueError(f"n_streamlines={self.n_streamlines!r} must be a positive integer")
        if self.max_steps is not None and (not isinstance(self.max_steps, int) or self.max_steps < 1):
            raise ValueError(f"max_steps={self.max_steps!r} must be a positive integer or None")
        if self.integrator not in ("rk4", "solve_ivp"):
            raise ValueError(f"integrator={self.integrator!r} is not one of ['rk4', 'solve_ivp']")
        self._check_ifds()
        if self.evaluator not in EVALUATORS:
            raise ValueError(f"evaluator={self.evaluator!r} is not one of {list(EVALUATORS)}")
        for name in ("disc_radius_m", "ds_m", "lat_accel_mps2", "lon_accel_mps2"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name}={v!r} must be > 0 or None")
        for name in ("lead_frac", "safe_distance_m", "floor_slope_frac"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be > 0")
        if not self.floor_slope_frac <= 1.0:
            raise ValueError(f"floor_slope_frac={self.floor_slope_frac} must lie in (0, 1]")
        for name in ("sphere_margin_m", "cylinder_margin_frac", "floor_margin_m", "ceiling_margin_m", "r0_frac"):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name}={getattr(self, name)!r} must be >= 0")
        if self.manoeuvre_deg < 0:
            raise ValueError(f"manoeuvre_deg={self.manoeuvre_deg} must be >= 0 degrees")

    def _check_ifds(self) -> None:
        if self.terrain not in TERRAIN_MODELS:
            raise ValueError(f"terrain={self.terrain!r} is not one of {list(TERRAIN_MODELS)}")
        for name in ("ifds_scale_m", "ifds_rho"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"{name}={getattr(self, name)!r} must be > 0")
        for name in ("climb_frac", "turn_frac"):
            if not 0.0 < getattr(self, name) <= 1.0:
                raise ValueError(f"{name}={getattr(self, name)!r} must lie in (0, 1]")
        if not (math.isfinite(self.pitch_rate_deg) and self.pitch_rate_deg >= 0):
            raise ValueError(f"pitch_rate_deg={self.pitch_rate_deg!r} must be >= 0 degrees per step_m (0: no limit)")
        fracs = self.ifds_retry_climb_fracs
        if not (isinstance(fracs, tuple) and all(isinstance(v, float) and 0.0 < v <= 1.0 for v in fracs)):
            raise ValueError(f"ifds_retry_climb_fracs={fracs!r} must be a tuple of floats in (0, 1]")
        if not (self.ifds_tangent >= 0 and 0 <= self.spread_deg <= 180):
            raise ValueError(
                f"ifds_tangent={self.ifds_tangent!r} must be >= 0 and spread_deg={self.spread_deg!r} in [0, 180]"
            )

    def resolved(self, scenario: Scenario) -> FluidParams:
        """A copy with the None defaults filled in for ``scenario``."""
        dist = float(np.linalg.norm(scenario.goal - scenario.start))
        ds = self.ds_m or scenario.limits.step_m / 5.0
        disc = self.disc_radius_m or min(0.05 * dist, 4.0 * scenario.limits.step_m)
        steps = self.max_steps or math.ceil(4.0 * dist / ds) + 100
        return replace(self, ds_m=ds, disc_radius_m=disc, max_steps=steps)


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
    from planners.fluid._kernel import blend_weights

    b = np.asarray(distances, dtype=float)
    out = np.empty_like(b)
    blend_weights(b, out)
    return out


def flow_velocity(world: FlowWorld, p: np.ndarray) -> np.ndarray:
    """The blended field (3,) at a flow-frame point p (3,) with the unit stream towards ``world.goal``."""
    from planners.fluid._kernel import velocity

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
        from planners.fluid.ifds import integrate_ifds, start_directions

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
    if params.evaluator == "labeller":
        grades[ok] = label_bundle(bundle.energy_j[ok], f[:, 1])
    else:
        from planners.fluid.gfcnn import load_model

        grades[ok] = load_model(params.model_path).grade(f)
    return grades


@register("fluid", FluidParams)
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
            counts[key] = counts.get(key, 0) + 1
        why = ", ".join(f"{v} x {k}" for k, v in sorted(counts.items(), key=lambda kv: -kv[1]))
        stats["time_s"] = time.perf_counter() - t0
        return PlanResult(False, f"no feasible streamline out of {len(bundle.reasons)}: {why}", stats=stats)
    costs = np.array([path_cost(scenario, bundle.paths[i]) for i in ok])
    chosen = int(ok[np.lexsort((costs, grades[ok]))[0]])
    path = bundle.paths[chosen]
    stats["chosen"] = chosen
    stats["time_s"] = time.perf_counter() - t0
    return PlanResult(
        True, "", bundle.streamlines[chosen], path, path_cost(scenario, path), bundle.metrics[chosen], stats
    )
