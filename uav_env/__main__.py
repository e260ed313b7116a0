"""``python -m uav_env``: load a scenario, print its summary and planning grid, optionally draw it."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from uav_env.io.atomic import atomic_path
from uav_env.world.grid import PlanningGrid
from uav_env.world.presets import available_scenarios, load_scenario


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m uav_env", description=__doc__)
    parser.add_argument("scenario", nargs="?", default="jacksboro", choices=available_scenarios())
    parser.add_argument("--dem", help="DEM file for scenarios that take one (isaa-paper)")
    parser.add_argument("--out", type=Path, help="write a PNG of the scenario (contour map + 3D view)")
    args = parser.parse_args(argv)
    kwargs = {"dem": args.dem} if args.dem else {}
    try:
        t0 = time.perf_counter()
        scenario = load_scenario(args.scenario, **kwargs)
        t1 = time.perf_counter()
        grid = PlanningGrid.from_scenario(scenario)
        t2 = time.perf_counter()
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(scenario.summary())
    print(grid.summary())
    print(f"loaded in {t1 - t0:.3f} s, grid built in {t2 - t1:.3f} s")
    if args.out:
        import matplotlib

        matplotlib.use("Agg")
        from uav_env.viz.render import scenario_figure

        fig = scenario_figure(scenario)
        with atomic_path(args.out) as tmp:
            fig.savefig(tmp, dpi=110, format="png")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
