"""The colony (eaco-csi), the fluid planner and OMPL plan in the forecast wind under the scenario's objective: their
costs are the flight model's (``path_cost``), they take the tailwind side under "time", the cost-per-metre bound and
OMPL's heuristic never overestimate, a wind that closes every way out fails fast naming the wind, and still air under
the ISAA cost keeps the paper's objective."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

from planners import plan
from planners.aco import layers as aco_layers
from planners.aco.layers import build_layers
from planners.air import cost_per_metre_bound, cost_unit, in_air, max_wind_speed
from planners.search.air import leg_table
from uav_env.world.fields import register_field
from uav_env.world.flight import fly_legs
from uav_env.world.geo import GeoReference
from uav_env.world.limits import UAVLimits
from uav_env.world.metrics import path_cost
from uav_env.world.objective import Objective
from uav_env.world.obstacles import Sphere
from uav_env.world.presets import load_scenario
from uav_env.world.scenario import Scenario
from uav_env.world.terrain import Terrain
from uav_env.world.violations import Violation
from uav_env.world.weather import WeatherCell
from uav_env.world.wind import WindField, wind_fields
from uav_env.world.wind_analysis import WindAnalysis

FAST_ACO = {"n_ants": 20, "n_iterations": 10}
UNIFORM_10 = {"speed_mps": 10.0, "from_deg": 250.0, "profile": "uniform", "slope": False}
Y_MID = 2000.0


@register_field("test-split-wind")
@dataclass(frozen=True)
class SplitWind(WindField):
    """Towards the east north of y = Y_MID, towards the west south of it (``sign`` -1 swaps them): ``speed`` m/s
    from 500 m off the line, ramping linearly through 0 on it."""

    speed: float = 10.0
    sign: float = 1.0

    def velocity(self, points: np.ndarray, t: float, terrain: Any) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        out = np.zeros((len(p), 3))
        out[:, 0] = self.sign * self.speed * np.clip((p[:, 1] - Y_MID) / 500.0, -1.0, 1.0)
        return out


@register_field("test-downdraft")
@dataclass(frozen=True)
class Downdraft(WindField):
    """Air sinking at ``speed`` m/s everywhere."""

    speed: float = 40.0

    def velocity(self, points: np.ndarray, t: float, terrain: Any) -> np.ndarray:
        out = np.zeros((len(np.asarray(points).reshape(-1, 3)), 3))
        out[:, 2] = -self.speed
        return out


def corridor(sphere: bool = False, **kw: Any) -> Scenario:
    """Flat 8 km x 4 km (100 m cells), west to east along y = Y_MID at 200 m; optionally a sphere on the axis."""
    t = Terrain.from_array(np.zeros((81, 41)), 100.0)
    lim = UAVLimits(step_m=200.0, min_clearance_m=50.0, ceiling_m=450.0, speed_mps=25.0)
    spheres = (Sphere((4000.0, Y_MID, 200.0), 500.0),) if sphere else ()
    return Scenario(t, (500.0, Y_MID, 200.0), (7500.0, Y_MID, 200.0), lim, spheres=spheres, **kw)


def windy(s: Scenario, spec: Any, kind: str = "time") -> Scenario:
    return s.replace(fields=(*s.fields, *wind_fields(spec)), objective=Objective(kind))


@pytest.fixture(scope="module")
def jacksboro_time() -> Scenario:
    return windy(load_scenario("jacksboro"), UNIFORM_10)


def _mean_y(path: np.ndarray) -> float:
    return float(np.mean(path[:, 1]))


# --------------------------------------------------------------------------------------------------- the colony
def test_colony_cost_is_path_cost_of_its_waypoints_in_a_10_mps_wind() -> None:
    s = windy(load_scenario("eaco-simple"), UNIFORM_10)
    r = plan("eaco-csi", s, seed=2, **FAST_ACO)
    assert r.success, r.reason
    want = path_cost(s, r.waypoints)
    assert r.cost == pytest.approx(want, rel=1e-12)
    assert r.stats["colony_cost"] == pytest.approx(want, rel=1e-9)
    assert r.stats["history"][-1] == pytest.approx(want, rel=1e-9)  # the best-so-far, in seconds
    assert r.metrics.duration_s == pytest.approx(path_cost(s, r.path), rel=1e-12)


def test_layer_edges_cost_what_the_flight_model_says() -> None:
    s = windy(corridor(), {"speed_mps": 8.0, "from_deg": 200.0}, "energy")  # sheared, with the slope's part
    g = build_layers(s, 4, 400.0, 100.0, 45.0)
    e, a, b = g.edges[1], g.layers[1], g.layers[2]
    src = np.repeat(np.arange(len(a.points)), np.diff(e.indptr))
    want = fly_legs(s, a.points[src], b.points[e.target]).cost / cost_unit(s)
    np.testing.assert_allclose(e.cost, want, rtol=1e-12)
    still = build_layers(corridor(), 4, 400.0, 100.0, 45.0)
    assert all(x.cost is x.length for x in still.edges)  # the paper's objective, the very array
    assert still.wind_closed == 0 and not still.wind_blocked


def hilly(**kw: Any) -> Scenario:
    """Hills 8 km x 4 km (100 m cells, geo-referenced near Jacksboro), west to east at 400 m, with a drifting and a
    resting weather cell."""
    x, y = np.meshgrid(np.arange(81) * 100.0, np.arange(41) * 100.0, indexing="ij")
    h = 120.0 + 80.0 * np.sin(x / 700.0) * np.cos(y / 500.0)
    t = Terrain.from_array(h, 100.0, georef=GeoReference.local(-84.3, 36.3))
    lim = UAVLimits(step_m=200.0, min_clearance_m=50.0, ceiling_m=700.0, speed_mps=25.0)
    cells = (
        WeatherCell((3000.0, 1200.0), 200.0, 900.0, velocity=(6.0, 4.0)),
        WeatherCell((5500.0, 2900.0), 150.0, 800.0),
    )
    return Scenario(t, (500.0, Y_MID, 400.0), (7500.0, Y_MID, 400.0), lim, weather=cells, **kw)


def _analysis() -> WindAnalysis:
    """A gridded analysis over 86..83 W, 35..38 N on 4 levels and 2 times, varying in all four."""
    lon, lat, z = np.array([-86.0, -84.5, -83.0]), np.array([35.0, 36.5, 38.0]), np.array([100.0, 400.0, 900.0, 2e3])
    shape = (2, 4, 3, 3)
    n, k, i, j = np.meshgrid(*(np.arange(m) for m in shape), indexing="ij")
    u = 4.0 + 2.0 * k + 3.0 * (i - j) - 5.0 * n
    times = np.datetime64("2010-10-26T12:00") + np.arange(2) * np.timedelta64(6, "h")
    heights = np.broadcast_to(z[None, :, None, None], shape)
    return WindAnalysis(lon, lat, heights, u, 0.5 * u + 2.0 * n, 0.1 * k, times=times)


def _random_edges(a: Any, b: Any, k_off: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """CSR edges from each node of layer a to up to 8 random nodes of layer b within k_off columns."""
    targets = []
    for k in a.k:
        near = np.flatnonzero(np.abs(b.k - k) <= k_off)
        targets.append(np.sort(rng.choice(near, size=min(8, len(near)), replace=False)))
    indptr = np.concatenate([[0], np.cumsum([len(x) for x in targets])]).astype(np.int64)
    return indptr, np.concatenate(targets).astype(np.int64)


WINDS = {
    "uniform": wind_fields({"speed_mps": 10.0, "from_deg": 250.0, "profile": "uniform", "slope": False}),
    "sheared": wind_fields({"speed_mps": 8.0, "from_deg": 200.0}),  # the shear and the slope's lift
    "gridded": (_analysis(),),
    "closing": wind_fields({"speed_mps": 24.0, "from_deg": 60.0, "profile": "uniform", "slope": False}),
}


@pytest.mark.parametrize("kind", ["time", "energy", "mix"])
@pytest.mark.parametrize("wind", list(WINDS))
def test_compiled_edge_pricing_equals_fly_legs_on_random_edges(wind: str, kind: str) -> None:
    obj = Objective(kind, (0.5, 0.3, 0.2)) if kind == "mix" else Objective(kind)
    s = hilly(fields=WINDS[wind], objective=obj)
    g = build_layers(s.replace(fields=(), objective=Objective()), 4, 400.0, 100.0, 45.0)  # the nodes
    rng = np.random.default_rng(7)
    table, n_closed, n = leg_table(s), 0, 0
    for a, b in zip(g.layers[:3], g.layers[1:4], strict=True):
        indptr, target = _random_edges(a, b, 3, rng)  # k_off = floor(1400 m tan 45 deg / 400 m)
        cost, closed = aco_layers._flown(s, a, b, indptr, target, 3, table)
        src = np.repeat(np.arange(len(a.points)), np.diff(indptr))
        f = fly_legs(s, a.points[src], b.points[target])
        np.testing.assert_array_equal(closed, f.code == Violation.WIND)
        np.testing.assert_allclose(cost[~closed], f.cost[~closed], rtol=1e-9)
        n_closed, n = n_closed + int(closed.sum()), n + len(closed)
    assert (0 < n_closed < n) if wind == "closing" else n_closed == 0


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_colony_takes_the_tailwind_side_under_time(sign: float) -> None:
    s = corridor(fields=(SplitWind(12.0, sign),), objective=Objective("time"))
    r = plan("eaco", s, seed=0, n_ants=30, n_iterations=20)
    assert r.success, r.reason
    assert sign * (_mean_y(r.waypoints) - Y_MID) > 300.0  # well into the tailwind half
    straight = plan("eaco", s.replace(fields=()), seed=0, n_ants=30, n_iterations=20)  # planned in still air
    assert r.cost < path_cost(s, straight.waypoints)  # faster in the true wind than the wind-blind plan


def test_colony_headwind_stronger_than_the_airspeed_fails_fast_naming_the_wind() -> None:
    s = windy(corridor(), {"speed_mps": 40.0, "from_deg": 90.0, "profile": "uniform", "slope": False})  # from E
    r = plan("eaco-csi", s, seed=0)
    assert not r.success and "wind closes" in r.reason and "crosswind" in r.reason
    assert r.stats["iterations"] == 0 and r.stats["wind_closed_edges"] > 0  # no colony budget spent


def test_still_air_default_keeps_the_papers_length_objective() -> None:
    s = corridor()
    assert not in_air(s) and in_air(s.replace(objective=Objective("time")))
    r = plan("eaco", s, seed=1, **FAST_ACO)
    length = float(np.sum(np.linalg.norm(np.diff(r.waypoints, axis=0), axis=1)))
    assert r.stats["colony_cost"] == pytest.approx(length, rel=1e-12)
    assert r.cost == pytest.approx(path_cost(s, r.waypoints), rel=1e-12)


# ---------------------------------------------------------------------------------------------------- the flow
@pytest.mark.parametrize("evaluator", ["gfcnn", "labeller"])
def test_fluid_ranks_by_the_flight_model_cost_in_a_10_mps_wind(jacksboro_time: Scenario, evaluator: str) -> None:
    s = jacksboro_time
    r = plan("fluid", s, seed=3, evaluator=evaluator)
    assert r.success, r.reason
    st = r.stats
    assert r.cost == pytest.approx(path_cost(s, r.path), rel=1e-12)
    ok = np.flatnonzero(st["feasible"])
    raw = st["objectives_raw"]
    for i in ok:  # f1, what the grades see, is each candidate's cost under "time"
        assert raw[i, 0] == pytest.approx(path_cost(s, st["paths"][i]), rel=1e-9)
    best = ok[st["grades"][ok] == st["grades"][ok].min()]
    assert r.cost == pytest.approx(raw[best, 0].min(), rel=1e-9)  # the cheapest of the best-graded


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_fluid_goes_round_the_sphere_on_the_tailwind_side(sign: float) -> None:
    s = corridor(sphere=True, fields=(SplitWind(12.0, sign),), objective=Objective("time"))
    r = plan("fluid", s, seed=0, evaluator="labeller", n_streamlines=24)
    assert r.success, r.reason
    ys = np.array([_mean_y(p) for p, ok in zip(r.stats["paths"], r.stats["feasible"], strict=True) if ok])
    assert (ys > Y_MID).any() and (ys < Y_MID).any()  # the bundle passes on both sides
    assert sign * (_mean_y(r.path) - Y_MID) > 0.0


def test_fluid_rejects_every_streamline_in_a_headwind_stronger_than_the_airspeed() -> None:
    s = windy(corridor(), {"speed_mps": 40.0, "from_deg": 90.0, "profile": "uniform", "slope": False})
    r = plan("fluid", s, seed=0, evaluator="labeller", n_streamlines=8)
    assert not r.success and "wind: legs that cannot be flown" in r.reason


# ---------------------------------------------------------------------------------------------------- the bound
@pytest.mark.parametrize("kind", ["isaa", "time", "energy", "mix"])
def test_the_cost_per_metre_bound_never_overestimates(kind: str) -> None:
    base = load_scenario("jacksboro")
    obj = Objective(kind, (0.5, 1.0, 0.25)) if kind == "mix" else Objective(kind)
    s = base.replace(fields=wind_fields({"speed_mps": 12.0, "from_deg": 300.0}), objective=obj)
    rng = np.random.default_rng(4)
    w, h = s.terrain.extent
    p = np.column_stack([rng.uniform(0, w, 4000), rng.uniform(0, h, 4000), rng.uniform(600, 1400, 4000)])
    d = rng.normal(size=(4000, 3)) * rng.uniform(10, 3000, (4000, 1))
    f = fly_legs(s, p, p + d)
    ok = np.isfinite(f.cost)
    lam = cost_per_metre_bound(s)
    assert lam >= 0 and ok.mean() > 0.9
    assert np.all(f.cost[ok] >= lam * f.length_m[ok] * (1 - 1e-12))
    assert max_wind_speed(s) >= np.linalg.norm(s.forecast_wind(p), axis=1).max()
    if kind == "time":  # tight: a leg along the strongest wind at the airspeed comes close
        assert lam == pytest.approx(1.0 / (25.0 + max_wind_speed(s)))


# ---------------------------------------------------------------------------------------------------------- OMPL
@pytest.fixture(scope="module")
def ompl() -> Any:
    return pytest.importorskip("ompl")


def test_ompl_directed_cost_and_admissible_heuristic(ompl: Any, jacksboro_time: Scenario) -> None:
    from ompl import base as ob

    from planners.ompl.problem import FLIGHT_BOUNDED_OBJECTIVE, Counts, make_objective

    s = jacksboro_time
    space = ob.RealVectorStateSpace(3)
    si = ob.SpaceInformation(space)
    obj = make_objective(si, s, Counts())
    assert isinstance(obj, FLIGHT_BOUNDED_OBJECTIVE)
    rng = np.random.default_rng(0)
    a, b = si.allocState(), si.allocState()
    for _ in range(200):
        p, q = rng.uniform([0, 0, 700], [*s.terrain.extent, 1300], (2, 3))
        for k in range(3):
            a[k], b[k] = float(p[k]), float(q[k])
        c = obj.motionCost(a, b).value() * obj.scale
        assert c == pytest.approx(path_cost(s, np.vstack([p, q])), rel=1e-12)  # the directed flight cost
        assert obj.motionCostHeuristic(a, b).value() <= obj.motionCost(a, b).value() * (1 + 1e-12)
        back = obj.motionCost(b, a).value() * obj.scale
        assert back == pytest.approx(path_cost(s, np.vstack([q, p])), rel=1e-12) and back != pytest.approx(c)


@pytest.mark.parametrize("name", ["ompl-bitstar", "ompl-rrtstar"])
def test_ompl_reports_the_flight_model_cost_in_a_10_mps_wind(ompl: Any, jacksboro_time: Scenario, name: str) -> None:
    s = jacksboro_time
    r = plan(name, s, seed=1, max_iterations=300)
    assert r.success, r.reason
    assert r.stats["ompl_cost"] == pytest.approx(path_cost(s, r.waypoints), rel=1e-9)
    assert r.cost == pytest.approx(path_cost(s, r.waypoints), rel=1e-12)


def test_ompl_takes_the_tailwind_side_under_time(ompl: Any) -> None:
    for sign in (1.0, -1.0):
        s = corridor(fields=(SplitWind(12.0, sign),), objective=Objective("time"))
        r = plan("ompl-bitstar", s, seed=0, max_iterations=1500, smoothing="none")
        assert r.success, r.reason
        assert sign * (_mean_y(r.waypoints) - Y_MID) > 200.0


def test_ompl_fails_fast_naming_the_wind(ompl: Any) -> None:
    s = corridor(fields=(Downdraft(40.0),), objective=Objective("time"))
    r = plan("ompl-bitstar", s, seed=0)
    assert not r.success and "wind closes every leg out of the start" in r.reason and r.stats["expanded"] == 0
    head = windy(corridor(), {"speed_mps": 40.0, "from_deg": 90.0, "profile": "uniform", "slope": False})
    r = plan("ompl-rrtconnect", head, seed=0, max_iterations=200)
    assert not r.success and "the wind closed" in r.reason
