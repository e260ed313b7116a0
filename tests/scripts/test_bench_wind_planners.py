"""``scripts/bench_wind_planners.py --voxel-bound``: the voxel lattice's exact cost-to-go at the start bounds the
wind-aware ISAA plan's cost from below and is at least as tight as the search's own heuristic."""

from __future__ import annotations

from planners import plan
from tests.planners.search.test_search_in_wind import _windy
from tests.scripts import load_script


def test_the_voxel_bound_lies_between_the_heuristic_and_the_cost() -> None:
    bench = load_script("bench_wind_planners")
    scn = _windy(1, "sheared", "time")
    r = plan("isaa", scn)
    assert r.success, r.reason
    ratio, seconds = bench.voxel_bound(scn, r)
    own = r.stats["h_start"] / r.cost
    assert own - 1e-9 <= float(ratio) <= 1.0 + 1e-9, (own, ratio)
    assert float(seconds) >= 0.0
    assert bench.voxel_bound(scn, plan("eaco-csi", scn, seed=0)) == ("-", "-")  # no search: no bound
