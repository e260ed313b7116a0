"""The flight of a leg: the one definition of what flying from p to q takes and costs.

Given the world (the scenario's terrain and environmental fields), the UAV (its limits and airframe), the departure
(points and time) and the commanded legs (end points, or a direction and a length), :func:`fly_legs` returns, per
leg, the end point, the duration, the energy, the cost terms and the violation code:

- length L (metres) and climb max(0, dz) (metres);
- threat: the mean of the threat W at the two ends, each met when the UAV is there: the start p at the departure
  time t, the end q at the arrival time t + duration (the duration below, in the wind; a leg that cannot be flown
  meets q at t). Drifting cells (a cell with a velocity) are thus met where they are when the UAV arrives; cells
  at rest give the same threat at any time, so still-air costs do not depend on this rule (ISAA eq. 4's threat term);
- cost = k1 L + k2 climb + k3 L (W_p + W_q) / 2 (ISAA eq. 4; the scenario's weights) under the default objective,
  else the scenario's objective of the duration and energy below (``uav_env.world.objective``);
- duration = L / ground speed. The autopilot holds the track over ground and crabs into the wind, so with the wind
  w sampled at the leg's midpoint at the departure time (the one rule; the packed forecast,
  ``Scenario.forecast_wind``), the ground speed along the track's unit
  vector u is ``V_g = w.u + sqrt(V_a^2 - |w - (w.u) u|^2)`` (:func:`ground_speed`); in still air it is the
  airspeed ``limits.speed_mps``. A crosswind of at least the airspeed, or a ground speed under
  ``limits.min_ground_speed_mps``, makes the leg infeasible (``Violation.WIND``; its duration and energy are inf);
- energy = the airframe's power at its airspeed on its *air-relative* slope (the air velocity is V_g u - w, so a
  rising wind lowers the climb the aircraft must make), times the duration (:mod:`uav_env.world.airframe`);
- code: the first violation at the leg's dense samples (``Scenario.first_violation``; 0 when clear), or WIND.

A path is flown leg after leg (:func:`fly_path`): leg k departs at t_k = t_0 + d_0 + ... + d_{k-1}, the sum of the
durations before it (a leg that cannot be flown takes no time), so ``path_cost`` and ``path_metrics`` meet every leg's
cells, threat and wind at the time the UAV flies it, as the env's step does (its clock is the same sum). Where the
forecast changes in time (an analysis with several times), the durations depend on the departure times; the times
are then iterated to their fixed point, which the first k iterations already give exactly for the first k legs.

``move_cost`` and ``path_metrics`` (``uav_env.world.metrics``), the OMPL problem and the planners' evaluations call
this module; its compiled copy (``uav_env.world._flight_kernel``) serves the env's step and shield and the A* / ISAA
search, and is tested equal to it on many random legs.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from uav_env.world.airframe import Airframe
from uav_env.world.columns import ThreatColumn
from uav_env.world.fields import packed_threat_rows
from uav_env.world.scenario import Scenario, as_points
from uav_env.world.violations import Violation


def leg_cost(
    weights: tuple[float, float, float],
    length: np.ndarray,
    climb: np.ndarray,
    wp: np.ndarray | float = 0.0,
    wq: np.ndarray | float = 0.0,
) -> np.ndarray:
    """k1 L + k2 climb + k3 L (W_p + W_q) / 2 for lengths and climbs in metres and end threats in [0, 1]."""
    k1, k2, k3 = weights
    cost = k1 * length + k2 * climb
    if k3:
        cost = cost + k3 * length * 0.5 * (wp + wq)
    return cost


def leg_duration(length: np.ndarray, airspeed: float) -> np.ndarray:
    """Seconds to fly legs of ``length`` metres over ground at ``airspeed`` m/s in still air."""
    return np.asarray(length, dtype=float) / airspeed


def ground_speed(track: np.ndarray, wind: np.ndarray, airspeed: float) -> np.ndarray:
    """(N,) ground speed m/s along (N, 3) unit track vectors in (N, 3) winds (m/s, towards) at ``airspeed`` m/s,
    holding the track (the wind triangle): ``w.u + sqrt(V_a^2 - |w_perp|^2)``; NaN where the crosswind |w_perp| is
    at least the airspeed (no heading holds the track)."""
    along = np.einsum("ij,ij->i", wind, track)
    cross2 = np.maximum(np.einsum("ij,ij->i", wind, wind) - along * along, 0.0)
    disc = airspeed * airspeed - cross2
    root = np.sqrt(np.where(disc > 0.0, disc, np.nan))
    return along + root


def leg_energy(
    airframe: Airframe, airspeed: float, length: np.ndarray, dz: np.ndarray, duration: np.ndarray
) -> np.ndarray:
    """Joules of legs flown ``length`` metres through the air, rising ``dz`` metres, for ``duration`` seconds at
    ``airspeed`` m/s: ``max(T, 0) V duration / eta`` (:meth:`Airframe.power_w` times the duration)."""
    length = np.asarray(length, dtype=float)
    s = np.divide(dz, length, out=np.zeros_like(length), where=length > 0)
    return airframe.power_w(airspeed, s) * np.asarray(duration, dtype=float)


@dataclass(frozen=True)
class LegFlight:
    """Legs flown (arrays of N legs; SI units).

    Attributes:
        end: (N, 3) end points, metres.
        length_m: (N,) length over ground, metres.
        climb_m: (N,) max(0, dz), metres.
        threat: (N,) mean threat (W_p + W_q) / 2 of the ends, p at the departure and q at the arrival time.
        cost: (N,) the move cost.
        duration_s: (N,) flight time, seconds.
        energy_j: (N,) energy, joules.
        code: (N,) int8 first violation code (``Violation``), 0 when clear; all 0 when not checked.
        depart_s: (N,) departure time of each leg, seconds (the arrival is ``depart_s + duration_s`` where finite).
    """

    end: np.ndarray
    length_m: np.ndarray
    climb_m: np.ndarray
    threat: np.ndarray
    cost: np.ndarray
    duration_s: np.ndarray
    energy_j: np.ndarray
    code: np.ndarray
    depart_s: np.ndarray


def fly_legs(
    scenario: Scenario,
    p: np.ndarray,
    q: np.ndarray,
    t: np.ndarray | float = 0.0,
    length_m: np.ndarray | float | None = None,
    check: bool = False,
) -> LegFlight:
    """Fly the legs p[i] -> q[i] ((3,) or (N, 3) metres) departing at time t seconds (a scalar, or (N,) one per
    leg); each end q[i] meets the threat at its arrival time t + duration.

    ``length_m`` is the commanded length when the leg is given as a direction and a length (the continuous env's
    ``step_m``); by default each leg's length is |q - p|. ``check`` also finds each leg's first violation (dense
    samples at the departure time, slower)."""
    pp, qq = np.broadcast_arrays(as_points(p), as_points(q))
    d = qq - pp
    length = np.linalg.norm(d, axis=1)
    climb = np.maximum(0.0, d[:, 2])
    if np.ndim(t):
        t = np.asarray(t, dtype=float).reshape(-1)
        if t.shape != length.shape:
            raise ValueError(f"t has shape {t.shape}: allowed a scalar or one departure time per leg, ({len(length)},)")
    flown = length if length_m is None else np.broadcast_to(np.asarray(length_m, dtype=float), length.shape)
    speed = scenario.limits.speed_mps
    code = np.zeros(len(length), dtype=np.int8)
    if check:
        for i in range(len(length)):
            code[i] = scenario.first_violation(np.stack([pp[i], qq[i]]), t[i] if np.ndim(t) else t)[0]
    if scenario.wind_fields:
        duration, energy, windy = _in_wind(scenario, pp, d, length, flown, t)
        code[windy & (code == 0)] = Violation.WIND  # a collision is reported before the wind
    else:  # still air: the ground speed is the airspeed
        duration = leg_duration(flown, speed)
        energy = leg_energy(scenario.airframe, speed, flown, d[:, 2], duration)
    k3 = scenario.weights[2]
    if k3 and scenario.has_threat:  # p met at the departure, q at the arrival (a leg not flown: at the departure)
        wp = scenario.threat_at(pp, t)
        wq = scenario.threat_at(qq, t + np.where(duration < np.inf, duration, 0.0))
    else:
        wp = wq = np.zeros(len(length))
    cost = leg_cost(scenario.weights, length, climb, wp, wq)
    if scenario.objective.kind != "isaa":  # the scenario's objective (uav_env.world.objective)
        e_level = scenario.airframe.level_energy_per_m(speed)
        cost = scenario.objective.leg_cost(cost, duration, energy, speed, e_level)
    depart = np.broadcast_to(np.asarray(t, dtype=float), length.shape).copy()
    return LegFlight(qq.copy(), length, climb, 0.5 * (wp + wq), cost, duration, energy, code, depart)


def departure_times(t0: float, duration: np.ndarray, begins: np.ndarray | None = None) -> np.ndarray:
    """(N,) departure times of legs flown one after another from t0 seconds: t0, t0 + d_0, t0 + d_0 + d_1, ...
    summed in flight order as the env's clock sums them (a leg with an infinite duration, one that cannot be
    flown, takes no time). ``begins`` (N,) bool marks legs that start a new path at t0 (default: the first)."""
    step = np.where(np.asarray(duration, dtype=float) < np.inf, duration, 0.0)
    n = len(step)
    starts = np.array([0] if begins is None else np.flatnonzero(begins), dtype=np.int64)
    if n and (len(starts) == 0 or starts[0] != 0):
        raise ValueError("begins must mark the first leg: every leg departs after a path's start")
    out = np.empty(n)
    for a, b in zip(starts, [*starts[1:], n], strict=True):
        out[a:b] = np.cumsum(np.concatenate([[float(t0)], step[a : b - 1]]))
    return out


def fly_path(
    scenario: Scenario, p: np.ndarray, q: np.ndarray, t0: float = 0.0, begins: np.ndarray | None = None
) -> LegFlight:
    """Fly the legs p[i] -> q[i] ((N, 3) metres) of a path one after another from time t0 seconds: each leg departs
    when the one before it arrives (:func:`departure_times`; ``begins`` marks legs that start another path at t0),
    so its cells, threat and wind are met at the time the UAV flies it. Where the forecast changes in time, the
    departure times are iterated until they reproduce themselves (at most N times: after k rounds the first k
    legs are exact)."""
    flight = fly_legs(scenario, p, q, t0)
    unsteady = bool(scenario.wind_fields) and len(scenario.wind_grid().times) > 1
    if not (unsteady or threat_drifts(scenario)):  # nothing depends on the time: only the departure times to fill in
        return replace(flight, depart_s=departure_times(t0, flight.duration_s, begins))
    for _ in range(len(flight.cost) + 1):
        depart = departure_times(t0, flight.duration_s, begins)
        if np.array_equal(depart, flight.depart_s):
            break
        flight = fly_legs(scenario, p, q, depart)
        if not unsteady:  # the durations do not depend on the time: one round gives the threat its times
            break
    return flight


def threat_drifts(scenario: Scenario) -> bool:
    """True when a threat field of the scenario moves (a row with a velocity), so that its threat depends on time."""

    def moving() -> bool:
        rows = packed_threat_rows(scenario.threat_fields)
        return bool(np.any(rows[:, [ThreatColumn.VX, ThreatColumn.VY]] != 0.0))

    return scenario.cached("threat_drifts", moving)


def _in_wind(
    scenario: Scenario, p: np.ndarray, d: np.ndarray, length: np.ndarray, flown: np.ndarray, t: np.ndarray | float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(duration s, energy J, infeasible in the wind) of legs p -> p + d, with the wind at their midpoints."""
    lim = scenario.limits
    va = lim.speed_mps
    track = np.divide(d, length[:, None], out=np.zeros_like(d), where=length[:, None] > 0)
    wind = scenario.forecast_wind(p + 0.5 * d, t)
    vg = ground_speed(track, wind, va)
    windy = ~(vg >= lim.min_ground_speed_mps) & (length > 0)  # NaN (crosswind >= airspeed) counts as windy
    vg = np.where(windy, np.nan, np.where(length > 0, vg, va))
    flying = np.where(windy, 0.0, flown / np.where(windy, va, vg))  # the legs that can be flown
    air_climb = np.where(windy, 0.0, vg * track[:, 2] - wind[:, 2])  # the air-relative vertical speed, m/s
    energy = leg_energy(scenario.airframe, va, va * flying, air_climb * flying, flying)
    return np.where(windy, np.inf, flying), np.where(windy, np.inf, energy), windy


def fly_direction(
    scenario: Scenario, p: np.ndarray, heading: np.ndarray, gamma: np.ndarray, length_m: float, t: float = 0.0
) -> LegFlight:
    """Fly legs commanded as a heading (rad, counter-clockwise from east), a flight-path angle (rad) and a length
    (metres) from (N, 3) points p at time t; the end points are p + L (cos g cos h, cos g sin h, sin g)."""
    pp = as_points(p)
    h, g = np.broadcast_arrays(np.asarray(heading, dtype=float), np.asarray(gamma, dtype=float))
    step = np.stack([np.cos(g) * np.cos(h), np.cos(g) * np.sin(h), np.sin(g)], axis=-1).reshape(-1, 3)
    return fly_legs(scenario, pp, pp + length_m * step, t, length_m=length_m, check=True)
