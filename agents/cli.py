"""Console commands: ``uav-train`` (train an SB3 agent from the YAML configs) and ``uav-compare`` (the main job:
every planner and shipped agent on a test suite, with the report table, CSV and plots)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tqdm import tqdm

from uav_env.cli_util import parse_key_values


def train_main(argv: list[str] | None = None) -> int:
    from agents.train import ENV_IDS, SHAPINGS, TrainConfig, algorithms, export_run, train

    p = argparse.ArgumentParser(prog="uav-train", description=__doc__)
    p.add_argument("--algo", required=True, choices=sorted(algorithms()))
    p.add_argument("--env", required=True, choices=ENV_IDS)
    p.add_argument("--shaping", choices=SHAPINGS, help="potential-based reward shaping from a planner")
    p.add_argument("--bc", metavar="PLANNER", help="pre-train by behaviour cloning on this planner's rollouts")
    p.add_argument("--bc-episodes", type=int, default=20)
    p.add_argument("--timesteps", type=int, required=True)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, required=True, help="run directory (config, curve, checkpoints, model)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    p.add_argument("--eval-freq", type=int, default=10_000, help="timesteps between validation evaluations")
    p.add_argument("--eval-scenarios", type=int, default=5)
    p.add_argument("--checkpoint-freq", type=int, default=10_000)
    p.add_argument("--hyper", action="append", default=[], metavar="KEY=VALUE", help="hyperparameter override")
    p.add_argument("--env-kwarg", action="append", default=[], metavar="KEY=VALUE", help="gym.make option")
    p.add_argument("--export", type=Path, metavar="DIR", help="copy model, config and curve here when done")
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    try:
        cfg = TrainConfig(
            algo=args.algo, env_id=args.env, timesteps=args.timesteps, seed=args.seed,
            env_kwargs=parse_key_values(args.env_kwarg, "--env-kwarg"), shaping=args.shaping, bc=args.bc,
            bc_episodes=args.bc_episodes, eval_freq=args.eval_freq, eval_scenarios=args.eval_scenarios,
            checkpoint_freq=args.checkpoint_freq, hyperparams=parse_key_values(args.hyper, "--hyper"),
        )  # fmt: skip
        if args.resume and not (args.out / "config.yaml").is_file():
            raise ValueError(f"--resume: no run to resume in {args.out} (config.yaml is missing)")
        print(f"training {cfg.algo} on {cfg.env_id}, seed {cfg.seed}, {cfg.timesteps} timesteps -> {args.out}")
        final = train(cfg, args.out, resume=args.resume, progress_bar=not args.no_progress)
        if args.export:
            export_run(args.out, args.export)
            print(f"exported the model, config and learning curve to {args.export}")
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {final}")
    return 0


def compare_main(argv: list[str] | None = None) -> int:
    from agents.compare import MODELS_DIR, clear_cache, model_specs, planner_specs, run_comparison, write_report
    from agents.report import to_markdown
    from agents.suites import suite

    p = argparse.ArgumentParser(prog="uav-compare", description=__doc__)
    p.add_argument("--quick", action="store_true", help="the 6-scenario quick suite (about two minutes)")
    p.add_argument("--suite", default="test", choices=["test", "validation", "quick", "presets"])
    p.add_argument("--n", type=int, help="only the first n scenarios of the suite")
    p.add_argument("--dem", default="jacksboro", help="DEM of the suite's windows (a sample name or a file)")
    p.add_argument("--out", type=Path, help="output directory (default: compare-<suite>)")
    p.add_argument("--models", type=Path, default=MODELS_DIR, help="directory of shipped agents")
    p.add_argument("--no-agents", action="store_true", help="planners and random only")
    p.add_argument("--policies", nargs="+", help="only these policies (names as in the table)")
    p.add_argument("--fresh", action="store_true", help="ignore cached records in --out")
    args = p.parse_args(argv)
    name = "quick" if args.quick else args.suite
    out = args.out or Path(f"compare-{name}")
    try:
        entries = suite(name, dem=args.dem, n=args.n)
        specs = planner_specs() + ([] if args.no_agents else model_specs(args.models))
        if args.policies:
            unknown = sorted(set(args.policies) - {s.name for s in specs})
            if unknown:
                raise ValueError(f"unknown policies {unknown}; available: {[s.name for s in specs]}")
            specs = [s for s in specs if s.name in args.policies]
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.fresh:
        clear_cache(out)
    bar = tqdm(total=len(specs), desc="policies", unit="policy")
    paths: dict = {}

    def progress(policy: str) -> None:
        bar.set_postfix_str(policy)

    records = run_comparison(entries, specs, out, progress=progress, paths=paths)
    bar.update(len(specs))
    bar.close()
    summaries = write_report(records, out)
    print(f"suite {name}: {len(entries)} scenarios over {args.dem}")
    print(to_markdown(summaries))
    _plots(out, summaries, entries, paths, args.models if not args.no_agents else None)
    print(f"wrote {out / 'report.md'}, {out / 'report.csv'} and the plots in {out}")
    return 0


def _plots(out: Path, summaries, entries, paths, models: Path | None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from agents.plots import bars_figure, learning_curves_figure, trajectories_figure
    from uav_env.io import atomic_path

    figures = {"bars.png": bars_figure(summaries)}
    first = entries[0].id
    mine = {policy: p for (policy, sid), p in paths.items() if sid == first}
    if mine:
        figures["trajectories.png"] = trajectories_figure(entries[0].scenario, mine)
    if models is not None and any(models.glob("*/learning_curve.csv")):
        figures["learning_curves.png"] = learning_curves_figure(sorted(models.glob("*")))
    for fname, fig in figures.items():
        with atomic_path(out / fname) as tmp:
            fig.savefig(tmp, dpi=110, format="png")


if __name__ == "__main__":
    raise SystemExit(compare_main())
