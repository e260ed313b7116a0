"""Benchmark the planners in still air against the same windows in a wind under an objective.

On the first --n windows of the ``wind`` suite (``agents.benchmark.suites``), each planner plans the window in still
air under the ISAA cost (its wind removed: the paper's planner) and in a uniform wind of --speed m/s from --from-deg
(or, with --suite-wind, the window's own drawn wind: shear and slope) under --objective; the two runs alternate,
each on a fresh copy of the scenario (no cached layer graph or packed
wind), after one warm-up call per planner that compiles the kernels; with --repeat R each pair runs R times and
the median of each is kept (--cpu-time: the process's CPU seconds, less disturbed by other work on the machine
than the wall clock). The table gives the planning seconds of both and their ratio, the flight time in the wind of
the still-air plan (flown wind-blind) and of the wind-aware one, and the seconds of the layer graph where the
planner builds one (EACO-CSI's ``graph_s``, of the last run); for the searches (ISAA, A*), the states each
expanded and their heuristic at the start over the cost found (``h/cost``: how tight the bound is; the states
with an f below the optimum, all expanded, grow as it falls). ``--voxel-bound`` also computes, for the wind-aware
searches, the bound a vertical-aware heuristic could reach: the voxel lattice's exact cost-to-go (A*'s 24 moves, no
heading: ``cost_to_go(scenario, "astar")``, a lower bound on ISAA's), its value at the start over the cost found and
its seconds. ``--scenario`` plans a preset (e.g. the 30 km ``jacksboro``) instead of the suite's windows.
Examples:

    python scripts/bench_wind_planners.py --n 4
    python scripts/bench_wind_planners.py --planners isaa --suite-wind --n 8 --repeat 5 --cpu-time
    python scripts/bench_wind_planners.py --planners isaa --suite-wind --n 8 --voxel-bound
    python scripts/bench_wind_planners.py --planners eaco-csi --speed 12 --from-deg 90 --objective energy
"""

from __future__ import annotations

import argparse
import statistics
import time

from agents.benchmark.suites import suite
from planners import PlanResult, plan
from planners.search.cost_to_go import cost_to_go
from uav_env.world.metrics import path_metrics
from uav_env.world.objective import KINDS, Objective
from uav_env.world.presets import available_scenarios, load_scenario
from uav_env.world.scenario import Scenario
from uav_env.world.wind import wind_fields

PLANNERS = ("isaa", "eaco-csi", "fluid")


def timed(planner: str, scn: Scenario, seed: int, cpu: bool = False) -> tuple[PlanResult, float]:
    """(result, seconds) of one whole ``plan`` call on a fresh copy of ``scn`` (its caches empty); ``cpu``: the
    process's CPU seconds, else the wall clock's."""
    fresh = scn.replace()
    clock = time.process_time if cpu else time.perf_counter
    t0 = clock()
    r = plan(planner, fresh, seed=seed)
    return r, clock() - t0


def flight_time(scn: Scenario, r: PlanResult) -> float:
    """Seconds to fly the plan's path in ``scn``'s wind (NaN without a path, inf where a leg cannot be flown)."""
    return path_metrics(scn, r.path).duration_s if r.path is not None else float("nan")


def graph_seconds(r: PlanResult) -> str:
    """The seconds the plan spent building its layer graph ("-" for a planner without one)."""
    return f"{r.stats['graph_s']:.2f}" if "graph_s" in r.stats else "-"


def search_columns(r: PlanResult) -> tuple[str, str]:
    """(states expanded, heuristic at the start / cost) of a search's plan ("-" for other planners or no plan)."""
    if "h_start" not in r.stats or not r.success:
        return "-", "-"
    return f"{r.stats['expanded']}", f"{r.stats['h_start'] / r.cost:.3f}"


def voxel_bound(scn: Scenario, r: PlanResult, cpu: bool = False) -> tuple[str, str]:
    """(the voxel lattice's exact cost-to-go at the start over the plan's cost, its seconds) for a search's plan
    ("-" for other planners or no plan): how tight a heuristic that sees the vertical could be, and its price."""
    if "h_start" not in r.stats or not r.success:
        return "-", "-"
    clock = time.process_time if cpu else time.perf_counter
    fresh = scn.replace()
    t0 = clock()
    field = cost_to_go(fresh, "astar")
    seconds = clock() - t0
    start = field.grid.nearest_free(fresh.start)
    return f"{field.values[tuple(start)] / r.cost:.3f}", f"{seconds:.2f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=4, help="windows of the wind suite (default 4)")
    ap.add_argument("--planners", nargs="+", default=list(PLANNERS), help=f"planners (default {list(PLANNERS)})")
    ap.add_argument("--speed", type=float, default=10.0, help="uniform wind speed, m/s (default 10)")
    ap.add_argument("--from-deg", type=float, default=270.0, help="the direction it blows from, deg (default 270)")
    ap.add_argument("--suite-wind", action="store_true", help="each window's own drawn wind, not the uniform one")
    ap.add_argument("--objective", choices=KINDS, default="time", help="the objective in the wind (default time)")
    ap.add_argument("--seed", type=int, default=0, help="the planners' seed (default 0)")
    ap.add_argument("--scenario", choices=available_scenarios(), help="plan this preset instead of the suite's windows")
    ap.add_argument("--repeat", type=int, default=1, help="runs of each pair, the median kept (default 1)")
    ap.add_argument("--cpu-time", action="store_true", help="time by the process's CPU seconds, not the wall clock")
    ap.add_argument("--voxel-bound", action="store_true", help="also the voxel lattice's exact bound (see above)")
    args = ap.parse_args()
    wind = wind_fields({"speed_mps": args.speed, "from_deg": args.from_deg, "profile": "uniform", "slope": False})
    rows, ratios = [], {p: [] for p in args.planners}
    for planner in args.planners:  # warm-up: compile the kernels, load the G-FCNN
        plan(planner, suite("wind", n=1)[0].scenario.replace(fields=()), seed=args.seed)
    if args.scenario:
        windows = [(args.scenario, load_scenario(args.scenario))]
    else:
        windows = [(e.id, e.scenario) for e in suite("wind", n=args.n)]
    for wid, scenario in windows:
        own = scenario.wind_fields
        still = scenario.replace(fields=tuple(f for f in scenario.fields if f not in own))
        still = still.replace(objective=Objective())
        windy = still.replace(fields=(*still.fields, *(own if args.suite_wind else wind)))
        windy = windy.replace(objective=Objective(args.objective))
        for planner in args.planners:
            t0s, t1s = [], []
            for _ in range(max(1, args.repeat)):
                r0, t = timed(planner, still, args.seed, args.cpu_time)
                t0s.append(t)
                r1, t = timed(planner, windy, args.seed, args.cpu_time)
                t1s.append(t)
            t0, t1 = statistics.median(t0s), statistics.median(t1s)
            ratios[planner].append(t1 / t0)
            f0, f1 = flight_time(windy, r0), flight_time(windy, r1)
            g = (graph_seconds(r0), graph_seconds(r1), *search_columns(r0), *search_columns(r1))
            if args.voxel_bound:
                g = (*g, *voxel_bound(windy, r1, args.cpu_time))
            rows.append((wid, planner, r0.success, t0, r1.success, t1, f0, f1, *g))
    what = "each window's drawn wind" if args.suite_wind else f"uniform {args.speed:g} m/s from {args.from_deg:g} deg"
    clock = "CPU" if args.cpu_time else "wall"
    print(f"wind: {what}, objective {args.objective!r}; {clock} seconds, median of {max(1, args.repeat)}")
    extra = " voxel h/cost | voxel s |" if args.voxel_bound else ""
    print(
        "| window | planner | still ok | still s | wind ok | wind s | wind / still | blind flight s | aware flight s "
        "| still graph s | wind graph s | still expanded | still h/cost | wind expanded | wind h/cost |" + extra
    )
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|" + ("---:|---:|" if extra else ""))
    for wid, planner, ok0, t0, ok1, t1, f0, f1, *g in rows:
        print(
            f"| {wid} | {planner} | {ok0} | {t0:.2f} | {ok1} | {t1:.2f} | {t1 / t0:.2f} | {f0:.1f} | {f1:.1f} | "
            + " | ".join(g)
            + " |"
        )
    for planner, rs in ratios.items():
        print(f"{planner}: median wind / still planning time {statistics.median(rs):.2f} over {len(rs)} windows")


if __name__ == "__main__":
    main()
