"""The flight of a leg (uav_env.world.flight) and its compiled copy: energy against hand computations for a level
leg, a climb and a descent; duration = length / airspeed in still air; energy that depends on the airspeed; the
compiled rules equal to the Python ones on many random legs; and the airframe's bad input.

Every expected number is worked out in the comment next to it from the airframe's constants, not by calling the
code under test another way.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from uav_env.envs import _env_kernels as K
from uav_env.envs.world_table import world_of
from uav_env.world import _flight_kernel as FK
from uav_env.world.airframe import FLUID_PAPER_AIRFRAME, Airframe
from uav_env.world.flight import fly_direction, fly_legs, leg_cost, leg_duration, leg_energy
from uav_env.world.limits import UAVLimits
from uav_env.world.metrics import path_metrics
from uav_env.world.presets import load_scenario
from uav_env.world.scenario import Scenario
from uav_env.world.terrain import Terrain
from uav_env.world.weather import WeatherCell


def _world(**kw: object) -> Scenario:
    """5 km x 5 km of flat ground at 0 m, start (500, 500, 300), goal (4500, 4500, 300)."""
    kw.setdefault("start", (500.0, 500.0, 300.0))
    kw.setdefault("goal", (4500.0, 4500.0, 300.0))
    return Scenario(Terrain.from_array(np.zeros((51, 51)), 100.0), **kw)  # type: ignore[arg-type]


# The default airframe at 25 m/s (Aerosonde-like: m = 13.5 kg, S = 0.55 m^2, C_D0 = 0.043, b = 2.8956 m, e = 0.9,
# eta = 0.6, rho = 1.225, g = 9.80665):
#   q = 1.225 * 25^2 / 2 = 382.8125 Pa;  D0 = q S C_D0 = 382.8125 * 0.55 * 0.043 = 9.053515625 N
#   AR = 2.8956^2 / 0.55 = 15.24454;  k = 1 / (pi e AR) = 0.0232008;  W = 13.5 * 9.80665 = 132.389775 N
#   induced drag in level flight: k W^2 / (q S) = 0.0232008 * 17527.06 / 210.546875 = 1.93131565 N
#   level: T = 10.98483127 N;  a 1000 m leg takes 40 s at 25 m/s: E = T V t / eta = 10.98483127 * 1000 / 0.6
LEVEL_J = 18_308.052124986796
#   climb of 100 m over 1000 m (sin g = 0.1): induced drag x cos^2 g = 0.99 -> 1.91200249, + W sin g = 13.2389775
#   T = 9.053515625 + 1.91200249 + 13.2389775 = 24.20449562 N;  E = 24.20449562 * 1000 / 0.6
CLIMB_J = 40_340.82603082026
#   descent of 50 m over 1000 m (sin g = -0.05): 9.053515625 + 1.92648736 - 6.61948875 = 4.36051424 N
DESCENT_J = 7_267.5237264451625
#   descent of 100 m over 1000 m (sin g = -0.1): 9.053515625 + 1.91200249 - 13.2389775 < 0: no thrust, E = 0


@pytest.mark.parametrize(("dz", "expected"), [(0.0, LEVEL_J), (100.0, CLIMB_J), (-50.0, DESCENT_J), (-100.0, 0.0)])
def test_energy_of_a_leg_equals_the_hand_computation(dz: float, expected: float) -> None:
    s = _world()
    horiz = math.sqrt(1000.0**2 - dz**2)  # a leg 1000 m long
    p = np.array([1000.0, 1000.0, 400.0])
    q = p + np.array([horiz, 0.0, dz])
    leg = fly_legs(s, p, q)
    assert leg.length_m[0] == pytest.approx(1000.0, rel=1e-12)
    assert leg.duration_s[0] == pytest.approx(40.0, rel=1e-12)  # 1000 m at 25 m/s
    assert leg.energy_j[0] == pytest.approx(expected, rel=1e-9, abs=1e-9)
    assert leg.energy_j[0] >= 0.0


def test_duration_of_a_path_is_the_sum_of_length_over_airspeed() -> None:
    s = _world()
    path = np.array([[500.0, 500.0, 300.0], [1500.0, 700.0, 350.0], [2500.0, 2500.0, 320.0], [4000.0, 4400.0, 300.0]])
    legs = np.linalg.norm(np.diff(path, axis=0), axis=1)
    m = path_metrics(s, path)
    assert m.duration_s == pytest.approx(legs.sum() / 25.0, rel=1e-12)
    fast = path_metrics(s.replace(limits={"speed_mps": 40.0}), path)
    assert fast.duration_s == pytest.approx(legs.sum() / 40.0, rel=1e-12)
    assert fast.length_m == m.length_m and fast.cost == m.cost  # the cost of ISAA eq. 4 is speed-free


def test_energy_of_a_path_depends_on_the_airspeed() -> None:
    s = _world()
    path = np.array([[500.0, 500.0, 300.0], [2500.0, 2500.0, 400.0], [4500.0, 4500.0, 300.0]])
    energies = [path_metrics(s.replace(limits={"speed_mps": v}), path).energy_j for v in (15.0, 25.0, 40.0)]
    assert all(e > 0 for e in energies)
    # parasitic drag grows with V^2 while the induced drag falls with 1 / V^2: at 40 m/s the parasitic term dominates
    assert len(set(energies)) == 3 and energies[2] > energies[1]


def test_an_isaa_plan_on_a_generated_window_spends_positive_energy_that_depends_on_airspeed() -> None:
    from planners import plan
    from uav_env.world.generator import generate_scenario

    s = generate_scenario(np.random.default_rng(9900), dem="jacksboro")
    r = plan("isaa", s)
    assert r.success
    e25 = r.metrics.energy_j
    e40 = path_metrics(s.replace(limits={"speed_mps": 40.0}), r.path).energy_j
    assert e25 > 0 and e40 > 0 and e40 != e25
    assert r.metrics.duration_s == pytest.approx(r.metrics.length_m / s.limits.speed_mps, rel=1e-12)


def test_fly_direction_ends_one_commanded_leg_away_and_checks_it() -> None:
    s = _world(weather=(WeatherCell((2000.0, 1000.0), 200.0, 400.0),))
    p = np.array([[1000.0, 1000.0, 400.0], [1000.0, 3000.0, 400.0]])
    leg = fly_direction(s, p, heading=np.array([0.0, 0.0]), gamma=np.array([0.0, 0.0]), length_m=1200.0)
    np.testing.assert_allclose(leg.end, [[2200.0, 1000.0, 400.0], [2200.0, 3000.0, 400.0]])
    assert leg.code.tolist() == [4, 0]  # the first one flies into the cell's core
    np.testing.assert_allclose(leg.duration_s, 1200.0 / 25.0)


def test_the_compiled_rules_equal_the_python_ones_on_random_legs() -> None:
    rng = np.random.default_rng(7)
    af = Airframe(mass_kg=20.0, cd0=0.03)
    for _ in range(2000):
        k = rng.dirichlet([1, 1, 1])
        length = rng.uniform(0.0, 500.0)
        dz = rng.uniform(-1.0, 1.0) * length
        wp, wq = rng.uniform(0, 1, 2)
        v = rng.uniform(10.0, 90.0)
        climb = max(0.0, dz)
        assert FK.move_cost(k[0], k[1], k[2], length, climb, wp, wq) == leg_cost(tuple(k), length, climb, wp, wq)
        assert FK.leg_duration(length, v) == leg_duration(length, v)
        d = FK.leg_duration(length, v)
        coef = af.at_airspeed(v)
        assert FK.leg_energy(*coef, length, dz, d) == pytest.approx(
            float(leg_energy(af, v, np.array([length]), np.array([dz]), np.array([d]))[0]), rel=1e-12, abs=1e-12
        )


def test_the_env_kernels_fly_a_leg_as_the_flight_model() -> None:
    """Cost, duration and energy of the kernels' leg equal the flight model's, the end meeting the drifting cells at
    the arrival time in both."""
    base = load_scenario("jacksboro")
    s = base.replace(weather=tuple(dataclasses.replace(c, velocity=(6.0, -4.0)) for c in base.weather))
    w = world_of(s, False)
    rng = np.random.default_rng(3)
    fpar = w.fpar[None, :]
    ipar = w.ipar[None, :]
    p = np.column_stack([rng.uniform(0, s.terrain.extent[0], 500), rng.uniform(0, s.terrain.extent[1], 500)])
    p = np.column_stack([p, rng.uniform(800.0, 1700.0, 500)])
    q = p + rng.normal(0.0, 80.0, (500, 3))
    leg = fly_legs(s, p, q, t=30.0)
    for i in range(500):
        duration, energy = K.leg_flight(fpar, 0, leg.length_m[i], q[i, 2] - p[i, 2])
        cost = K.leg_cost(fpar, ipar, w.objs, 0, *p[i], *q[i], 30.0, 30.0 + duration)
        assert cost == pytest.approx(leg.cost[i], rel=1e-12)
        assert duration == pytest.approx(leg.duration_s[i], rel=1e-12)
        assert energy == pytest.approx(leg.energy_j[i], rel=1e-9, abs=1e-9)
    assert not np.allclose(leg.cost, fly_legs(base, p, q, t=30.0).cost)  # the drift mattered


def test_the_fluid_preset_flies_the_papers_aircraft() -> None:
    s = load_scenario("fluid-paper")
    assert s.airframe == FLUID_PAPER_AIRFRAME and s.airframe.mass_kg == 6000.0 and s.limits.speed_mps == 80.0
    assert load_scenario("jacksboro").airframe == Airframe()


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("mass_kg", 0.0, "must be > 0"),
        ("cd0", -0.01, "must be > 0"),
        ("oswald", 1.2, r"must lie in \(0, 1\]"),
        ("efficiency", math.nan, "must be a finite number"),
        ("wing_area_m2", True, "must be a finite number"),
    ],
)
def test_bad_airframes_name_the_field_and_the_rule(field: str, value: float, message: str) -> None:
    with pytest.raises(ValueError, match=rf"Airframe\.{field}=.*{message}"):
        Airframe(**{field: value})


def test_a_scenario_rejects_what_is_not_an_airframe() -> None:
    with pytest.raises(ValueError, match="airframe must be an Airframe, got dict"):
        _world(airframe={"mass_kg": 3.0})
    assert UAVLimits().speed_mps == 25.0
