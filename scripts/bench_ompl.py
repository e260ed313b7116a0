"""OMPL's planners beside ISAA on one scenario: success, cost ratio to ISAA (waypoints and final path) and time,
over several seeds, with the default iteration budgets and with a pure wall-clock budget.

    python scripts/bench_ompl.py --scenario jacksboro --seeds 5

Needs the extra ``ompl`` (``pip install -e ".[ompl]"``).
"""

from __future__ import annotations

import argparse
import statistics as st
import sys

OMPL_PLANNERS = ("ompl-rrtconnect", "ompl-rrtstar", "ompl-informedrrtstar", "ompl-bitstar")


def main(argv: list[str] | None = None) -> int:
    from planners import available, plan
    from uav_env.world.presets import available_scenarios, load_scenario

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", default="jacksboro", choices=available_scenarios())
    p.add_argument("--seeds", type=int, default=5, help="seeds 0 .. N-1 per planner and budget")
    p.add_argument("--time-budget", type=float, default=1.0, help="seconds of the wall-clock-only budget")
    args = p.parse_args(argv)
    if not set(OMPL_PLANNERS) <= set(available()):
        print('error: the OMPL planners need the extra ompl: pip install -e ".[ompl]"', file=sys.stderr)
        return 2
    s = load_scenario(args.scenario)
    plan("isaa", s)  # compile and cache
    isaa = plan("isaa", s)
    print(f"isaa: cost {isaa.cost:.0f}, path cost {isaa.metrics.cost:.0f}, {isaa.stats['time_s']:.2f} s")
    print("| planner | budget | success | cost / ISAA (median, range) | path cost / ISAA | time (median) |")
    print("|---|---|---|---|---|---|")
    budgets = (("defaults", {}), (f"{args.time_budget:g} s wall clock",
               {"max_iterations": None, "time_limit_s": args.time_budget}))  # fmt: skip
    for name in OMPL_PLANNERS:
        for label, budget in budgets:
            rs = [plan(name, s, seed=seed, **budget) for seed in range(args.seeds)]
            ok = [r for r in rs if r.success]
            ratio = [r.cost / isaa.cost for r in ok] or [float("nan")]
            path_ratio = [r.metrics.cost / isaa.metrics.cost for r in ok] or [float("nan")]
            print(
                f"| {name} | {label} | {len(ok)}/{len(rs)} | {st.median(ratio):.3f} "
                f"({min(ratio):.3f}-{max(ratio):.3f}) | {st.median(path_ratio):.3f} | "
                f"{st.median(r.stats['time_s'] for r in rs):.2f} s |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
