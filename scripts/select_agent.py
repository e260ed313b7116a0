"""Model selection on the validation suite (never the test suite): evaluate the best and the final model of each
run directory on the first ``--n`` validation scenarios, print the table, and export the winner (highest success
rate, then highest mean return) with ``agents.training.outputs.export_run``. ``--dem`` pools the validation
windows of several DEMs (for agents trained over several).

    uav-train --algo ppo --env UAVTerrain-v0 --timesteps 100000 --seeds 0-1 --out runs/ppo
    python scripts/select_agent.py runs/ppo/seed_* --n 30 --export agents/models/ppo-continuous
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from tqdm import tqdm


def main(argv: list[str] | None = None) -> int:
    import torch

    from agents.benchmark.evaluate import evaluate_policy_on_suite
    from agents.benchmark.suites import suite
    from agents.loader import algorithms, observation_kwargs, read_model_config
    from agents.training.outputs import export_run

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", type=Path, help="run directories (config.yaml, best_model.zip, model.zip)")
    p.add_argument("--n", type=int, default=30, help="validation scenarios")
    p.add_argument("--export", type=Path, metavar="DIR", help="export the winner here")
    p.add_argument(
        "--dem", nargs="+", default=["jacksboro"], metavar="DEM",
        help="DEMs of the validation windows (sample names or files): --n windows of each, pooled",
    )  # fmt: skip
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    entries = [e for dem in args.dem for e in suite("validation", dem=dem, n=args.n)]
    candidates = [(d, which) for d in args.runs for which in ("best", "final")]
    rows = []
    for d, which in tqdm(candidates, desc="candidates", unit="model"):
        f = d / ("best_model.zip" if which == "best" else "model.zip")
        if not f.is_file():
            continue
        try:
            cfg = read_model_config(d)
        except ValueError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        model = algorithms()[cfg["algo"]].load(f, device="cpu")
        recs = evaluate_policy_on_suite(model, str(d), entries, cfg["env_id"], env_kwargs=observation_kwargs(cfg))
        rows.append((float(np.mean([r.success for r in recs])), float(np.mean([r.episode_return for r in recs])),
                     d, which))  # fmt: skip
    if not rows:
        print("error: no model files in the given run directories", file=sys.stderr)
        return 2
    print(f"| run | model | validation success ({len(entries)}) | mean return |\n|---|---|---:|---:|")
    for sr, ret, d, which in rows:
        print(f"| {d} | {which} | {sr:.3f} | {ret:.1f} |")
    sr, ret, d, which = max(rows, key=lambda r: (r[0], r[1]))
    print(f"winner: {d} ({which}), success {sr:.3f}, mean return {ret:.1f}")
    if args.export:
        export_run(d, args.export, which=which)
        print(f"exported to {args.export}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
