"""``uav-compare``: the main job, every planner and shipped agent on a test suite, with the report table, CSV and
plots, in a local process pool (``--workers N``) or as Ray tasks (``--ray ADDRESS``).

A user's error (a bad argument value, a missing or corrupt input file, an output that cannot be written, a run
directory in use by another run) is one line on stderr and exit status 2; every output path is checked before
any episode runs.

Examples: ``uav-compare --quick``; ``uav-compare --suite test --n 20 --dem ../shared/data/dem/N44W072.hgt
--policies isaa ppo-continuous random --out runs/compare-n44w072`` (a held-out tile);
``uav-compare --suite presets --no-agents``. Each example is run by ``tests/scripts/test_help_examples.py``."""

from __future__ import annotations

import argparse
from pathlib import Path

from tqdm import tqdm

from agents.cli_args import add_parallel_arguments
from uav_env.io.cli_errors import check_writable, user_errors_exit_2

DEFAULT_DEM = "jacksboro"
OUTPUT_FILES = ("records.jsonl", "manifest.json", "report.md", "report.csv")
OUTPUT_FILES += ("bars.png", "trajectories.png", "learning_curves.png")


@user_errors_exit_2("uav-compare")
def main(argv: list[str] | None = None) -> int:
    from agents.benchmark.compare import (
        MODELS_DIR,
        run_comparison,
        write_report,
    )
    from agents.benchmark.records import run_lock
    from agents.benchmark.report import to_markdown
    from agents.benchmark.suites import SUITES, suite, write_wind_table
    from agents.loader import TRUST_NOTE

    p = argparse.ArgumentParser(
        prog="uav-compare", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--quick", action="store_true", help="the 6-scenario quick suite (about two minutes)")
    suites = ["test", "validation", "quick", "drift", "wind", "drift-wind", "presets", "gfs"]
    p.add_argument("--suite", default="test", choices=suites)
    p.add_argument(
        "--n",
        type=int,
        help="the first n scenarios of the suite; beyond its standard count (30 for wind) a generated suite adds "
        "fresh windows, the first ones unchanged (up to 1000)",
    )
    p.add_argument(
        "--first",
        type=int,
        default=0,
        metavar="K",
        help="fly windows K..n-1 of the first n only (a fresh set beyond windows already flown, e.g. --first 200 "
        "--n 280); default 0",
    )
    dem_help = f"DEM of the suite's windows (a sample name or a file; default {DEFAULT_DEM}); not with presets"
    p.add_argument("--dem", help=dem_help)
    p.add_argument(
        "--window-km",
        metavar="W[,H]",
        help="the windows' width (and height) in km (default: the suite's 10 x 10 km, fitted to a smaller --dem)",
    )
    p.add_argument("--out", type=Path, help="output directory (default: compare-<suite>)")
    p.add_argument("--models", type=Path, default=MODELS_DIR, help=f"directory of shipped agents ({TRUST_NOTE})")
    p.add_argument("--no-agents", action="store_true", help="planners and random only")
    p.add_argument(
        "--shield",
        type=int,
        default=0,
        metavar="LEGS",
        help="also fly each continuous agent with the env's safety shield of LEGS legs of look-ahead (<name>+shield)",
    )
    p.add_argument(
        "--policies",
        nargs="+",
        help="only these policies (names as in the table; with --shield, an agent's name also selects its +shield row)",
    )
    p.add_argument(
        "--turbulence",
        choices=["light", "moderate", "severe"],
        help="every policy flies through Dryden turbulence of this severity (the env's turbulence=; seeded)",
    )
    p.add_argument(
        "--gusts",
        type=float,
        metavar="PER_MIN",
        help="every policy meets discrete 1 - cos gusts arriving at this rate per minute (the env's gusts=; seeded)",
    )
    p.add_argument("--fresh", action="store_true", help="recompute the cached records of the policies run")
    p.add_argument("--html", type=Path, metavar="FILE", help="also write an interactive 3D page (extra html)")
    add_parallel_arguments(p, "(policy, scenario) episodes")
    args = p.parse_args(argv)
    name = "quick" if args.quick else args.suite
    out = args.out or Path(f"compare-{name}")
    # every output before the work: the run directory, the files written in it, the page
    check_writable(out, "--out", directory=True)
    for fname in OUTPUT_FILES:
        if out.is_dir():
            check_writable(out / fname, f"--out {out}:")
    if args.html is not None:
        if args.html.suffix.lower() not in (".html", ".htm"):
            raise ValueError(f"--html {str(args.html)!r} must end in .html or .htm (it is written as an HTML page)")
        check_writable(args.html, "--html")
        from uav_env.viz.html import plotly_go

        try:
            plotly_go()
        except ImportError as exc:
            raise ImportError(f"--html: {exc}") from None
    fixed = name in ("presets", "gfs")  # suites of presets, each on its own terrain
    if fixed and args.dem is not None:
        raise ValueError(
            f"--dem {args.dem!r} does not apply to --suite {name} (each preset has its own terrain); "
            "leave --dem out, or use a generated suite (test, validation, quick, drift, wind, drift-wind)"
        )
    dem = args.dem if args.dem is not None else DEFAULT_DEM
    window = None if args.window_km is None else _window_km(args.window_km)
    if fixed and window is not None:
        raise ValueError(f"--window-km {args.window_km!r} does not apply to --suite presets (each has its terrain)")
    if not fixed:
        from agents.benchmark.suites import window_for

        window_m, note = window_for(name, dem, window)
        if note:
            print(f"note: {note}")
        window = window_m if (window is not None or note) else None
    entries = suite(name, dem=None if fixed else dem, n=args.n, window_m=window)
    if not 0 <= args.first < len(entries):
        raise ValueError(
            f"--first {args.first} must be in [0, {len(entries)}): the suite has {len(entries)} windows here "
            "(--n sets how many; --first skips that many of them)"
        )
    entries = entries[args.first :]
    windy = any(e.scenario.wind_fields for e in entries)
    specs = policy_specs(args, name in SUITES and SUITES[name].drift_speed_mps[1] > 0, windy)
    bar: tqdm | None = None
    paths: dict = {}

    def progress(done: int, total: int, policy: str) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=total, desc="episodes", unit="episode")
        bar.set_postfix_str(policy)
        bar.update(done - bar.n)

    out.mkdir(parents=True, exist_ok=True)
    with run_lock(out):  # the records, the report and the pictures of one run at a time
        try:
            kw = {"progress": progress, "paths": paths, "workers": args.workers, "ray_address": args.ray}
            records = run_comparison(entries, specs, out, fresh=args.fresh, locked=True, **kw)
        except ConnectionError as exc:  # no Ray cluster at --ray
            raise ConnectionError(f"--ray {args.ray}: {exc}") from None
        finally:
            if bar is not None:
                bar.close()
        summaries = write_report(records, out)
        if windy:
            print(f"wrote {write_wind_table(records, entries, out)}")
        where = "each preset's own terrain" if fixed else dem
        print(f"suite {name}: {len(entries)} scenarios over {where}")
        print(to_markdown(summaries))
        _plots(out, summaries, entries, paths, args.models if not args.no_agents else None)
        print(f"wrote {out / 'report.md'}, {out / 'report.csv'} and the plots in {out}")
        if args.html is not None:
            from agents.benchmark.html_report import write_compare_html

            print(f"wrote {write_compare_html(args.html, entries, summaries, paths)}")
    return 0


def policy_specs(args: argparse.Namespace, drifting: bool, windy: bool) -> list:
    """The policies ``args`` asks for on a suite (``drifting``: its cells drift; ``windy``: it has wind), with the
    weather every one of them meets; the models flown are read here, before any episode runs."""
    from agents.benchmark.compare import (
        check_models,
        model_specs,
        planner_specs,
        select_policies,
        weather_options,
        with_env_options,
    )

    specs = planner_specs(drifting, windy) + ([] if args.no_agents else model_specs(args.models, args.shield))
    if not args.no_agents:  # the agents' learning curves are drawn at the end: read them now
        from agents.benchmark.plots import read_learning_curve

        for f in sorted(args.models.glob("*/learning_curve.csv")):
            read_learning_curve(f)
    weather = weather_options(args.turbulence, args.gusts)
    if weather:
        specs = with_env_options(specs, weather)
    if args.policies:
        specs = select_policies(specs, args.policies, args.shield)
    check_models(specs)  # only the models flown are read, before any episode runs
    return specs


def _window_km(text: str) -> tuple[float, float]:
    """``--window-km W[,H]`` in metres (H = W when left out)."""
    try:
        parts = [float(v) for v in text.split(",")]
    except ValueError:
        parts = []
    if len(parts) not in (1, 2) or not all(0 < v < float("inf") for v in parts):
        raise ValueError(f"--window-km {text!r} must be W or W,H: kilometres > 0 (e.g. 4 or 5,4)")
    w = parts[0] * 1000.0
    return (w, parts[1] * 1000.0 if len(parts) == 2 else w)


def _plots(out: Path, summaries, entries, paths, models: Path | None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from agents.benchmark.plots import bars_figure, learning_curves_figure, trajectories_figure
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
        plt.close(fig)  # pyplot keeps every figure it made until closed (a caller running many comparisons)


if __name__ == "__main__":
    raise SystemExit(main())
