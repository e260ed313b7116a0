"""Cardinal and natural cubic spline smoothing: the splines' defining properties, the dense check, refinement
and the fall-back."""

import itertools
import math

import numpy as np
import pytest

from planners.smoothing import (
    cardinal_spline,
    chord_parameter,
    failing_legs,
    natural_spline,
    resample,
    shortcut,
    smooth,
)
from tests.worlds import scen
from uav_env import Sphere, UAVLimits, load_scenario, path_cost, path_metrics
from uav_env.world.metrics import turn_angles

ZIGZAG = np.array([[0, 0, 0], [100, 0, 10], [200, 100, 20], [300, 100, 20], [400, 0, 0]], dtype=float)


def _matrix_form(p: np.ndarray, k: int, tension: float, u: np.ndarray) -> np.ndarray:
    """ISAA eqs. 6-7: P(u) = [u^3 u^2 u 1] M_c [P_k-1, P_k, P_k+1, P_k+2], s = (1 - t) / 2."""
    s = (1.0 - tension) / 2.0
    mc = np.array([[-s, 2 - s, s - 2, s], [2 * s, s - 3, 3 - 2 * s, -s], [-s, 0, s, 0], [0, 1, 0, 0]])
    basis = np.column_stack([u**3, u**2, u, np.ones_like(u)])
    return basis @ mc @ p[k - 1 : k + 3]


@pytest.mark.parametrize("tension", [0.0, 0.3, 0.8])
def test_cardinal_spline_on_even_controls_is_the_papers_matrix_form(tension):
    p = np.array([[0, 0, 0], [100, 0, 0], [200, 0, 0], [300, 0, 0], [400, 0, 0]], dtype=float)
    p[:, 1] = [0, 30, -20, 10, 0]  # lateral wiggle, even chord lengths not required by the matrix form
    p[:, 0] = np.arange(5) * 100.0
    # make the chords equal so that chord length is a uniform parameter
    d = np.linalg.norm(np.diff(p, axis=0), axis=1)
    p = np.vstack([[0, 0, 0], np.cumsum(np.diff(p, axis=0) / d[:, None] * 100.0, axis=0)])
    spline = cardinal_spline(p, tension)
    u = np.linspace(0.0, 1.0, 11)
    for k in (1, 2):
        np.testing.assert_allclose(spline(100.0 * (k + u)), _matrix_form(p, k, tension, u), atol=1e-9)


def test_splines_interpolate_their_controls_and_natural_ends_have_zero_curvature():
    u = chord_parameter(ZIGZAG)
    for spline in (cardinal_spline(ZIGZAG), cardinal_spline(ZIGZAG, 1.0), natural_spline(ZIGZAG)):
        np.testing.assert_allclose(spline(u), ZIGZAG, atol=1e-9)
    nat = natural_spline(ZIGZAG)
    np.testing.assert_allclose(nat(u[[0, -1]], 2), 0.0, atol=1e-9)
    # tension 1 gives zero tangents at the controls
    np.testing.assert_allclose(cardinal_spline(ZIGZAG, 1.0)(u, 1), 0.0, atol=1e-12)


def test_resample_keeps_the_ends_and_legs_at_most_one_step():
    spline = natural_spline(ZIGZAG)
    pts, u = resample(spline, chord_parameter(ZIGZAG)[-1], 37.0)
    np.testing.assert_allclose(pts[[0, -1]], ZIGZAG[[0, -1]], atol=1e-9)
    legs = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert legs.max() <= 37.0 + 1e-9 and legs.min() > 0.9 * legs.max()  # equal arc length, chords close to it
    assert np.all(np.diff(u) > 0)


def test_bad_inputs_name_the_field():
    sc = scen()
    with pytest.raises(ValueError, match=r"method='bezier' is not one of \['cardinal', 'natural'\]"):
        smooth(sc, ZIGZAG, method="bezier")
    with pytest.raises(ValueError, match=r"tension=-0.1 must lie in \[0, 1\]"):
        cardinal_spline(ZIGZAG, -0.1)
    with pytest.raises(ValueError, match="max_refinements=-1 must be a non-negative integer"):
        smooth(sc, ZIGZAG, max_refinements=-1)
    with pytest.raises(ValueError, match="distinct consecutive points"):
        chord_parameter(np.array([[0.0, 0, 0], [0.0, 0, 0]]))


def _corner_around_a_sphere():
    """A path at 200 m turning left by 60 deg, with a sphere outside the corner: the straight legs clear it by 25 m,
    but a spline through the three points swings out by 30-40 m before the corner and hits it until refined."""
    lim = UAVLimits(step_m=50.0, max_turn_deg=80.0, min_clearance_m=20.0, ceiling_m=600.0)
    sc = scen(limits=lim, spheres=(Sphere((440.0, 330.0, 200.0), 45.0),), start=(100, 400, 200), goal=(850, 833, 200))
    wp = np.array([[100, 400, 200], [600, 400, 200], [850, 833, 200]], dtype=float)
    return sc, wp


@pytest.mark.parametrize("method", ["cardinal", "natural"])
def test_refinement_pulls_the_spline_clear_of_an_obstacle(method):
    sc, wp = _corner_around_a_sphere()
    assert all(sc.segment_clear(a, b) for a, b in itertools.pairwise(wp))
    spline = cardinal_spline(wp) if method == "cardinal" else natural_spline(wp)
    first, _ = resample(spline, chord_parameter(wp)[-1], 50.0)
    assert failing_legs(sc, first)[0].size > 0  # the unrefined spline hits the sphere
    r = smooth(sc, wp, method, simplify=False)
    assert r.ok and r.refinements > 0 and r.n_controls > 3, r.reason
    m = path_metrics(sc, r.path)
    assert m.feasible, m.violations
    np.testing.assert_allclose(r.path[[0, -1]], wp[[0, -1]])


def test_fall_back_to_the_waypoints_with_a_reason():
    sc, wp = _corner_around_a_sphere()
    r = smooth(sc, wp, "natural", simplify=False, max_refinements=0)  # no refinement allowed: still hits
    assert not r.ok and r.reason.startswith("fell back to the waypoints: collision at x=")
    np.testing.assert_array_equal(r.path, wp)
    assert r.as_stats()["ok"] is False
    # a 2 km minimum turn radius cannot be met inside a 60 deg corner between 500 m legs: refining only tightens
    tight = sc.replace(limits={"min_turn_radius_m": 2000.0})
    r = smooth(tight, wp, "cardinal", simplify=False, max_refinements=6)
    assert not r.ok and "turn" in r.reason and r.refinements == 6
    np.testing.assert_array_equal(r.path, wp)
    # while the same corner with a 45 deg turn limit is smoothed into legal 50 m legs
    r = smooth(sc.replace(limits={"max_turn_deg": 45.0}), wp, "cardinal", simplify=False)
    assert r.ok and turn_angles(r.path).max() <= 45.0


def test_shortcut_never_raises_the_cost_and_respects_the_limits():
    sc = load_scenario("eaco-complex")
    from planners import plan

    wp = plan("isaa", sc, smoothing="none").waypoints
    keep = shortcut(sc, wp)
    assert keep[0] == 0 and keep[-1] == len(wp) - 1 and np.all(np.diff(keep) > 0)
    poly = wp[keep]
    assert path_cost(sc, sc.densify(poly)[0]) <= path_cost(sc, wp) + 1e-6
    m = path_metrics(sc, poly)
    assert m.feasible, m.violations
    assert turn_angles(poly).max(initial=0) <= sc.limits.max_turn_deg + 1e-9


def _shortcut_one_chord_at_a_time(sc, p, t=0.0, window=48):
    """The shortcut's rule checked chord by chord, farthest first (the reference of the batched one)."""
    from uav_env.world.flight import fly_path

    lim = sc.limits
    flight = fly_path(sc, p[:-1], p[1:], t)
    leg_cost = np.concatenate([[0.0], np.cumsum(flight.cost)])
    depart = np.append(flight.depart_s, t)
    keep, i = [0], 0
    while i < len(p) - 1:
        best = i + 1
        for j in range(min(len(p) - 1, i + window), i + 1, -1):
            d = p[j] - p[i]
            gamma = math.degrees(math.atan2(d[2], math.hypot(d[0], d[1])))
            if gamma > lim.max_climb_deg or -gamma > lim.max_dive_deg:
                continue
            if len(keep) > 1 and turn_angles(np.vstack([p[keep[-2]], p[i], p[j]])).max(initial=0.0) > lim.max_turn_deg:
                continue
            dense, _ = sc.densify(np.vstack([p[i], p[j]]))
            if np.any(sc.violations(dense, depart[i])):
                continue
            if path_cost(sc, dense, depart[i]) > leg_cost[j] - leg_cost[i] + 1e-9 * (1.0 + leg_cost[j]):
                continue
            best = j
            break
        keep.append(best)
        i = best
    return np.asarray(keep)


@pytest.mark.parametrize("weather", ["still", "wind", "drift"])
def test_the_batched_shortcut_keeps_the_chords_of_one_at_a_time(weather):
    """Checking the chords from a waypoint in batches keeps exactly the waypoints that checking them one at a time
    keeps: on random lattice-like paths, in still air, in a sheared wind under the time objective, and among
    drifting cells (whose threat each chord meets at its own times)."""
    from uav_env import WeatherCell
    from uav_env.world.objective import Objective
    from uav_env.world.wind import wind_fields

    sc = load_scenario("jacksboro")
    if weather == "wind":
        spec = {"speed_mps": 12.0, "from_deg": 30.0, "profile": "power", "slope": True}
        sc = sc.replace(fields=wind_fields(spec), objective=Objective("time"))
    if weather == "drift":
        cell = WeatherCell(center=(6000.0, 5000.0), core_radius=300.0, influence_radius=1500.0, velocity=(4.0, 2.0))
        sc = sc.replace(weather=(cell,))
    rng = np.random.default_rng(5)
    for _ in range(3):
        steps = rng.integers(-1, 2, size=(60, 3)) * np.array([100.0, 100.0, 20.0])
        steps[:, 0] = np.abs(steps[:, 0]) + 100.0  # always forward in x: a path that shortcuts can straighten
        p = sc.start + np.concatenate([[np.zeros(3)], np.cumsum(steps, axis=0)])
        p[:, 2] = np.maximum(p[:, 2], sc.terrain.height_at(p[:, 0], p[:, 1]) + 150.0)
        np.testing.assert_array_equal(shortcut(sc, p), _shortcut_one_chord_at_a_time(sc, p))


@pytest.mark.parametrize("name", ["jacksboro", "eaco-simple"])
@pytest.mark.parametrize("method", ["cardinal", "natural"])
def test_smoothed_planner_paths_are_feasible_and_smoother(name, method):
    from planners import plan

    sc = load_scenario(name)
    r = plan("isaa", sc, smoothing=method)
    assert r.success and r.stats["smoothing"]["ok"], r.stats
    assert r.stats["smoothing"]["method"] == method
    assert r.metrics.feasible, r.metrics.violations
    assert r.metrics.min_clearance_m >= sc.limits.min_clearance_m - 1e-6
    raw = path_metrics(sc, r.waypoints)
    assert r.metrics.max_curvature < raw.max_curvature and r.metrics.max_turn_deg < raw.max_turn_deg
    legs = np.linalg.norm(np.diff(r.path, axis=0), axis=1)
    assert legs.max() <= sc.limits.step_m + 1e-6
    assert math.isclose(r.cost, path_cost(sc, r.waypoints), rel_tol=1e-12)  # cost stays the search's


def test_limit_slopes_clamps_only_the_overshoot():
    from planners.smoothing import limit_slopes

    # level, then a dive at exactly 20 deg, with a 5 cm dip overshooting the limit at the corner
    x = np.arange(0.0, 1000.0, 50.0)
    z = np.where(x < 500, 300.0, 300.0 - (x - 500) * math.tan(math.radians(20)))
    z[10] -= 0.05
    p = np.column_stack([x, np.zeros_like(x), z])
    out = limit_slopes(p, 20.0, 20.0)
    gamma = np.degrees(np.arctan2(np.diff(out[:, 2]), np.diff(out[:, 0])))
    assert gamma.min() >= -20.0 - 1e-9 and gamma.max() <= 20.0 + 1e-9
    assert np.abs(out[:, 2] - p[:, 2]).max() <= 0.05 + 1e-9
    np.testing.assert_array_equal(out[[0, -1]], p[[0, -1]])
    np.testing.assert_array_equal(limit_slopes(out, 20.0, 20.0), out)  # already legal: unchanged


def test_a_path_that_loops_back_to_a_waypoint_is_smoothed_without_repeated_controls():
    # ISAA replanning met this on a held-out tile: the path returns to a waypoint it passed, the shortcut skips the
    # loop by a zero-length chord (every longer chord from there climbs too steeply), and the control polyline held
    # that point twice, which the spline's chord parameter refused
    sc = scen()
    a, b, c, d = [300.0, 300.0, 200.0], [400.0, 400.0, 200.0], [400.0, 300.0, 600.0], [500.0, 300.0, 650.0]
    wp = np.array([a, b, a, c, d])
    keep = shortcut(sc, wp)
    np.testing.assert_array_equal(keep, [0, 2, 3, 4])  # the zero chord 0 -> 2 is taken
    for method in ("cardinal", "natural"):
        r = smooth(sc, wp, method, max_refinements=0)  # no error; the 76 deg climb a -> c fails the check
        assert r.n_controls == 3 and not r.ok  # a, c, d: the repeated point once
        assert r.reason.startswith("fell back to the waypoints") and "climb/dive limits" in r.reason
        np.testing.assert_array_equal(r.path[0], a)
        np.testing.assert_array_equal(r.path[-1], d)
