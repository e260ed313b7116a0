"""What the colony, the fluid planner and OMPL share about planning in moving air under the scenario's objective.

A planner plans *in the air* when the scenario has a forecast wind or an objective other than the default ISAA cost
(``uav_env.world.objective``); otherwise it plans as its paper does, and gives today's plans bit for bit. In the
air, the cost of a leg is the flight model's (``uav_env.world.flight.fly_legs``: its cost under the objective, in
the forecast wind at the leg's midpoint at t = 0, as ``path_cost`` measures it), and a leg that cannot be flown in
the wind (``Violation.WIND``) is closed.
"""

from __future__ import annotations

import numpy as np

from uav_env.world.scenario import Scenario


def in_air(scenario: Scenario) -> bool:
    """True when the planners plan on the flight model's cost: a forecast wind, or an objective other than
    ``"isaa"``."""
    return bool(scenario.wind_fields) or scenario.objective.kind != "isaa"


def cost_unit(scenario: Scenario) -> float:
    """The objective's cost of one metre of level flight in still air (``Objective.scale`` of a 1 m leg): seconds per
    metre under "time", joules per metre under "energy", k1 under "isaa" (1 when k1 = 0). A cost over it is in
    metres, the scale the colony's pheromone and heuristic were tuned on."""
    speed = scenario.limits.speed_mps
    e_level = scenario.airframe.level_energy_per_m(speed)
    return float(scenario.objective.scale(1.0, scenario.weights[0], speed, e_level))


def max_wind_speed(scenario: Scenario) -> float:
    """The strongest forecast wind in the window, m/s (3D speed): the largest node of the packed forecast
    (``Scenario.wind_grid``), which bounds every sample of it (the samples interpolate the nodes linearly); 0 in
    still air. A ground speed never exceeds the airspeed plus it (the wind triangle), which makes distance /
    (airspeed + it) a lower bound of a flight time."""
    if not scenario.wind_fields:
        return 0.0
    return float(np.sqrt(np.max(np.sum(scenario.wind_grid().values ** 2, axis=-1))))


def cost_per_metre_bound(scenario: Scenario) -> float:
    """A lower bound of the objective's cost per metre of any leg in the forecast wind (so ``bound * distance`` never
    overestimates the cost between two points): k1 under "isaa" (the climb and threat terms are >= 0); under "time"
    1 / (airspeed + :func:`max_wind_speed`) (no ground speed is faster); 0 under "energy" (a glide can spend no
    energy at all); under "mix" ``w_isaa k1 + w_time V_a / (V_a + w_max)`` (its energy term bounded by 0)."""
    kind, k1 = scenario.objective.kind, scenario.weights[0]
    if kind == "isaa":
        return float(k1)
    speed = scenario.limits.speed_mps
    fastest = speed + max_wind_speed(scenario)
    if kind == "time":
        return 1.0 / fastest
    if kind == "energy":
        return 0.0
    a, b, _ = scenario.objective.weights
    return a * k1 + b * speed / fastest
