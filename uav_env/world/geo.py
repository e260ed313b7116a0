"""Geodesy: the map between longitude/latitude and the local metric frame of a terrain.

Every geo-referenced :class:`~uav_env.world.terrain.Terrain` lives in a local frame: x east and y north, in metres,
from the south-west corner of its window. :class:`GeoReference` keeps that frame's link to the Earth both ways
(``to_lonlat`` / ``from_lonlat``) for export and for placing things given in degrees.

The projection is transverse Mercator on the WGS84 ellipsoid (Krueger's series to fourth order in the third
flattening, Karney 2011: a round trip within 1e-10 deg). Centred on the window, its scale error is
1 + d^2 / (2 R^2): 1.1e-5 at 30 km from the central meridian, far inside the 0.1 % this project promises over
60 km. Projected GeoTIFFs in a UTM zone use the same code with the zone's parameters; any other projected CRS
goes through PROJ (rasterio, the ``geo`` extra).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Protocol

import numpy as np

from uav_env.world._optional import import_rasterio

WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563

_N = WGS84_F / (2.0 - WGS84_F)
_A_RECT = WGS84_A / (1.0 + _N) * (1.0 + _N**2 / 4.0 + _N**4 / 64.0)
_ALPHA = (
    _N / 2.0 - 2.0 * _N**2 / 3.0 + 5.0 * _N**3 / 16.0 + 41.0 * _N**4 / 180.0,
    13.0 * _N**2 / 48.0 - 3.0 * _N**3 / 5.0 + 557.0 * _N**4 / 1440.0,
    61.0 * _N**3 / 240.0 - 103.0 * _N**4 / 140.0,
    49561.0 * _N**4 / 161280.0,
)
_BETA = (
    _N / 2.0 - 2.0 * _N**2 / 3.0 + 37.0 * _N**3 / 96.0 - _N**4 / 360.0,
    _N**2 / 48.0 + _N**3 / 15.0 - 437.0 * _N**4 / 1440.0,
    17.0 * _N**3 / 480.0 - 37.0 * _N**4 / 840.0,
    4397.0 * _N**4 / 161280.0,
)
_DELTA = (
    2.0 * _N - 2.0 * _N**2 / 3.0 - 2.0 * _N**3 + 116.0 * _N**4 / 45.0,
    7.0 * _N**2 / 3.0 - 8.0 * _N**3 / 5.0 - 227.0 * _N**4 / 45.0,
    56.0 * _N**3 / 15.0 - 136.0 * _N**4 / 35.0,
    4279.0 * _N**4 / 630.0,
)
_TWO_SQRT_N = 2.0 * math.sqrt(_N) / (1.0 + _N)


class Projection(Protocol):
    """A map projection: degrees <-> projected metres (easting, northing)."""

    def forward(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...

    def inverse(self, e: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class TransverseMercator:
    """Transverse Mercator on WGS84 with central meridian ``lon0_deg`` and scale ``k0`` on it."""

    lon0_deg: float
    k0: float = 1.0
    false_easting: float = 0.0
    false_northing: float = 0.0

    def __post_init__(self) -> None:
        if not -180.0 <= self.lon0_deg <= 180.0:
            raise ValueError(f"lon0_deg={self.lon0_deg} is outside [-180, 180] degrees")
        if not 0.0 < self.k0 <= 2.0:
            raise ValueError(f"k0={self.k0} must lie in (0, 2]")

    def forward(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Degrees -> (easting, northing) in metres; vectorised, any matching shapes. A latitude beyond +-90 deg
        raises ValueError (it names no point on the Earth)."""
        lat_deg = np.asarray(lat, dtype=float)
        check_latitude(lat_deg)
        phi = np.radians(lat_deg)
        dlam = np.radians(np.asarray(lon, dtype=float) - self.lon0_deg)
        s = np.sin(phi)
        t = np.sinh(np.arctanh(s) - _TWO_SQRT_N * np.arctanh(_TWO_SQRT_N * s))
        xi_p = np.arctan2(t, np.cos(dlam))
        eta_p = np.arctanh(np.sin(dlam) / np.sqrt(1.0 + t * t))
        xi, eta = xi_p.copy(), eta_p.copy()
        for j, a in enumerate(_ALPHA, start=1):
            xi += a * np.sin(2 * j * xi_p) * np.cosh(2 * j * eta_p)
            eta += a * np.cos(2 * j * xi_p) * np.sinh(2 * j * eta_p)
        scale = self.k0 * _A_RECT
        return self.false_easting + scale * eta, self.false_northing + scale * xi

    def inverse(self, e: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(easting, northing) in metres -> (lon, lat) in degrees."""
        scale = self.k0 * _A_RECT
        xi = (np.asarray(n, dtype=float) - self.false_northing) / scale
        eta = (np.asarray(e, dtype=float) - self.false_easting) / scale
        xi_p, eta_p = xi.copy(), eta.copy()
        for j, b in enumerate(_BETA, start=1):
            xi_p -= b * np.sin(2 * j * xi) * np.cosh(2 * j * eta)
            eta_p -= b * np.cos(2 * j * xi) * np.sinh(2 * j * eta)
        chi = np.arcsin(np.sin(xi_p) / np.cosh(eta_p))
        phi = chi.copy()
        for j, d in enumerate(_DELTA, start=1):
            phi += d * np.sin(2 * j * chi)
        lam = np.arctan2(np.sinh(eta_p), np.cos(xi_p))
        return self.lon0_deg + np.degrees(lam), np.degrees(phi)


def check_latitude(lat: np.ndarray | float, name: str = "lat") -> None:
    """Raise ValueError naming ``name`` and the worst value when a latitude lies beyond +-90 degrees."""
    a = np.abs(np.asarray(lat, dtype=float))
    if a.size and np.nanmax(a, initial=0.0) > 90.0:
        worst = np.asarray(lat, dtype=float).reshape(-1)[int(np.nanargmax(a.reshape(-1)))]
        raise ValueError(f"{name}={worst} deg is outside [-90, 90] deg")


def utm_projection(epsg: int) -> TransverseMercator | None:
    """The UTM zone of a WGS84 EPSG code (326zz north, 327zz south), or None for any other code."""
    if 32601 <= epsg <= 32660:
        zone, northing = epsg - 32600, 0.0
    elif 32701 <= epsg <= 32760:
        zone, northing = epsg - 32700, 10_000_000.0
    else:
        return None
    return TransverseMercator(-183.0 + 6.0 * zone, 0.9996, 500_000.0, northing)


@dataclass(frozen=True)
class ProjCRS:
    """Any projected CRS, through PROJ (rasterio, the ``geo`` extra); used for non-UTM GeoTIFFs.

    ``forward`` / ``inverse`` work in metres: a CRS whose linear unit is not the metre (US survey feet, EPSG:2229)
    is scaled by ``unit_m``, the metres of one of its units (``crs.linear_units_factor``)."""

    wkt: str
    unit_m: float = 1.0

    def _transform(self, src: str, dst: str, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        warp = import_rasterio("rasterio.warp")
        shape = np.shape(a)
        xs, ys = warp.transform(src, dst, np.ravel(a).tolist(), np.ravel(b).tolist())
        return np.reshape(xs, shape), np.reshape(ys, shape)

    def forward(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        e, n = self._transform("EPSG:4326", self.wkt, lon, lat)
        return e * self.unit_m, n * self.unit_m

    def inverse(self, e: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self._transform(self.wkt, "EPSG:4326", np.asarray(e) / self.unit_m, np.asarray(n) / self.unit_m)


@dataclass(frozen=True)
class GeoReference:
    """Local frame (x east, y north, metres) = projected coordinates minus the origin ``(e0, n0)``."""

    projection: TransverseMercator | ProjCRS
    e0: float
    n0: float

    @classmethod
    def local(cls, lon0: float, lat0: float, lon_c: float | None = None) -> GeoReference:
        """A frame with origin at (lon0, lat0) deg, on a transverse Mercator centred on meridian ``lon_c``;
        lon0 must lie in [-180, 180] and lat0 in [-90, 90] deg."""
        if not -180.0 <= float(lon0) <= 180.0:
            raise ValueError(f"lon0={lon0} deg is outside [-180, 180] deg")
        check_latitude(lat0, "lat0")
        tm = TransverseMercator(lon0 if lon_c is None else lon_c)
        e0, n0 = tm.forward(np.array(lon0), np.array(lat0))
        return cls(tm, float(e0), float(n0))

    def to_lonlat(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Local metres -> (lon, lat) degrees, vectorised."""
        return self.projection.inverse(np.asarray(x, dtype=float) + self.e0, np.asarray(y, dtype=float) + self.n0)

    def from_lonlat(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lon, lat) degrees -> local metres, vectorised."""
        e, n = self.projection.forward(lon, lat)
        return e - self.e0, n - self.n0

    def shifted(self, dx: float, dy: float) -> GeoReference:
        """The frame whose origin is this frame's point (dx, dy) metres (for crops)."""
        return replace(self, e0=self.e0 + dx, n0=self.n0 + dy)


def inscribed_rectangle(
    georef: GeoReference, lon_min: float, lat_min: float, lon_max: float, lat_max: float
) -> tuple[tuple[float, float], tuple[float, float]]:
    """The largest axis-aligned metric rectangle inside a lon/lat box: ((x_lo, x_hi), (y_lo, y_hi))."""
    t = np.linspace(0.0, 1.0, 65)
    west = georef.from_lonlat(np.full_like(t, lon_min), lat_min + t * (lat_max - lat_min))
    east = georef.from_lonlat(np.full_like(t, lon_max), lat_min + t * (lat_max - lat_min))
    south = georef.from_lonlat(lon_min + t * (lon_max - lon_min), np.full_like(t, lat_min))
    north = georef.from_lonlat(lon_min + t * (lon_max - lon_min), np.full_like(t, lat_max))
    return (
        (float(west[0].max()), float(east[0].min())),
        (float(south[1].max()), float(north[1].min())),
    )


_TILE_RE = re.compile(r"([NS])(\d{2})([EW])(\d{3})(?!\d)", re.IGNORECASE)


def parse_tile_name(name: str) -> tuple[float, float]:
    """(lon0, lat0) degrees of the south-west corner named by an SRTM tile name such as ``N29E103``."""
    m = _TILE_RE.search(Path(name).name)
    if m is None:
        raise ValueError(
            f"{name!r} is not an SRTM tile name: expected [N|S]dd[E|W]ddd naming the south-west corner, "
            "e.g. 'N29E103.hgt' or 'S12W077.hgt' (case-insensitive, a prefix such as 'gh_' is allowed)"
        )
    lat0 = int(m.group(2)) * (1 if m.group(1).upper() == "N" else -1)
    lon0 = int(m.group(4)) * (1 if m.group(3).upper() == "E" else -1)
    if not (-90 <= lat0 <= 89 and -180 <= lon0 <= 179):
        raise ValueError(f"{name!r}: tile corner lat={lat0}, lon={lon0} deg is outside [-90, 89] x [-180, 179]")
    return float(lon0), float(lat0)
