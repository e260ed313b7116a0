"""The streamline bundle and its sub-objectives (seed section 4).

Start points are drawn (from the planner's Generator) in a small disc perpendicular to the start-goal
direction, ``lead`` metres ahead of the start; each streamline runs from its start point to the goal and its
path is [start] + streamline, resampled at ``step_m`` and checked by the shared path metrics (all paths at once,
``path_metrics_many``): a streamline that does not reach the goal or breaks a limit is rejected.
Sub-objectives per path:

- f1: the fuel, the energy (J) the flight model spends on the path (``path_metrics(...).energy_j``, the quantity the
  labeller grades): the paper's f1 is "the fuel constraint" approximated by the 3D Manhattan length, and with a
  flight model the energy itself is available (docs/decisions.md);
- f2: safe distance, max_j f_D(d_j) (eq. 7): 1/d_j for 0 < d_j <= Ds, else 1/Ds, with d_j the distance (m)
  from the dense streamline to the nearest real obstacle (sphere surface, weather core, no-fly zone, ground);
- f3, f4: manoeuvre counts in the longitudinal and lateral planes (eq. 8), from ``path_metrics``;

normalised over the bundle's feasible paths by eq. 9. In the air (a forecast wind or an objective other than the
ISAA cost, ``planners.air``) f1 is the path's cost under the scenario's objective in the forecast wind
(``path_metrics(...).cost``, the flight model's); so in both the G-FCNN and the labeller grade by the same f1. A path
with a leg that cannot be flown in the wind is rejected by ``path_metrics`` (its ``Violation.WIND``), like any
infeasible one.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planners.air import in_air
from planners.fluid import _kernel as kernel
from planners.fluid.obstacles import FlowWorld
from uav_env.world.metrics import PathMetrics, path_metrics_many
from uav_env.world.scenario import Scenario

STATUS_TEXT = {
    kernel.REACHED: "reached the goal",
    kernel.BUDGET: "step budget spent",
    kernel.STAGNATION: "stagnation point",
    kernel.INSIDE: "entered an obstacle",
    kernel.OUTSIDE: "left the area",
    kernel.TERRAIN: "went below terrain + clearance",
    kernel.CEILING: "went above the ceiling",
}


@dataclass(frozen=True, eq=False)
class Bundle:
    """A computed bundle of n streamlines (metres AMSL).

    Attributes:
        streamlines: n arrays (M_i, 3): start, then the integrated streamline points.
        paths: n arrays (K_i, 3): the streamlines resampled at ``step_m`` (empty when not reached).
        status: (n,) kernel status per streamline.
        reasons: n strings, "" for a feasible path, else why it was rejected.
        metrics: n PathMetrics (None when not reached).
        feasible: (n,) bool.
        raw: (n, 4) f1..f4 (NaN when not reached).
        energy_j: (n,) energy each path spends, joules (the flight model's; NaN when not reached).
        steps: integration steps over the bundle; integrate_s: seconds spent integrating.
        in_air: f1 is the objective's cost in the wind (``planners.air.in_air``), not the energy spent.
    """

    streamlines: list[np.ndarray]
    paths: list[np.ndarray]
    status: np.ndarray
    reasons: list[str]
    metrics: list[PathMetrics | None]
    feasible: np.ndarray
    raw: np.ndarray
    energy_j: np.ndarray
    steps: int
    integrate_s: float
    in_air: bool = False

    def normalised(self) -> np.ndarray:
        """(n, 4) objectives normalised by eq. 9 over the feasible paths, clipped to [0, 1] (NaN if not reached)."""
        return normalise(self.raw, self.feasible)


def normalise(raw: np.ndarray, ref: np.ndarray | None = None) -> np.ndarray:
    """Eq. 9: (f - min f) / (max f - min f) per column over the rows where ``ref`` (bool) holds; a constant
    column gives 0; results clipped to [0, 1]."""
    raw = np.asarray(raw, dtype=float)
    rows = raw[ref] if ref is not None else raw
    out = np.full_like(raw, np.nan)
    if len(rows) == 0:
        return out
    lo, hi = np.nanmin(rows, axis=0), np.nanmax(rows, axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    out = np.clip((raw - lo) / span, 0.0, 1.0)
    return np.where(hi > lo, out, np.where(np.isnan(raw), np.nan, 0.0))


def start_points(world: FlowWorld, n: int, radius: float, lead: float, rng: np.random.Generator) -> np.ndarray:
    """(n, 3) flow-frame start points: the first on the start-goal line ``lead`` m ahead of the start, the
    others uniform in the disc of ``radius`` m perpendicular to that line (mirrored above the floor)."""
    d = world.goal - world.start
    d /= np.linalg.norm(d)
    e1 = np.array([-d[1], d[0], 0.0]) if math.hypot(d[0], d[1]) > 1e-9 else np.array([1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d, e1)
    rho = radius * np.sqrt(rng.uniform(0.0, 1.0, n))
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    rho[0] = 0.0
    pts = world.start + lead * d + (rho * np.cos(phi))[:, None] * e1 + (rho * np.sin(phi))[:, None] * e2
    pts[:, 2] = np.abs(pts[:, 2])  # never below the floor: heights below it are mirrored above
    return pts


Integrated = tuple  # (points, counts, status, steps) and optionally (n, 3) heads


def integrate(
    world: FlowWorld, starts: np.ndarray, ds: float, max_steps: int, lo: np.ndarray, hi: np.ndarray
) -> Integrated:
    """Run the compiled integrator: ((n, max_steps + 2, 3) points, (n,) counts, (n,) status, steps)."""
    n = len(starts)
    out = np.empty((n, max_steps + 2, 3))
    counts = np.zeros(n, dtype=np.int64)
    status = np.zeros(n, dtype=np.int64)
    steps = kernel.integrate_bundle(
        np.ascontiguousarray(starts, dtype=float),
        world.goal.astype(float),
        world.sphere_centers,
        world.sphere_radii,
        world.cyl_centers,
        world.cyl_radii,
        float(ds),
        int(max_steps),
        lo,
        hi,
        out,
        counts,
        status,
    )
    return out, counts, status, int(steps)


def integrate_ivp(
    world: FlowWorld, starts: np.ndarray, ds: float, max_steps: int, lo: np.ndarray, hi: np.ndarray
) -> Integrated:
    """As :func:`integrate` with ``scipy.integrate.solve_ivp`` (RK45, max_step ds, rtol 1e-6) in arc length:
    a terminal event within ds of the goal, another on leaving the box; the arc-length budget is
    max_steps * ds. Slower than the compiled RK4 (a Python call per evaluation); for checking it."""
    from scipy.integrate import solve_ivp

    n_obs = len(world.sphere_radii) + len(world.cyl_radii)
    b, alpha, v = np.empty(n_obs), np.empty(n_obs), np.empty(3)
    args = (world.goal, world.sphere_centers, world.sphere_radii, world.cyl_centers, world.cyl_radii, b, alpha, v)

    def rhs(_s: float, p: np.ndarray) -> np.ndarray:
        kernel.velocity(p, *args)
        speed = float(np.linalg.norm(v))
        return v / speed if speed > 1e-9 else np.zeros(3)

    def at_goal(_s: float, p: np.ndarray) -> float:
        return float(np.linalg.norm(p - world.goal)) - ds

    def outside(_s: float, p: np.ndarray) -> float:
        return float(min(np.min(p - lo), np.min(hi - p)))

    at_goal.terminal = outside.terminal = True  # type: ignore[attr-defined]
    n = len(starts)
    out = np.empty((n, max_steps + 2, 3))
    counts, status = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    steps = 0
    for i, p0 in enumerate(np.asarray(starts, dtype=float)):
        sol = solve_ivp(rhs, (0.0, max_steps * ds), p0, max_step=ds, rtol=1e-6, atol=1e-6, events=(at_goal, outside))
        pts = sol.y.T[: max_steps + 1]
        steps += len(pts) - 1
        if sol.status == 1 and len(sol.t_events[0]):
            pts, status[i] = np.vstack([pts, world.goal]), kernel.REACHED
        else:
            status[i] = kernel.OUTSIDE if sol.status == 1 else kernel.BUDGET
        out[i, : len(pts)] = pts
        counts[i] = len(pts)
    return out, counts, status, steps


INTEGRATORS = {"rk4": integrate, "solve_ivp": integrate_ivp}


def resample(path: np.ndarray, spacing: float) -> np.ndarray:
    """Points at equal arc length along an (M, 3) polyline, legs at least ``spacing`` m (ends kept)."""
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(1, int(s[-1] // spacing))
    t = np.linspace(0.0, s[-1], n + 1)
    return np.column_stack([np.interp(t, s, path[:, k]) for k in range(3)])


def obstacle_distance(scenario: Scenario, pts: np.ndarray) -> np.ndarray:
    """(N,) distance (m) from points (metres AMSL) to the nearest real obstacle, the ground included."""
    x, y, z = pts[:, 0], pts[:, 1], pts[:, 2]
    d = scenario.clearance_at(pts)
    if scenario.spheres:  # compiled: the nearest sphere surface per point, as Sphere.surface_distance
        c = np.array([s.center for s in scenario.spheres], dtype=float)
        r = np.array([s.radius for s in scenario.spheres], dtype=float)
        d = np.array(d, dtype=float)
        kernel.nearest_sphere_distance(np.ascontiguousarray(pts, dtype=float), c.reshape(-1, 3), r, d)
    for c in scenario.weather:
        below = np.ones_like(z, dtype=bool) if c.top is None else z <= c.top
        d = np.where(below, np.minimum(d, c.distance(x, y) - c.core_radius), d)
    for nz in scenario.no_fly:
        inside_h = (z >= nz.floor) & (z <= nz.top)
        d = np.where(inside_h, np.minimum(d, np.hypot(x - nz.center[0], y - nz.center[1]) - nz.radius), d)
    return d


def objectives(
    scenario: Scenario,
    dense: np.ndarray,
    m: PathMetrics,
    ds_safe: float,
    dmin: float | None = None,
) -> np.ndarray:
    """(4,) raw f1..f4 of one path (see the module docstring): f1 the energy spent (J), in the air the objective's
    cost; ``dmin`` (m, the nearest obstacle distance of ``dense``), when given, is used as computed once for the
    bundle."""
    f1 = float(m.cost) if in_air(scenario) else float(m.energy_j)
    if dmin is None:
        dmin = float(obstacle_distance(scenario, dense).min())
    f2 = 1.0 / ds_safe if dmin > ds_safe else 1.0 / max(dmin, 1e-6)
    return np.array([f1, f2, m.n_manoeuvres_lon, m.n_manoeuvres_lat], dtype=float)


def make_bundle(
    scenario: Scenario,
    world: FlowWorld,
    starts: np.ndarray,
    ds: float,
    max_steps: int,
    ds_safe: float,
    manoeuvre_deg: float,
    integrator: str = "rk4",
    min_radius_m: float = 0.0,
    run: Callable[[np.ndarray, np.ndarray], Integrated] | None = None,
) -> Bundle:
    """Integrate, map back, resample, check and score every streamline from ``starts`` (n, 3) flow frame;
    ``min_radius_m`` > 0 also rejects paths whose tightest turn (Menger, at ``step_m`` legs) is sharper.
    ``run(lo, hi)``, when given, integrates instead of ``integrator`` (the IFDS integrator); it may add (n, 3)
    heads, the point each line starts from (default the start)."""
    w, h = scenario.terrain.extent
    lo, hi = np.array([0.0, 0.0, -1e7]), np.array([w, h, 1e7])
    t0 = time.perf_counter()
    res = run(lo, hi) if run is not None else INTEGRATORS[integrator](world, starts, ds, max_steps, lo, hi)
    out, counts, status, steps = res[:4]
    heads = res[4] if len(res) > 4 else np.tile(scenario.start, (len(starts), 1))
    t_int = time.perf_counter() - t0
    n = len(starts)
    lines, paths, reasons = [], [], []
    mets: list[PathMetrics | None] = [None] * n
    feasible = np.zeros(n, dtype=bool)
    raw, energy = np.full((n, 4), np.nan), np.full(n, np.nan)
    flow = world.to_world(np.concatenate([out[i, : counts[i]] for i in range(n)]))  # all lines, mapped at once
    ends = np.cumsum(counts)
    for i in range(n):
        dense = np.vstack([heads[i], flow[ends[i] - counts[i] : ends[i]]])
        dense[-1] = scenario.goal if status[i] == kernel.REACHED else dense[-1]
        lines.append(dense)
        reached = status[i] == kernel.REACHED
        paths.append(resample(dense, scenario.limits.step_m) if reached else np.zeros((0, 3)))
        reasons.append("" if reached else STATUS_TEXT[int(status[i])])
    done = np.flatnonzero(status == kernel.REACHED)
    if done.size:  # the checks and f2's obstacle distances of all reached paths at once
        checked = path_metrics_many(scenario, [paths[i] for i in done], manoeuvre_threshold_deg=manoeuvre_deg)
        sizes = np.array([len(lines[i]) for i in done])
        dmins = np.minimum.reduceat(
            obstacle_distance(scenario, np.concatenate([lines[i] for i in done])),
            np.concatenate([[0], np.cumsum(sizes)[:-1]]),
        )
        for i, m, dmin in zip(done, checked, dmins, strict=True):
            mets[i] = m
            problems = list(m.violations)
            if min_radius_m > 0 and m.max_curvature > 1.0 / min_radius_m + 1e-9:
                problems.append(f"turn radius {1.0 / m.max_curvature:.1f} m is below R_lat={min_radius_m:.1f} m")
            feasible[i] = not problems
            reasons[i] = "; ".join(problems)
            raw[i] = objectives(scenario, lines[i], m, ds_safe, float(dmin))
            energy[i] = m.energy_j
    return Bundle(lines, paths, status, reasons, mets, feasible, raw, energy, steps, t_int, in_air(scenario))
