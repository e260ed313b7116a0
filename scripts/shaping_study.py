"""What the planners' help buys: train every condition of ``agents.study.CONDITIONS`` over several seeds, then
print the table of steps to 80 % validation success (with bootstrap CIs over seeds) and draw the learning
curves (mean and band over seeds).

    python scripts/shaping_study.py --seeds 0-2 --timesteps 150000 --workers 2 --out runs/study

Finished runs (a ``model.zip`` in the run directory) are skipped, so an interrupted study resumes; ``--report``
only summarises what is there.
"""

from __future__ import annotations

import argparse
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from tqdm import tqdm


def _run(condition: str, seed: int, timesteps: int, out: str) -> str:
    import torch

    torch.set_num_threads(1)
    from agents.study import condition_config
    from agents.train import train

    run_dir = Path(out) / condition / f"seed_{seed}"
    resume = (run_dir / "state.json").is_file()
    train(condition_config(condition, seed, timesteps), run_dir, resume=resume)
    return f"{condition}/seed_{seed}"


def parse_seeds(spec: str) -> list[int]:
    """``"0-2,5"`` -> [0, 1, 2, 5]."""
    seeds: list[int] = []
    try:
        for part in spec.split(","):
            a, _, b = part.partition("-")
            seeds += list(range(int(a), int(b) + 1)) if b else [int(a)]
    except ValueError:
        raise ValueError(f"--seeds {spec!r}: expected integers and ranges like 0-2,5") from None
    return seeds


def main(argv: list[str] | None = None) -> int:
    from agents.study import CONDITIONS

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, default=Path("runs/study"))
    p.add_argument("--seeds", default="0-2")
    p.add_argument("--timesteps", type=int, default=150_000)
    p.add_argument("--conditions", nargs="+", default=list(CONDITIONS), choices=list(CONDITIONS))
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--threshold", type=float, default=0.8, help="validation success rate to reach")
    p.add_argument("--report", action="store_true", help="only summarise the runs already in --out")
    args = p.parse_args(argv)
    try:
        seeds = parse_seeds(args.seeds)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if not args.report:
        jobs = [
            (c, s) for s in seeds for c in args.conditions if not (args.out / c / f"seed_{s}" / "model.zip").is_file()
        ]
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            futures = [pool.submit(_run, c, s, args.timesteps, str(args.out)) for c, s in jobs]
            for f in tqdm(as_completed(futures), total=len(futures), desc="runs", unit="run"):
                f.result()
    report(args.out, args.threshold)
    return 0


def report(out: Path, threshold: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from agents.plots import study_curves_figure
    from agents.study import summarise, to_markdown
    from uav_env.io import atomic_path

    summaries = summarise(out, threshold)
    table = to_markdown(summaries, threshold)
    print(table)
    with atomic_path(out / "study.md") as tmp:
        tmp.write_text(table + "\n")
    fig = study_curves_figure(out)
    with atomic_path(out / "study_curves.png") as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    print(f"wrote {out / 'study.md'} and {out / 'study_curves.png'}")


if __name__ == "__main__":
    raise SystemExit(main())
