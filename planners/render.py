"""Pictures of plans: the scenario's contour map and 3D view with a planner's path (and its search nodes), a
fluid bundle where the result carries one, and convergence curves. matplotlib is imported here only."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np

from planners.base import PlanResult
from uav_env.viz.render import plot_3d, plot_map
from uav_env.world.scenario import Scenario

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def plan_figure(scenario: Scenario, result: PlanResult, label: str = "plan") -> Figure:
    """Two panels: contour map with weather, obstacles, the waypoints (thin) and the path (thick), and a 3D view.
    A result whose stats hold a streamline ``bundle`` gets it drawn by grade
    (``planners.fluid.planner.plot_bundle``)."""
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
        from planners.fluid.planner import plot_bundle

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
