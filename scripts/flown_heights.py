"""How high each policy flies above the terrain, and into what wind: on a suite's windows where every policy named
succeeds, the mean height above ground of the flown paths' vertices, the mean wind along track (the forecast wind
at each leg's midpoint along the leg's direction, m/s; negative: a headwind), the same height over the legs flown
into a headwind stronger than ``--headwind`` m/s, and the mean flight time. In a sheared wind (it grows with the
height) a policy that climbs higher into a headwind is slower: this table says where one loses time to another.
Re-flies the episodes as ``uav-compare`` does (same seeds, same turbulence and gusts; its records cached in
``--out``). Example:

    python scripts/flown_heights.py --suite wind --n 2 --policies isaa isaa-blind --out runs/heights
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from tqdm import tqdm

from agents.benchmark.cli import policy_specs
from agents.benchmark.compare import MODELS_DIR, run_comparison
from agents.benchmark.suites import SUITES, suite
from uav_env.io.atomic import atomic_path


def path_heights(scenario, path: np.ndarray, headwind_mps: float) -> tuple[float, float, float]:
    """(mean height above ground of the vertices m, mean along-track forecast wind m/s, mean height above ground
    of the midpoints of the legs whose along-track wind is below -headwind_mps (NaN when none)) of an (N, 3)
    flown path over ``scenario``."""
    agl = scenario.clearance_at(path)
    legs = np.diff(path, axis=0)
    length = np.linalg.norm(legs[:, :2], axis=1)
    keep = length > 1e-9
    mid = 0.5 * (path[1:] + path[:-1])[keep]
    along = np.einsum("ij,ij->i", scenario.forecast_wind(mid)[:, :2], legs[keep, :2] / length[keep, None])
    mid_agl = scenario.clearance_at(mid)
    into = along < -headwind_mps
    return float(agl.mean()), float(along.mean()), float(mid_agl[into].mean()) if into.any() else float("nan")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--suite", default="wind", choices=sorted(n for n in SUITES if n not in ("presets", "gfs")))
    ap.add_argument("--dem", default="jacksboro", help="DEM of the windows (a sample name or a file)")
    ap.add_argument("--n", type=int, default=10, help="the suite's first n windows")
    ap.add_argument("--policies", nargs="+", required=True, help="the policies compared (names as uav-compare's)")
    ap.add_argument("--shield", type=int, default=0, metavar="LEGS", help="as uav-compare's --shield")
    ap.add_argument("--turbulence", choices=["light", "moderate", "severe"], help="as uav-compare's")
    ap.add_argument("--gusts", type=float, metavar="PER_MIN", help="as uav-compare's")
    ap.add_argument("--headwind", type=float, default=5.0, help="the headwind (m/s) of the last column (default 5)")
    ap.add_argument("--workers", type=int, default=None, help="local processes (default: one per usable CPU)")
    ap.add_argument("--out", type=Path, required=True, help="run folder (records cached there) and heights.md")
    args = ap.parse_args(argv)
    if args.n < 1:
        ap.error(f"--n must be >= 1, got {args.n}")
    entries = suite(args.suite, dem=args.dem, n=args.n)
    windy = any(e.scenario.wind_fields for e in entries)
    ns = argparse.Namespace(no_agents=False, models=MODELS_DIR, **vars(args))
    specs = policy_specs(ns, SUITES[args.suite].drift_speed_mps[1] > 0, windy)
    missing = sorted(set(args.policies) - {s.name for s in specs})
    if missing:
        ap.error(f"--policies: unknown {missing} (uav-compare's policies: {sorted(s.name for s in specs)})")
    paths: dict[tuple[str, str], np.ndarray] = {}
    args.out.mkdir(parents=True, exist_ok=True)
    with tqdm(desc="episodes", unit="episode") as bar:

        def progress(done: int, total: int, policy: str) -> None:
            bar.total = total
            bar.set_postfix_str(policy)
            bar.update(done - bar.n)

        kw = {"paths": paths, "workers": args.workers, "progress": progress}
        records = run_comparison(entries, specs, args.out, fresh=True, **kw)
    ok = {(r.policy, r.scenario): r for r in records if r.success}
    names = [s.name for s in specs]
    both = [e for e in entries if all((p, e.id) in ok for p in names)]
    lines = [
        f"{len(both)} of {len(entries)} windows of the {args.suite} suite over {Path(args.dem).name} where every "
        "policy succeeds",
        "",
        f"| policy | height above ground (m) | wind along track (m/s) | height in a headwind > {args.headwind:g} m/s "
        "(m) | flight time (s) |",
        "|---|---:|---:|---:|---:|",
    ]
    for p in names:
        rows = np.array([path_heights(e.scenario, paths[(p, e.id)], args.headwind) for e in both]).reshape(-1, 3)
        t = np.mean([ok[(p, e.id)].duration_s for e in both]) if both else float("nan")
        h, w, hh = (np.nanmean(c) if np.isfinite(c).any() else float("nan") for c in rows.T)
        into = f"{hh:.0f}" if np.isfinite(hh) else "-"  # no leg met such a headwind
        lines.append(f"| {p} | {h:.0f} | {w:+.2f} | {into} | {t:.0f} |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    with atomic_path(args.out / "heights.md") as tmp:
        Path(tmp).write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
