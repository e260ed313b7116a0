"""Collect ``uav-compare`` reports of several tiles into one held-out table: per tile and policy, success with its
95 % CI, the share of ISAA's successes, and the cost ratio against ISAA on the windows both solve. Example:

    uav-compare --suite test --n 20 --dem ../shared/data/dem/N44W072.hgt --out cmp/N44W072   # one per held-out tile
    uav-compare --suite test --n 20 --dem ../shared/data/dem/N46E008.tif --out cmp/N46E008
    python scripts/heldout_table.py --run N44W072=cmp/N44W072 --run N46E008=cmp/N46E008 \\
        --out docs/results/agents.md --title "Held-out tiles"

``--wide POLICY ...`` gives one row per policy and one column per tile (the README's table); ``--relief-buckets
800 1500`` the success per window relief bucket, pooled over the runs' windows.
"""

from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
import re
from pathlib import Path

from uav_env.io.atomic import atomic_path


def read_report(out_dir: Path) -> dict[str, dict[str, str]]:
    """``report.csv`` of a ``uav-compare`` output directory, by policy."""
    with open(out_dir / "report.csv") as f:
        return {row["policy"]: row for row in csv.DictReader(f)}


def table(runs: list[tuple[str, Path]]) -> list[str]:
    """Markdown rows: tile, policy, episodes, success [CI], success / ISAA's, cost / ISAA."""
    lines = [
        "| tile | policy | episodes | success (95 % CI) | share of ISAA's successes | cost / ISAA |",
        "|---|---|---:|---|---:|---:|",
    ]
    for tile, out_dir in runs:
        rows = read_report(out_dir)
        isaa = float(rows["isaa"]["success_rate"]) if "isaa" in rows else float("nan")
        for name, r in rows.items():
            s = float(r["success_rate"])
            share = s / isaa if isaa > 0 else float("nan")
            ci = f"{s:.2f} [{float(r['success_lo']):.2f}, {float(r['success_hi']):.2f}]"
            cost = float(r["cost_ratio_isaa"])
            lines.append(f"| {tile} | {name} | {r['episodes']} | {ci} | {share:.2f} | {cost:.3f} |")
    return lines


def wide_table(runs: list[tuple[str, Path]], policies: list[str] | None = None) -> list[str]:
    """Markdown rows: one per policy (``policies`` in that order, else every policy of the first run), one column
    per tile: success, and its cost / ISAA over the windows both solve ("-" where the policy was not flown)."""
    reports = [(tile, read_report(d)) for tile, d in runs]
    names = policies or list(reports[0][1])
    lines = ["| policy | " + " | ".join(tile for tile, _ in reports) + " |", "|---|" + "---:|" * len(reports)]
    for name in names:
        cells = []
        for _, rows in reports:
            r = rows.get(name)
            cells.append("-" if r is None else f"{float(r['success_rate']):.2f} at {float(r['cost_ratio_isaa']):.2f}x")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines


RELIEF = re.compile(r"terrain (-?\d+)-(-?\d+) m")


def window_relief_m(out_dir: Path) -> dict[str, float]:
    """Relief (highest minus lowest terrain height, m) of each scenario of a ``uav-compare`` directory, read from
    its manifest (the scenarios' ``Scenario.summary``)."""
    manifest = json.loads((out_dir / "manifest.json").read_text())
    out = {}
    for sid, fingerprint in manifest["scenarios"].items():
        m = RELIEF.search(fingerprint)
        if m is None:
            raise ValueError(f"{out_dir}/manifest.json: scenario {sid!r} has no 'terrain LOW-HIGH m' in its summary")
        out[sid] = float(m.group(2)) - float(m.group(1))
    return out


def relief_table(runs: list[tuple[str, Path]], edges: list[float], policies: list[str]) -> list[str]:
    """Markdown rows: success of each policy per relief bucket (``edges`` in m), pooled over the runs' windows."""
    bounds = [-math.inf, *sorted(edges), math.inf]
    buckets = list(itertools.pairwise(bounds))
    wins: dict[tuple[int, str], list[bool]] = {}
    windows = [0] * len(buckets)
    for _, d in runs:
        relief = window_relief_m(d)
        last = {}
        for line in (d / "records.jsonl").read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                last[(r["policy"], r["scenario"])] = bool(r["success"])
        for sid, rel in relief.items():
            b = next(n for n, (lo, hi) in enumerate(buckets) if lo <= rel < hi)
            windows[b] += 1
            for name in policies:
                if (name, sid) in last:
                    wins.setdefault((b, name), []).append(last[(name, sid)])

    def label(lo: float, hi: float) -> str:
        return f"< {hi:.0f} m" if lo == -math.inf else f">= {lo:.0f} m" if hi == math.inf else f"{lo:.0f}-{hi:.0f} m"

    lines = [
        "| policy | "
        + " | ".join(f"{label(lo, hi)} ({n})" for (lo, hi), n in zip(buckets, windows, strict=True))
        + " |",
        "|---|" + "---:|" * len(buckets),
    ]
    for name in policies:
        cells = []
        for b in range(len(buckets)):
            got = wins.get((b, name), [])
            cells.append(f"{sum(got) / len(got):.2f}" if got else "-")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--run", action="append", required=True, metavar="TILE=DIR", help="a tile and its compare dir")
    p.add_argument("--out", type=Path, required=True, help="Markdown file written (atomically)")
    p.add_argument("--title", default="Held-out tiles")
    p.add_argument("--note", default="", help="a paragraph under the title (the commands, what was held out)")
    p.add_argument(
        "--wide",
        nargs="*",
        metavar="POLICY",
        help="one row per policy and one column per tile (success at cost / ISAA), e.g. for the README; the "
        "policies named, in that order (all of the first run's when none are)",
    )
    p.add_argument(
        "--relief-buckets",
        nargs="+",
        type=float,
        metavar="M",
        help="instead: success per window relief bucket (edges in m), pooled over the runs' windows, for the "
        "--wide policies (all of the first run's when none are named)",
    )
    args = p.parse_args(argv)
    runs = []
    for spec in args.run:
        tile, sep, d = spec.partition("=")
        if not sep or not (Path(d) / "report.csv").is_file():
            p.error(f"--run {spec!r} must be TILE=DIR with DIR/report.csv (a uav-compare output)")
        runs.append((tile, Path(d)))
    if args.relief_buckets:
        rows = relief_table(runs, args.relief_buckets, args.wide or list(read_report(runs[0][1])))
    else:
        rows = table(runs) if args.wide is None else wide_table(runs, args.wide or None)
    lines = [f"# {args.title}", "", *([args.note, ""] if args.note else []), *rows]
    text = "\n".join(lines) + "\n"
    with atomic_path(args.out) as tmp:
        tmp.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
