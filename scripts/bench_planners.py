"""Benchmark the grid planners: time, expansions, cost and length per scenario, planner, variant and heuristic.

Times are the median of --repeat whole ``plan`` calls after one warm-up call (which compiles the kernel and
builds the grid and its work arrays; both are cached per scenario). Example:

    python scripts/bench_planners.py --repeat 3
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from tqdm import tqdm

from planners import plan
from uav_env.presets import load_scenario

VARIANTS = (
    ("astar", {"heuristic": "euclidean"}),
    ("astar", {"heuristic": "bestcost"}),
    ("isaa", {"heuristic": "euclidean"}),
    ("isaa", {"heuristic": "bestcost"}),
    ("isaa", {"heuristic": "euclidean", "close_on": "voxel"}),
    ("isaa", {"heuristic": "bestcost", "close_on": "voxel"}),
    ("dijkstra", {}),
)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3, help="timed runs per row (median reported)")
    parser.add_argument("--scenarios", nargs="+", default=["jacksboro", "eaco-simple", "eaco-complex", "isaa-paper"])
    parser.add_argument(
        "--dem", type=Path, default=Path(__file__).resolve().parents[1].parent / "shared/data/dem/N27E086.hgt",
        help="SRTM-3 tile for isaa-paper (skipped when missing)",
    )  # fmt: skip
    args = parser.parse_args(argv)
    rows = []
    jobs = [(s, v) for s in args.scenarios for v in VARIANTS]
    scenarios = {}
    for name, (planner, params) in tqdm(jobs, desc="bench", unit="case"):
        if name not in scenarios:
            if name == "isaa-paper" and not args.dem.is_file():
                continue
            scenarios[name] = load_scenario(name, **({"dem": args.dem} if name == "isaa-paper" else {}))
        scn = scenarios.get(name)
        if scn is None:
            continue
        result = plan(planner, scn, **params)
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            result = plan(planner, scn, **params)
            times.append(time.perf_counter() - t0)
        variant = ", ".join(f"{k}={v}" for k, v in params.items()) or "-"
        length = result.metrics.length_m / 1000 if result.metrics else float("nan")
        rows.append((name, planner, variant, statistics.median(times), result.stats["expanded"], result.cost, length))
    print("| scenario | planner | variant | time s | expanded | cost | length km |")
    print("|---|---|---|---:|---:|---:|---:|")
    for name, planner, variant, sec, expanded, cost, length in rows:
        print(f"| {name} | {planner} | {variant} | {sec:.3f} | {expanded} | {cost:.1f} | {length:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
