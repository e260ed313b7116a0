"""``uav-compare``: the main job, every planner and shipped agent on a test suite, with the report table, CSV and
plots, in a local process pool (``--workers N``) or as Ray tasks (``--ray ADDRESS``)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from tqdm import tqdm

from agents.cli import add_parallel_arguments
from agents.parallel import MissingExtraError

if TYPE_CHECKING:
    pass


def main(argv: list[str] | None = None) -> int:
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
    add_parallel_arguments(p, "(policy, scenario) episodes")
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
    raise SystemExit(main())
