"""Named, seeded suites of scenarios: the fixed sets every policy is trained against (validation) and compared on
(test, quick), over windows of a real DEM (the embedded jacksboro by default), plus the paper presets.

Scenario k of a suite is ``generate_scenario(np.random.default_rng([seed, k]), dem=dem, ...)``, so a suite is
the same on every machine and each of its scenarios can be rebuilt alone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from uav_env.io.atomic import atomic_path
from uav_env.world.generator import generate_scenario, load_dem
from uav_env.world.objective import Objective
from uav_env.world.presets import load_scenario
from uav_env.world.scenario import Scenario
from uav_env.world.terrain import Terrain
from uav_env.world.wind import WindDraw

if TYPE_CHECKING:
    from agents.benchmark.records import EpisodeRecord

WIND_BINS = ((0.0, 5.0), (5.0, 10.0), (10.0, 15.0), (15.0, math.inf))
"""The mean wind speed's bins (m/s at 10 m above ground) of the benchmark's success-by-wind table."""


MAX_WINDOWS = 1000
"""The most windows a generated suite gives: window k is drawn from its own seed (the suite's seed, k), so asking for
more than the suite's standard count adds fresh windows and leaves the first ones as they are (a confirmation on
windows no one has flown, on a DEM whose first ones have all been looked at)."""


@dataclass(frozen=True)
class SuiteSpec:
    """A suite: ``n`` scenarios drawn with seed ``seed`` (window ``size_m`` metres; weather cells drifting at
    ``drift_speed_mps``; a wind drawn by ``wind``, a ``uav_env.world.wind.WindDraw``; see ``GeneratorConfig``),
    each flown under the objective ``objective`` (``uav_env.world.objective.KINDS``)."""

    n: int
    seed: int
    size_m: tuple[float, float] = (10_000.0, 10_000.0)
    drift_speed_mps: tuple[float, float] = (0.0, 0.0)
    wind: WindDraw | None = None
    objective: str = "isaa"


SUITES: dict[str, SuiteSpec] = {
    "train": SuiteSpec(n=0, seed=0),  # training draws a new random scenario at every reset (n = 0: unbounded)
    "validation": SuiteSpec(n=30, seed=1_000),  # training evaluates the first 10; selection may use all 30
    "test": SuiteSpec(n=50, seed=2_000),
    "quick": SuiteSpec(n=6, seed=3_000),
    # drifting weather: each cell crosses the route at 4-8 m/s (a third of the UAV's 25 m/s or less), so a plan
    # made at take-off meets the cells elsewhere
    "drift": SuiteSpec(n=30, seed=4_000, drift_speed_mps=(4.0, 8.0)),
    # wind: a sheared wind of 0-15 m/s at 10 m (more aloft) from any direction, with its slope-induced vertical part;
    # the cost is the flight time (what the wind changes most)
    "wind": SuiteSpec(n=30, seed=5_000, wind=WindDraw(speed_mps=(0.0, 15.0)), objective="time"),
    # the two at once: cells drifting across the route in a wind of 0-15 m/s, under the time objective
    "drift-wind": SuiteSpec(
        n=30, seed=6_000, drift_speed_mps=(4.0, 8.0), wind=WindDraw(speed_mps=(0.0, 15.0)), objective="time"
    ),
}
PRESET_SUITE = ("jacksboro", "eaco-simple", "eaco-complex", "fluid-paper")
GFS_SUITE = ("jacksboro-gfs", "white-mountains-gfs")
"""Suite ``gfs``: the presets in the real GFS analysis (``uav_env.io.weather_presets``; they need the shared weather
file), flown under the time objective."""


@dataclass(frozen=True, eq=False)
class SuiteEntry:
    """One scenario of a suite, with its id (``"test/007"``)."""

    id: str
    scenario: Scenario


def window_for(
    name: str, dem: str | Path | Terrain | None, window_m: tuple[float, float] | None
) -> tuple[tuple[float, float], str]:
    """The window (metres) suite ``name`` draws from ``dem``, and a note ("" when none): ``window_m`` when given
    (it must fit the DEM), else the suite's own size, fitted to a smaller DEM (90 % of its extent, with a note
    saying so; a DEM under 10 km is common, e.g. a 10 m LiDAR tile of 5 x 5 km)."""
    size = SUITES[name].size_m
    full = load_dem("jacksboro" if dem is None else dem)
    w, h = full.extent
    (dx, dy) = full.cell_size
    fits = (w - 2 * dx, h - 2 * dy)  # whole samples, with one to spare to place the window
    if window_m is not None:
        ok = len(window_m) == 2 and all(isinstance(v, int | float) and not isinstance(v, bool) for v in window_m)
        if not ok or not (0 < window_m[0] <= fits[0] and 0 < window_m[1] <= fits[1]):
            raise ValueError(
                f"window_m={window_m!r} must be (width, height) metres > 0 inside the DEM {full.source!r} "
                f"({w / 1000:.2f} x {h / 1000:.2f} km): at most ({fits[0]:.0f}, {fits[1]:.0f}) m"
            )
        return (float(window_m[0]), float(window_m[1])), ""
    if size[0] <= fits[0] and size[1] <= fits[1]:
        return size, ""
    fitted = (min(size[0], 0.9 * w), min(size[1], 0.9 * h))
    note = (
        f"the DEM {full.source!r} ({w / 1000:.2f} x {h / 1000:.2f} km) is smaller than suite {name!r}'s "
        f"{size[0] / 1000:g} x {size[1] / 1000:g} km window: its windows are {fitted[0] / 1000:.2f} x "
        f"{fitted[1] / 1000:.2f} km (set them with --window-km)"
    )
    return fitted, note


def suite(
    name: str,
    dem: str | Path | Terrain | None = None,
    n: int | None = None,
    window_m: tuple[float, float] | None = None,
) -> list[SuiteEntry]:
    """The scenarios of suite ``name`` ("validation", "test", "quick", "drift", "wind", "drift-wind", "presets" or
    "gfs"): its standard count, or ``n`` (a generated suite gives up to :data:`MAX_WINDOWS`, the first ones the same
    whatever ``n``).

    ``dem`` is the DEM the generated suites draw their windows from (None: the embedded ``"jacksboro"``); the
    presets have their own terrains, so a ``dem`` with ``"presets"`` is an error (it would be ignored).
    ``window_m``: the windows' (width, height) in metres (default: the suite's, fitted to a smaller DEM, see
    :func:`window_for`)."""
    if name in ("presets", "gfs"):
        presets = PRESET_SUITE if name == "presets" else GFS_SUITE
        if dem is not None or window_m is not None:
            what = f"dem={str(dem)!r}" if dem is not None else f"window_m={window_m!r}"
            raise ValueError(f"{what} does not apply to suite {name!r} (each preset has its own terrain)")
        if n is not None and not 1 <= n <= len(presets):
            raise ValueError(f"n={n!r} must lie in [1, {len(presets)}] for suite {name!r}")
        names = presets[: n if n is not None else None]
        scenarios = [load_scenario(p) for p in names]
        if name == "gfs":
            scenarios = [s.replace(objective=Objective("time")) for s in scenarios]
        return [SuiteEntry(f"{name}/{p}", s) for p, s in zip(names, scenarios, strict=True)]
    if name not in SUITES or SUITES[name].n == 0:
        valid = [k for k, v in SUITES.items() if v.n > 0] + ["presets", "gfs"]
        raise ValueError(f"unknown suite {name!r}; valid suites: {valid}")
    spec = SUITES[name]
    if n is not None and (isinstance(n, bool) or not isinstance(n, (int, np.integer))):
        raise ValueError(f"n={n!r} must be an integer in [1, {MAX_WINDOWS}] for suite {name!r}")
    count = spec.n if n is None else int(n)
    if not 1 <= count <= MAX_WINDOWS:
        raise ValueError(
            f"n={n!r} must lie in [1, {MAX_WINDOWS}] for suite {name!r} (its standard {spec.n} windows, or more: "
            "each window has its own seed, so the first ones stay the same)"
        )
    dem = "jacksboro" if dem is None else dem
    size = spec.size_m if window_m is None and dem == "jacksboro" else window_for(name, dem, window_m)[0]
    out = []
    for k in range(count):
        rng = np.random.default_rng([spec.seed, k])
        scenario = generate_scenario(rng, dem=dem, size_m=size, drift_speed_mps=spec.drift_speed_mps, wind=spec.wind)
        if spec.objective != "isaa":
            scenario = scenario.replace(objective=Objective(spec.objective))
        out.append(SuiteEntry(f"{name}/{k:03d}", scenario.replace(name=f"{name}/{k:03d}")))
    return out


def mean_wind_mps(scenario: Scenario, n: int = 16) -> float:
    """The mean horizontal forecast wind speed (m/s) 10 m above the ground at ``n`` points along the straight line
    from start to goal (the wind suite draws its speed there); 0 in still air."""
    if not scenario.wind_fields:
        return 0.0
    f = np.linspace(0.0, 1.0, n)[:, None]
    pts = scenario.start[None, :] + f * (scenario.goal - scenario.start)[None, :]
    pts[:, 2] = scenario.terrain.height_at(pts[:, 0], pts[:, 1]) + 10.0
    return float(np.hypot(*scenario.forecast_wind(pts)[:, :2].T).mean())


def wind_bin(speed_mps: float) -> str:
    """The label of the :data:`WIND_BINS` bin of a mean wind speed ("0-5 m/s", ..., "15+ m/s")."""
    for lo, hi in WIND_BINS:
        if lo <= speed_mps < hi:
            return f"{lo:g}-{hi:g} m/s" if math.isfinite(hi) else f"{lo:g}+ m/s"
    raise ValueError(f"speed_mps={speed_mps!r} must be a finite speed >= 0")


def write_wind_table(records: Sequence[EpisodeRecord], entries: Sequence[SuiteEntry], out_dir: Path) -> Path:
    """Write ``report_by_wind.md`` into ``out_dir`` (atomically): each policy's success by the scenarios' mean wind
    speed (:func:`mean_wind_mps`, :data:`WIND_BINS`); returns its path."""
    from agents.benchmark.report import paired_savings, success_by_group

    group = {e.id: wind_bin(mean_wind_mps(e.scenario)) for e in entries}
    labels = [wind_bin(lo) for lo, _ in WIND_BINS]
    used = [g for g in labels if g in group.values()]
    names = sorted({r.policy for r in records})
    pairs = [(n.replace("-blind", ""), n) for n in names if "-blind" in n and n.replace("-blind", "") in names]
    if "isaa-replan" in names:  # the agents against the wind-aware planner that replans
        pairs += [(n, "isaa-replan") for n in names if n.startswith(("ppo", "maskable"))]
    path = Path(out_dir) / "report_by_wind.md"
    title = "Success by mean wind speed (10 m above ground, along the start-goal line)"
    saved = "What knowing the wind is worth, and the agents against ISAA replanning (the scenarios where both succeed)"
    text = f"{title}\n\n{success_by_group(records, group, used)}\n\n{saved}\n\n"
    with atomic_path(path) as tmp:
        tmp.write_text(text + paired_savings(records, pairs, group, used) + "\n")
    return path
