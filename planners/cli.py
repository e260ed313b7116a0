"""``uav-plan``: run one registered planner on a scenario, print the path metrics and draw the plan.

Example: ``uav-plan --scenario jacksboro --planner isaa --out plan.png``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from planners.base import PlanResult, available, parameters, plan
from uav_env.cli_util import parse_key_values
from uav_env.io import atomic_path
from uav_env.presets import available_scenarios, load_scenario


def parse_params(pairs: list[str], planner: str) -> dict[str, Any]:
    """``["key=value", ...]`` -> a dict, values read as Python literals (strings when they are not one)."""
    valid = [f.name for f in dataclasses.fields(parameters(planner))]
    try:
        return parse_key_values(pairs, "--param")
    except ValueError as exc:
        raise ValueError(f"{exc}; parameters of {planner}: {valid}") from None


def metrics_table(result: PlanResult) -> str:
    """A two-column text table of the result: outcome, search stats and ``path_metrics``."""
    rows: list[tuple[str, str]] = [("success", str(result.success))]
    if result.reason:
        rows.append(("reason", result.reason))
    rows.append(("search cost", f"{result.cost:.3f}"))
    for key in ("expanded", "iterations", "best_iteration", "time_s"):
        if key in result.stats:
            v = result.stats[key]
            rows.append((key, f"{v:.4f}" if isinstance(v, float) else str(v)))
    if "smoothing" in result.stats:
        s = result.stats["smoothing"]
        rows.append(("smoothing", f"{s['method']}, ok={s['ok']}, refinements={s['refinements']} {s['reason']}"))
    if result.metrics is not None:
        for key, value in result.metrics.as_dict().items():
            if key == "violations":
                value = "; ".join(value) or "none"
            rows.append((key, f"{value:.4g}" if isinstance(value, float) else str(value)))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="uav-plan", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--scenario", default="jacksboro", choices=available_scenarios())
    parser.add_argument("--dem", help="DEM file for scenarios that take one (isaa-paper)")
    parser.add_argument("--planner", default="isaa", choices=available())
    parser.add_argument("--seed", type=int, default=0, help="seed of the planner's random generator")
    parser.add_argument("--param", action="append", default=[], metavar="KEY=VALUE", help="planner parameter")
    parser.add_argument("--out", type=Path, help="write the plan figure (contour map + 3D view) as PNG")
    parser.add_argument("--convergence", type=Path, help="write the convergence curve (planners with a history)")
    parser.add_argument("--json", type=Path, help="write the metrics, stats and path as JSON")
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(args.scenario, **({"dem": args.dem} if args.dem else {}))
        params = parse_params(args.param, args.planner)
        result = plan(args.planner, scenario, seed=args.seed, **params)
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{args.planner} on {scenario.name} (seed {args.seed})")
    print(metrics_table(result))
    if args.out or args.convergence:
        import matplotlib

        matplotlib.use("Agg")
        from planners.render import convergence_figure, plan_figure

        if args.out:
            with atomic_path(args.out) as tmp:
                plan_figure(scenario, result, args.planner).savefig(tmp, dpi=110, format="png")
            print(f"wrote {args.out}")
        if args.convergence:
            if "history" not in result.stats:
                print(f"error: planner {args.planner!r} records no convergence history", file=sys.stderr)
                return 2
            with atomic_path(args.convergence) as tmp:
                convergence_figure({args.planner: [result.stats["history"]]}).savefig(tmp, dpi=110, format="png")
            print(f"wrote {args.convergence}")
    if args.json:
        record = {
            "planner": args.planner, "scenario": scenario.name, "seed": args.seed, "params": params,
            "success": result.success, "reason": result.reason, "cost": result.cost,
            "metrics": None if result.metrics is None else result.metrics.as_dict(),
            "stats": {k: v for k, v in result.stats.items() if isinstance(v, (int, float, str, bool, dict, tuple))},
            "path": np.asarray(result.path).tolist(),
        }  # fmt: skip
        with atomic_path(args.json) as tmp:
            tmp.write_text(json.dumps(record, indent=1, default=str))
        print(f"wrote {args.json}")
    return 0 if result.success else 1


if __name__ == "__main__":
    raise SystemExit(main())
