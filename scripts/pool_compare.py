"""Pool the records of several ``uav-compare`` outputs (for instance one per held-out DEM) and compare every policy
with a baseline on the same windows: successes and their share of the baseline's, and the flight time over the
windows both succeed on (the ratio of the means and the mean per-window ratio, with 95 % bootstrap CIs;
``agents.benchmark.report.against_baseline``). Each run's scenario ids are prefixed with its folder's name, so
windows of different runs stay apart. Example (the results page pools three held-out DEMs' runs this way):

    uav-compare --quick --no-agents --out runs/quick
    python scripts/pool_compare.py runs/quick --baseline isaa
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from agents.benchmark.records import read_records
from agents.benchmark.report import against_baseline
from uav_env.io.atomic import atomic_path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", type=Path, help="uav-compare output folders (each with records.jsonl)")
    ap.add_argument("--baseline", default="isaa-replan", help="the policy compared against (default isaa-replan)")
    ap.add_argument("--out", type=Path, help="also write the table to this Markdown file")
    args = ap.parse_args(argv)
    records = []
    for run in args.runs:
        found = read_records(run / "records.jsonl")
        if not found:
            ap.error(f"{run}: no records.jsonl with records (run uav-compare --out {run} first)")
        records += [dataclasses.replace(r, scenario=f"{run.name}:{r.scenario}") for r in found]
    table = against_baseline(records, args.baseline)
    windows = len({r.scenario for r in records})
    text = f"{windows} windows pooled over {', '.join(r.name for r in args.runs)}\n\n{table}\n"
    print(text, end="")
    if args.out:
        with atomic_path(args.out) as tmp:
            Path(tmp).write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
