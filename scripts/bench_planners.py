"""Benchmark the grid planners: time, expansions, cost and length per scenario, planner, variant and heuristic,
and the ISAA paper's Table 3 redone as A*/ISAA ratios.

Times are the median of --repeat whole ``plan`` calls after one warm-up call (which compiles the kernels and
builds the grid and its work arrays; both are cached per scenario); "search s" is the compiled search alone.
Examples:

    python scripts/bench_planners.py --repeat 3
    python scripts/bench_planners.py --table3 --dem ../shared/data/dem/N27E086.hgt
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from tqdm import tqdm

from planners import PlanResult, plan
from uav_env.world.presets import load_scenario
from uav_env.world.scenario import Scenario

VARIANTS = (
    ("astar", {"heuristic": "euclidean"}),
    ("astar", {"heuristic": "bestcost"}),
    ("isaa", {"heuristic": "euclidean"}),
    ("isaa", {"heuristic": "bestcost"}),
    ("isaa", {"heuristic": "euclidean", "close_on": "voxel"}),
    ("isaa", {"heuristic": "bestcost", "close_on": "voxel"}),
    ("dijkstra", {}),
)
DEFAULT_DEM = Path(__file__).resolve().parents[1].parent / "shared/data/dem/N27E086.hgt"
PAPER_TABLE3 = {"time": 6.325 / 3.128, "cost": 35.67 / 28.16, "length": 147.93 / 134.78}


def timed(planner: str, scn: Scenario, repeat: int, **params: object) -> tuple[PlanResult, float, float]:
    """(last result, median whole-call seconds, median search seconds) after one warm-up call."""
    plan(planner, scn, **params)
    results, times = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        results.append(plan(planner, scn, **params))
        times.append(time.perf_counter() - t0)
    search = statistics.median(r.stats.get("search_s", float("nan")) for r in results)
    return results[-1], statistics.median(times), search


def bench(scenarios: dict[str, Scenario], repeat: int) -> None:
    rows = []
    for (name, scn), (planner, params) in tqdm(
        [(s, v) for s in scenarios.items() for v in VARIANTS], desc="bench", unit="case"
    ):
        result, sec, search = timed(planner, scn, repeat, **params)
        variant = ", ".join(f"{k}={v}" for k, v in params.items()) or "-"
        length = result.metrics.length_m / 1000 if result.metrics else float("nan")
        rows.append((name, planner, variant, sec, search, result.stats["expanded"], result.cost, length))
    print("| scenario | planner | variant | time s | search s | expanded | cost | smoothed length km |")
    print("|---|---|---|---:|---:|---:|---:|---:|")
    for name, planner, variant, sec, search, expanded, cost, length in rows:
        print(f"| {name} | {planner} | {variant} | {sec:.3f} | {search:.3f} | {expanded} | {cost:.1f} | {length:.2f} |")


def table3(scn: Scenario, repeat: int) -> None:
    """A*/ISAA ratios of time, cost and length, as the paper's Table 3, for each heuristic and ISAA variant."""
    print(f"Table 3 redone on {scn.name} ({scn.terrain.source}); paper's A*/ISAA ratios: "
          + ", ".join(f"{k} {v:.2f}" for k, v in PAPER_TABLE3.items()))  # fmt: skip
    print("| heuristic | ISAA variant | A* time s | ISAA time s | time ratio | cost ratio | length ratio "
          "(nodes) | length ratio (A* nodes / ISAA smoothed) |")  # fmt: skip
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for heuristic in ("euclidean", "bestcost"):
        a, ta, _ = timed("astar", scn, repeat, heuristic=heuristic)
        for close_on in ("state", "voxel"):
            i, ti, _ = timed("isaa", scn, repeat, heuristic=heuristic, close_on=close_on)
            if not (a.success and i.success):
                print(f"| {heuristic} | {close_on} | failed: {a.reason or i.reason} |")
                continue
            from uav_env.world.metrics import path_metrics

            la, li = path_metrics(scn, a.waypoints).length_m, path_metrics(scn, i.waypoints).length_m
            print(f"| {heuristic} | close_on={close_on} | {ta:.3f} | {ti:.3f} | {ta / ti:.2f} | {a.cost / i.cost:.4f} "
                  f"| {la / li:.4f} | {la / i.metrics.length_m:.4f} |")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3, help="timed runs per row (median reported)")
    parser.add_argument("--scenarios", nargs="+", default=["jacksboro", "eaco-simple", "eaco-complex", "isaa-paper"])
    parser.add_argument("--dem", type=Path, default=DEFAULT_DEM, help="SRTM-3 tile for isaa-paper (skipped if missing)")
    parser.add_argument("--table3", action="store_true", help="only the Table 3 ratios on isaa-paper")
    args = parser.parse_args(argv)
    scenarios = {}
    for name in ["isaa-paper"] if args.table3 else args.scenarios:
        if name == "isaa-paper" and not args.dem.is_file():
            print(f"skipping isaa-paper: no DEM at {args.dem}")
            continue
        scenarios[name] = load_scenario(name, **({"dem": args.dem} if name == "isaa-paper" else {}))
    if args.table3:
        if "isaa-paper" in scenarios:
            table3(scenarios["isaa-paper"], args.repeat)
        return 0
    bench(scenarios, args.repeat)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
