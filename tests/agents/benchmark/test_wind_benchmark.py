"""The benchmark in wind: flight time and energy in the records, success by mean wind speed, the weather every
policy meets (``--turbulence``, ``--gusts``), and the wind suite's objective."""

import json
import math

import pytest

from agents.benchmark.compare import planner_specs, weather_options, with_env_options
from agents.benchmark.records import EpisodeRecord
from agents.benchmark.report import aggregate, success_by_group, to_markdown
from agents.benchmark.suites import mean_wind_mps, suite, wind_bin


def _record(policy: str, scenario: str, success: bool, duration: float = 100.0) -> EpisodeRecord:
    metrics = (1000.0, 5.0, 0.0, 60.0, 10, 1e-4, 0.0)  # length, climb, threat, clearance, steps, decision, planning
    return EpisodeRecord(policy, scenario, success, "", 0.0, 1.0, 1.0, *metrics, duration, 1000.0 * duration)


def test_a_record_without_flight_time_reads_as_nan_and_a_new_one_round_trips():
    r = _record("isaa", "wind/000", True, 250.0)
    assert EpisodeRecord.from_json(r.to_json()) == r
    old = json.loads(r.to_json())
    del old["duration_s"], old["energy_j"]
    back = EpisodeRecord.from_json(json.dumps(old))
    assert math.isnan(back.duration_s) and math.isnan(back.energy_j)


def test_the_report_gives_flight_time_and_energy_over_successes():
    recs = [_record("isaa", "a", True, 200.0), _record("isaa", "b", True, 400.0), _record("isaa", "c", False, 1e9)]
    [s] = aggregate(recs, n_boot=200)
    assert s.flight_s == pytest.approx(300.0) and s.energy_kj == pytest.approx(300.0)
    assert "| flight s | energy kJ |" in to_markdown([s])


def test_success_by_wind_speed_groups_scenarios():
    recs = [_record("isaa", "a", True), _record("isaa", "b", False), _record("blind", "a", False)]
    table = success_by_group(recs, {"a": "0-5 m/s", "b": "5-10 m/s"}, ["0-5 m/s", "5-10 m/s"], n_boot=100)
    lines = table.splitlines()
    assert lines[0] == "| policy | 0-5 m/s | 5-10 m/s |"
    assert lines[2].startswith("| isaa | 1.00") and "(n=1)" in lines[2] and "0.00" in lines[2]
    assert lines[3] == "| blind | 0.00 [0.00, 0.00] (n=1) | - |"
    bins = [wind_bin(v) for v in (0.0, 4.99, 5.0, 14.9, 20.0)]
    assert bins == ["0-5 m/s", "0-5 m/s", "5-10 m/s", "10-15 m/s", "15+ m/s"]


def test_the_wind_suite_flies_under_the_time_objective_in_its_drawn_wind():
    entries = suite("wind", n=3)
    assert all(e.scenario.objective.kind == "time" and e.scenario.wind_fields for e in entries)
    assert all(0.0 < mean_wind_mps(e.scenario) < 25.0 for e in entries)
    assert suite("test", n=1)[0].scenario.objective.kind == "isaa"


def test_the_weather_options_reach_every_policy_and_its_fingerprint():
    assert weather_options(None, None) == {}
    opts = weather_options("moderate", 2.0)
    assert opts == {"turbulence": "moderate", "gusts": {"rate_per_min": 2.0}}
    specs = planner_specs(windy=True)
    out = with_env_options(specs, opts)
    assert all(s.env_kwargs["turbulence"] == "moderate" for s in out)
    assert all(a.fingerprint != b.fingerprint for a, b in zip(specs, out, strict=True))
    assert {"isaa-blind", "isaa-replan"} <= {s.name for s in specs}
    with pytest.raises(ValueError, match=r"--gusts -1\.0 must be a rate > 0"):
        weather_options(None, -1.0)
