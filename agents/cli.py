"""Console commands: ``uav-train`` (train an SB3 agent from the YAML configs; ``--seeds`` for one run per seed)
and ``uav-compare`` (the main job: every planner and shipped agent on a test suite, with the report table, CSV
and plots). Both run their jobs in a local process pool (``--workers N``) or as Ray tasks (``--ray ADDRESS``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from tqdm import tqdm

from agents.parallel import MissingExtraError
from uav_env.io.cli_args import parse_key_values

if TYPE_CHECKING:
    from agents.train import TrainConfig


def train_main(argv: list[str] | None = None) -> int:
    from agents.train import ENV_IDS, SHAPINGS, TrainConfig, algorithms, export_run, train

    p = argparse.ArgumentParser(prog="uav-train", description=__doc__)
    p.add_argument("--algo", required=True, choices=sorted(algorithms()))
    p.add_argument("--env", required=True, choices=ENV_IDS)
    p.add_argument("--shaping", choices=SHAPINGS, help="potential-based reward shaping from a planner")
    p.add_argument("--bc", metavar="PLANNER", help="pre-train by behaviour cloning on this planner's rollouts")
    p.add_argument("--bc-episodes", type=int, default=20, help="demonstration episodes (and per DAgger round)")
    p.add_argument("--dagger-rounds", type=int, default=0, help="rounds of DAgger after cloning (needs --bc)")
    p.add_argument("--timesteps", type=int, required=True)
    seeds = p.add_mutually_exclusive_group()
    seeds.add_argument("--seed", type=int, default=0, help="the seed of a single run in --out")
    seeds.add_argument(
        "--seeds", metavar="SPEC", help="one run per seed into --out/seed_<k>/ (e.g. 0-9 or 0-2,5); finished runs "
        "are skipped and interrupted ones resume",
    )  # fmt: skip
    _add_parallel_arguments(p, "training runs (with --seeds)")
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
            bc_episodes=args.bc_episodes, dagger_rounds=args.dagger_rounds, eval_freq=args.eval_freq,
            eval_scenarios=args.eval_scenarios, checkpoint_freq=args.checkpoint_freq,
            hyperparams=parse_key_values(args.hyper, "--hyper"),
        )  # fmt: skip
        if args.seeds is not None:
            return _train_seeds(cfg, args)
        if args.workers is not None or args.ray is not None:
            raise ValueError("--workers and --ray run several seeds: give --seeds (e.g. --seeds 0-4)")
        if args.resume and not (args.out / "config.yaml").is_file():
            raise ValueError(f"--resume: no run to resume in {args.out} (config.yaml is missing)")
        print(f"training {cfg.algo} on {cfg.env_id}, seed {cfg.seed}, {cfg.timesteps} timesteps -> {args.out}")
        from agents.parallel import single_threaded

        with single_threaded():  # one torch thread, as in --seeds runs: the same seed gives the same weights
            final = train(cfg, args.out, resume=args.resume, progress_bar=not args.no_progress)
        if args.export:
            export_run(args.out, args.export)
            print(f"exported the model, config and learning curve to {args.export}")
    except (ValueError, FileNotFoundError, MissingExtraError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ConnectionError as exc:  # no Ray cluster at --ray
        print(f"error: --ray {args.ray}: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {final}")
    return 0


def _train_seeds(cfg: TrainConfig, args: argparse.Namespace) -> int:
    """``uav-train --seeds``: one run per seed (errors propagate to ``train_main``)."""
    from agents.parallel import default_workers, parse_seeds, seed_dir, train_seeds

    try:
        seeds = parse_seeds(args.seeds)
    except ValueError as exc:
        raise ValueError(f"--seeds: {exc}") from None
    if args.export:
        raise ValueError("--export copies one run: use it with --seed, or export_run() a seed_<k> directory")
    where = f"Ray at {args.ray}" if args.ray else f"{args.workers or default_workers(len(seeds))} worker(s)"
    print(f"training {cfg.algo} on {cfg.env_id}, seeds {seeds}, {cfg.timesteps} timesteps each, on {where}")
    bar = tqdm(total=len(seeds), desc="runs", unit="run", disable=args.no_progress)

    def done(seed: int, path: Path) -> None:
        bar.update(1)
        bar.set_postfix_str(f"seed {seed}")

    try:
        finals = train_seeds(cfg, seeds, args.out, workers=args.workers, ray_address=args.ray, on_done=done)
    finally:
        bar.close()
    for seed, final in zip(seeds, finals, strict=True):
        print(f"seed {seed}: {final}")
    print(f"wrote {len(finals)} runs under {args.out} ({seed_dir(args.out, seeds[0]).name}, ...)")
    return 0


def _add_parallel_arguments(p: argparse.ArgumentParser, what: str) -> None:
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--workers", type=_positive_int, metavar="N",
        help=f"local processes running the {what} (default: one per usable CPU, at most one per job; 1: in this "
        "process)",
    )  # fmt: skip
    g.add_argument(
        "--ray", metavar="ADDRESS", help=f"run the {what} as Ray tasks on ray.init(address=ADDRESS): 'auto' (a "
        "running cluster), 'local' (start one here) or host:port; needs the ray extra",
    )  # fmt: skip


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer >= 1")
    return value


def compare_main(argv: list[str] | None = None) -> int:
    from agents.compare import MODELS_DIR, clear_cache, model_specs, planner_specs, run_comparison, write_report
    from agents.report import to_markdown
    from agents.suites import SUITES, suite

    p = argparse.ArgumentParser(prog="uav-compare", description=__doc__)
    p.add_argument("--quick", action="store_true", help="the 6-scenario quick suite (about two minutes)")
    p.add_argument("--suite", default="test", choices=["test", "validation", "quick", "drift", "presets"])
    p.add_argument("--n", type=int, help="only the first n scenarios of the suite")
    p.add_argument("--dem", default="jacksboro", help="DEM of the suite's windows (a sample name or a file)")
    p.add_argument("--out", type=Path, help="output directory (default: compare-<suite>)")
    p.add_argument("--models", type=Path, default=MODELS_DIR, help="directory of shipped agents")
    p.add_argument("--no-agents", action="store_true", help="planners and random only")
    p.add_argument("--policies", nargs="+", help="only these policies (names as in the table)")
    p.add_argument("--fresh", action="store_true", help="ignore cached records in --out")
    p.add_argument("--html", type=Path, metavar="FILE", help="also write an interactive 3D page (extra html)")
    _add_parallel_arguments(p, "(policy, scenario) episodes")
    args = p.parse_args(argv)
    name = "quick" if args.quick else args.suite
    out = args.out or Path(f"compare-{name}")
    try:
        entries = suite(name, dem=args.dem, n=args.n)
        drifting = name in SUITES and SUITES[name].drift_speed_mps[1] > 0
        specs = planner_specs(drifting) + ([] if args.no_agents else model_specs(args.models))
        if args.policies:
            unknown = sorted(set(args.policies) - {s.name for s in specs})
            if unknown:
                raise ValueError(f"unknown policies {unknown}; available: {[s.name for s in specs]}")
            specs = [s for s in specs if s.name in args.policies]
    except (ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.html is not None:  # fail before any episode runs
        from uav_env.viz.html import plotly_go

        try:
            plotly_go()
        except ImportError as exc:
            print(f"error: --html: {exc}", file=sys.stderr)
            return 2
    if args.fresh:
        clear_cache(out)
    bar: tqdm | None = None
    paths: dict = {}

    def progress(done: int, total: int, policy: str) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=total, desc="episodes", unit="episode")
        bar.set_postfix_str(policy)
        bar.update(done - bar.n)

    try:
        records = run_comparison(
            entries, specs, out, progress=progress, paths=paths, workers=args.workers, ray_address=args.ray
        )
    except MissingExtraError as exc:  # --ray without the extra
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ConnectionError as exc:  # no Ray cluster at --ray
        print(f"error: --ray {args.ray}: {exc}", file=sys.stderr)
        return 2
    finally:
        if bar is not None:
            bar.close()
    summaries = write_report(records, out)
    print(f"suite {name}: {len(entries)} scenarios over {args.dem}")
    print(to_markdown(summaries))
    _plots(out, summaries, entries, paths, args.models if not args.no_agents else None)
    print(f"wrote {out / 'report.md'}, {out / 'report.csv'} and the plots in {out}")
    if args.html is not None:
        from agents.html_report import write_compare_html

        print(f"wrote {write_compare_html(args.html, entries, summaries, paths)}")
    return 0


def _plots(out: Path, summaries, entries, paths, models: Path | None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from agents.plots import bars_figure, learning_curves_figure, trajectories_figure
    from uav_env.io.atomic import atomic_path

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
