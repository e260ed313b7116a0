"""Path smoothing: cubic cardinal splines (ISAA eqs. 5-7) and natural cubic splines (EACO's CSI), each checked
densely against the scenario and the UAV's limits, and refined until clear or fallen back to the waypoints.

- Cardinal spline with tension t: the Hermite cubic through the control points with tangents
  (1 - t) (P[k+1] - P[k-1]) / 2 per unit parameter (the matrix form of eqs. 6-7 with s = (1 - t) / 2; eq. 5 as
  printed drops the 1/2 that the matrix keeps). We parameterise by chord length, so the tangent is
  (1 - t) (P[k+1] - P[k-1]) / (u[k+1] - u[k-1]); with evenly spaced controls this is exactly the paper's uniform
  form, and with uneven ones it does not overshoot short legs. t = 0 is Catmull-Rom; the end tangents are the
  one-sided chords scaled by (1 - t).
- Natural cubic spline over chord length (``scipy.interpolate.CubicSpline(bc_type="natural")``).

``smooth`` first drops waypoints that a straight chord can skip without a collision, without breaking the climb
and dive limits and without raising the cost (``uav_env.world.metrics.path_cost`` over the densified chord), fits the
spline through what is left, resamples it at equal arc length of about one leg (``limits.step_m``), clamps the
residual slope overshoot near corners that climb at the limit (:func:`limit_slopes`), and checks the polyline:
dense samples with ``Scenario.violations`` (the one feasibility check), the turn limit at every vertex, the
climb and dive limits on every leg and the minimum turn radius. Where a leg fails, the control span around it is
refined (its chord midpoint becomes a control, which pulls the curve towards the control polyline, itself clear
and within the limits) and the spline is refitted. A path that is still not clear after ``max_refinements``
rounds falls back to the waypoints, and ``Smoothed.reason`` says why.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TypedDict

import numpy as np
from scipy.interpolate import CubicHermiteSpline, CubicSpline

from uav_env.world.flight import fly_path
from uav_env.world.metrics import curvatures, leg_angles, turn_angles
from uav_env.world.scenario import Scenario, as_points

METHODS = ("cardinal", "natural")
_TOL_DEG = 1e-6


class SmoothingStats(TypedDict):
    """``PlanResult.stats["smoothing"]``, the one summary of a smoothing every planner reports (a planner may add
    keys of its own, such as the OMPL adapter's ``corner_rounds``)."""

    ok: bool
    reason: str
    method: str
    refinements: int
    n_controls: int


@dataclass(frozen=True, eq=False)
class Smoothed:
    """The result of :func:`smooth`.

    Attributes:
        path: (M, 3) metres: the checked smoothed path, or the waypoints when ``ok`` is False.
        ok: the smoothed path passed every check.
        reason: why it fell back ("" when ok).
        method: "cardinal", "natural" or "none".
        refinements: refinement rounds used.
        n_controls: control points of the final spline.
    """

    path: np.ndarray
    ok: bool
    reason: str
    method: str
    refinements: int
    n_controls: int

    def as_stats(self) -> SmoothingStats:
        """The summary planners put in ``PlanResult.stats["smoothing"]``."""
        return {
            "ok": bool(self.ok),
            "reason": self.reason,
            "method": self.method,
            "refinements": int(self.refinements),
            "n_controls": int(self.n_controls),
        }

    @classmethod
    def unsmoothed(cls, waypoints: np.ndarray, ok: bool, reason: str) -> Smoothed:
        """The waypoints kept as they are (method "none"), for a planner that skips smoothing; ``ok`` says whether
        they pass every check, ``reason`` why they were kept."""
        p = as_points(waypoints)
        return cls(p, bool(ok), reason, "none", 0, len(p))


def check_tension(tension: float) -> None:
    """Raise ValueError unless the cardinal spline's tension lies in [0, 1]."""
    if not (0.0 <= tension <= 1.0):
        raise ValueError(f"tension={tension} must lie in [0, 1]")


def chord_parameter(points: np.ndarray) -> np.ndarray:
    """(N,) cumulative chord length (metres) of (N, 3) points; consecutive points must be distinct."""
    p = as_points(points)
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    if len(p) < 2 or np.any(seg <= 0):
        raise ValueError(f"control points must be N >= 2 distinct consecutive points, got {len(p)} points")
    return np.concatenate([[0.0], np.cumsum(seg)])


def cardinal_spline(points: np.ndarray, tension: float = 0.0) -> CubicHermiteSpline:
    """Cardinal spline through (N, 3) control points over chord length, tension t in [0, 1] (0 = Catmull-Rom)."""
    check_tension(tension)
    p = as_points(points)
    u = chord_parameter(p)
    m = np.empty_like(p)
    m[1:-1] = (p[2:] - p[:-2]) / (u[2:] - u[:-2])[:, None]
    m[0] = (p[1] - p[0]) / (u[1] - u[0])
    m[-1] = (p[-1] - p[-2]) / (u[-1] - u[-2])
    return CubicHermiteSpline(u, p, (1.0 - tension) * m, axis=0)


def natural_spline(points: np.ndarray) -> CubicSpline:
    """Natural cubic spline through (N, 3) control points over chord length."""
    p = as_points(points)
    return CubicSpline(chord_parameter(p), p, axis=0, bc_type="natural")


def resample(spline: CubicHermiteSpline | CubicSpline, u_end: float, step_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Points at equal arc length along ``spline`` on [0, u_end], legs of at most ``step_m`` metres.

    Returns ((M, 3) points including both ends, (M,) their spline parameters)."""
    fine_u = np.linspace(0.0, u_end, max(64, math.ceil(16 * u_end / step_m)) + 1)
    fine = spline(fine_u)
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(fine, axis=0), axis=1))])
    n_legs = max(1, math.ceil(arc[-1] / step_m - 1e-9))
    u = np.interp(np.linspace(0.0, arc[-1], n_legs + 1), arc, fine_u)
    u[0], u[-1] = 0.0, u_end
    return spline(u), u


def limit_slopes(path: np.ndarray, max_climb_deg: float, max_dive_deg: float, passes: int = 4) -> np.ndarray:
    """Move the interior points of an (M, 3) path vertically, as little as a clamp does, until every leg's
    flight-path angle lies within the limits (forward and backward clamping passes; the ends stay put).

    A spline through a polyline that climbs at exactly the limit overshoots it near the polyline's corners by a
    fixed share of the slope change, which refinement shrinks in extent but not in size; this removes that
    residue (centimetres). The result is checked again like any other path."""
    p = as_points(path).copy()
    horiz = np.hypot(*np.diff(p[:, :2], axis=0).T)
    up = horiz * math.tan(math.radians(max_climb_deg)) * (1 - 1e-12)
    down = horiz * math.tan(math.radians(max_dive_deg)) * (1 - 1e-12)
    z = p[:, 2]
    for _ in range(passes):
        dz = np.diff(z)
        if np.all((dz <= up) & (-dz <= down)):
            break
        for i in range(1, len(z) - 1):  # forward: each point within reach of the previous one
            z[i] = min(max(z[i], z[i - 1] - down[i - 1]), z[i - 1] + up[i - 1])
        for i in range(len(z) - 2, 0, -1):  # backward: and of the next one
            z[i] = min(max(z[i], z[i + 1] - up[i]), z[i + 1] + down[i])
    return p


def failing_legs(scenario: Scenario, path: np.ndarray, t: float = 0.0) -> tuple[np.ndarray, str]:
    """Legs of an (M, 3) polyline that break a check, and a one-line description of the first failure.

    Checks: dense samples free by ``Scenario.violations``; each leg's climb and dive within the limits; the turn
    at each vertex within ``max_turn_deg`` and its curvature within ``1 / min_turn_radius_m`` (a vertex failure
    marks both legs at it). Returns ((K,) sorted leg indices, "" when K = 0)."""
    p = as_points(path)
    lim = scenario.limits
    bad = np.zeros(len(p) - 1, dtype=bool)
    first = ""
    dense, leg = scenario.densify(p)
    codes = scenario.violations(dense, t)
    hit = codes != 0
    if hit.any():
        bad[leg[hit]] = True
        x, y, z = dense[np.argmax(hit)]
        first = f"collision at x={x:.0f}, y={y:.0f}, z={z:.0f} m"
    _heading, gamma, horiz = leg_angles(p)
    steep = (gamma > lim.max_climb_deg + _TOL_DEG) | (-gamma > lim.max_dive_deg + _TOL_DEG)
    if steep.any():
        bad |= steep
        first = first or f"flight-path angle {gamma[np.argmax(steep)]:.1f} deg beyond the climb/dive limits"
    vertex_bad = np.zeros(len(p), dtype=bool)
    if len(p) > 2 and np.all(horiz > 1e-6):
        turns = turn_angles(p)
        vertex_bad[1:-1] |= turns > lim.max_turn_deg + _TOL_DEG
        if lim.min_turn_radius_m > 0:
            vertex_bad[1:-1] |= curvatures(p) > 1.0 / lim.min_turn_radius_m + 1e-12
        if vertex_bad.any():
            first = first or f"turn {turns[np.argmax(vertex_bad[1:-1])]:.1f} deg beyond max_turn_deg or turn radius"
    bad |= vertex_bad[:-1] | vertex_bad[1:]
    return np.flatnonzero(bad), first


def shortcut(scenario: Scenario, waypoints: np.ndarray, t: float = 0.0, window: int = 48) -> np.ndarray:
    """Indices of the waypoints kept when straight chords skip the others greedily (at most ``window`` ahead).

    A chord i -> j is taken when it is clear by dense samples, within the climb and dive limits, turns at i by no
    more than ``max_turn_deg``, and costs no more than the waypoints it replaces (so simplifying never raises
    the cost), each chord checked and costed departing when the path flown from t reaches waypoint i
    (``uav_env.world.flight.fly_path``); the farthest such j is kept. The chords from i are checked in batches
    of 1, 2, 4, ... farthest first (:func:`_first_good_chord`), which takes the same j as one chord at a time.
    Returns (K,) increasing indices with the first and last waypoint."""
    p = as_points(waypoints)
    n = len(p)
    lim = scenario.limits
    keep = [0]
    i = 0
    flight = fly_path(scenario, p[:-1], p[1:], t)
    leg_cost = np.concatenate([[0.0], np.cumsum(flight.cost)])
    depart = np.append(flight.depart_s, t)  # the time the path reaches each waypoint (the last one unused)
    while i < n - 1:
        best = i + 1
        batch: list[int] = []
        size = 1
        for j in range(min(n - 1, i + window), i + 1, -1):
            d = p[j] - p[i]
            gamma = math.degrees(math.atan2(d[2], math.hypot(d[0], d[1])))
            if gamma > lim.max_climb_deg or -gamma > lim.max_dive_deg:
                continue
            if len(keep) > 1 and turn_angles(np.vstack([p[keep[-2]], p[i], p[j]])).max(initial=0.0) > lim.max_turn_deg:
                continue
            batch.append(j)
            if len(batch) == size or j == i + 2:
                found = _first_good_chord(scenario, p, i, batch, depart[i], leg_cost)
                if found is not None:
                    best = found
                    break
                batch, size = [], 2 * size
        else:
            found = _first_good_chord(scenario, p, i, batch, depart[i], leg_cost) if batch else None
            best = best if found is None else found
        keep.append(best)
        i = best
    return np.asarray(keep, dtype=np.int64)


def _first_good_chord(
    scenario: Scenario, p: np.ndarray, i: int, js: list[int], t: float, leg_cost: np.ndarray
) -> int | None:
    """The first j of ``js`` whose chord p[i] -> p[j] is clear by dense samples at time t and costs no more than
    the legs i..j it replaces (``leg_cost`` (n,) cumulative; :func:`uav_env.world.metrics.path_cost` over the
    densified chord, flown from t); None when none is. The chords are densified, checked and flown together: each
    sample and leg exactly as alone (``Scenario.densify_many``; ``fly_path`` with a path starting at each chord)."""
    dense, _, offsets = scenario.densify_many([np.vstack([p[i], p[j]]) for j in js])
    hit = scenario.violations(dense, t) != 0
    clear = np.logical_or.reduceat(hit, offsets[:-1]) == 0
    if not clear.any():
        return None
    ok = np.flatnonzero(clear)
    pieces = [dense[offsets[c] : offsets[c + 1]] for c in ok]
    legs = np.array([len(q) - 1 for q in pieces])  # each chord's legs, one path each, all flown from t
    starts = np.concatenate([[0], np.cumsum(legs)[:-1]])
    begins = np.zeros(int(legs.sum()), dtype=bool)
    begins[starts] = True
    flight = fly_path(
        scenario, np.concatenate([q[:-1] for q in pieces]), np.concatenate([q[1:] for q in pieces]), t, begins
    )
    for c, a, b in zip(ok, starts, starts + legs, strict=True):
        j = js[c]
        if not float(np.sum(flight.cost[a:b])) > leg_cost[j] - leg_cost[i] + 1e-9 * (1.0 + leg_cost[j]):
            return j
    return None


def _without_repeats(points: np.ndarray) -> np.ndarray:
    """(N, 3) points without those that repeat the point before them (within 1e-9 m)."""
    keep = np.concatenate([[True], np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-9])
    return points[keep]


def _fit(controls: np.ndarray, method: str, tension: float) -> CubicHermiteSpline | CubicSpline:
    if len(controls) == 2 or method == "natural":
        return natural_spline(controls)  # two points: a straight line either way
    return cardinal_spline(controls, tension)


def smooth(
    scenario: Scenario,
    waypoints: np.ndarray,
    method: str = "cardinal",
    tension: float = 0.0,
    max_refinements: int = 40,
    t: float = 0.0,
    simplify: bool = True,
) -> Smoothed:
    """Smooth an (N, 3) waypoint path (metres) with a checked spline; see the module docstring.

    ``method`` "cardinal" (with ``tension``) or "natural"; ``simplify`` drops waypoints that straight chords
    can skip first; weather is evaluated at time ``t`` seconds."""
    if method not in METHODS:
        raise ValueError(f"method={method!r} is not one of {list(METHODS)}")
    check_tension(tension)
    if not (isinstance(max_refinements, int) and max_refinements >= 0):
        raise ValueError(f"max_refinements={max_refinements!r} must be a non-negative integer")
    w = _without_repeats(as_points(waypoints))
    if len(w) < 2:
        return Smoothed(w, False, "fewer than two distinct waypoints", method, 0, len(w))
    # The control polyline (the waypoints a straight chord cannot skip) is clear and within the limits; a failing
    # span gets its chord midpoint as a new control, which pulls the spline towards that polyline. A path that
    # returns to a waypoint it passed is shortcut by a zero-length chord, which keeps that point twice: once here.
    pts = _without_repeats(w[shortcut(scenario, w, t)]) if simplify else w
    if len(pts) < 2:
        return Smoothed(w, False, "the shortcut left fewer than two distinct waypoints", method, 0, len(pts))
    reason = ""
    rounds = 0
    for rounds in range(max_refinements + 1):
        u_ctrl = chord_parameter(pts)
        path, u = resample(_fit(pts, method, tension), u_ctrl[-1], scenario.limits.step_m)
        path = limit_slopes(path, scenario.limits.max_climb_deg, scenario.limits.max_dive_deg)
        bad, reason = failing_legs(scenario, path, t)
        if bad.size == 0:
            return Smoothed(path, True, "", method, rounds, len(pts))
        if rounds == max_refinements:
            break
        # control spans touched by a failing leg (a leg may straddle two spans)
        lo = np.searchsorted(u_ctrl, u[bad], side="right") - 1
        hi = np.searchsorted(u_ctrl, u[bad + 1], side="left") - 1
        spans = np.unique(np.clip(np.concatenate([lo, hi]), 0, len(pts) - 2))
        spans = spans[np.linalg.norm(pts[spans + 1] - pts[spans], axis=1) > 0.05 * scenario.limits.step_m]
        if spans.size == 0:
            reason = f"{reason}; no control span left to refine"
            break
        pts = np.insert(pts, spans + 1, 0.5 * (pts[spans] + pts[spans + 1]), axis=0)
    return Smoothed(w, False, f"fell back to the waypoints: {reason}", method, rounds, len(pts))
