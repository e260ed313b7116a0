"""Frames of the env: the contour map of :func:`uav_env.viz.render.plot_map` (terrain, weather at the current time,
goal, the flown path and the UAV), drawn on an Agg canvas for ``rgb_array`` or in a pyplot window for ``human``.
Optionally a 3D view (:func:`uav_env.viz.render.plot_3d`) beside the map."""

from __future__ import annotations

from typing import Any

import numpy as np

from uav_env.viz.render import plot_3d, plot_map
from uav_env.world.scenario import Scenario


class FrameRenderer:
    """Draws frames of one env; keeps its figure between frames and closes it in :meth:`close`.

    Args:
        mode: ``"rgb_array"`` (an Agg canvas, no window) or ``"human"`` (a pyplot window).
        size: (width, height) of a frame in pixels.
        view_3d: add the 3D view beside the map.
    """

    def __init__(self, mode: str, size: tuple[int, int] = (720, 640), view_3d: bool = False) -> None:
        self.mode = mode
        self.size = size
        self.view_3d = view_3d
        self.fig: Any = None

    def _figure(self) -> Any:
        dpi = 100
        w, h = self.size
        if self.fig is None:
            if self.mode == "human":
                import matplotlib.pyplot as plt

                self.fig = plt.figure(figsize=(w / dpi, h / dpi), dpi=dpi)
            else:
                from matplotlib.backends.backend_agg import FigureCanvasAgg
                from matplotlib.figure import Figure

                self.fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi)
                FigureCanvasAgg(self.fig)
        self.fig.clear()
        return self.fig

    def draw(self, scenario: Scenario, path: np.ndarray, t: float, title: str) -> np.ndarray | None:
        """Draw one frame: ``path`` (N, 3) metres flown so far, weather at time ``t`` seconds. Returns the
        (H, W, 3) uint8 frame for ``rgb_array``, None for ``human``."""
        fig = self._figure()
        if self.view_3d:
            ax = fig.add_subplot(1, 2, 1)
            ax3 = fig.add_subplot(1, 2, 2, projection="3d")
            plot_3d(scenario, ax3, {"flown": path})
        else:
            ax = fig.add_subplot(1, 1, 1)
        plot_map(scenario, ax, {"flown": path}, t=t)
        ax.plot(path[-1, 0] / 1e3, path[-1, 1] / 1e3, "^", color="orange", mec="k", ms=9, label="UAV")
        ax.set_title(title, fontsize=9)
        fig.tight_layout()
        if self.mode == "human":
            import matplotlib.pyplot as plt

            fig.canvas.draw_idle()
            if plt.get_backend().lower() not in ("agg", "pdf", "ps", "svg", "cairo", "template"):
                plt.pause(0.001)
            return None
        fig.canvas.draw()
        rgba = np.asarray(fig.canvas.buffer_rgba())
        return np.ascontiguousarray(rgba[:, :, :3], dtype=np.uint8)

    def close(self) -> None:
        """Close the figure (safe to call twice)."""
        if self.fig is not None and self.mode == "human":
            import matplotlib.pyplot as plt

            plt.close(self.fig)
        self.fig = None
