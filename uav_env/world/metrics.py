"""The cost of a move and the metrics of a path: the single definitions every planner, the env and the
benchmark use.

move_cost = k1 * L + k2 * max(0, z_q - z_p) + k3 * L * (W(p) + W(q)) / 2, with L the Euclidean length of the
move in metres and W the weather threat (ISAA eq. 4: distance, climb and threat costs).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from uav_env.world.scenario import Scenario, Violation, as_points


def move_cost(scenario: Scenario, p: np.ndarray, q: np.ndarray, t: float = 0.0) -> np.ndarray | float:
    """Cost of flying straight from p to q (each (3,) or (N, 3) metres) with the weather at time t seconds.

    Returns a float for single points, an (N,) array otherwise.
    """
    single = np.ndim(p) == 1 and np.ndim(q) == 1
    pp, qq = as_points(p), as_points(q)
    pp, qq = np.broadcast_arrays(pp, qq)
    k1, k2, k3 = scenario.weights
    length = np.linalg.norm(qq - pp, axis=1)
    climb = np.maximum(0.0, qq[:, 2] - pp[:, 2])
    cost = k1 * length + k2 * climb
    if k3 and scenario.weather:
        cost = cost + k3 * length * 0.5 * (scenario.threat_at(pp, t) + scenario.threat_at(qq, t))
    return float(cost[0]) if single else cost


def path_cost(scenario: Scenario, path: np.ndarray, t: float = 0.0) -> float:
    """Sum of :func:`move_cost` over the legs of an (N, 3) path."""
    p = as_points(path)
    if len(p) < 2:
        return 0.0
    return float(np.sum(move_cost(scenario, p[:-1], p[1:], t)))


@dataclass(frozen=True)
class EnergyModel:
    """The fluid-flow paper's UAV (eqs. 15-17, its section 6 values): airspeed v0 (m/s), wing area S (m^2),
    thrust coefficient C_T, air density rho (kg/m^3), motor and propeller efficiencies, g (m/s^2), mass (kg)."""

    v0: float = 80.0
    wing_area: float = 30.0
    thrust_coefficient: float = 140.0
    air_density: float = 1.2
    eta_motor: float = 0.8
    eta_propeller: float = 0.8
    g: float = 9.8
    mass: float = 6000.0

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"EnergyModel.{name}={value} must be > 0")

    def specific_energy_per_metre(self) -> float:
        """d e_s / d l (eq. 15): -q S C_T / (m g eta_ec eta_p), with q = rho v0^2 / 2; dimensionless.

        The extracted text is garbled; we read eq. 15 as d e_s/dt = -q S C_T v0 / (m g eta eta) (power over
        weight) divided by v0 = dl/dt, so that e_s is an energy height in metres and m g e_s is in joules."""
        q = 0.5 * self.air_density * self.v0**2
        return (
            -q * self.wing_area * self.thrust_coefficient / (self.mass * self.g * self.eta_motor * self.eta_propeller)
        )

    def path_energy(self, path: np.ndarray) -> float:
        """E_tot = sum_i [m g h_{i+1} + m v0^2 / 2 + m g e_s(l_i)] (eqs. 16-17), joules, for an (N, 3) path;
        h_{i+1} is the altitude at the end of leg i."""
        p = as_points(path)
        if len(p) < 2:
            return 0.0
        legs = np.linalg.norm(np.diff(p, axis=0), axis=1)
        m, g = self.mass, self.g
        e = m * g * p[1:, 2] + 0.5 * m * self.v0**2 + m * g * self.specific_energy_per_metre() * legs
        return float(e.sum())


@dataclass(frozen=True)
class PathMetrics:
    """Quality of a path (SI units, angles in degrees). ``violations`` says why ``feasible`` is False."""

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
    h = heading[horiz > min_leg_m]
    return np.abs(_wrap_deg(np.diff(h))) if len(h) > 1 else np.zeros(0)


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
    energy_model: EnergyModel | None = None,
    tol: float = 1e-6,
) -> PathMetrics:
    """Metrics of an (N, 3) path (metres) in a scenario, with the weather at time t seconds.

    Length and cost are over the path's own legs; clearance, threat exposure (integral of W ds) and collisions
    come from dense samples (``scenario.densify``). Manoeuvre counts are the fluid paper's f3 and f4 (eq. 8):
    vertices where the flight-path angle (f3) or the heading (f4) changes by more than the threshold.
    ``feasible`` holds when nothing is hit and every limit of ``scenario.limits`` is met (``tol`` slack).
    """
    p = as_points(path)
    if len(p) < 2 or not np.all(np.isfinite(p)):
        raise ValueError(f"path must be a finite (N, 3) array with N >= 2, got shape {p.shape}")
    lim = scenario.limits
    legs = np.linalg.norm(np.diff(p, axis=0), axis=1)
    _heading, gamma, _horiz = leg_angles(p)
    turns = turn_angles(p)
    kappa = curvatures(p)
    dense, _ = scenario.densify(p)
    clearance = scenario.clearance_at(dense)
    seg = np.linalg.norm(np.diff(dense, axis=0), axis=1)
    w = scenario.threat_at(dense, t)
    exposure = float(np.sum(0.5 * (w[1:] + w[:-1]) * seg))
    codes = scenario.violations(dense, t)
    metrics = dict(
        n_waypoints=len(p),
        length_m=float(legs.sum()),
        cost=path_cost(scenario, p, t),
        max_turn_deg=float(turns.max(initial=0.0)),
        max_climb_deg=float(max(0.0, gamma.max())),
        max_dive_deg=float(max(0.0, -gamma.min())),
        min_clearance_m=float(clearance.min()),
        threat_exposure=exposure,
        n_manoeuvres_lon=int(np.count_nonzero(np.abs(np.diff(gamma[legs > tol])) > manoeuvre_threshold_deg)),
        n_manoeuvres_lat=int(np.count_nonzero(turns > manoeuvre_threshold_deg)),
        max_curvature=float(kappa.max(initial=0.0)),
        energy_j=(energy_model or EnergyModel()).path_energy(p),
    )
    problems: list[str] = []
    bad = np.flatnonzero(codes)
    if bad.size:
        kinds = sorted({Violation(int(c)).name.lower() for c in codes[bad]})
        x, y, z = dense[bad[0]]
        problems.append(f"collision ({', '.join(kinds)}) first at x={x:.1f}, y={y:.1f}, z={z:.1f} m")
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
            f"turn radius {1.0 / metrics['max_curvature']:.1f} m is below min_turn_radius_m={lim.min_turn_radius_m:.1f}"
        )
    return PathMetrics(**metrics, feasible=not problems, violations=tuple(problems))
