"""Time the fluid planner: the 34-streamline bundle integration on fluid-paper (compiled RK4, after warm-up)
and whole ``plan("fluid", ...)`` calls (virtual obstacles, bundle, checks by path_metrics, G-FCNN grading)
on fluid-paper and jacksboro. Prints the median seconds of ``--repeat`` runs as a Markdown table.

    python scripts/bench_fluid.py --repeat 5
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _median_time(fn, repeat: int) -> tuple[float, object]:
    fn()  # warm-up: numba compilation / cache load, torch import, DEM read
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5, help="timed runs per case (default 5)")
    ap.add_argument("--seed", type=int, default=0, help="planner seed (default 0)")
    args = ap.parse_args(argv)

    from planners import plan
    from planners.fluid.bundle import integrate, start_points
    from planners.fluid.obstacles import build_flow_world
    from planners.fluid.planner import FluidParams
    from uav_env.world.presets import load_scenario

    rows = []
    s = load_scenario("fluid-paper")
    p = FluidParams().resolved(s)
    world = build_flow_world(s, p)
    starts = start_points(world, 34, p.disc_radius_m, p.lead_frac * p.disc_radius_m, np.random.default_rng(args.seed))
    w, h = s.terrain.extent
    lo, hi = np.array([0.0, 0.0, -1e7]), np.array([w, h, 1e7])
    t, out = _median_time(lambda: integrate(world, starts, p.ds_m, p.max_steps, lo, hi), args.repeat)
    rows.append(("34-streamline bundle (integration)", "fluid-paper", t, out[3], "-"))
    for name in ("fluid-paper", "jacksboro"):
        scen = load_scenario(name)
        t, r = _median_time(lambda scen=scen: plan("fluid", scen, seed=args.seed), args.repeat)
        n_ok = sum(r.stats["feasible"])
        length = f"{r.metrics.length_m / 1000:.2f} km" if r.success else r.reason
        rows.append(
            (f'plan("fluid") ({n_ok}/{len(r.stats["feasible"])} feasible)', name, t, r.stats["expanded"], length)
        )
    print(f"median of {args.repeat} runs after one warm-up run\n")
    print("| what | scenario | median s | steps | chosen path |")
    print("|---|---|---:|---:|---|")
    for what, name, t, steps, length in rows:
        print(f"| {what} | {name} | {t:.4f} | {steps} | {length} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
