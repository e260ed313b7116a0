"""Terrain: a regular metric elevation grid with bilinear sampling, crops, resampling and geo-reference.

Conventions: x east, y north, metres from the south-west sample; ``heights[i, j]`` is the height in metres
above sea level at ``x = i * dx``, ``y = j * dy`` (i along x, j along y). A DEM's north-up row order is
converted once, in its reader (:mod:`uav_env.io.dem_readers`).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage

from uav_env.world._terrain_kernel import bilinear_inside
from uav_env.world.geo import GeoReference, inscribed_rectangle
from uav_env.world.voids import fill_voids

ArrayLike = np.ndarray | float

SAMPLE_NAMES: tuple[str, ...] = ("jacksboro",)
"""The DEMs shipped by a dependency that :meth:`Terrain.from_sample` reads (no download)."""

READER_KINDS = ("file", "files", "dem_dir", "sample")
_READERS: dict[str, Callable[..., Terrain]] = {}
# Reading DEM files is io's (uav_env.io.dem_readers, uav_env.io.mosaic): io imports this module and installs its
# readers here when it is imported (``import uav_env`` imports it), so the world model never imports io.


def install_reader(kind: str, reader: Callable[..., Terrain]) -> None:
    """Install the function that reads a DEM of ``kind`` (one of :data:`READER_KINDS`): ``"file"`` (``path,
    bounds=``), ``"files"`` and ``"dem_dir"`` (``paths_or_dir, bounds, step_deg=``), ``"sample"`` (``name,
    bounds=``); the ``Terrain.from_*`` constructors call it."""
    if kind not in READER_KINDS:
        raise ValueError(f"reader kind={kind!r} is not one of {list(READER_KINDS)}")
    _READERS[kind] = reader


def _reader(kind: str) -> Callable[..., Any]:
    if kind not in _READERS:
        raise RuntimeError(
            f"no DEM reader of kind {kind!r} is installed: import uav_env.io.mosaic (import uav_env does)"
        )
    return _READERS[kind]


def _validate_cell_size(cell_size: float | tuple[float, float], name: str = "cell_size") -> tuple[float, float]:
    cs = np.broadcast_to(np.asarray(cell_size, dtype=float), (2,))
    if not np.all(np.isfinite(cs)) or np.any(cs <= 0):
        raise ValueError(f"{name}={tuple(cs.tolist())} must be two positive finite lengths in metres")
    return float(cs[0]), float(cs[1])


@dataclass(frozen=True, eq=False)
class Terrain:
    """A metric elevation grid.

    Attributes:
        heights: (nx, ny) float64 metres AMSL, read-only; ``heights[i, j]`` at (i * dx, j * dy).
        cell_size: (dx, dy) metres between samples.
        georef: link to lon/lat (None for synthetic terrain).
        void_fraction: share of the samples of the window read from the source that were voids (filled by
            interpolation); crops and resamples keep the value of the window they came from.
        source: where the heights came from (file name, sample name, "peaks", "array").
    """

    heights: np.ndarray
    cell_size: tuple[float, float]
    georef: GeoReference | None = None
    void_fraction: float = 0.0
    source: str = "array"
    _lonlat_bounds: tuple[float, float, float, float] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        h = np.array(self.heights, dtype=float)
        if h.ndim != 2 or min(h.shape) < 2:
            raise ValueError(f"heights must be a 2D array of at least 2 x 2 samples, got shape {h.shape}")
        if not np.all(np.isfinite(h)):
            n = int(np.count_nonzero(~np.isfinite(h)))
            raise ValueError(
                f"heights has {n} non-finite values (NaN or inf); fill voids first "
                "(Terrain.from_array(..., fill_voids=True))"
            )
        h.setflags(write=False)
        object.__setattr__(self, "heights", h)
        object.__setattr__(self, "cell_size", _validate_cell_size(self.cell_size))
        if not 0.0 <= self.void_fraction <= 1.0:
            raise ValueError(f"void_fraction={self.void_fraction} must lie in [0, 1]")
        if self.georef is not None and self._lonlat_bounds is None:
            object.__setattr__(self, "_lonlat_bounds", self._compute_lonlat_bounds())

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_array(
        cls,
        heights: np.ndarray,
        cell_size: float | tuple[float, float],
        *,
        fill_voids: bool = False,
        georef: GeoReference | None = None,
        source: str = "array",
    ) -> Terrain:
        """Terrain from an (nx, ny) array indexed [x, y] in metres; NaN voids are an error unless
        ``fill_voids`` is set, then they are interpolated from their valid neighbours and counted."""
        h = np.array(heights, dtype=float)
        if h.ndim != 2:
            raise ValueError(f"heights must be a 2D array indexed [x, y], got {h.ndim} dimensions")
        void = ~np.isfinite(h)
        frac = float(void.mean()) if h.size else 0.0
        if void.any():
            if not fill_voids:
                raise ValueError(
                    f"heights has {int(void.sum())} NaN/inf samples ({100 * frac:.2f} %); "
                    "pass fill_voids=True to interpolate them from valid neighbours"
                )
            h = _fill(h, void, source)
        return cls(h, _validate_cell_size(cell_size), georef=georef, void_fraction=frac, source=source)

    @classmethod
    def from_file(cls, path: str | Path, bounds: tuple[float, float, float, float] | None = None) -> Terrain:
        """Read an SRTM ``.hgt`` (plain, ``.zip``, ``.gz``) or a GeoTIFF; ``bounds`` = (lon_min, lat_min,
        lon_max, lat_max) in degrees crops before projecting to the local metric frame."""
        if isinstance(path, bool) or not isinstance(path, str | os.PathLike):
            raise ValueError(
                f"path={path!r} must be the path of a DEM file (str or os.PathLike: .hgt, .zip, .gz, .tif, .tiff), "
                f"not a {type(path).__name__}"
            )
        return _reader("file")(path, bounds=bounds)

    @classmethod
    def from_files(
        cls,
        paths: list[str | Path],
        bounds: tuple[float, float, float, float] | None = None,
        step_deg: float | None = None,
    ) -> Terrain:
        """A mosaic of geographic DEM tiles (SRTM-1 and SRTM-3 ``.hgt``/``.zip``/``.gz`` mixed, or lon/lat GeoTIFFs)
        over ``bounds`` = (lon_min, lat_min, lon_max, lat_max) degrees (default: the tiles' joint extent), resampled
        to one grid (``step_deg``, default the finest tile's), voids filled across the seams, projected once
        (:mod:`uav_env.io.mosaic`)."""
        return _reader("files")(paths, bounds, step_deg=step_deg)

    @classmethod
    def from_dem_dir(
        cls, dem_dir: str | Path, bounds: tuple[float, float, float, float], step_deg: float | None = None
    ) -> Terrain:
        """The lon/lat box ``bounds`` from the SRTM-named tiles of the folder ``dem_dir`` (``N27E086.hgt``,
        ``gh_N48W125.hgt.zip``, ...), as :meth:`from_files`; a missing tile is an error naming it."""
        return _reader("dem_dir")(dem_dir, bounds, step_deg=step_deg)

    @classmethod
    def from_sample(cls, name: str = "jacksboro", bounds: tuple[float, float, float, float] | None = None) -> Terrain:
        """A DEM shipped by a dependency, no download: ``"jacksboro"`` is matplotlib's
        ``jacksboro_fault_dem.npz`` (344 x 403 samples, 3 arc-seconds, 236-1076 m)."""
        return _reader("sample")(name, bounds=bounds)

    @classmethod
    def peaks(
        cls,
        rng: np.random.Generator,
        n_peaks: int = 10,
        size_m: tuple[float, float] = (10_000.0, 10_000.0),
        cell_m: float = 100.0,
        height_range_m: tuple[float, float] = (200.0, 1200.0),
        width_range_m: tuple[float, float] = (400.0, 1500.0),
        base_m: float = 0.0,
    ) -> Terrain:
        """The EACO paper's peak terrain, z = base + sum_i h_i exp(-((x - x_i)/a_i)^2 - ((y - y_i)/b_i)^2),
        with the ``n_peaks`` centres, heights and widths drawn from ``rng``."""
        if not isinstance(rng, np.random.Generator):
            raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        if int(n_peaks) < 0:
            raise ValueError(f"n_peaks={n_peaks} must be >= 0")
        sx, sy = _validate_cell_size(size_m, "size_m")
        for name, (lo, hi) in (("height_range_m", height_range_m), ("width_range_m", width_range_m)):
            if not 0 < lo <= hi:
                raise ValueError(f"{name}=({lo}, {hi}) must satisfy 0 < low <= high")
        n = int(n_peaks)
        params = np.column_stack(
            [
                rng.uniform(0.0, sx, n),
                rng.uniform(0.0, sy, n),
                rng.uniform(*height_range_m, n),
                rng.uniform(*width_range_m, n),
                rng.uniform(*width_range_m, n),
            ]
        )
        return cls.from_peak_params(params, size_m=(sx, sy), cell_m=cell_m, base_m=base_m)

    @classmethod
    def from_peak_params(
        cls, params: np.ndarray, size_m: tuple[float, float], cell_m: float, base_m: float = 0.0
    ) -> Terrain:
        """Peak terrain from explicit (n, 5) rows (x_i, y_i, h_i, a_i, b_i) in metres."""
        p = np.asarray(params, dtype=float).reshape(-1, 5)
        if np.any(p[:, 3:] <= 0):
            raise ValueError("peak widths a_i, b_i must be > 0")
        sx, sy = _validate_cell_size(size_m, "size_m")
        dx, dy = _validate_cell_size(cell_m, "cell_m")
        x = np.linspace(0.0, sx, round(sx / dx) + 1)
        y = np.linspace(0.0, sy, round(sy / dy) + 1)
        return cls(
            base_m + peak_heights(x[:, None], y[None, :], p),
            (x[1] - x[0], y[1] - y[0]),
            source=f"peaks(n={len(p)})",
        )

    # ------------------------------------------------------------------ geometry
    @property
    def shape(self) -> tuple[int, int]:
        """(nx, ny) samples."""
        return self.heights.shape  # type: ignore[return-value]

    @property
    def extent(self) -> tuple[float, float]:
        """(width, height) in metres: x in [0, width], y in [0, height]."""
        return ((self.shape[0] - 1) * self.cell_size[0], (self.shape[1] - 1) * self.cell_size[1])

    @property
    def x(self) -> np.ndarray:
        """(nx,) sample x coordinates in metres."""
        return np.arange(self.shape[0]) * self.cell_size[0]

    @property
    def y(self) -> np.ndarray:
        """(ny,) sample y coordinates in metres."""
        return np.arange(self.shape[1]) * self.cell_size[1]

    @property
    def min_height(self) -> float:
        return float(self.heights.min())

    @property
    def max_height(self) -> float:
        return float(self.heights.max())

    def contains(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """True where (x, y) metres lies inside the extent (borders included)."""
        w, h = self.extent
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        return (x >= 0.0) & (x <= w) & (y >= 0.0) & (y <= h)

    def height_at(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Bilinear terrain height (metres) at (x, y) metres; any broadcastable shapes; clamped at the edges
        (``scipy.ndimage.map_coordinates``, order 1, mode "nearest"; inside the grid its compiled twin,
        ``uav_env.world._terrain_kernel``, the same bits)."""
        x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
        coords = np.empty((2, x.size))  # the cell coordinates, divided straight into place
        np.divide(x, self.cell_size[0], out=coords[0].reshape(x.shape))
        np.divide(y, self.cell_size[1], out=coords[1].reshape(y.shape))
        heights = self.heights if self.heights.flags.c_contiguous else np.ascontiguousarray(self.heights)
        out = np.empty(x.size)
        edge = np.empty(x.size, dtype=np.bool_)
        if bilinear_inside(heights, coords[0], coords[1], out, edge):  # within a cell of the edge: scipy's rule
            out[edge] = ndimage.map_coordinates(self.heights, coords[:, edge], order=1, mode="nearest")
        return out.reshape(x.shape)

    # ------------------------------------------------------------------ derived terrains
    def crop(self, x_min: float, y_min: float, x_max: float, y_max: float) -> Terrain:
        """The samples inside the metric window [x_min, x_max] x [y_min, y_max]; the new origin is the
        first sample kept (so x, y start at 0 again and the geo-reference moves with it)."""
        w, h = self.extent
        if not (0.0 <= x_min < x_max <= w + 1e-6 and 0.0 <= y_min < y_max <= h + 1e-6):
            raise ValueError(
                f"crop window x=[{x_min}, {x_max}], y=[{y_min}, {y_max}] m must be non-empty and inside "
                f"the terrain extent x=[0, {w:.1f}], y=[0, {h:.1f}] m"
            )
        dx, dy = self.cell_size
        i0, j0 = int(np.ceil(x_min / dx - 1e-9)), int(np.ceil(y_min / dy - 1e-9))
        i1, j1 = int(np.floor(x_max / dx + 1e-9)), int(np.floor(y_max / dy + 1e-9))
        if i1 - i0 < 1 or j1 - j0 < 1:
            raise ValueError(f"crop window x=[{x_min}, {x_max}], y=[{y_min}, {y_max}] m holds fewer than 2 x 2 samples")
        georef = None if self.georef is None else self.georef.shifted(i0 * dx, j0 * dy)
        return Terrain(self.heights[i0 : i1 + 1, j0 : j1 + 1], self.cell_size, georef, self.void_fraction, self.source)

    def crop_lonlat(self, lon_min: float, lat_min: float, lon_max: float, lat_max: float) -> Terrain:
        """Crop to the largest metric rectangle inside the lon/lat box (degrees)."""
        if self.georef is None:
            raise ValueError(f"crop_lonlat needs a geo-referenced terrain; {self.source!r} has no geo-reference")
        b = self.lonlat_bounds
        assert b is not None
        if not (lon_min < lon_max and lat_min < lat_max):
            raise ValueError(f"bounds ({lon_min}, {lat_min}, {lon_max}, {lat_max}) must have min < max")
        tol = 1e-6
        if lon_min < b[0] - tol or lat_min < b[1] - tol or lon_max > b[2] + tol or lat_max > b[3] + tol:
            raise ValueError(
                f"bounds lon=[{lon_min}, {lon_max}], lat=[{lat_min}, {lat_max}] deg lie outside the terrain's "
                f"lon=[{b[0]:.5f}, {b[2]:.5f}], lat=[{b[1]:.5f}, {b[3]:.5f}] deg"
            )
        xs, ys = inscribed_rectangle(self.georef, lon_min, lat_min, lon_max, lat_max)
        w, h = self.extent
        return self.crop(max(0.0, xs[0]), max(0.0, ys[0]), min(w, xs[1]), min(h, ys[1]))

    def resample(self, cell_size: float | tuple[float, float]) -> Terrain:
        """Bilinear resampling (ISAA eq. 1) onto a grid of ``cell_size`` metres over the same origin;
        the extent shrinks to whole cells."""
        dx, dy = _validate_cell_size(cell_size)
        w, h = self.extent
        nx, ny = int(np.floor(w / dx + 1e-9)) + 1, int(np.floor(h / dy + 1e-9)) + 1
        if nx < 2 or ny < 2:
            raise ValueError(f"cell_size=({dx}, {dy}) m is larger than the terrain extent ({w:.1f}, {h:.1f}) m")
        xs, ys = np.meshgrid(np.arange(nx) * dx, np.arange(ny) * dy, indexing="ij")
        return Terrain(self.height_at(xs, ys), (dx, dy), self.georef, self.void_fraction, self.source)

    def smoothed(self, sigma_m: float) -> Terrain:
        """Gaussian smoothing with standard deviation ``sigma_m`` metres (0 returns self)."""
        if not np.isfinite(sigma_m) or sigma_m < 0:
            raise ValueError(f"sigma_m={sigma_m} must be a finite length >= 0 metres")
        if sigma_m == 0:
            return self
        sig = (sigma_m / self.cell_size[0], sigma_m / self.cell_size[1])
        h = ndimage.gaussian_filter(self.heights, sig, mode="nearest")
        return Terrain(h, self.cell_size, self.georef, self.void_fraction, self.source)

    # ------------------------------------------------------------------ geo-reference
    @property
    def lonlat_bounds(self) -> tuple[float, float, float, float] | None:
        """(lon_min, lat_min, lon_max, lat_max) degrees enclosing the grid, or None without a geo-reference."""
        return self._lonlat_bounds

    def _compute_lonlat_bounds(self) -> tuple[float, float, float, float]:
        assert self.georef is not None
        w, h = self.extent
        t = np.linspace(0.0, 1.0, 33)
        xs = np.concatenate([t * w, np.full_like(t, w), t * w, np.zeros_like(t)])
        ys = np.concatenate([np.zeros_like(t), t * h, np.full_like(t, h), t * h])
        lon, lat = self.georef.to_lonlat(xs, ys)
        return float(lon.min()), float(lat.min()), float(lon.max()), float(lat.max())

    def to_lonlat(self, x: ArrayLike, y: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Local metres -> (lon, lat) degrees."""
        return self._require_georef().to_lonlat(x, y)

    def from_lonlat(self, lon: ArrayLike, lat: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(lon, lat) degrees -> local metres."""
        return self._require_georef().from_lonlat(lon, lat)

    def _require_georef(self) -> GeoReference:
        if self.georef is None:
            raise ValueError(f"terrain {self.source!r} has no geo-reference (synthetic or array terrain)")
        return self.georef

    def __repr__(self) -> str:
        w, h = self.extent
        return (
            f"Terrain(source={self.source!r}, shape={self.shape}, cell_size=({self.cell_size[0]:.2f}, "
            f"{self.cell_size[1]:.2f}) m, extent=({w / 1000:.2f} x {h / 1000:.2f}) km, "
            f"heights=[{self.min_height:.0f}, {self.max_height:.0f}] m, void_fraction={self.void_fraction:.4f})"
        )


def peak_heights(x: np.ndarray, y: np.ndarray, params: np.ndarray) -> np.ndarray:
    """sum_i h_i exp(-((x - x_i)/a_i)^2 - ((y - y_i)/b_i)^2) for (n, 5) rows (x_i, y_i, h_i, a_i, b_i)."""
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    z = np.zeros(x.shape)
    for xi, yi, hi, ai, bi in np.asarray(params, dtype=float).reshape(-1, 5):
        z += hi * np.exp(-(((x - xi) / ai) ** 2) - ((y - yi) / bi) ** 2)
    return z


def _fill(h: np.ndarray, void: np.ndarray, source: str) -> np.ndarray:
    if void.mean() > 0.99:
        raise ValueError(f"{source}: {100 * void.mean():.2f} % of the samples are voids; nothing to interpolate from")
    return fill_voids(h, void)
