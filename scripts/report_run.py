"""Write a training run's learning curve (validation success and return against env steps and wall time) as a
Markdown table with the run's config, so that results pages quote the run itself rather than numbers copied by
hand. Example:

    uav-train --algo ppo --env UAVTerrain-v0 --timesteps 100000 --out runs/recipe
    python scripts/report_run.py runs/recipe --title "Recipe on the native layout" --out docs/results/recipe.md
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import yaml

from uav_env.io.atomic import atomic_path


def curve_markdown(run_dir: Path, title: str, command: str | None) -> str:
    """The Markdown page of ``run_dir``'s ``learning_curve.csv`` and ``config.yaml``."""
    with open(run_dir / "learning_curve.csv") as f:
        rows = list(csv.DictReader(f))
    cfg = yaml.safe_load((run_dir / "config.yaml").read_text())
    lines = [f"# {title}", ""]
    if command:
        lines += [f"Trained by `{command}`.", ""]
    conf = cfg["config"]
    lines += [
        f"algo `{conf['algo']}` on `{conf['env_id']}`, seed {conf['seed']}, shaping `{conf.get('shaping')}`, "
        f"bc `{conf.get('bc')}` ({conf.get('bc_episodes')} episodes, {conf.get('dagger_rounds')} DAgger rounds"
        + (f", expert `{conf['bc_expert']}`" if conf.get("bc_expert") else "")
        + "), "
        f"layout `{conf.get('vec', 'dummy')}`; env options `{conf.get('env_kwargs')}`; hyperparameters "
        f"`{cfg.get('resolved_hyperparams')}`. Validation: {conf.get('eval_scenarios')} windows pooled over the "
        "training DEMs; wall time from the start of the run (pool, cloning and DAgger included).",
    ]
    mixed = bool(rows) and all(r.get("success_plain") not in (None, "") for r in rows)  # a shield mix's run
    if mixed:
        lines[-1] += " With the shield in part of the envs each window is flown plain and shielded."
    anchored = any(r.get("anchor_mse") not in (None, "") for r in rows)  # a run with shield_anchor
    if anchored:
        lines[-1] += (
            " Anchor: the mean squared distance of the shielded actions from the start policy's when the update's "
            "anchor step began."
        )
    lines += [
        "",
        "| env steps | wall time (s) | validation success | mean return |"
        + (" plain | shielded |" if mixed else "")
        + (" anchor |" if anchored else ""),
        "|---:|---:|---:|---:|" + ("---:|---:|" if mixed else "") + ("---:|" if anchored else ""),
    ]
    for r in rows:
        wall = r.get("wall_s") or "-"
        steps, success, ret = float(r["timesteps"]), float(r["success_rate"]), float(r["mean_return"])
        both = f" {float(r['success_plain']):.2f} | {float(r['success_shielded']):.2f} |" if mixed else ""
        if anchored:
            both += f" {float(r['anchor_mse']):.2e} |" if r.get("anchor_mse") not in (None, "") else " - |"
        lines.append(f"| {steps:,.0f} | {wall} | {success:.2f} | {ret:.1f} |{both}")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run_dir", type=Path, help="a uav-train run directory (learning_curve.csv, config.yaml)")
    p.add_argument("--title", default="Learning curve")
    p.add_argument("--command", help="the uav-train command that made the run (quoted on the page)")
    p.add_argument("--out", type=Path, required=True, help="Markdown file written (atomically)")
    args = p.parse_args(argv)
    for name in ("learning_curve.csv", "config.yaml"):
        if not (args.run_dir / name).is_file():
            p.error(f"{args.run_dir / name} is missing: not a uav-train run directory")
    text = curve_markdown(args.run_dir, args.title, args.command)
    with atomic_path(args.out) as tmp:
        tmp.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
