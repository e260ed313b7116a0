"""The shared 3D planning grid: free voxels and threat per voxel, built once from a Scenario.

Voxel (i, j, k) is the point (x0 + i * dx, y0 + j * dy, z0 + k * dz). The horizontal cell is the UAV's leg
``step_m`` unless given; the layer height is chosen by ISAA's rule, so that one layer per horizontal step
respects both the climb and the dive limit: dz = min(dx, dy) * tan(min(max_climb, max_dive)).
A voxel is free exactly when :meth:`Scenario.violation_codes` says so at its centre (one source of truth), with
one conservative change: the ground under a column is the highest terrain inside the column's footprint
(+-dx/2, +-dy/2), not the height at its centre, so that every level grid move between free voxels (straight or
diagonal) clears the terrain + clearance along its whole length. A move that changes layer flies the half over
its upper voxel's column as low as z - dz/2, so the upper end of such a move must also be ``layer_ok``: free with
ground + clearance <= z - dz/2 (the move rule, written once in :mod:`uav_env.world.move_rule` and inlined by every
compiled kernel; :meth:`PlanningGrid.move_ok` is its array form). Weather cores, no-fly zones and spheres are tested
at the voxel centres. Smoothing and ``path_metrics`` re-check every path densely.

The grid is built at the UAV's leg whatever the DEM's resolution (a 10 m or 30 m DEM gives the same 100 m columns,
each with the footprint maximum of the fine samples), its bytes are estimated before it is allocated
(:mod:`uav_env.world.memory`), and :meth:`PlanningGrid.reachable` answers whether two voxels are joined under the
move rule before any search.

The eight lattice headings (``HEADINGS``) are the sparse-A* moves: heading h moves ``HEADINGS[h]`` cells in
(x, y), counter-clockwise from east in 45 deg steps (a diagonal moves one cell in x and in y).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from uav_env.world.memory import GRID_BYTES_PER_VOXEL, check_allocation
from uav_env.world.move_rule import HEADINGS, grid_move_ok_many, reachable_kernel
from uav_env.world.scenario import Scenario, as_points
from uav_env.world.terrain import Terrain
from uav_env.world.violations import Violation
from uav_env.world.weather import threat_at

__all__ = [
    "FLYABLE_NEIGHBOURS",
    "HEADINGS",
    "PlanningGrid",
    "carry_planning_grid",
    "footprint_max_height",
    "heading_index",
    "planning_grid",
]

# 3 x 3 x 3 neighbourhood without the two pure vertical moves, which no climb limit below 90 deg allows.
FLYABLE_NEIGHBOURS = np.ones((3, 3, 3), dtype=bool)
FLYABLE_NEIGHBOURS[1, 1, 0] = FLYABLE_NEIGHBOURS[1, 1, 2] = False


def heading_index(angle_rad: float) -> int:
    """The nearest of the eight lattice headings (0 = east, counter-clockwise, 45 deg steps): ISAA's start heading
    and the discrete env's."""
    return round(angle_rad / (math.pi / 4)) % 8


@dataclass(frozen=True, eq=False)
class PlanningGrid:
    """Voxel grid of a scenario.

    Attributes:
        scenario: the scenario it was built from.
        origin: (x0, y0, z0) metres of voxel (0, 0, 0).
        cell: (dx, dy, dz) metres.
        free: (nx, ny, nz) bool, True where flyable.
        threat: (nx, ny, nz) float64 weather threat W at the voxel centres.
        ground: (nx, ny) highest terrain (metres) in each column's footprint.
        layer_ok: (nx, ny, nz) bool, free with half a layer to spare (ground + clearance <= z - dz/2): a voxel that
            may be the upper end of a layer-changing move.
        t: the time (seconds) the weather was evaluated at.
    """

    scenario: Scenario
    origin: tuple[float, float, float]
    cell: tuple[float, float, float]
    free: np.ndarray
    threat: np.ndarray
    ground: np.ndarray
    layer_ok: np.ndarray
    t: float = 0.0

    @classmethod
    def from_scenario(
        cls,
        scenario: Scenario,
        cell_m: float | tuple[float, float] | None = None,
        layer_m: float | None = None,
        t: float = 0.0,
        max_memory_gb: float | None = None,
        window: tuple[float, float, float, float] | None = None,
    ) -> PlanningGrid:
        """Build the grid: horizontal cell ``cell_m`` (default ``limits.step_m``, the UAV's leg, whatever the
        DEM's resolution), layer ``layer_m`` (default ISAA's rule), weather at time ``t`` seconds. The ground of a
        column is the exact footprint maximum over the terrain's own (fine) samples. Raises ValueError before
        allocating when the grid would exceed the memory budget (:mod:`uav_env.world.memory`).

        ``window`` = (x_min, y_min, x_max, y_max) metres builds only the columns of the full grid's lattice that
        cover it (snapped outwards, clipped to the terrain): the same voxels, at the same places and layers, as the
        full grid has there (the corridor refinement of long missions plans in such windows)."""
        lim = scenario.limits
        (dx, dy, dz), (nx, ny, nz), z0 = _layout(scenario, cell_m, layer_m)
        w, h = scenario.terrain.extent
        i0 = j0 = 0
        if window is not None:
            x_min, y_min, x_max, y_max = (float(v) for v in window)
            if not (x_min < x_max and y_min < y_max):
                raise ValueError(f"window={tuple(window)} must be (x_min, y_min, x_max, y_max) metres with min < max")
            i0, j0 = max(0, math.floor(x_min / dx + 1e-9)), max(0, math.floor(y_min / dy + 1e-9))
            i1, j1 = min(nx - 1, math.ceil(x_max / dx - 1e-9)), min(ny - 1, math.ceil(y_max / dy - 1e-9))
            if i1 <= i0 or j1 <= j0:
                raise ValueError(f"window={tuple(window)} m holds fewer than 2 x 2 grid columns of the terrain")
            nx, ny = i1 - i0 + 1, j1 - j0 + 1
        check_allocation(
            "planning grid (nx, ny, nz voxels)",
            (nx, ny, nz),
            GRID_BYTES_PER_VOXEL,
            f"raise cell_m (now {dx:g} x {dy:g} m; the UAV's leg limits.step_m={lim.step_m:g} m is the default), "
            f"lower the ceiling ({lim.ceiling_m:g} m) or plan over a smaller window "
            f"({w / 1000:.1f} x {h / 1000:.1f} km)",
            max_memory_gb=max_memory_gb,
        )
        x = (i0 + np.arange(nx)) * dx
        y = (j0 + np.arange(ny)) * dy
        z = z0 + np.arange(nz) * dz
        ground = footprint_max_height(scenario.terrain, x, y, dx, dy)
        xb, yb, zb = x[:, None, None], y[None, :, None], z[None, None, :]
        codes = scenario.violation_codes(xb, yb, zb, t=t, ground=ground[:, :, None])
        free = codes == Violation.FREE
        threat = np.broadcast_to(threat_at(scenario.weather, xb, yb, zb, t), free.shape).astype(np.float64)
        hazards = scenario.hazard_fields  # the other threat fields (uav_env.world.fields), at every voxel centre
        if hazards:
            centres = np.stack([a.ravel() for a in np.broadcast_arrays(xb, yb, zb)], axis=1)
            for f in hazards:
                np.maximum(threat, f.threat(centres, t).reshape(free.shape), out=threat)
        layer_ok = free & (ground[:, :, None] + lim.min_clearance_m <= zb - dz / 2 + 1e-9)
        for a in (free, threat, ground, layer_ok):
            a.setflags(write=False)
        cell = (float(dx), float(dy), float(dz))
        return cls(scenario, (float(i0 * dx), float(j0 * dy), float(z0)), cell, free, threat, ground, layer_ok, t)

    @property
    def shape(self) -> tuple[int, int, int]:
        """(nx, ny, nz) voxels."""
        return self.free.shape  # type: ignore[return-value]

    def to_point(self, index: np.ndarray) -> np.ndarray:
        """Voxel indices (..., 3) -> centre points (..., 3) metres."""
        idx = np.asarray(index, dtype=float)
        return np.asarray(self.origin) + idx * np.asarray(self.cell)

    def to_index(self, points: np.ndarray) -> np.ndarray:
        """Points (N, 3) or (3,) metres -> nearest voxel indices, clipped into the grid (same leading shape)."""
        p = np.asarray(points, dtype=float)
        idx = np.rint((p - np.asarray(self.origin)) / np.asarray(self.cell)).astype(np.int64)
        return np.clip(idx, 0, np.asarray(self.shape) - 1)

    def move_ok(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Whether the grid moves a -> b ((N, 3) or (3,) voxel indices) are flyable: b inside and free, one cell
        horizontally at most, one layer at most, not straight up or down, and a layer change only with its upper
        end ``layer_ok`` (the compiled rule of :mod:`uav_env.world.move_rule`, the one every kernel inlines; an
        origin outside the grid moves nowhere). Returns (N,) bool (a bool for single indices)."""
        single = np.ndim(a) == 1 and np.ndim(b) == 1
        ia, ib = np.broadcast_arrays(np.atleast_2d(a).astype(np.int64), np.atleast_2d(b).astype(np.int64))
        inside = np.all((ia >= 0) & (ia < np.asarray(self.shape)), axis=1)
        ok = np.zeros(len(ia), dtype=bool)
        ok[inside] = grid_move_ok_many(self.free, self.layer_ok, ia[inside], ib[inside] - ia[inside])
        return bool(ok[0]) if single else ok

    def nearest_free(self, point: np.ndarray, max_radius: int = 2) -> tuple[int, int, int] | None:
        """The free voxel nearest to ``point`` within ``max_radius`` voxels of its own, or None."""
        p = as_points(point)[0]
        centre = self.to_index(p)
        lo = np.maximum(centre - max_radius, 0)
        hi = np.minimum(centre + max_radius + 1, np.asarray(self.shape))
        block = self.free[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]]
        cand = np.argwhere(block) + lo
        if cand.size == 0:
            return None
        d = np.linalg.norm(self.to_point(cand) - p, axis=1)
        return tuple(int(v) for v in cand[int(np.argmin(d))])  # type: ignore[return-value]

    def components(self) -> np.ndarray:
        """(nx, ny, nz) int32 labels of the free voxels' connected components under flyable moves
        (26 neighbours less straight up and down, ignoring the ``layer_ok`` rule); 0 = blocked."""
        labels, _ = ndimage.label(self.free, structure=FLYABLE_NEIGHBOURS)
        return labels

    def connected(self, a: np.ndarray, b: np.ndarray) -> bool:
        """True when the free voxels nearest to points a and b are joined by grid moves under the move rule
        (the layer rule included); it ignores the turn limit, so it is necessary, not sufficient, for a path of
        ISAA. See :meth:`reachable`."""
        ia, ib = self.nearest_free(a), self.nearest_free(b)
        if ia is None or ib is None:
            return False
        return self.reachable(ia, ib)

    def reachable(
        self,
        a: tuple[int, int, int],
        b: tuple[int, int, int],
        max_visits: int | None = None,
        max_memory_gb: float | None = None,
    ) -> bool:
        """True when voxels a and b (free (i, j, k) indices) lie in one component of the move rule
        (:mod:`uav_env.world.move_rule`): a compiled bidirectional flood that grows the smaller side first, so an
        enclosed end is refused after visiting its own small component. ``max_visits`` (default: all voxels)
        bounds the work; beyond it the answer is True (not disproved). Memory: 5 bytes per voxel."""
        n = self.free.size
        qtype = np.int32 if n < 2**31 else np.int64
        check_allocation(
            "connectivity check (voxels)",
            self.shape,
            1 + np.dtype(qtype).itemsize,
            "raise cell_m or plan over a smaller window",
            max_memory_gb=max_memory_gb,
        )
        for name, v in (("a", a), ("b", b)):
            v = tuple(int(c) for c in v)
            if len(v) != 3 or not all(0 <= c < s for c, s in zip(v, self.shape, strict=True)) or not self.free[v]:
                raise ValueError(f"{name}={v} must be a free voxel index of the {self.shape} grid")
        mark = np.zeros(n, dtype=np.uint8)
        queue = np.empty(n, dtype=qtype)
        limit = n if max_visits is None else int(max_visits)
        res = reachable_kernel(
            self.free, self.layer_ok, np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64), mark, queue, limit
        )
        return res != 0

    def summary(self) -> str:
        """One line: shape, cells and free share."""
        nx, ny, nz = self.shape
        return (
            f"planning grid {nx} x {ny} x {nz} voxels ({self.free.size / 1e6:.2f} M), cells {self.cell[0]:.1f} x "
            f"{self.cell[1]:.1f} x {self.cell[2]:.1f} m, z from {self.origin[2]:.0f} m, "
            f"{100 * self.free.mean():.1f} % free"
        )


def _layout(
    scenario: Scenario, cell_m: float | tuple[float, float] | None, layer_m: float | None
) -> tuple[tuple[float, float, float], tuple[int, int, int], float]:
    """((dx, dy, dz) metres, (nx, ny, nz) voxels, z0 metres) of the full grid of ``scenario``."""
    lim = scenario.limits
    dx, dy = np.broadcast_to(np.asarray(lim.step_m if cell_m is None else cell_m, dtype=float), (2,))
    if not (dx > 0 and dy > 0 and np.isfinite(dx) and np.isfinite(dy)):
        raise ValueError(f"cell_m={cell_m} must be one or two positive lengths in metres")
    dz = min(dx, dy) * math.tan(min(lim.max_climb, lim.max_dive)) if layer_m is None else float(layer_m)
    if not (dz > 0 and math.isfinite(dz)):
        raise ValueError(f"layer_m={layer_m} must be a positive length in metres")
    w, h = scenario.terrain.extent
    nx, ny = math.floor(w / dx + 1e-9) + 1, math.floor(h / dy + 1e-9) + 1
    z0 = scenario.terrain.min_height + lim.min_clearance_m
    if z0 > lim.ceiling_m:
        raise ValueError(
            f"ceiling {lim.ceiling_m:.1f} m is below the lowest flyable altitude {z0:.1f} m "
            "(terrain minimum + clearance)"
        )
    nz = math.floor((lim.ceiling_m - z0) / dz + 1e-9) + 1
    return (float(dx), float(dy), float(dz)), (nx, ny, nz), float(z0)


def grid_shape(scenario: Scenario, cell_m: float | tuple[float, float] | None = None) -> tuple[int, int, int]:
    """(nx, ny, nz) of the scenario's full planning grid at ``cell_m`` (default the leg), without building it (for
    memory estimates: ``uav_env.world.memory``)."""
    return _layout(scenario, cell_m, None)[1]


def planning_grid(
    scenario: Scenario,
    cell_m: float | tuple[float, float] | None = None,
    t: float = 0.0,
    max_memory_gb: float | None = None,
) -> PlanningGrid:
    """The scenario's PlanningGrid (default layers), built once and shared by the generator's connectivity
    check, the discrete env and the planners while the scenario lives (``Scenario.cached``)."""
    return scenario.cached(
        _grid_key(cell_m, t), lambda: PlanningGrid.from_scenario(scenario, cell_m, t=t, max_memory_gb=max_memory_gb)
    )


def _grid_key(cell_m: float | tuple[float, float] | None, t: float) -> tuple:
    cell = None if cell_m is None else tuple(np.broadcast_to(np.asarray(cell_m, dtype=float), (2,)).tolist())
    return ("planning_grid", cell, float(t))


def carry_planning_grid(
    old: Scenario, new: Scenario, cell_m: float | tuple[float, float] | None = None, t: float = 0.0
) -> bool:
    """Give ``new`` the planning grid ``old`` has built (``cell_m``, ``t`` as :func:`planning_grid` takes them)
    when it cannot differ: the same terrain, limits, weather cells, spheres, no-fly zones and threat fields, so
    ``new`` differs in its objective, its wind or its name only (the grid reads none of them). The grid is rebound
    to ``new`` (its arrays shared). Returns whether it was carried."""
    key = _grid_key(cell_m, t)
    grid = old.derived(key)
    same = (
        old.terrain is new.terrain
        and old.limits == new.limits
        and old.weather == new.weather
        and old.spheres == new.spheres
        and old.no_fly == new.no_fly
        and old.hazard_fields == new.hazard_fields
    )
    if grid is None or not same or new.derived(key) is not None:
        return False
    new.cached(key, lambda: dataclasses.replace(grid, scenario=new))
    return True


def footprint_max_height(terrain: Terrain, x: np.ndarray, y: np.ndarray, dx: float, dy: float) -> np.ndarray:
    """(nx, ny) highest bilinear terrain height inside each cell [x - dx/2, x + dx/2] x [y - dy/2, y + dy/2].

    Exact: over a rectangle the bilinear surface peaks at a corner of the pieces that the terrain's sample lines
    cut it into, so the maximum is taken over the grid of footprint edges and the sample lines between them."""

    def axis(c: np.ndarray, d: float, samples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        edges = np.append(c - d / 2, c[-1] + d / 2)
        fine = np.union1d(edges, samples[(samples > edges[0]) & (samples < edges[-1])])
        return fine, np.searchsorted(fine, edges)

    fx, ex = axis(np.asarray(x, dtype=float), dx, terrain.x)
    fy, ey = axis(np.asarray(y, dtype=float), dy, terrain.y)
    fine = terrain.height_at(fx[:, None], fy[None, :])
    mx = np.maximum(np.maximum.reduceat(fine, ex[:-1], axis=0), fine[ex[1:]])
    return np.maximum(np.maximum.reduceat(mx, ey[:-1], axis=1), mx[:, ey[1:]])
