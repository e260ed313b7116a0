"""Benchmark the world model: DEM reading, preset loading, planning-grid builds and random scenarios.

Prints one table (median of --repeat runs, seconds). Example:

    python scripts/bench_world.py --repeat 5 --dem-dir ../shared/data/dem
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from uav_env.world.generator import generate_scenario, load_dem
from uav_env.world.grid import PlanningGrid
from uav_env.world.presets import load_scenario
from uav_env.world.terrain import Terrain


def median_time(fn: Callable[[], object], repeat: int) -> float:
    """Median wall time (s) of ``repeat`` calls after one warm-up call."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=5, help="timed runs per row (median reported)")
    parser.add_argument("--dem-dir", type=Path, default=Path(__file__).resolve().parents[1].parent / "shared/data/dem")
    args = parser.parse_args(argv)

    rows: list[tuple[str, str, float]] = []
    rows.append(
        ("read sample", "jacksboro (344 x 403)", median_time(lambda: Terrain.from_sample("jacksboro"), args.repeat))
    )
    for name in ("N27E086.hgt", "gh_N42E001.hgt.zip", "N46E008.tif", "bigtujunga.tif"):
        path = args.dem_dir / name
        if path.is_file():
            rows.append(("read file", name, median_time(lambda p=path: Terrain.from_file(p), args.repeat)))
    presets = ["jacksboro", "eaco-simple", "eaco-complex", "fluid-paper"]
    for name in presets:
        scen = load_scenario(name)
        grid = PlanningGrid.from_scenario(scen)
        shape = "x".join(map(str, grid.shape))
        rows.append(
            ("grid build", f"{name} ({shape})", median_time(lambda s=scen: PlanningGrid.from_scenario(s), args.repeat))
        )
    load_dem("jacksboro")
    seeds = iter(range(10**6))
    rows.append(
        (
            "random scenario",
            "jacksboro 10 x 10 km, 2 cells",
            median_time(lambda: generate_scenario(np.random.default_rng(next(seeds))), max(args.repeat, 20)),
        )
    )
    width = max(len(r[1]) for r in rows)
    print(f"| {'what':<16} | {'case':<{width}} | median s |")
    print(f"|{'-' * 18}|{'-' * (width + 2)}|----------|")
    for what, case, sec in rows:
        print(f"| {what:<16} | {case:<{width}} | {sec:8.4f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
