"""A gridded real analysis of the wind (GFS, ECMWF, ...) as a wind field, and its packing for the kernels.

An analysis gives u, v (and w) on pressure levels at the nodes of a lon/lat grid, with each level's height above
mean sea level at every node (from the file's geopotential, or the standard atmosphere). :class:`WindAnalysis`
samples it at the scenario's points through the terrain's geographic frame:

- bilinear in longitude and latitude (a level is valid at a point only where its four nodes with a weight are);
- linear in height along the column at the point, using only the levels above the ground there (a level below the
  terrain is *masked*, not extrapolated into the mountain); below the lowest valid level the wind is that level's,
  above the highest the highest's;
- linear in time between analyses; within ``hold_s`` (default 3 h, half the 6-hourly cycle of the GFS and ECMWF
  analyses) before the first or after the last analysis the nearest analysis holds; further out is an error. The
  mission's start (``start_time``) must lie in that range, checked when the analysis is built. The scenario's
  packed forecast (``uav_env.world.wind_grid``: what the flight model and the env's kernels sample) needs only the
  start covered: a mission that outlasts the last analysis flies in it (there the last analysis holds for ever).

:meth:`WindAnalysis.pack` samples it once on a regular grid over the terrain's window in terrain-following levels
(heights above ground): :class:`PackedWind`, whose ``sample`` (trilinear in x, y, height above ground, linear in time)
is the reference for the compiled samplers. Files are read by :func:`uav_env.io.weather_readers.read_analysis`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uav_env.world.fields import register_field
from uav_env.world.wind import WindField

DEFAULT_HOLD_S = 3 * 3600.0
DEFAULT_HEIGHTS_AGL = (0.0, 10.0, 25.0, 50.0, 100.0, 200.0, 350.0, 500.0, 750.0, 1000.0, 1500.0, 2000.0, 3000.0)
_VALID = 1.0 - 1e-9


def _axis(values: Any, name: str, lo: float, hi: float) -> np.ndarray:
    a = np.array(values, dtype=float).reshape(-1)
    if len(a) < 2 or not np.all(np.isfinite(a)) or np.any(np.diff(a) <= 0) or a[0] < lo or a[-1] > hi:
        raise ValueError(
            f"WindAnalysis.{name} must be at least 2 finite degrees, strictly ascending, within [{lo:g}, {hi:g}]; "
            f"got {len(a)} values from {a[:1].tolist()} to {a[-1:].tolist()}"
        )
    a.setflags(write=False)
    return a


def _iso(t: np.datetime64) -> str:
    return str(np.datetime_as_string(t, unit="m"))


def interp_column(cols: np.ndarray, z: np.ndarray, ground: np.ndarray | None, where: str) -> np.ndarray:
    """The wind (N, nz, 3) at heights z (N, nz) metres AMSL from level columns (N, nlev, 5) [height, u, v, w,
    valid]: linear in height over the valid levels at or above ``ground`` (N,) metres (None: every valid level),
    held constant below the lowest and above the highest. ``where`` names the field in the error raised where a
    column has no level left."""
    h = cols[..., 0]
    valid = cols[..., 4] > _VALID
    if ground is not None:
        valid &= h >= ground[:, None]
    nv = valid.sum(axis=1)
    if np.any(nv == 0):
        k = int(np.argmax(nv == 0))
        g = "" if ground is None else f" (ground {ground[k]:.0f} m)"
        top = np.max(np.where(cols[k, :, 4] > _VALID, h[k], -np.inf))
        raise ValueError(
            f"{where}: no valid level above the ground at {int(np.sum(nv == 0))} of {len(nv)} points, e.g. point "
            f"{k}{g}, where its highest valid level is at {top:.0f} m: allowed are points with at least one level "
            "of the analysis above the ground"
        )
    key = np.where(valid, h, np.inf)
    order = np.argsort(key, axis=1)
    hs = np.take_along_axis(key, order, axis=1)
    vals = np.take_along_axis(cols[..., 1:4], order[..., None], axis=1)
    cnt = (hs[:, None, :] <= z[..., None]).sum(axis=-1)
    top = (nv - 1)[:, None]
    lo = np.minimum(np.maximum(cnt - 1, 0), top)
    hi = np.minimum(cnt, top)
    hlo, hhi = np.take_along_axis(hs, lo, axis=1), np.take_along_axis(hs, hi, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(hi > lo, (z - hlo) / (hhi - hlo), 0.0)
    vlo = np.take_along_axis(vals, lo[..., None], axis=1)
    vhi = np.take_along_axis(vals, hi[..., None], axis=1)
    return vlo + frac[..., None] * (vhi - vlo)


@dataclass(frozen=True, eq=False)
class PackedWind:
    """An analysis's wind on a regular grid over a terrain's window, in terrain-following levels, for the kernels.

    Attributes:
        x: (nx,) metres east, y: (ny,) metres north (the terrain's frame, covering its extent).
        heights_agl: (nz,) ascending metres above the ground.
        t: (nt,) seconds from the mission's start (the analysis times); ``t_min``, ``t_max``: the times covered
            (the nearest analysis holds between its time and these; -inf, inf for a steady analysis).
        ground: (nx, ny) metres AMSL, the terrain at the grid's columns (heights above ground are measured from it).
        wind: (nt, nx, ny, nz, 3) float64 m/s east, north, up (towards).
    """

    x: np.ndarray
    y: np.ndarray
    heights_agl: np.ndarray
    t: np.ndarray
    ground: np.ndarray
    wind: np.ndarray
    t_min: float
    t_max: float

    def sample(self, points: ArrayLike, t: float = 0.0) -> np.ndarray:
        """(N, 3) m/s at (N, 3) points metres and time t seconds: trilinear in (x, y, height above the grid's
        bilinear ground), linear in time, clamped at the grid's edges (the reference of the compiled sampler)."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        if not self.t_min <= t <= self.t_max:
            raise ValueError(f"t={t!r} s is outside the packed wind's times: allowed {self.t_min} to {self.t_max} s")

        def cell(axis: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            if len(axis) == 1:
                return np.zeros(len(q), dtype=int), np.zeros(len(q))
            q = np.clip(q, axis[0], axis[-1])
            i = np.clip(np.searchsorted(axis, q, side="right") - 1, 0, len(axis) - 2)
            return i, (q - axis[i]) / (axis[i + 1] - axis[i])

        i, fx = cell(self.x, p[:, 0])
        j, fy = cell(self.y, p[:, 1])
        i1, j1 = np.minimum(i + 1, len(self.x) - 1), np.minimum(j + 1, len(self.y) - 1)
        g = self.ground
        ground = (
            (1 - fx) * (1 - fy) * g[i, j] + fx * (1 - fy) * g[i1, j] + (1 - fx) * fy * g[i, j1] + fx * fy * g[i1, j1]
        )
        k, fz = cell(self.heights_agl, p[:, 2] - ground)
        k1 = np.minimum(k + 1, len(self.heights_agl) - 1)
        n, ft = cell(self.t, np.array([t]).repeat(len(p)))
        n1 = np.minimum(n + 1, len(self.t) - 1)
        out = np.zeros((len(p), 3))
        for tn, wt in ((n, 1 - ft), (n1, ft)):
            for ii, wx in ((i, 1 - fx), (i1, fx)):
                for jj, wy in ((j, 1 - fy), (j1, fy)):
                    for kk, wz in ((k, 1 - fz), (k1, fz)):
                        out += (wt * wx * wy * wz)[:, None] * self.wind[tn, ii, jj, kk]
        return out


@register_field("wind-analysis")
@dataclass(frozen=True, eq=False)
class WindAnalysis(WindField):
    """The wind of a gridded analysis on pressure levels (read one with ``uav_env.io.weather_readers``).

    Attributes:
        lon: (nlon,) degrees east, ascending, covering the window's longitudes in -180..180 (a global grid read
            from a file repeats a column on each side, so its axis runs a little past -180 and 180).
        lat: (nlat,) degrees north, ascending, within [-90, 90].
        heights: (nt, nlev, nlat, nlon) metres AMSL of each level at each node ((nlev, nlat, nlon) for one time).
        u, v: eastward and northward wind, m/s, same shape as ``heights``; NaN where missing.
        w: upward wind m/s, same shape, or None (then 0: the file has no vertical wind).
        times: (nt,) datetime64 of the analyses, strictly ascending; None for a steady field (nt = 1, any t).
        start_time: the mission's t = 0 (datetime64; default the first analysis time).
        levels_pa: (nlev,) pressure of each level, Pa (for reports), or None.
        source: where it came from (file name).
        heights_from: how the level heights were found ("geopotential height", "geopotential",
            "standard atmosphere" or "given").
        hold_s: seconds before the first and after the last analysis during which the nearest one holds.
    """

    lon: np.ndarray
    lat: np.ndarray
    heights: np.ndarray
    u: np.ndarray
    v: np.ndarray
    w: np.ndarray | None = None
    times: np.ndarray | None = None
    start_time: np.datetime64 | None = None
    levels_pa: np.ndarray | None = None
    source: str = "array"
    heights_from: str = "given"
    hold_s: float = DEFAULT_HOLD_S
    _table: np.ndarray = field(init=False, repr=False)
    _checked: dict = field(init=False, repr=False, default_factory=dict)

    def __post_init__(self) -> None:
        lon, lat = _axis(self.lon, "lon", -360.0, 360.0), _axis(self.lat, "lat", -90.0, 90.0)
        arrays = {}
        for name in ("heights", "u", "v", "w"):
            a = getattr(self, name)
            a = np.zeros_like(arrays["heights"]) if a is None else np.array(a, dtype=float)
            if a.ndim == 3:
                a = a[None]
            if a.ndim != 4 or a.shape[2:] != (len(lat), len(lon)) or (arrays and a.shape != arrays["heights"].shape):
                raise ValueError(
                    f"WindAnalysis.{name} has shape {np.shape(getattr(self, name))}: allowed (nt, nlev, nlat, nlon) "
                    f"or (nlev, nlat, nlon) with nlat={len(lat)}, nlon={len(lon)}, the same for heights, u, v, w"
                )
            a.setflags(write=False)
            arrays[name] = a
        nt = arrays["heights"].shape[0]
        if not (isinstance(self.hold_s, (int, float)) and math.isfinite(self.hold_s) and self.hold_s >= 0):
            raise ValueError(f"WindAnalysis.hold_s={self.hold_s!r} must be a finite number of seconds >= 0")
        times, start = self.times, self.start_time
        if times is None:
            if nt != 1 or start is not None:
                raise ValueError(
                    f"WindAnalysis.times=None (a steady field) allows one time and no start_time; got {nt} times, "
                    f"start_time={start!r}"
                )
        else:
            times = np.array(times, dtype="datetime64[s]").reshape(-1)
            if len(times) != nt or np.any(np.isnat(times)) or np.any(np.diff(times) <= np.timedelta64(0, "s")):
                raise ValueError(
                    f"WindAnalysis.times={times!r} must be {nt} strictly ascending datetime64 values (one a time slice)"
                )
            times.setflags(write=False)
            start = times[0] if start is None else np.datetime64(start, "s")
            hold = np.timedelta64(int(self.hold_s), "s")
            if np.isnat(start) or not times[0] - hold <= start <= times[-1] + hold:
                raise ValueError(
                    f"WindAnalysis.start_time={start!r} is not covered by analysis {self.source!r}: allowed "
                    f"{_iso(times[0] - hold)} to {_iso(times[-1] + hold)} (its times {_iso(times[0])} to "
                    f"{_iso(times[-1])}, hold_s={self.hold_s:g} s)"
                )
        for name, value in (("lon", lon), ("lat", lat), ("times", times), ("start_time", start), *arrays.items()):
            object.__setattr__(self, name, value)
        h, u, v, w = (arrays[k] for k in ("heights", "u", "v", "w"))
        ok = np.isfinite(h) & np.isfinite(u) & np.isfinite(v) & np.isfinite(w)
        table = np.stack([h, u, v, w, ok.astype(float)], axis=-1)  # (nt, nlev, nlat, nlon, 5)
        table[..., :4][~ok] = 0.0
        object.__setattr__(self, "_table", np.ascontiguousarray(table.transpose(0, 2, 3, 1, 4)))

    # ------------------------------------------------------------------ coverage
    @property
    def coverage(self) -> tuple[float, float, float, float]:
        """(lon_min, lat_min, lon_max, lat_max) degrees covered by the grid."""
        return float(self.lon[0]), float(self.lat[0]), float(self.lon[-1]), float(self.lat[-1])

    @property
    def t_range(self) -> tuple[float, float]:
        """(t_min, t_max) mission seconds covered (the hold included); (-inf, inf) for a steady field."""
        if self.times is None:
            return -math.inf, math.inf
        t0 = float((self.times[0] - self.start_time) / np.timedelta64(1, "s"))
        t1 = float((self.times[-1] - self.start_time) / np.timedelta64(1, "s"))
        return t0 - self.hold_s, t1 + self.hold_s

    def pack_times(self) -> tuple[float, ...]:
        """The mission seconds of the analyses, at which the scenario's packed forecast samples this field
        (``uav_env.world.wind_grid``; (0.0,) for a steady field or one analysis)."""
        if self.times is None or len(self.times) == 1:
            return (0.0,)
        return tuple(float(v) for v in (self.times - self.start_time) / np.timedelta64(1, "s"))

    def _window(self, bounds: tuple[float, float, float, float], what: str) -> None:
        lo0, la0, lo1, la1 = self.coverage
        b = bounds
        eps = 1e-9
        if b[0] < lo0 - eps or b[2] > lo1 + eps or b[1] < la0 - eps or b[3] > la1 + eps:
            raise ValueError(
                f"{what} lon {b[0]:.4f}..{b[2]:.4f}, lat {b[1]:.4f}..{b[3]:.4f} deg is not covered by analysis "
                f"{self.source!r}: allowed lon {lo0:g}..{lo1:g}, lat {la0:g}..{la1:g} deg"
            )

    def check_covers(self, terrain: Any) -> None:
        """Raise ValueError unless the analysis covers the terrain's window (lon/lat) and has, at every time and
        over the whole window, a level above the terrain's highest point. Remembered per window once passed."""
        georef = getattr(terrain, "georef", None)
        if georef is None:
            raise ValueError(
                f"WindAnalysis {self.source!r} needs a geo-referenced terrain (one read from a DEM or a sample) to "
                f"place its lon/lat grid; terrain {getattr(terrain, 'source', terrain)!r} has no geo-reference"
            )
        key = (terrain.lonlat_bounds, terrain.max_height)
        if key in self._checked:
            return
        b = terrain.lonlat_bounds
        self._window(b, f"the window of terrain {terrain.source!r}")
        lon, lat = np.meshgrid(np.linspace(b[0], b[2], 9), np.linspace(b[1], b[3], 9))
        for k in range(self._table.shape[0]):
            cols = self._columns(k, lon.ravel(), lat.ravel())
            top = np.where(cols[..., 4] > _VALID, cols[..., 0], -np.inf).max(axis=1)
            if top.min() < terrain.max_height:
                m = int(np.argmin(top))
                raise ValueError(
                    f"analysis {self.source!r} has no level above the terrain of {terrain.source!r}: its highest "
                    f"level at lon {lon.flat[m]:.3f}, lat {lat.flat[m]:.3f} is at {top[m]:.0f} m, the terrain rises "
                    f"to {terrain.max_height:.0f} m; allowed: an analysis with a level above the ground everywhere"
                )
        self._checked[key] = True

    # ------------------------------------------------------------------ sampling
    def _time_weights(self, t: float) -> list[tuple[int, float]]:
        if self.times is None:
            return [(0, 1.0)]
        t0, t1 = self.t_range
        numeric = isinstance(t, (int, float, np.floating, np.integer)) and not isinstance(t, bool)
        if not (numeric and t0 <= t <= t1):
            finite = numeric and math.isfinite(t)
            when = f" ({_iso(self.start_time + np.timedelta64(round(t), 's'))})" if finite else ""
            raise ValueError(
                f"t={t!r} s{when} is not covered by analysis {self.source!r}: allowed {t0:g} to {t1:g} s from the "
                f"start {_iso(self.start_time)} (its times {_iso(self.times[0])} to {_iso(self.times[-1])}, "
                f"hold_s={self.hold_s:g} s)"
            )
        rel = (self.times - self.start_time) / np.timedelta64(1, "s")
        s = min(max(float(t), rel[0]), rel[-1])
        if len(rel) == 1:
            return [(0, 1.0)]
        n = min(int(np.searchsorted(rel, s, side="right")) - 1, len(rel) - 2)
        a = (s - rel[n]) / (rel[n + 1] - rel[n])
        return [(n, 1.0 - a), (n + 1, a)]

    def _columns(self, k: int, lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
        """(N, nlev, 5) level columns [height, u, v, w, valid] of time slice k, bilinear at (N,) lon, lat."""

        def cell(axis: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            i = np.clip(np.searchsorted(axis, q, side="right") - 1, 0, len(axis) - 2)
            return i, ((q - axis[i]) / (axis[i + 1] - axis[i]))[:, None, None]

        i, fx = cell(self.lon, lon)
        j, fy = cell(self.lat, lat)
        tab = self._table[k]
        return (1 - fy) * ((1 - fx) * tab[j, i] + fx * tab[j, i + 1]) + fy * (
            (1 - fx) * tab[j + 1, i] + fx * tab[j + 1, i + 1]
        )

    def at(
        self, lon: ArrayLike, lat: ArrayLike, z: ArrayLike, t: float = 0.0, ground: ArrayLike | None = None
    ) -> np.ndarray:
        """(N, 3) m/s east, north, up at (N,) lon, lat degrees, z metres AMSL, t seconds from ``start_time``;
        levels below ``ground`` (N,) metres AMSL are masked (None: no terrain, every level is used)."""
        lon, lat, z = (np.asarray(a, dtype=float).reshape(-1) for a in (lon, lat, z))
        if not len(lon) == len(lat) == len(z):
            raise ValueError(f"lon, lat, z must have one value per point; got {len(lon)}, {len(lat)}, {len(z)}")
        if len(lon) == 0:
            return np.zeros((0, 3))
        g = None if ground is None else np.broadcast_to(np.asarray(ground, dtype=float).reshape(-1), lon.shape)
        bounds = (float(lon.min()), float(lat.min()), float(lon.max()), float(lat.max()))
        self._window(bounds, "points spanning")
        out = np.zeros((len(lon), 3))
        for k, wt in self._time_weights(t):
            if wt:
                cols = self._columns(k, lon, lat)
                out += wt * interp_column(cols, z[:, None], g, f"analysis {self.source!r}")[:, 0]
        return out

    def velocity(self, points: np.ndarray, t: float, terrain: Any) -> np.ndarray:
        """(N, 3) m/s east, north, up (towards) at (N, 3) points metres of the terrain's frame, time t seconds from
        ``start_time``: the terrain's geo-reference places the points, its heights mask the levels below ground."""
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        self.check_covers(terrain)
        lon, lat = terrain.to_lonlat(p[:, 0], p[:, 1])
        return self.at(lon, lat, p[:, 2], t, terrain.height_at(p[:, 0], p[:, 1]))

    # ------------------------------------------------------------------ packing
    def pack(
        self, terrain: Any, nx: int = 33, ny: int = 33, heights_agl: ArrayLike = DEFAULT_HEIGHTS_AGL
    ) -> PackedWind:
        """The wind on an (nx, ny) grid over the terrain's extent at ``heights_agl`` (nz,) metres above its
        ground, at every analysis time: a :class:`PackedWind` with ``wind`` (nt, nx, ny, nz, 3) float64."""
        for name, n in (("nx", nx), ("ny", ny)):
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
                raise ValueError(f"WindAnalysis.pack {name}={n!r} must be an int >= 2")
        agl = np.array(heights_agl, dtype=float).reshape(-1)
        if len(agl) == 0 or not np.all(np.isfinite(agl)) or np.any(agl < 0) or np.any(np.diff(agl) <= 0):
            raise ValueError(
                f"WindAnalysis.pack heights_agl={agl.tolist()!r} must be finite metres >= 0, strictly ascending"
            )
        self.check_covers(terrain)
        w, h = terrain.extent
        xs, ys = np.linspace(0.0, w, nx), np.linspace(0.0, h, ny)
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        lon, lat = terrain.to_lonlat(gx.ravel(), gy.ravel())
        ground = terrain.height_at(gx.ravel(), gy.ravel())
        z = ground[:, None] + agl[None, :]
        nt = self._table.shape[0]
        wind = np.empty((nt, nx * ny, len(agl), 3))
        for k in range(nt):
            wind[k] = interp_column(self._columns(k, lon, lat), z, ground, f"analysis {self.source!r}")
        if self.times is None:
            t = np.zeros(1)
        else:
            t = (self.times - self.start_time) / np.timedelta64(1, "s")
        t_min, t_max = self.t_range
        for a in (xs, ys, agl, t):
            a.setflags(write=False)
        return PackedWind(
            xs,
            ys,
            agl,
            np.asarray(t, dtype=float),
            ground.reshape(nx, ny),
            wind.reshape(nt, nx, ny, len(agl), 3),
            t_min,
            t_max,
        )
