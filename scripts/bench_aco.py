"""The EACO paper's experiments, redone: (a) timing of 100 ants x 100 iterations per ACO variant, (b) the comparison
of Tables 3-4 (TACO, IHACO, IHVCACO, EACO-CSI, classic A*) over seeds, (c) the Table 2 sensitivity sweep and
(d) the convergence plot. Computations live in ``planners.aco.study``; this script parses, prints and writes
(atomically) JSON with the records, the seeds and the configuration, and the PNG, under --out.

Examples:

    python scripts/bench_aco.py --timing
    python scripts/bench_aco.py --compare --seeds 10
    python scripts/bench_aco.py --sweep --sweep-seeds 5 --sweep-scenarios eaco-complex
    python scripts/bench_aco.py            # everything
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from pathlib import Path
from typing import Any

from tqdm import tqdm

from planners.aco import study
from planners.render import aco_convergence_plot
from uav_env.io.atomic import atomic_path
from uav_env.io.cli_args import parse_key_values
from uav_env.world.presets import load_scenario

SCENARIOS = ("eaco-simple", "eaco-complex")


def _fmt(v: Any, digits: int = 1) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return f"{v:.{digits}f}" if isinstance(v, float) else str(v)


def _pct(v: float | None) -> str:
    return "-" if v is None or math.isnan(v) else f"{100 * v:.0f} %"


def parse_params(pairs: list[str]) -> dict[str, Any]:
    """``["key=value", ...]`` -> a dict of ACO parameters (``uav_env.io.cli_args.parse_key_values``)."""
    try:
        return parse_key_values(pairs, "--aco-param")
    except ValueError as exc:
        raise SystemExit(str(exc)) from None


def write_json(path: Path, payload: dict[str, Any]) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(payload, indent=1, default=float))


def print_timing(rows: list[dict]) -> None:
    print(
        "| scenario | planner | cold s (graph built) | graph s | warm s (graph cached) | colony s | edges evaluated |"
    )
    print("|---|---|---:|---:|---:|---:|---:|")
    for r in rows:
        print(
            f"| {r['scenario']} | {r['planner']} | {r['cold_s']:.3f} | {r['graph_s']:.3f} | {r['warm_s']:.3f} | "
            f"{r['colony_s']:.3f} | {r['expanded']} |"
        )


def print_summary(rows: list[dict], optimum: dict[str, float]) -> None:
    print(
        "| scenario | planner | runs | success | length m (mean, 95 % CI) | raw length m | iteration of best "
        "(mean, 95 % CI) | max turn deg | max curvature 1/m | ants arrived | time s | paper length m "
        "| paper iteration |"
    )
    print("|---|---|---:|---:|---|---:|---|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        it = (
            "-"
            if r["best_iteration"] is None or math.isnan(r["best_iteration"])
            else (f"{r['best_iteration']:.1f} [{_fmt(r['best_iteration_lo'])}, {_fmt(r['best_iteration_hi'])}]")
        )
        print(
            f"| {r['scenario']} | {r['planner']} | {r['runs']} | {100 * r['success']:.0f} % | {r['length_m']:.1f} "
            f"[{_fmt(r['length_lo'])}, {_fmt(r['length_hi'])}] | {_fmt(r['raw_length_m'])} | {it} | "
            f"{r['max_turn_deg']:.1f} | {r['max_curvature']:.5f} | {_pct(r['arrived'])} | {r['time_s']:.2f} | "
            f"{_fmt(r['paper_length_m'], 2)} | {_fmt(r['paper_best_iteration'])} |"
        )
    for scen, v in optimum.items():
        print(f"layer-graph optimum of {scen} (shortest chain, turn limit ignored): {v:.1f} m")


def print_sweep(rows: list[dict]) -> None:
    print("| scenario | parameter | value | success | length m (95 % CI) | raw length m | iteration of best |")
    print("|---|---|---:|---:|---|---:|---:|")
    for r in rows:
        ci = f"{_fmt(r['length_m'], 0)} [{_fmt(r['length_lo'], 0)}, {_fmt(r['length_hi'], 0)}]"
        print(
            f"| {r['scenario']} | {r['param']} | {r['value']:g} | {100 * r['success']:.0f} % | {ci} | "
            f"{_fmt(r['raw_length_m'], 0)} | {_fmt(r['best_iteration'])} |"
        )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--timing", action="store_true", help="(a) time 100 ants x 100 iterations per variant")
    ap.add_argument("--compare", action="store_true", help="(b) Tables 3-4 over seeds, and (d) the convergence PNG")
    ap.add_argument("--sweep", action="store_true", help="(c) the Table 2 sensitivity sweep")
    ap.add_argument("--scenarios", nargs="+", default=list(SCENARIOS), choices=SCENARIOS)
    ap.add_argument("--seeds", type=int, default=10, help="seeds 0..N-1 for the comparison (default 10)")
    ap.add_argument("--sweep-seeds", type=int, default=10, help="seeds 0..N-1 per sweep value (default 10)")
    ap.add_argument("--sweep-scenarios", nargs="+", default=list(SCENARIOS), choices=SCENARIOS)
    ap.add_argument("--timing-scenario", default="eaco-complex", choices=SCENARIOS)
    ap.add_argument("--repeat", type=int, default=3, help="warm timing repeats (default 3)")
    ap.add_argument(
        "--aco-param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a parameter for every ACO variant in --compare (repeatable), e.g. turn_lookahead=False",
    )
    ap.add_argument("--out", type=Path, default=Path("runs/aco"), help="output folder (default runs/aco)")
    args = ap.parse_args(argv)
    if not (args.timing or args.compare or args.sweep):
        args.timing = args.compare = args.sweep = True
    config = {
        "argv": sys.argv[1:] if argv is None else argv,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    if args.timing:
        rows = study.timing(args.timing_scenario, repeat=args.repeat)
        print_timing(rows)
        write_json(args.out / "timing.json", {"config": config, "rows": rows})
    if args.compare:
        seeds = list(range(args.seeds))
        aco_params = parse_params(args.aco_param)
        recs = study.compare(
            args.scenarios, seeds, progress=lambda j: tqdm(j, desc="compare", unit="run"), aco_params=aco_params
        )
        rows = study.summarize(recs)
        optimum = {s: study.graph_optimum(load_scenario(s)) for s in args.scenarios}
        print_summary(rows, optimum)
        cfg = {**config, "seeds": seeds, "scenarios": args.scenarios, "aco_params": aco_params}
        payload = {"config": cfg, "summary": rows, "graph_optimum_m": optimum, "records": recs}
        write_json(args.out / "compare.json", payload)
        aco_convergence_plot(recs, args.out / "convergence.png", optimum)
        print(f"wrote {args.out / 'compare.json'} and {args.out / 'convergence.png'}")
    if args.sweep:
        seeds = list(range(args.sweep_seeds))
        rows = []
        for scen in args.sweep_scenarios:
            rows += study.sweep(scen, seeds, progress=lambda j, s=scen: tqdm(j, desc=f"sweep {s}", unit="value"))
        print_sweep(rows)
        write_json(args.out / "sweep.json", {"config": {**config, "seeds": seeds, "grid": study.SWEEP}, "rows": rows})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
