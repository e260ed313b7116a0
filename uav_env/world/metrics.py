"""The cost of a move and the metrics of a path: the single definitions every planner, the env and the
benchmark use.

move_cost = k1 * L + k2 * max(0, z_q - z_p) + k3 * L * (W(p) + W(q)) / 2, with L the Euclidean length of the
move in metres and W the threat (ISAA eq. 4: distance, climb and threat costs); the cost, the duration and the
energy of each leg come from the flight model, :mod:`uav_env.world.flight`. A path is flown from its start time t:
each leg departs when the one before it arrives (``flight.fly_path``), and is costed and checked at that time.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from uav_env.world.flight import fly_legs, fly_path
from uav_env.world.scenario import Scenario, as_points
from uav_env.world.violations import Violation


def move_cost(scenario: Scenario, p: np.ndarray, q: np.ndarray, t: float = 0.0) -> np.ndarray | float:
    """Cost of flying straight from p to q (each (3,) or (N, 3) metres) departing at time t seconds (q meets the
    weather at the arrival time): the cost of :func:`uav_env.world.flight.fly_legs`.

    Returns a float for single points, an (N,) array otherwise.
    """
    single = np.ndim(p) == 1 and np.ndim(q) == 1
    cost = fly_legs(scenario, p, q, t).cost
    return float(cost[0]) if single else cost


def path_cost(scenario: Scenario, path: np.ndarray, t: float = 0.0) -> float:
    """Sum of the legs' costs of an (N, 3) path flown from time t seconds, each leg departing when the one before it
    arrives (:func:`uav_env.world.flight.fly_path`; without drifting cells, the sum of :func:`move_cost` at t)."""
    p = as_points(path)
    if len(p) < 2:
        return 0.0
    return float(np.sum(fly_path(scenario, p[:-1], p[1:], t).cost))


@dataclass(frozen=True)
class PathMetrics:
    """Quality of a path (SI units, angles in degrees). ``energy_j`` and ``duration_s`` are the flight model's
    (the airframe's energy at the UAV's airspeed, and the flight time). ``violations`` says why ``feasible`` is
    False."""

    n_waypoints: int
    length_m: float
    cost: float
    max_turn_deg: float
    max_climb_deg: float
    max_dive_deg: float
    min_clearance_m: float
    threat_exposure: float
    n_manoeuvres_lon: int
    n_manoeuvres_lat: int
    max_curvature: float
    energy_j: float
    duration_s: float
    feasible: bool
    violations: tuple[str, ...] = ()

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


def _wrap_deg(a: np.ndarray) -> np.ndarray:
    return (a + 180.0) % 360.0 - 180.0


def leg_angles(path: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per leg of an (N, 3) path: (heading deg from +x counter-clockwise, flight-path angle deg, horizontal
    length m)."""
    d = np.diff(as_points(path), axis=0)
    horiz = np.hypot(d[:, 0], d[:, 1])
    heading = np.degrees(np.arctan2(d[:, 1], d[:, 0]))
    gamma = np.degrees(np.arctan2(d[:, 2], horiz))
    return heading, gamma, horiz


def turn_angles(path: np.ndarray, min_leg_m: float = 1e-6) -> np.ndarray:
    """Absolute heading changes (deg) at the interior vertices, skipping legs shorter than ``min_leg_m``
    horizontally (a heading is undefined there)."""
    heading, _, horiz = leg_angles(path)
    return _turns(heading, horiz, np.zeros(len(heading), dtype=np.int64), min_leg_m)[0]


def _within(values: np.ndarray, group: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Differences of consecutive values that belong to the same group (ids non-decreasing), and their group."""
    same = group[1:] == group[:-1]
    return np.diff(values)[same], group[1:][same]


def _turns(
    heading: np.ndarray, horiz: np.ndarray, group: np.ndarray, min_leg_m: float = 1e-6
) -> tuple[np.ndarray, np.ndarray]:
    """The turn rule of :func:`turn_angles` over legs tagged with a path id: (absolute heading changes deg, path
    id of each); legs shorter than ``min_leg_m`` horizontally are skipped."""
    keep = horiz > min_leg_m
    d, g = _within(heading[keep], group[keep])
    return np.abs(_wrap_deg(d)), g


def curvatures(path: np.ndarray) -> np.ndarray:
    """Menger curvature (1/m) at the interior vertices: 2 |a x b| / (|a| |b| |a + b|)."""
    p = as_points(path)
    if len(p) < 3:
        return np.zeros(0)
    a = p[1:-1] - p[:-2]
    b = p[2:] - p[1:-1]
    num = 2.0 * np.linalg.norm(np.cross(a, b), axis=1)
    den = np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1) * np.linalg.norm(a + b, axis=1)
    return np.divide(num, den, out=np.zeros_like(num), where=den > 0)


def path_metrics(
    scenario: Scenario,
    path: np.ndarray,
    t: float = 0.0,
    manoeuvre_threshold_deg: float = 1.0,
    tol: float = 1e-6,
) -> PathMetrics:
    """Metrics of an (N, 3) path (metres) in a scenario, flown from time t seconds.

    Length and cost are over the path's own legs, each flown when the UAV gets there (``flight.fly_path``: leg k
    departs at t plus the durations before it); clearance, threat exposure (integral of W ds) and collisions come
    from dense samples (``scenario.densify``), each at the departure time of its leg (as the env checks a leg).
    Manoeuvre counts are the fluid paper's f3 and f4 (eq. 8): vertices where the flight-path angle (f3) or the
    heading (f4) changes by more than the threshold.
    ``feasible`` holds when nothing is hit and every limit of ``scenario.limits`` is met (``tol`` slack).
    The one-path case of :func:`path_metrics_many` (the same code).
    """
    p = as_points(path)
    if len(p) < 2 or not np.all(np.isfinite(p)):
        raise ValueError(f"path must be a finite (N, 3) array with N >= 2, got shape {p.shape}")
    return _metrics(scenario, [p], t, manoeuvre_threshold_deg, tol)[0]


def path_metrics_many(
    scenario: Scenario,
    paths: Sequence[np.ndarray],
    t: float = 0.0,
    manoeuvre_threshold_deg: float = 1.0,
    tol: float = 1e-6,
) -> list[PathMetrics]:
    """:func:`path_metrics` of each (N_i, 3) path (metres), computed at once: the dense samples of all paths are
    checked by one call of the scenario's feasibility code. Each result equals ``path_metrics`` of that path
    alone, to the bit."""
    pts = [as_points(p) for p in paths]
    for i, p in enumerate(pts):
        if len(p) < 2 or not np.all(np.isfinite(p)):
            raise ValueError(f"paths[{i}] must be a finite (N, 3) array with N >= 2, got shape {p.shape}")
    return _metrics(scenario, pts, t, manoeuvre_threshold_deg, tol)


def _group_max(values: np.ndarray, group: np.ndarray, n: int) -> np.ndarray:
    """(n,) max of values >= 0 per group id (0 for a group without values)."""
    out = np.zeros(n)
    np.maximum.at(out, group, values)
    return out


def _metrics(
    scenario: Scenario, pts: list[np.ndarray], t: float, threshold_deg: float, tol: float
) -> list[PathMetrics]:
    """The metrics of validated (N_i >= 2, 3) paths: every per-leg, per-vertex and per-sample quantity is
    evaluated once over the paths laid end to end (the joints between paths are dropped), sums are taken per
    path, so each path gets the numbers it gets alone."""
    n = len(pts)
    if n == 0:
        return []
    lim = scenario.limits
    sizes = np.array([len(p) for p in pts], dtype=np.int64)
    first = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    allp = np.concatenate(pts)
    own = np.ones(len(allp) - 1, dtype=bool)  # leg j runs from vertex j to j + 1; the joints are not legs
    own[(first + sizes - 1)[:-1]] = False
    leg_path = np.repeat(np.arange(n), sizes)[:-1]
    legs = np.linalg.norm(np.diff(allp, axis=0), axis=1)
    heading, gamma, horiz = leg_angles(allp)
    turns, turn_path = _turns(heading[own], horiz[own], leg_path[own])
    max_turn = _group_max(turns, turn_path, n)
    n_lat = np.bincount(turn_path[turns > threshold_deg], minlength=n)
    steady = own & (legs > tol)
    dgamma, dgamma_path = _within(gamma[steady], leg_path[steady])
    n_lon = np.bincount(dgamma_path[np.abs(dgamma) > threshold_deg], minlength=n)
    leg_first = first - np.arange(n)  # each path's first leg among the own legs
    gamma_hi = np.maximum.reduceat(gamma[own], leg_first)
    gamma_lo = np.minimum.reduceat(gamma[own], leg_first)
    interior = own[:-1] & own[1:]  # vertex j + 1 between legs j and j + 1 of one path
    kappa = _group_max(curvatures(allp)[interior], leg_path[:-1][interior], n)
    begins = np.zeros(len(allp) - 1, dtype=bool)
    begins[first] = True
    flight = fly_path(scenario, allp[:-1], allp[1:], t, begins)
    dense, leg, offsets = scenario.densify_many(pts)
    per_sample = np.diff(offsets)
    # the leg each sample lies on among all legs (a path's last vertex: its last leg)
    own_leg = np.repeat(first, per_sample) + np.minimum(leg, np.repeat(sizes - 2, per_sample))
    when = flight.depart_s[own_leg]  # each sample at its leg's departure time
    clearance = np.minimum.reduceat(scenario.clearance_at(dense), offsets[:-1])
    seg = np.linalg.norm(np.diff(dense, axis=0), axis=1)
    w = scenario.threat_at(dense, when)
    w_ds = 0.5 * (w[1:] + w[:-1]) * seg  # trapezoids of integral W ds (the last of each path is a joint)
    codes = scenario.violations(dense, when)
    out = []
    for i in range(n):
        legs_i = slice(first[i], first[i] + sizes[i] - 1)
        metrics = dict(
            n_waypoints=int(sizes[i]),
            length_m=float(legs[legs_i].sum()),
            cost=float(np.sum(flight.cost[legs_i])),
            max_turn_deg=float(max_turn[i]),
            max_climb_deg=float(max(0.0, gamma_hi[i])),
            max_dive_deg=float(max(0.0, -gamma_lo[i])),
            min_clearance_m=float(clearance[i]),
            threat_exposure=float(np.sum(w_ds[offsets[i] : offsets[i + 1] - 1])),
            n_manoeuvres_lon=int(n_lon[i]),
            n_manoeuvres_lat=int(n_lat[i]),
            max_curvature=float(kappa[i]),
            energy_j=float(flight.energy_j[legs_i].sum()),
            duration_s=float(flight.duration_s[legs_i].sum()),
        )
        problems = _collisions(dense[offsets[i] : offsets[i + 1]], codes[offsets[i] : offsets[i + 1]])
        windy = np.flatnonzero(flight.code[legs_i] == Violation.WIND)
        if windy.size:
            problems.append(
                f"wind: {windy.size} leg(s) cannot be flown (a crosswind >= the airspeed {lim.speed_mps:g} m/s or a "
                f"ground speed under min_ground_speed_mps={lim.min_ground_speed_mps:g}), first leg {int(windy[0])}"
            )
        checks = (
            ("max_turn_deg", metrics["max_turn_deg"], lim.max_turn_deg),
            ("max_climb_deg", metrics["max_climb_deg"], lim.max_climb_deg),
            ("max_dive_deg", metrics["max_dive_deg"], lim.max_dive_deg),
        )
        for name, value, limit in checks:
            if value > limit + tol:
                problems.append(f"{name}={value:.3f} exceeds the limit {limit:.3f}")
        if lim.min_turn_radius_m > 0 and metrics["max_curvature"] > 1.0 / lim.min_turn_radius_m + tol:
            problems.append(
                f"turn radius {1.0 / metrics['max_curvature']:.1f} m is below "
                f"min_turn_radius_m={lim.min_turn_radius_m:.1f}"
            )
        out.append(PathMetrics(**metrics, feasible=not problems, violations=tuple(problems)))
    return out


def _collisions(dense: np.ndarray, codes: np.ndarray) -> list[str]:
    """The collision message of one path's dense samples and violation codes ([] when clear)."""
    bad = np.flatnonzero(codes)
    if not bad.size:
        return []
    kinds = sorted(Violation(int(c)).name.lower() for c in np.unique(codes[bad]))
    x, y, z = dense[bad[0]]
    return [f"collision ({', '.join(kinds)}) first at x={x:.1f}, y={y:.1f}, z={z:.1f} m"]
