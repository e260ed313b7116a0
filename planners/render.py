"""All pictures of plans: the scenario's contour map and 3D view with a planner's path (and its search nodes), a
fluid bundle drawn by grade, convergence curves and the ACO study's convergence panels. No planner module
plots; matplotlib is imported here only."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from planners.base import PlanResult
from uav_env.viz.render import plot_3d, plot_map
from uav_env.world.scenario import Scenario

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

GRADE_COLOURS = {1: "red", 2: "gold", 3: "green", 4: "blue", 5: "black"}  # the fluid paper's Fig. 12


def plan_figure(scenario: Scenario, result: PlanResult, label: str = "plan") -> Figure:
    """Two panels: contour map with weather, obstacles, the waypoints (thin) and the path (thick), and a 3D view.
    A result whose stats hold a streamline ``bundle`` gets it drawn by grade
    (:func:`plot_bundle`)."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(14, 6.2))
    ax = fig.add_subplot(1, 2, 1)
    paths: dict[str, np.ndarray] = {}
    if result.success:
        if len(result.waypoints) and not np.array_equal(result.waypoints, result.path):
            paths[f"{label} nodes"] = result.waypoints
        paths[label] = result.path
    plot_map(scenario, ax, paths)
    if "bundle" in result.stats:
        plot_bundle(ax, result, scale=1e-3)  # plot_map draws in km
    lines = ax.get_lines()
    if f"{label} nodes" in paths:  # thin, dashed search nodes under the smoothed path
        for line in lines:
            if line.get_label() == f"{label} nodes":
                line.set(lw=0.8, ls="--", alpha=0.8)
    if not result.success:
        ax.set_title(f"{scenario.name}: {label} failed: {result.reason[:60]}")
    plot_3d(scenario, fig.add_subplot(1, 2, 2, projection="3d"), {label: result.path} if result.success else {})
    fig.tight_layout()
    return fig


def convergence_figure(histories: Mapping[str, Sequence[np.ndarray]], ylabel: str = "best length (m)") -> Figure:
    """Best value per iteration for each named variant: the mean over runs with a band from min to max."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for name, runs in histories.items():
        h = np.vstack([np.asarray(r, dtype=float) for r in runs])
        it = np.arange(1, h.shape[1] + 1)
        ax.plot(it, h.mean(axis=0), lw=1.8, label=f"{name} (n={len(h)})")
        if len(h) > 1:
            ax.fill_between(it, h.min(axis=0), h.max(axis=0), alpha=0.2)
    ax.set_xlabel("iteration")
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    return fig


def plot_bundle(ax: Axes, result: PlanResult, scale: float = 1.0) -> Axes:
    """Draw ``result.stats["bundle"]`` on a 2D axes (x, y in metres times ``scale``; 1e-3 for the km axes of
    ``uav_env.viz.render.plot_map``): feasible streamlines coloured by grade (I red, II yellow, III green, IV blue,
    V black, as the paper's Fig. 12), rejected ones thin grey, the chosen path thick."""
    stats = result.stats
    grades = np.asarray(stats.get("grades", []))
    seen: set[int] = set()
    for i, line in enumerate(stats.get("bundle", [])):
        g = int(grades[i]) if i < len(grades) else -1
        if g < 1:
            ax.plot(line[:, 0] * scale, line[:, 1] * scale, color="0.6", lw=0.5, alpha=0.7)
            continue
        label = None if g in seen else f"grade {'I II III IV V'.split()[g - 1]}"
        seen.add(g)
        ax.plot(line[:, 0] * scale, line[:, 1] * scale, color=GRADE_COLOURS[g], lw=1.0, label=label)
    if result.success and len(result.path):
        ax.plot(result.path[:, 0] * scale, result.path[:, 1] * scale, color="magenta", lw=3.0, label="chosen")
    return ax


def aco_convergence_plot(
    records: Sequence[dict[str, Any]], path: str | Path, optimum: dict[str, float] | None = None
) -> None:
    """Best raw length against iteration per ACO variant, one panel per scenario: the mean over seeds and a band
    from the 10th to the 90th percentile, with A*'s length and the layer-graph optimum (``graph_optimum``) as
    horizontal lines (records of ``planners.aco.study.compare``); written atomically as PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from planners.aco.study import COMPARED
    from uav_env.io.atomic import atomic_path

    scens = sorted({r["scenario"] for r in records})
    fig, axes = plt.subplots(1, len(scens), figsize=(6.5 * len(scens), 4.5), squeeze=False)
    for ax, scen in zip(axes[0], scens, strict=True):
        for planner in [p for p in COMPARED if p != "astar"]:
            hs = [r["history"] for r in records if r["scenario"] == scen and r["planner"] == planner and r["history"]]
            if not hs:
                continue
            h = np.array([np.where(np.isfinite(x), x, np.nan) for x in hs]) / 1000.0
            it = np.arange(1, h.shape[1] + 1)
            line = ax.plot(it, np.nanmean(h, axis=0), label=f"{planner} (n={len(hs)})")[0]
            lo, hi = np.nanpercentile(h, [10, 90], axis=0)
            ax.fill_between(it, lo, hi, color=line.get_color(), alpha=0.15, linewidth=0)
        astar = [r["length_m"] for r in records if r["scenario"] == scen and r["planner"] == "astar" and r["success"]]
        if astar:
            ax.axhline(astar[0] / 1000.0, color="k", linestyle="--", linewidth=1, label="classic A* (voxel path)")
        if optimum and scen in optimum:
            ax.axhline(
                optimum[scen] / 1000.0,
                color="gray",
                linestyle=":",
                linewidth=1.2,
                label="layer-graph optimum (turn limit ignored)",
            )
        ax.set(title=scen, xlabel="iteration", ylabel="best path length so far (km, before smoothing)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=120)
    plt.close(fig)
