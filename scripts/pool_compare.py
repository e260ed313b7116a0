"""Pool the records of several ``uav-compare`` outputs (for instance one per held-out DEM) and compare every policy
with a baseline on the same windows: successes and their share of the baseline's, and the flight time over the
windows both succeed on (the ratio of the means and the mean per-window ratio, with 95 % bootstrap CIs;
``agents.benchmark.report.against_baseline``). Each run's scenario ids are prefixed with its folder's name, so
windows of different runs stay apart; ``--windows START:STOP`` keeps the suite's windows START to STOP - 1 of each
run (a run of ``--n 20`` whose first 10 windows were looked at: ``--windows 10:20`` pools only the fresh ones).
Example (the results page pools three held-out DEMs' runs this way):

    uav-compare --quick --no-agents --out runs/quick
    python scripts/pool_compare.py runs/quick --baseline isaa --windows 0:3
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from agents.benchmark.records import EpisodeRecord, read_records
from agents.benchmark.report import against_baseline
from uav_env.io.atomic import atomic_path


def window_range(text: str) -> range:
    """``"START:STOP"`` as the range of window indices it names; a clear error otherwise."""
    start, sep, stop = text.partition(":")
    try:
        lo, hi = int(start), int(stop)
    except ValueError:
        lo = hi = -1
    if not sep or lo < 0 or hi <= lo:
        raise argparse.ArgumentTypeError(f"--windows must be START:STOP with 0 <= START < STOP, got {text!r}")
    return range(lo, hi)


def window_index(record: EpisodeRecord) -> int:
    """The index of a record's window in its suite (``"wind/012"`` -> 12)."""
    tail = record.scenario.rpartition("/")[2]
    if not tail.isdigit():
        raise ValueError(f"scenario id {record.scenario!r} does not end in a window number ('suite/NNN')")
    return int(tail)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", type=Path, help="uav-compare output folders (each with records.jsonl)")
    ap.add_argument("--baseline", default="isaa-replan", help="the policy compared against (default isaa-replan)")
    only = "only the suite's windows START to STOP - 1 of each run"
    ap.add_argument("--windows", type=window_range, metavar="START:STOP", help=only)
    ap.add_argument("--out", type=Path, help="also write the table to this Markdown file")
    args = ap.parse_args(argv)
    records = []
    for run in args.runs:
        found = read_records(run / "records.jsonl")
        if not found:
            ap.error(f"{run}: no records.jsonl with records (run uav-compare --out {run} first)")
        if args.windows is not None:
            found = [r for r in found if window_index(r) in args.windows]
            if not found:
                ap.error(f"{run}: no records of windows {args.windows.start}:{args.windows.stop}")
        records += [dataclasses.replace(r, scenario=f"{run.name}:{r.scenario}") for r in found]
    table = against_baseline(records, args.baseline)
    windows = len({r.scenario for r in records})
    which = "" if args.windows is None else f" (windows {args.windows.start}-{args.windows.stop - 1} of each)"
    text = f"{windows} windows pooled over {', '.join(r.name for r in args.runs)}{which}\n\n{table}\n"
    print(text, end="")
    if args.out:
        with atomic_path(args.out) as tmp:
            Path(tmp).write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
