"""The scenario's forecast wind packed once on a terrain-following grid: what every consumer samples.

The wind fields of a scenario (``uav_env.world.wind`` and the analyses) are sampled once, at the nodes of a regular
grid over its window (x every ``dx``, y every ``dy`` metres) at fixed heights above the terrain below
(:data:`AGL_LEVELS`) and at the analysis times; between nodes the wind is trilinear in (x, y, height above ground)
and linear in time, clamped at the edges. One compiled sampler (``uav_env.world._wind_kernels.sample_wind``) reads
it for everyone: the flight model (so ``path_metrics`` and the planners) through :meth:`WindGrid.sample`, the env's
and the planners' kernels directly, so a leg takes the same time in all of them. Terrain-following levels keep the
shear near the ground, where it is strongest.

Time: the mission's start (t = 0) must be covered by every analysis, which
:class:`uav_env.world.wind_analysis.WindAnalysis` checks when it is built (its ``start_time`` within its times,
``hold_s`` included; otherwise an error naming the field, the value and the range). Once flying, a mission never
fails on its clock: before the first packed time the first holds, after the last the last holds, however long the
mission lasts (a mission that outlasts the last analysis flies in it), in :meth:`WindGrid.sample` and in the
compiled sampler alike. The analysis sampled directly (``WindAnalysis.at``) keeps its stricter rule: an error
beyond ``hold_s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from uav_env.world._wind_kernels import sample_points

if TYPE_CHECKING:
    from uav_env.world.scenario import Scenario

AGL_LEVELS = (0.0, 10.0, 25.0, 50.0, 100.0, 200.0, 400.0, 700.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0, 4000.0, 5000.0)
"""Heights above the terrain (metres) of the packed levels."""


@dataclass(frozen=True, eq=False)
class WindGrid:
    """Packed forecast wind (SI units).

    Attributes:
        dx, dy: node spacing, metres (nodes at x = i dx, y = j dy from the window's south-west corner).
        levels: (nz,) heights above the terrain, metres, increasing.
        times: (nt,) seconds from the mission's start, increasing (one time: steady).
        values: (nt, nx, ny, nz, 3) float64 wind m/s east, north, up.
    """

    dx: float
    dy: float
    levels: np.ndarray
    times: np.ndarray
    values: np.ndarray

    def flat(self) -> np.ndarray:
        """The grid as one float64 array for the kernels: levels, times, then the values raveled."""
        return np.concatenate([self.levels, self.times, self.values.ravel()])

    @cached_property
    def _flat(self) -> np.ndarray:
        return self.flat()

    def sample(self, x: np.ndarray, y: np.ndarray, agl: np.ndarray, t: np.ndarray | float) -> np.ndarray:
        """(N, 3) wind at points x, y (metres) and heights above ground ``agl`` (metres), time t (seconds; a scalar
        or (N,), one per point): trilinear between the nodes, linear in time, clamped at the edges. Before the
        first and after the last time the nearest one holds (see the module). The compiled sampler
        (``uav_env.world._wind_kernels.sample_wind``) computes it, the one the env's kernels use."""
        nt, nx, ny, nz, _ = self.values.shape
        x = np.ascontiguousarray(x, dtype=float).ravel()
        y = np.ascontiguousarray(y, dtype=float).ravel()
        agl = np.ascontiguousarray(agl, dtype=float).ravel()
        tt = np.ascontiguousarray(np.broadcast_to(np.asarray(t, dtype=float), x.shape))
        return sample_points(self._flat, nx, ny, nz, nt, self.dx, self.dy, x, y, agl, tt)


def wind_grid(scenario: Scenario, spacing_m: float | None = None, times: tuple[float, ...] = (0.0,)) -> WindGrid:
    """Pack the scenario's wind fields (zeros when it has none): nodes every ``spacing_m`` metres (default: 250 m,
    or the window / 200 when that is coarser; the slope wind is resolved at that spacing) at :data:`AGL_LEVELS`, at
    ``times`` (seconds; the fields' own times when they say so). A field with a ``pack`` method (an analysis) packs
    itself onto the same nodes."""
    ter = scenario.terrain
    w, h = ter.extent
    sp = spacing_m if spacing_m is not None else max(250.0, max(w, h) / 200.0)
    if not (math.isfinite(sp) and sp > 0):
        raise ValueError(f"spacing_m={spacing_m!r} must be a finite number of metres > 0")
    nx, ny = max(2, math.ceil(w / sp) + 1), max(2, math.ceil(h / sp) + 1)
    dx, dy = w / (nx - 1), h / (ny - 1)
    levels = np.array(AGL_LEVELS)
    own = sorted({float(s) for f in scenario.wind_fields for s in getattr(f, "pack_times", lambda: ())()})
    tt = np.array(own if own else list(times), dtype=float)
    x, y = np.meshgrid(np.arange(nx) * dx, np.arange(ny) * dy, indexing="ij")
    ground = ter.height_at(x.ravel(), y.ravel())
    pts = np.column_stack(
        [np.repeat(x.ravel(), len(levels)), np.repeat(y.ravel(), len(levels)), (ground[:, None] + levels).ravel()]
    )
    values = np.zeros((len(tt), nx, ny, len(levels), 3))
    for f in scenario.wind_fields:
        own = tuple(getattr(f, "pack_times", lambda: ())())
        if hasattr(f, "pack") and own and np.array_equal(np.array(own), tt):  # the field packs itself (an analysis)
            values += f.pack(ter, nx, ny, levels).wind
            continue
        for n, t in enumerate(tt):
            values[n] += f.velocity(pts, float(t), ter).reshape(nx, ny, len(levels), 3)
    return WindGrid(dx, dy, levels, tt, values)
