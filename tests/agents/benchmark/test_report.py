"""The report's statistics on hand-made records."""

import math

import numpy as np
import pytest

from agents.benchmark.records import EpisodeRecord
from agents.benchmark.report import aggregate, iqm, normalised_scores, to_markdown, write_tables


def rec(policy, scenario, ret, success=True, cost=100.0, ratio=1.0):
    metrics = (1000.0, 5.0, 10.0, 60.0, 10, 1e-4, 0.0)
    return EpisodeRecord(policy, scenario, success, "" if success else "terrain", ret, cost, ratio, *metrics)


def test_iqm_is_the_mean_of_the_middle_half():
    assert iqm(np.array([0.0, 1, 2, 3, 4, 5, 6, 100])) == pytest.approx(np.mean([2, 3, 4, 5]))


def test_normalised_score_maps_random_to_0_and_isaa_to_1_per_scenario():
    returns = [("random", "a", -50.0), ("isaa", "a", -10.0), ("ppo", "a", -30.0), ("random", "b", -100.0)]
    returns += [("isaa", "b", -20.0), ("ppo", "b", -20.0), ("ppo", "c", -5.0)]
    records = [rec(*r) for r in returns]
    s = normalised_scores(records)
    assert [s[0], s[1], s[2]] == [0.0, 1.0, 0.5]
    assert s[5] == 1.0 and math.isnan(s[6])  # no references on scenario c


def test_aggregate_success_rate_ci_and_stratified_iqm():
    records = []
    for k in range(10):
        sc = f"s{k}"
        records += [rec("random", sc, -100.0, success=False), rec("isaa", sc, -10.0)]
        records.append(rec("ppo", sc, -10.0 - 90.0 * (k % 2), success=k % 2 == 0, ratio=1.2))
    summary = {s.policy: s for s in aggregate(records, n_boot=500, seed=1)}
    assert summary["isaa"].success_rate == 1.0 and summary["isaa"].success_lo == 1.0  # degenerate: no spread
    assert summary["random"].success_rate == 0.0 and summary["random"].score_iqm == 0.0
    ppo = summary["ppo"]
    assert ppo.success_rate == 0.5 and 0.1 < ppo.success_lo < 0.5 < ppo.success_hi < 0.9
    assert ppo.score_iqm == pytest.approx(0.5)  # scores are 1, 0, 1, 0, ...: the middle half averages 0.5
    assert ppo.score_lo <= ppo.score_iqm <= ppo.score_hi
    assert ppo.cost_ratio_isaa == pytest.approx(1.2) and ppo.episodes == 10
    # same seed, same intervals
    again = {s.policy: s for s in aggregate(records, n_boot=500, seed=1)}
    assert again["ppo"] == ppo


def test_a_policys_intervals_do_not_depend_on_the_other_policies():
    u = np.random.default_rng(0).random(20)
    base = []
    for k in range(20):
        base += [rec("random", f"s{k}", -100.0, success=False), rec("isaa", f"s{k}", -10.0)]
        base.append(rec("agent", f"s{k}", -10.0 - 90.0 * u[k], success=u[k] < 0.7))
    others = [rec("other", f"s{k}", -10.0 - 50.0 * u[-k], success=k % 3 == 0) for k in range(20)]
    one = {s.policy: s for s in aggregate(base, n_boot=500, seed=1)}["agent"]
    two = {s.policy: s for s in aggregate(others + base, n_boot=500, seed=1)}["agent"]
    assert one.score_lo < one.score_iqm < one.score_hi  # a real interval, not a degenerate one
    assert one == two


def test_tables_and_record_round_trip(tmp_path):
    records = [rec("random", "a", -50.0, success=False, ratio=math.nan), rec("isaa", "a", -10.0)]
    md, cs = write_tables(aggregate(records, n_boot=200), tmp_path)
    assert md.read_text().startswith("| policy | episodes | success (95 % CI)")
    assert "| isaa | 1 | 1.00 [1.00, 1.00] | 1.00 [1.00, 1.00] |" in md.read_text()
    assert cs.read_text().splitlines()[0].startswith("policy,episodes,success_rate")
    r = records[0]
    back = EpisodeRecord.from_json(r.to_json())
    assert back.policy == r.policy and math.isnan(back.cost_ratio_isaa)
    with pytest.raises(ValueError, match=r"record is missing field\(s\) \['collision'"):
        EpisodeRecord.from_json('{"policy": "x", "scenario": "a"}')
    with pytest.raises(ValueError, match="records is empty"):
        aggregate([])
    assert "nan" in to_markdown(aggregate(records, n_boot=10))  # undefined cells say so


def test_against_the_baseline_counts_successes_and_pairs_flight_times():
    from agents.benchmark.report import against_baseline

    def rec(policy, scenario, ok, t):
        return EpisodeRecord(policy, scenario, ok, "", 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 100.0, 10, 0.001, 0.0, t, 1.0)

    records = [
        rec("replan", "a", True, 100.0),
        rec("replan", "b", True, 200.0),
        rec("replan", "c", False, math.inf),
        rec("agent", "a", True, 110.0),  # 1.10
        rec("agent", "b", True, 190.0),  # 0.95
        rec("agent", "c", True, 300.0),  # the baseline failed here: not paired
    ]
    table = against_baseline(records, "replan").splitlines()
    assert table[0].startswith("| policy | success (95 % CI) | of replan's | both succeed |")
    agent = table[3].split(" | ")
    assert agent[1].startswith("3/3: 1.00") and agent[2] == "150%" and agent[3] == "2"
    assert agent[4] == f"{300.0 / 300.0:.3f}"  # mean 150 s against mean 150 s
    assert agent[5].startswith(f"{(1.10 + 0.95) / 2:.3f} [")
    with pytest.raises(ValueError, match="baseline='isaa' has no records"):
        against_baseline(records, "isaa")
