"""uav_env.world.metrics against hand-computed cases: the move cost (ISAA eq. 4), the path metrics, the flight model's
energy and duration (tests/uav_env/world/test_flight.py has the hand computations), feasibility with its ``violations``
messages, and a few invariants (hypothesis).

Every expected number is worked out in the comment next to it; none is obtained by calling the code under test
another way.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.worlds import flat, scen
from uav_env.world.limits import UAVLimits
from uav_env.world.metrics import (
    PathMetrics,
    curvatures,
    leg_angles,
    move_cost,
    path_cost,
    path_metrics,
    turn_angles,
)
from uav_env.world.obstacles import NoFlyZone, Sphere
from uav_env.world.terrain import Terrain
from uav_env.world.weather import WeatherCell

SQ3 = math.sqrt(3.0)
SQ2 = math.sqrt(2.0)


# a cell centred at (500, 500): core r = 100 m, influence R = 300 m, so W(d) = (300 - d) / 200 for 100 < d < 300
CELL = WeatherCell(center=(500.0, 500.0), core_radius=100.0, influence_radius=300.0)


# ---------------------------------------------------------------------------------------------------- move cost
def test_move_cost_level_move_without_weather() -> None:
    sc = scen(weights=(0.6, 0.2, 0.2))
    # L = |(300, 400, 0)| = 500 m, no climb, no weather: 0.6 * 500 = 300
    assert move_cost(sc, np.array([100.0, 100.0, 200.0]), np.array([400.0, 500.0, 200.0])) == pytest.approx(300.0)


def test_move_cost_climb_pays_k2_and_descent_does_not() -> None:
    sc = scen(weights=(0.6, 0.2, 0.2))
    p, q = np.array([100.0, 100.0, 200.0]), np.array([400.0, 100.0, 600.0])
    # L = |(300, 0, 400)| = 500; climb 400: 0.6 * 500 + 0.2 * 400 = 300 + 80 = 380
    assert move_cost(sc, p, q) == pytest.approx(380.0)
    # the same move downwards: no climb term, 0.6 * 500 = 300
    assert move_cost(sc, q, p) == pytest.approx(300.0)


def test_move_cost_inside_the_weather_influence_ring() -> None:
    sc = scen(weights=(0.6, 0.2, 0.2), weather=(CELL,))
    p = np.array([700.0, 500.0, 200.0])  # d = 200: W = (300 - 200) / 200 = 0.5
    q = np.array([750.0, 500.0, 200.0])  # d = 250: W = (300 - 250) / 200 = 0.25
    # L = 50: 0.6 * 50 + 0 + 0.2 * 50 * (0.5 + 0.25) / 2 = 30 + 3.75 = 33.75
    assert move_cost(sc, p, q) == pytest.approx(33.75)
    # outside R (d = 350 and 400): no threat, 0.6 * 50 = 30
    assert move_cost(sc, np.array([850.0, 500.0, 200.0]), np.array([900.0, 500.0, 200.0])) == pytest.approx(30.0)


def test_move_cost_threat_needs_k3_and_stops_at_the_cell_top() -> None:
    p, q = np.array([700.0, 500.0, 200.0]), np.array([750.0, 500.0, 200.0])
    # k3 = 0: only the distance term, 0.8 * 50 = 40
    assert move_cost(scen(weights=(0.8, 0.2, 0.0), weather=(CELL,)), p, q) == pytest.approx(40.0)
    # a cell whose top (150 m) is below the move: W = 0, 0.6 * 50 = 30
    low = WeatherCell(center=(500.0, 500.0), core_radius=100.0, influence_radius=300.0, top=150.0)
    assert move_cost(scen(weights=(0.6, 0.2, 0.2), weather=(low,)), p, q) == pytest.approx(30.0)


def test_move_cost_follows_a_drifting_cell() -> None:
    drifting = WeatherCell(center=(300.0, 500.0), core_radius=100.0, influence_radius=300.0, velocity=(10.0, 0.0))
    sc = scen(weights=(0.6, 0.2, 0.2), weather=(drifting,))
    p, q = np.array([700.0, 500.0, 200.0]), np.array([750.0, 500.0, 200.0])
    # t = 0: d = 400 and 450 >= R, W = 0: 0.6 * 50 = 30
    assert move_cost(sc, p, q, t=0.0) == pytest.approx(30.0)
    # departing at t = 20 s: the centre has moved 200 m east to (500, 500), so p (d = 200) has W = 0.5; the leg
    # takes 50 m / 25 m/s = 2 s and q is met at t = 22 s, when the centre is at 520: d = 230, W = 0.35, so
    # 0.6 * 50 + 0.2 * 50 * (0.5 + 0.35) / 2 = 34.25 (the end at the departure time would give 33.75)
    assert sc.limits.speed_mps == 25.0
    assert move_cost(sc, p, q, t=20.0) == pytest.approx(34.25)


def test_a_path_meets_drifting_cells_when_it_gets_there() -> None:
    """path_cost and path_metrics fly leg k at t0 + d_0 + ... + d_{k-1}: the three 50 m legs of this path (2 s
    each) depart at 20, 22 and 24 s, and each end is met 2 s later."""
    drifting = WeatherCell(center=(300.0, 500.0), core_radius=100.0, influence_radius=300.0, velocity=(10.0, 0.0))
    sc = scen(weights=(0.6, 0.2, 0.2), weather=(drifting,))
    path = np.array([[700.0, 500.0, 200.0], [750.0, 500.0, 200.0], [800.0, 500.0, 200.0], [850.0, 500.0, 200.0]])
    legs = [move_cost(sc, path[k], path[k + 1], t=20.0 + 2.0 * k) for k in range(3)]
    # W at x, time t: (300 - (x - 300 - 10 t)) / 200 within R: legs (0.5, 0.35), (0.35, 0.2), (0.2, 0.05)
    np.testing.assert_allclose(legs, [34.25, 32.75, 31.25], rtol=1e-12)
    assert path_cost(sc, path, t=20.0) == pytest.approx(sum(legs), rel=1e-12)
    m = path_metrics(sc, path, t=20.0)
    assert m.cost == path_cost(sc, path, t=20.0)
    assert m.duration_s == pytest.approx(6.0)
    # still cells: the same path costs the sum of its moves at one time, whatever the time
    still = scen(weights=(0.6, 0.2, 0.2), weather=(WeatherCell((500.0, 500.0), 100.0, 300.0),))
    assert path_cost(still, path, t=20.0) == float(np.sum(move_cost(still, path[:-1], path[1:], 0.0)))


def test_move_cost_vectorised_equals_the_single_moves() -> None:
    sc = scen(weights=(0.6, 0.2, 0.2), weather=(CELL,))
    ps = np.array([[100.0, 100.0, 200.0], [100.0, 100.0, 200.0], [400.0, 100.0, 600.0], [700.0, 500.0, 200.0]])
    qs = np.array([[400.0, 500.0, 200.0], [400.0, 100.0, 600.0], [100.0, 100.0, 200.0], [750.0, 500.0, 200.0]])
    # move 0 ends at (400, 500), d = 100 = r: W = 1 (d of its start 565 > R: W = 0), so with this weather it
    # costs 300 + 0.2 * 500 * (0 + 1) / 2 = 350; moves 1 and 2 stay at d >= 400 (W = 0): 380 and 300 as above;
    # move 3 is the ring move above: 33.75
    expected = np.array([350.0, 380.0, 300.0, 33.75])
    out = move_cost(sc, ps, qs)
    assert isinstance(out, np.ndarray) and out.shape == (4,)
    np.testing.assert_allclose(out, expected, rtol=1e-12)
    singles = [move_cost(sc, p, q) for p, q in zip(ps, qs, strict=True)]
    assert all(type(s) is float for s in singles)
    np.testing.assert_allclose(singles, expected, rtol=1e-12)


def test_path_cost_is_the_sum_of_the_moves() -> None:
    sc = scen(weights=(0.6, 0.2, 0.2))
    path = np.array([[100.0, 100.0, 200.0], [400.0, 100.0, 600.0], [400.0, 500.0, 600.0], [700.0, 500.0, 200.0]])
    # legs: |(300, 0, 400)| = 500 up 400 -> 0.6 * 500 + 0.2 * 400 = 380; 400 level -> 240;
    # |(300, 0, -400)| = 500 down -> 300; total 920
    assert path_cost(sc, path) == pytest.approx(920.0)
    assert path_cost(sc, path[:1]) == 0.0


# ---------------------------------------------------------------------------------------------- leg geometry
def test_leg_angles_heading_gamma_and_horizontal_length() -> None:
    path = np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [100.0, 100.0, 100.0], [0.0, 100.0, 100.0 - 100 / SQ3]])
    heading, gamma, horiz = leg_angles(path)
    # legs: east level; north with dz = 100 over 100 (45 deg up); west with dz = -100/sqrt(3) over 100 (-30 deg)
    np.testing.assert_allclose(heading, [0.0, 90.0, 180.0], atol=1e-12)
    np.testing.assert_allclose(gamma, [0.0, 45.0, -30.0], atol=1e-12)
    np.testing.assert_allclose(horiz, [100.0, 100.0, 100.0], atol=1e-12)


def test_turn_angles_wrap_and_skip_vertical_legs() -> None:
    a, b = math.radians(170.0), math.radians(-170.0)
    p0 = np.array([500.0, 500.0, 100.0])
    p1 = p0 + 100 * np.array([math.cos(a), math.sin(a), 0.0])
    p2 = p1 + 100 * np.array([math.cos(b), math.sin(b), 0.0])
    # heading 170 -> -170 is a 20 deg turn, not 340
    np.testing.assert_allclose(turn_angles(np.array([p0, p1, p2])), [20.0], atol=1e-9)
    # east, straight up (no heading), north: one 90 deg turn between the two horizontal legs
    up = np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [100.0, 0.0, 50.0], [100.0, 100.0, 50.0]])
    np.testing.assert_allclose(turn_angles(up), [90.0], atol=1e-9)
    assert turn_angles(up[:2]).shape == (0,)


def test_curvatures_menger() -> None:
    # right angle with legs of length L = 100: 2 L^2 / (L * L * L sqrt(2)) = sqrt(2) / L
    corner = np.array([[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [100.0, 100.0, 0.0]])
    np.testing.assert_allclose(curvatures(corner), [SQ2 / 100.0], rtol=1e-12)
    # legs 400 and 300 at 90 deg: 2 * 400 * 300 / (400 * 300 * 500) = 1 / 250
    ell = np.array([[0.0, 0.0, 0.0], [400.0, 0.0, 0.0], [400.0, 300.0, 0.0]])
    np.testing.assert_allclose(curvatures(ell), [1 / 250.0], rtol=1e-12)
    # collinear points and a repeated point have no curvature; fewer than 3 points give an empty array
    line = np.array([[0.0, 0.0, 0.0], [50.0, 0.0, 0.0], [50.0, 0.0, 0.0], [120.0, 0.0, 0.0]])
    np.testing.assert_array_equal(curvatures(line), [0.0, 0.0])
    assert curvatures(line[:2]).shape == (0,)


# ---------------------------------------------------------------------------------------------- path metrics
def test_path_metrics_of_an_l_shaped_path() -> None:
    sc = scen(weights=(0.6, 0.2, 0.2))
    path = np.array([[100.0, 100.0, 200.0], [500.0, 100.0, 200.0], [500.0, 400.0, 200.0]])
    m = path_metrics(sc, path)
    assert isinstance(m, PathMetrics)
    assert m.n_waypoints == 3
    assert m.length_m == pytest.approx(700.0)  # 400 + 300
    assert m.cost == pytest.approx(420.0)  # 0.6 * 700, level, no weather
    assert m.max_turn_deg == pytest.approx(90.0)
    assert m.max_climb_deg == 0.0 and m.max_dive_deg == 0.0
    assert m.min_clearance_m == pytest.approx(200.0)  # flat 0 m terrain, z = 200
    assert m.threat_exposure == 0.0
    assert (m.n_manoeuvres_lon, m.n_manoeuvres_lat) == (0, 1)
    assert m.max_curvature == pytest.approx(1 / 250.0)  # legs 400 and 300 at 90 deg
    # a 90 deg turn breaks the 45 deg limit, and nothing else does
    assert not m.feasible
    assert m.violations == ("max_turn_deg=90.000 exceeds the limit 45.000",)
    assert m.as_dict()["length_m"] == m.length_m


def test_path_metrics_45_deg_zigzag() -> None:
    s = 100 / SQ2
    # headings 0, 45, 0, 45 deg with 100 m legs: three 45 deg turns, right at the limit (feasible)
    path = np.array(
        [
            [100, 100, 200],
            [200, 100, 200],
            [200 + s, 100 + s, 200],
            [300 + s, 100 + s, 200],
            [300 + 2 * s, 100 + 2 * s, 200],
        ],
        dtype=float,
    )
    m = path_metrics(scen(), path)
    assert m.max_turn_deg == pytest.approx(45.0)
    assert m.n_manoeuvres_lat == 3
    assert m.length_m == pytest.approx(400.0)
    assert m.feasible, m.violations


def test_path_metrics_climb_and_dive_angles() -> None:
    # 45 deg up (dz = 100 over 100), 30 deg down (dz = -100 over 100 sqrt(3)), then level
    path = np.array([[100, 100, 200], [200, 100, 300], [200 + 100 * SQ3, 100, 200], [600, 100, 200]], dtype=float)
    m = path_metrics(scen(), path)
    assert m.max_climb_deg == pytest.approx(45.0)
    assert m.max_dive_deg == pytest.approx(30.0)
    # gamma 45 -> -30 -> 0: two longitudinal manoeuvres, no lateral one
    assert (m.n_manoeuvres_lon, m.n_manoeuvres_lat) == (2, 0)
    # length 100 sqrt(2) + 200 + (600 - 200 - 100 sqrt(3))
    assert m.length_m == pytest.approx(100 * SQ2 + 200 + 400 - 100 * SQ3)
    assert m.max_turn_deg == 0.0
    # limits 20 / 20 deg: both broken; nothing is hit
    assert not m.feasible
    assert m.violations == (
        "max_climb_deg=45.000 exceeds the limit 20.000",
        "max_dive_deg=30.000 exceeds the limit 20.000",
    )


def _legs_path(legs: list[tuple[float, float]], start: tuple[float, float, float] = (100, 100, 200)) -> np.ndarray:
    """A path of 100 m horizontal legs given as (heading deg, flight-path angle deg)."""
    pts = [np.array(start, dtype=float)]
    for heading, gamma in legs:
        h, g = math.radians(heading), math.radians(gamma)
        pts.append(pts[-1] + 100.0 * np.array([math.cos(h), math.sin(h), math.tan(g)]))
    return np.array(pts)


def test_manoeuvre_counts_and_threshold() -> None:
    # gamma changes 0.5, 2, 0, 0 deg; heading changes 0, 0, 3, 0.5 deg
    path = _legs_path([(0, 0), (0, 0.5), (0, 2.5), (3, 2.5), (3.5, 2.5)])
    sc = scen()
    m = path_metrics(sc, path)  # threshold 1 deg: one change of each kind is above it
    assert (m.n_manoeuvres_lon, m.n_manoeuvres_lat) == (1, 1)
    m = path_metrics(sc, path, manoeuvre_threshold_deg=0.25)  # both of each kind
    assert (m.n_manoeuvres_lon, m.n_manoeuvres_lat) == (2, 2)
    m = path_metrics(sc, path, manoeuvre_threshold_deg=5.0)  # none
    assert (m.n_manoeuvres_lon, m.n_manoeuvres_lat) == (0, 0)


def test_repeated_waypoint_is_not_a_longitudinal_manoeuvre() -> None:
    # a steady 10 deg climb with its middle waypoint written twice: gamma is 10 deg on both real legs, so no
    # flight-path-angle change at all; the zero-length leg has no angle (as it has no heading)
    path = _legs_path([(0, 10), (0, 10)])
    path = np.vstack([path[:2], path[1:]])
    m = path_metrics(scen(), path)
    assert m.n_manoeuvres_lat == 0  # turn_angles already skips the zero-length leg
    assert m.n_manoeuvres_lon == 0  # today 2: gamma reads 10, 0, 10


def test_min_clearance_over_flat_and_sloped_terrain() -> None:
    path = np.array([[100.0, 500.0, 250.0], [500.0, 500.0, 180.0], [900.0, 500.0, 300.0]])
    # flat 100 m terrain: the lowest point is the middle waypoint, 180 - 100 = 80
    assert path_metrics(scen(flat(100.0)), path).min_clearance_m == pytest.approx(80.0)
    # the plane h = 0.1 x (bilinear is exact on it); level path at 300 m from x = 100 to 900: 300 - 90 = 210
    ramp = Terrain.from_array(np.repeat(np.arange(101.0)[:, None], 101, axis=1), 10.0)  # h = i = x / 10
    level = np.array([[100.0, 500.0, 300.0], [900.0, 500.0, 300.0]])
    sc = scen(ramp, start=(100.0, 100.0, 200.0), goal=(800.0, 800.0, 300.0))
    assert path_metrics(sc, level).min_clearance_m == pytest.approx(210.0)


def test_threat_exposure_radial_leg_is_a_triangle() -> None:
    sc = scen(weather=(CELL,))
    # from d = 150 (W = 0.75) straight out to d = 300 (W = 0): W is linear in s, integral = 150 * 0.75 / 2
    leg = np.array([[650.0, 500.0, 200.0], [800.0, 500.0, 200.0]])
    m = path_metrics(sc, leg)
    assert m.threat_exposure == pytest.approx(56.25, rel=1e-9)
    # k3 scales the cost only: exposure does not depend on the weights
    assert path_metrics(scen(weather=(CELL,), weights=(1.0, 0.0, 0.0)), leg).threat_exposure == pytest.approx(56.25)
    # cost: 0.6 * 150 + 0.2 * 150 * (0.75 + 0) / 2 = 90 + 11.25 (the move cost averages the end points)
    assert m.cost == pytest.approx(101.25)
    assert m.feasible


def test_threat_exposure_chord_at_an_offset() -> None:
    sc = scen(weather=(CELL,))
    # the line y = 700 passes the centre at y0 = 200 > r (clear of the core); it is inside R for |s| <= a with
    # a = sqrt(R^2 - y0^2) = sqrt(50000). With d = sqrt(s^2 + y0^2):
    #   int_{-a}^{a} (R - d) / (R - r) ds = (a R - y0^2 ln((a + R) / y0)) / (R - r)
    r, big_r, y0 = 100.0, 300.0, 200.0
    a = math.sqrt(big_r**2 - y0**2)
    expected = (a * big_r - y0**2 * math.log((a + big_r) / y0)) / (big_r - r)  # = 142.925...
    m = path_metrics(sc, np.array([[100.0, 700.0, 200.0], [900.0, 700.0, 200.0]]))
    assert m.threat_exposure == pytest.approx(expected, rel=1e-3)
    assert m.feasible


# ---------------------------------------------------------------------------------------------- feasibility
def test_clean_path_is_feasible() -> None:
    m = path_metrics(scen(), np.array([[100.0, 500.0, 200.0], [900.0, 500.0, 200.0]]))
    assert m.feasible and m.violations == ()


def _straight(z: float = 200.0) -> np.ndarray:
    """West to east along y = 500 at altitude z: dense samples at x = 100 + 2.5 k."""
    return np.array([[100.0, 500.0, z], [900.0, 500.0, z]])


def test_mid_leg_hill_is_a_terrain_collision() -> None:
    h = np.zeros((101, 101))
    h[48:53, 48:53] = 180.0  # a 180 m block over x, y in [480, 520], ramps over the next 10 m
    sc = scen(Terrain.from_array(h, 10.0))
    m = path_metrics(sc, _straight())  # both waypoints have 200 m clearance
    # on the ramp x in [470, 480] h = 18 (x - 470); clearance < 50 needs h > 150, i.e. x > 478.33; the first
    # sample past it is x = 480; over the block the clearance is 200 - 180 = 20
    assert not m.feasible
    assert m.violations == ("collision (terrain) first at x=480.0, y=500.0, z=200.0 m",)
    assert m.min_clearance_m == pytest.approx(20.0)


def test_weather_core_is_a_collision_unless_the_path_is_above_its_top() -> None:
    m = path_metrics(scen(weather=(CELL,)), _straight())
    # d <= r = 100 first at x = 400 (a dense sample)
    assert m.violations == ("collision (weather_core) first at x=400.0, y=500.0, z=200.0 m",)
    low = WeatherCell(center=(500.0, 500.0), core_radius=100.0, influence_radius=300.0, top=150.0)
    m = path_metrics(scen(weather=(low,)), _straight())
    assert m.feasible and m.threat_exposure == 0.0


def test_sphere_is_a_collision() -> None:
    m = path_metrics(scen(spheres=(Sphere((500.0, 500.0, 200.0), 50.0),)), _straight())
    assert m.violations == ("collision (sphere) first at x=450.0, y=500.0, z=200.0 m",)


def test_no_fly_zone_is_a_collision_unless_the_path_is_below_its_floor() -> None:
    # radius 62: d <= 62 first at the sample x = 440 (d = 60)
    m = path_metrics(scen(no_fly=(NoFlyZone((500.0, 500.0), 62.0),)), _straight())
    assert m.violations == ("collision (no_fly) first at x=440.0, y=500.0, z=200.0 m",)
    m = path_metrics(scen(no_fly=(NoFlyZone((500.0, 500.0), 62.0, floor=300.0),)), _straight())
    assert m.feasible


def test_leaving_the_area_is_a_collision() -> None:
    # westwards from x = 100: x = 0 is inside (borders count), the next sample x = -2.5 is outside
    m = path_metrics(scen(), np.array([[100.0, 500.0, 200.0], [-100.0, 500.0, 200.0]]))
    assert m.violations == ("collision (outside) first at x=-2.5, y=500.0, z=200.0 m",)


def test_above_the_ceiling_is_a_collision() -> None:
    sc = scen(limits=UAVLimits(ceiling_m=500.0))
    # from z = 400 at x = 100 to z = 600 at x = 900 (14 deg climb). The leg is sqrt(800^2 + 200^2) = 824.6 m,
    # so it gets ceil(824.6 / 2.5) = 330 samples: x_k = 100 + 800 k / 330, z_k = 400 + 200 k / 330.
    # z_k > 500 first for k = 166: x = 502.42, z = 500.61
    m = path_metrics(sc, np.array([[100.0, 500.0, 400.0], [900.0, 500.0, 600.0]]))
    assert m.violations == ("collision (ceiling) first at x=502.4, y=500.0, z=500.6 m",)


def test_several_problems_are_all_listed() -> None:
    sc = scen(spheres=(Sphere((500.0, 500.0, 200.0), 50.0),))
    path = np.array([[100.0, 500.0, 200.0], [900.0, 500.0, 200.0], [900.0, 900.0, 200.0]])
    m = path_metrics(sc, path)
    assert m.violations == (
        "collision (sphere) first at x=450.0, y=500.0, z=200.0 m",
        "max_turn_deg=90.000 exceeds the limit 45.000",
    )


def test_turn_radius_checked_only_when_min_turn_radius_is_set() -> None:
    # a 30 deg turn with 100 m legs: kappa = 2 sin(15 deg) / 100 = 0.0051764 /m, radius 193.185 m
    path = _legs_path([(0, 0), (30, 0)])
    assert path_metrics(scen(), path).max_curvature == pytest.approx(2 * math.sin(math.radians(15)) / 100)
    assert path_metrics(scen(), path).feasible  # min_turn_radius_m = 0: not checked
    assert path_metrics(scen(limits=UAVLimits(min_turn_radius_m=150.0)), path).feasible
    m = path_metrics(scen(limits=UAVLimits(min_turn_radius_m=200.0)), path)
    assert m.violations == ("turn radius 193.2 m is below min_turn_radius_m=200.0",)


@pytest.mark.parametrize(
    "path",
    [
        np.zeros((0, 3)),
        np.array([[100.0, 100.0, 200.0]]),
        np.array([100.0, 100.0, 200.0]),
        np.array([[100.0, 100.0, 200.0], [200.0, np.nan, 200.0]]),
        np.array([[100.0, 100.0, 200.0], [200.0, 100.0, np.inf]]),
        np.array([[100.0, 100.0], [200.0, 100.0]]),
    ],
    ids=["empty", "one-point", "one-point-1d", "nan", "inf", "2d-points"],
)
def test_bad_paths_raise(path: np.ndarray) -> None:
    with pytest.raises(ValueError, match=r"path|points"):
        path_metrics(scen(), path)


# ---------------------------------------------------------------------------------------------- invariants
_coord = st.floats(200.0, 800.0, allow_nan=False)
_alt = st.floats(100.0, 600.0, allow_nan=False)
_paths = st.lists(st.tuples(_coord, _coord, _alt), min_size=2, max_size=6).map(lambda p: np.array(p, dtype=float))

_WEATHER = scen(
    weights=(0.5, 0.3, 0.2),
    weather=(WeatherCell((300.0, 300.0), 40.0, 300.0), WeatherCell((700.0, 600.0), 30.0, 250.0, top=400.0)),
)
_PLAIN = scen(weights=(0.5, 0.3, 0.2))


@settings(max_examples=25, deadline=None)
@given(_paths)
def test_cost_is_at_least_k1_times_length(path: np.ndarray) -> None:
    m = path_metrics(_WEATHER, path)
    assert m.cost >= 0.5 * m.length_m - 1e-9


@settings(max_examples=25, deadline=None)
@given(_paths)
def test_reversing_keeps_length_and_exposure_and_swaps_climb_and_dive(path: np.ndarray) -> None:
    fwd, back = path_metrics(_WEATHER, path), path_metrics(_WEATHER, path[::-1])
    assert back.length_m == pytest.approx(fwd.length_m, rel=1e-12)
    assert back.threat_exposure == pytest.approx(fwd.threat_exposure, rel=1e-9, abs=1e-9)
    assert back.max_climb_deg == pytest.approx(fwd.max_dive_deg, abs=1e-9)
    assert back.max_dive_deg == pytest.approx(fwd.max_climb_deg, abs=1e-9)
    assert back.max_turn_deg == pytest.approx(fwd.max_turn_deg, abs=1e-9)
    assert back.min_clearance_m == pytest.approx(fwd.min_clearance_m, abs=1e-9)


@settings(max_examples=25, deadline=None)
@given(_paths, st.floats(-150.0, 150.0), st.floats(-150.0, 150.0))
def test_translating_on_flat_terrain_keeps_every_metric(path: np.ndarray, dx: float, dy: float) -> None:
    a = path_metrics(_PLAIN, path).as_dict()
    b = path_metrics(_PLAIN, path + np.array([dx, dy, 0.0])).as_dict()
    va, vb = a.pop("violations"), b.pop("violations")
    assert len(va) == len(vb)
    for key, value in a.items():
        assert b[key] == pytest.approx(value, rel=1e-9, abs=1e-6), key
