"""The contract every registered planner keeps (``planners.available()``, OMPL's only with the extra): its cost is
``path_cost`` of its waypoints, the same seed gives the same plan, ``stats["time_s"]`` is there, a failure comes
with a reason, and bad arguments are ``ValueError``s that name them. On a flat 1 km world, a few seconds in all."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import planners.base as base
from planners import PlanResult, available, parameters, plan
from planners.smoothing import METHODS, Smoothed, SmoothingStats
from tests.worlds import flat, scen
from uav_env.world.limits import UAVLimits
from uav_env.world.metrics import path_cost
from uav_env.world.obstacles import NoFlyZone
from uav_env.world.scenario import Scenario

NAMES = available()
SEED = 1  # a seed with which every planner, OMPL's included, finds a path on the open world


@pytest.fixture(scope="module")
def open_world() -> Scenario:
    """Flat 1 km x 1 km at 0 m, start (100, 100, 200), goal (900, 900, 200): every planner's easy case."""
    return scen()


@pytest.fixture(scope="module")
def walled_world() -> Scenario:
    """Flat 1 km x 1 km with a wall of no-fly cylinders (no top) across x = 500 m: the goal is unreachable."""
    wall = tuple(NoFlyZone((500.0, y), 60.0) for y in np.arange(0.0, 1041.0, 80.0))
    lim = UAVLimits(min_clearance_m=50.0, ceiling_m=400.0)
    return Scenario(flat(), (100.0, 500.0, 200.0), (900.0, 500.0, 200.0), lim, no_fly=wall)


_FIRST: dict[str, PlanResult] = {}


def _first_plan(name: str, s: Scenario) -> PlanResult:
    if name not in _FIRST:
        _FIRST[name] = plan(name, s, seed=SEED)
    return _FIRST[name]


def test_the_built_in_planners_are_available() -> None:
    assert {"astar", "dijkstra", "isaa", "taco", "ihaco", "ihvcaco", "eaco", "eaco-csi", "fluid"} <= set(NAMES)
    assert NAMES == tuple(sorted(NAMES)) and set(NAMES) <= set(base.PLANNERS)


@pytest.mark.parametrize("name", NAMES)
def test_parameters_are_a_frozen_dataclass_with_defaults(name: str) -> None:
    cls = parameters(name)
    assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen  # type: ignore[attr-defined]
    cls()  # every parameter has a default


@pytest.mark.parametrize("name", NAMES)
def test_cost_is_path_cost_of_the_waypoints(name: str, open_world: Scenario) -> None:
    r = _first_plan(name, open_world)
    assert r.success, r.reason
    assert r.reason == ""
    assert r.waypoints.ndim == 2 and r.waypoints.shape[1] == 3 and len(r.waypoints) >= 2
    assert r.cost == pytest.approx(path_cost(open_world, r.waypoints), rel=1e-9)
    assert r.metrics is not None and r.metrics.feasible
    assert "expanded" in r.stats


@pytest.mark.parametrize("name", NAMES)
def test_same_seed_same_plan(name: str, open_world: Scenario) -> None:
    a, b = _first_plan(name, open_world), plan(name, open_world, seed=SEED)
    assert a.success == b.success and a.reason == b.reason
    np.testing.assert_array_equal(a.waypoints, b.waypoints)
    np.testing.assert_array_equal(a.path, b.path)
    assert a.cost == b.cost


@pytest.mark.parametrize("name", NAMES)
def test_time_s_is_set_by_plan(name: str, open_world: Scenario) -> None:
    t = _first_plan(name, open_world).stats["time_s"]
    assert isinstance(t, float) and math.isfinite(t) and t >= 0.0


def _fields(name: str) -> set[str]:
    return {f.name for f in dataclasses.fields(parameters(name))}


@pytest.mark.parametrize("name", NAMES)
def test_failure_comes_with_a_reason(name: str, walled_world: Scenario) -> None:
    short = {"max_iterations": 100} if "max_iterations" in _fields(name) else {}  # OMPL: keep the search short
    r = plan(name, walled_world, seed=SEED, **short)
    assert not r.success
    assert isinstance(r.reason, str) and r.reason.strip()
    assert math.isfinite(r.stats["time_s"]) and r.stats["time_s"] >= 0.0


@pytest.mark.parametrize("name", [n for n in NAMES if "max_expanded" in _fields(n)])
def test_a_spent_budget_fails_with_a_reason(name: str, open_world: Scenario) -> None:
    r = plan(name, open_world, seed=SEED, max_expanded=1)
    assert not r.success and "budget" in r.reason and "max_expanded=1" in r.reason
    assert r.stats["time_s"] >= 0.0


@pytest.mark.parametrize("name", NAMES)
def test_an_unknown_parameter_lists_the_valid_ones(name: str, open_world: Scenario) -> None:
    with pytest.raises(ValueError, match="no_such_parameter") as e:
        plan(name, open_world, no_such_parameter=1)
    for f in dataclasses.fields(parameters(name)):
        assert repr(f.name) in str(e.value)


@pytest.mark.parametrize("name", NAMES)
def test_a_missing_scenario_is_named(name: str) -> None:
    with pytest.raises(ValueError, match=r"scenario must be a Scenario.*got None"):
        plan(name, None)  # type: ignore[arg-type]


@pytest.mark.parametrize("seed", ["abc", 1.5, -1, True, [1, 2]])
def test_a_bad_seed_is_named(seed: object, open_world: Scenario) -> None:
    with pytest.raises(ValueError, match="seed must be None or a non-negative integer, got ") as e:
        plan("isaa", open_world, seed=seed)  # type: ignore[arg-type]
    assert str(e.value).endswith(repr(seed))


def test_an_unknown_planner_lists_the_valid_names(open_world: Scenario) -> None:
    with pytest.raises(ValueError, match="unknown planner 'no-such-planner'; valid names") as e:
        plan("no-such-planner", open_world)
    assert all(repr(n) in str(e.value) for n in NAMES)
    with pytest.raises(ValueError, match="unknown planner"):
        parameters("no-such-planner")


def test_every_table_row_resolves_to_a_function_and_a_dataclass() -> None:
    for name in NAMES:
        fn, cls = base._resolve(name)
        assert callable(fn) and dataclasses.is_dataclass(cls)
        assert base.PLANNERS[name].params.endswith(":" + cls.__name__)


# ------------------------------------------------------------------ the registry's facts: how a planner flies
@pytest.mark.parametrize("name", NAMES)
def test_every_planner_says_how_it_flies(name: str) -> None:
    e = base.planner_spec(name)
    assert e is base.PLANNERS[name]
    assert e.flies and len(set(e.flies)) == len(e.flies) and set(e.flies) <= set(base.FLIGHTS)
    assert e.env_kinds == tuple(base.ENV_KINDS[f] for f in e.flies)
    assert set(e.env_kinds) <= {"discrete", "continuous"}
    assert set(base.FLIGHTS.values()) == {"UAVTerrainDiscrete-v0", "UAVTerrain-v0"}
    for fact in ("replans", "benchmark", "exact_expert", "blind"):
        assert isinstance(getattr(e, fact), bool), fact
    assert not e.replans or "pursuit" in e.flies  # a replanning plan is pursued
    assert not e.exact_expert or "replay" in e.flies  # the exact expert is the discrete env's
    if e.heading_param is not None:  # a parameter of the planner, in degrees
        assert e.heading_param in _fields(name) and e.heading_param.endswith("_deg")


SEEING = tuple(n for n in NAMES if not base.PLANNERS[n].blind)  # the planners that plan in the wind they are given


def test_the_facts_of_the_built_in_planners() -> None:
    flies = {n: base.PLANNERS[n].flies for n in SEEING}
    assert flies["isaa"] == ("replay", "pursuit") and flies["astar"] == flies["dijkstra"] == ("replay",)
    assert all(flies[n] == ("pursuit",) for n in SEEING if n not in ("isaa", "astar", "dijkstra"))
    assert {n for n in SEEING if base.PLANNERS[n].replans} == {"isaa", "fluid"}
    assert {n for n in SEEING if base.PLANNERS[n].exact_expert} == {"isaa"}
    assert {n for n in SEEING if base.PLANNERS[n].heading_param} == {"isaa"}
    left_out = {"dijkstra", "taco", "ihaco", "ihvcaco", "eaco"}
    assert {n for n in SEEING if not base.PLANNERS[n].benchmark} == left_out
    # each benchmarked planner has its wind-blind twin: the same function and flights, no exact expert
    blind = {n for n in NAMES if base.PLANNERS[n].blind}
    assert blind == {n + base.BLIND_SUFFIX for n in SEEING if base.PLANNERS[n].benchmark}
    for n in blind:
        twin, me = base.PLANNERS[n.removesuffix(base.BLIND_SUFFIX)], base.PLANNERS[n]
        assert (me.entry_point, me.flies, me.exact_expert) == (twin.entry_point, twin.flies, False)


@pytest.mark.parametrize(
    ("facts", "match"),
    [
        ({"flies": ()}, "flies"),
        ({"flies": ("teleport",)}, "flies"),
        ({"flies": ("pursuit", "pursuit")}, "flies"),
        ({"flies": ("replay",), "replans": True}, "replans=True needs 'pursuit'"),
        ({"flies": ("pursuit",), "exact_expert": True}, "exact_expert=True needs 'replay'"),
        ({"benchmark": 1}, "benchmark=1 must be a bool"),
        ({"heading_param": ""}, "heading_param"),
    ],
)
def test_a_bad_fact_is_named(facts: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        base.PlannerSpec("m:f", "m:P", **facts)


def test_the_facts_drive_the_benchmarks_planners() -> None:
    """uav-compare's planner specs are the registry's: each benchmarked planner in each env it flies in (its own
    name in the first, ``<name>-<flight>`` in the others), the replanning ones on drifting suites, in table order."""
    from agents.benchmark.compare import planner_specs

    for drifting, windy in ((False, False), (True, False), (False, True)):
        specs = planner_specs(drifting, windy)
        assert specs[-1].name == "random"
        # with drift or wind the field pursuit follows the replanning planners (not a registry planner)
        assert (specs[-2].name == "isaa-ctg") == (drifting or windy)
        if drifting or windy:
            specs = [*specs[:-2], specs[-1]]
        flown = {(s.name, s.env_id): (s.build.args, s.build.keywords) for s in specs[:-1]}
        expected = {}
        for flight, env_id in base.FLIGHTS.items():
            for n in NAMES:
                e = base.PLANNERS[n]
                if e.benchmark and flight in e.flies and (windy or not e.blind):
                    expected[(n if e.flies[0] == flight else f"{n}-{flight}", env_id)] = ((n,), {})
        rule = {"replan_drift_m": 300.0} if drifting else {"replan_wind_mps": 2.0}
        for n in SEEING if drifting or windy else ():
            if base.PLANNERS[n].benchmark and base.PLANNERS[n].replans:
                expected[(f"{n}-replan", base.FLIGHTS["pursuit"])] = ((n,), rule)
        assert flown == expected
        order = [s.name for s in specs[:-1]]
        assert order[:5] == ["isaa", "astar", "isaa-pursuit", "eaco-csi", "fluid"]
        assert order[-2:] == (["isaa-replan", "fluid-replan"] if drifting or windy else order[-2:])


def _straight(s: Scenario, p: _StraightParams, rng: np.random.Generator) -> PlanResult:
    w = np.vstack([s.start, s.goal])
    return PlanResult(True, "", w, w, path_cost(s, w), None, {"expanded": 0})  # no time_s of its own


@dataclasses.dataclass(frozen=True)
class _StraightParams:
    climb_ok: bool = True


def test_a_planner_from_outside_registers_as_a_table_row(open_world: Scenario, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(base, "PLANNERS", dict(base.PLANNERS))
    here = __name__
    base.register("test-straight", base.PlannerSpec(f"{here}:_straight", f"{here}:_StraightParams"))
    assert "test-straight" in available() and parameters("test-straight") is _StraightParams
    assert base.planner_spec("test-straight").flies == ("pursuit",)  # the default facts
    r = plan("test-straight", open_world)
    assert r.success and r.stats["time_s"] >= 0.0  # written by plan(), not by the planner
    with pytest.raises(ValueError, match="registered already"):
        base.register("test-straight", base.PlannerSpec(f"{here}:_straight", f"{here}:_StraightParams"))
    with pytest.raises(TypeError, match="must be a PlannerSpec"):
        base.register("test-bad", int)  # type: ignore[arg-type]
    base.register("test-bad", base.PlannerSpec(f"{here}:_straight", "builtins:int"))
    with pytest.raises(TypeError, match="must be a dataclass"):
        parameters("test-bad")


@pytest.mark.parametrize("name", NAMES)
def test_smoothing_stats_are_the_one_type(name: str, open_world: Scenario) -> None:
    st = _first_plan(name, open_world).stats.get("smoothing")
    if st is None:
        pytest.skip(f"{name} does not smooth by default")
    assert set(SmoothingStats.__annotations__) <= set(st), st
    assert isinstance(st["ok"], bool) and isinstance(st["reason"], str) and st["method"] in ("none", *METHODS)


def test_unsmoothed_is_a_smoothing_of_method_none(open_world: Scenario) -> None:
    w = np.vstack([open_world.start, open_world.goal])
    st = Smoothed.unsmoothed(w, True, "smoothing off").as_stats()
    assert st == {"ok": True, "reason": "smoothing off", "method": "none", "refinements": 0, "n_controls": 2}
