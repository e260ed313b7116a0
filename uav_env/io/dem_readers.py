"""DEM readers: SRTM ``.hgt`` (plain, ``.zip``, ``.gz``), GeoTIFF and matplotlib's shipped sample DEM.

Every reader returns a :class:`~uav_env.world.terrain.Terrain` in a local metric frame (x east, y north, metres from
its south-west sample). A north-up lon/lat grid (SRTM, a geographic GeoTIFF, the sample) is cropped to the
requested box in index space, its voids are filled, and it is projected once: a transverse Mercator centred
on the window, metric nodes at the native spacing inside the box, heights sampled bilinearly from the
lon/lat grid. A projected GeoTIFF is only re-ordered to ``[x, y]`` (and scaled to metres when its CRS is in feet).

Voids are the file's nodata samples (SRTM: -32768) and, in SRTM tiles, any sample outside
:data:`HGT_VALID_RANGE_M` (-1500 to 9000 m: the lowest and highest land, -430 and 8849 m, with a margin; a
sample such as 32767 or -32000 is a fault, not a height) and, in GeoTIFFs, any sample outside
:data:`EARTH_RANGE_M` (-11,500 to 9,000 m: the ocean's deepest point to the highest peak, so bathymetry
stays). They are counted in ``Terrain.void_fraction`` and filled; a window more than :data:`MAX_VOID_FRACTION`
void is refused (too little terrain to interpolate from).
"""

from __future__ import annotations

import functools
import gzip
import os
import zipfile
import zlib
from pathlib import Path

import numpy as np
from scipy import ndimage

from uav_env.world._optional import import_rasterio
from uav_env.world.geo import GeoReference, ProjCRS, inscribed_rectangle, parse_tile_name, utm_projection
from uav_env.world.terrain import SAMPLE_NAMES, Terrain, install_reader
from uav_env.world.voids import fill_voids

Bounds = tuple[float, float, float, float]

SUPPORTED_SUFFIXES: tuple[str, ...] = (".hgt", ".zip", ".gz", ".tif", ".tiff")
HGT_VOID = -32768
HGT_VALID_RANGE_M: tuple[float, float] = (-1500.0, 9000.0)  # SRTM samples outside are voids
EARTH_RANGE_M: tuple[float, float] = (-11_500.0, 9_000.0)  # GeoTIFF samples outside are voids
MAX_VOID_FRACTION = 0.95  # a window with a larger share of voids is refused
_HGT_SIDES: dict[int, int] = {2 * 1201**2: 1201, 2 * 3601**2: 3601}  # byte size -> samples per side
_BOUNDS_TOL_DEG = 1e-6


# ---------------------------------------------------------------------------------------------- dispatch
def read_dem(path: str | os.PathLike[str], bounds: Bounds | None = None) -> Terrain:
    """Read a DEM file into a metric Terrain.

    ``path`` ends in ``.hgt``, ``.zip`` (holding exactly one ``.hgt``), ``.gz`` (gzip of a ``.hgt``), ``.tif`` or
    ``.tiff``; ``bounds`` = (lon_min, lat_min, lon_max, lat_max) in degrees (longitudes in [-180, 180], latitudes
    in [-90, 90]), or None for the whole file. A file that is not what its suffix says raises ValueError naming it.
    """
    p = Path(path)
    name = p.name.lower()
    if not name.endswith(SUPPORTED_SUFFIXES):
        raise ValueError(f"{str(p)!r}: unsupported DEM file type; supported suffixes are {SUPPORTED_SUFFIXES}")
    if p.is_dir():
        raise ValueError(f"DEM {str(p)!r} is a directory, not a DEM file")
    if not p.is_file():
        raise FileNotFoundError(f"DEM file not found: {str(p)!r}")
    box = None if bounds is None else _validate_bounds(bounds)
    if name.endswith(".hgt"):
        return _hgt_terrain(p.read_bytes(), p.name, box, p.name)
    if name.endswith(".zip"):
        data, member = _read_zip_member(p)
        return _hgt_terrain(data, Path(member).name, box, p.name)
    if name.endswith(".gz"):
        try:
            with gzip.open(p, "rb") as f:
                data = f.read()
        except (OSError, EOFError) as exc:
            raise ValueError(f"{str(p)!r} is not a readable gzip file: {exc}") from exc
        return _hgt_terrain(data, p.name[:-3], box, p.name)
    return _read_geotiff(p, box)


def _validate_bounds(bounds: Bounds) -> Bounds:
    try:
        b = tuple(float(v) for v in bounds)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"bounds={bounds!r} must be 4 numbers (lon_min, lat_min, lon_max, lat_max) deg") from exc
    if len(b) == 4 and all(np.isfinite(b)) and b[0] > 0 > b[2] and b[1] < b[3] and max(abs(b[0]), abs(b[2])) <= 180:
        raise ValueError(
            f"bounds={bounds!r} has lon_min > lon_max: a box across the antimeridian (lon +-180 deg), which is not "
            "supported; ask for each side of 180 deg alone"
        )
    if len(b) != 4 or not all(np.isfinite(b)) or not (b[0] < b[2] and b[1] < b[3]):
        raise ValueError(
            f"bounds={bounds!r} must be 4 finite numbers (lon_min, lat_min, lon_max, lat_max) deg "
            "with lon_min < lon_max and lat_min < lat_max"
        )
    for name, v, lim in (("lon_min", b[0], 180), ("lat_min", b[1], 90), ("lon_max", b[2], 180), ("lat_max", b[3], 90)):
        if abs(v) > lim:
            raise ValueError(f"bounds {name}={v} deg is outside [-{lim}, {lim}] deg")
    return b  # type: ignore[return-value]


# ---------------------------------------------------------------------------------------------- SRTM
def _read_zip_member(path: Path) -> tuple[bytes, str]:
    """Bytes and name of the ``.hgt`` member of a zip archive; none, or more than one, is an error naming them."""
    try:
        with zipfile.ZipFile(path) as zf:
            names = zf.namelist()
            members = [n for n in names if n.lower().endswith(".hgt") and not n.endswith("/")]
            if not members:
                raise ValueError(f"{str(path)!r} holds no .hgt member; its members are {names}")
            if len(members) > 1:
                raise ValueError(
                    f"{str(path)!r} holds {len(members)} .hgt members {members}; a zip must hold one tile "
                    "(extract the one you mean and read it, or zip each tile on its own)"
                )
            return zf.read(members[0]), members[0]
    except (zipfile.BadZipFile, EOFError, zlib.error) as exc:
        raise ValueError(f"{str(path)!r} is not a valid zip archive: {exc}") from exc


def _hgt_terrain(data: bytes, tile_name: str, bounds: Bounds | None, source: str) -> Terrain:
    """Decode SRTM-3/SRTM-1 bytes (big-endian int16, row 0 north, samples on nodes) into a Terrain."""
    n = _HGT_SIDES.get(len(data))
    if n is None:
        allowed = ", ".join(
            f"{size} bytes (SRTM-{1 if side == 3601 else 3}, {side}x{side})" for size, side in _HGT_SIDES.items()
        )
        raise ValueError(f"{source}: .hgt data is {len(data)} bytes; expected {allowed} (truncated file?)")
    lon0, lat0 = parse_tile_name(tile_name)
    grid = np.frombuffer(data, dtype=">i2").reshape(n, n)
    step = 1.0 / (n - 1)
    return geographic_grid_to_terrain(
        grid, lon0, lat0 + 1.0, (step, step), bounds, HGT_VOID, source, valid_range=HGT_VALID_RANGE_M
    )


# ---------------------------------------------------------------------------------------------- geographic grids
def geographic_grid_to_terrain(
    grid: np.ndarray,
    lon_first: float,
    lat_first: float,
    step_deg: tuple[float, float],
    bounds: Bounds | None,
    nodata: float | None,
    source: str,
    valid_range: tuple[float, float] | None = None,
) -> Terrain:
    """Project a north-up lon/lat grid onto a local metric Terrain.

    ``grid`` rows run north -> south and columns west -> east; sample (r, c) lies at
    lon = ``lon_first`` + c * dlon, lat = ``lat_first`` - r * dlat with ``step_deg`` = (dlon, dlat) > 0 degrees.
    Samples equal to ``nodata``, NaN, or outside ``valid_range`` (metres) are voids: counted over the cropped
    window and filled. A grid reaching beyond latitude +-90 or longitude +-180 deg raises ValueError.
    """
    dlon, dlat = float(step_deg[0]), float(step_deg[1])
    nrows, ncols = grid.shape
    full = (lon_first, lat_first - (nrows - 1) * dlat, lon_first + (ncols - 1) * dlon, lat_first)
    tol = _BOUNDS_TOL_DEG
    if -90 - tol <= full[1] and full[3] <= 90 + tol and (full[0] < -180 - tol) != (full[2] > 180 + tol):
        if full[0] < 180 + tol and full[2] > -180 - tol:  # one side beyond +-180: it runs across the antimeridian
            raise ValueError(
                f"{source}: the grid spans lon=[{full[0]:.6f}, {full[2]:.6f}] deg, across the antimeridian (lon "
                "+-180 deg), which is not supported: crop or split the DEM at 180 deg and read each side alone"
            )
    if not (-90 - tol <= full[1] and full[3] <= 90 + tol and -180 - tol <= full[0] and full[2] <= 180 + tol):
        raise ValueError(
            f"{source}: the grid spans lon=[{full[0]:.6f}, {full[2]:.6f}], lat=[{full[1]:.6f}, {full[3]:.6f}] deg, "
            "beyond the Earth's lon [-180, 180], lat [-90, 90] deg (a wrong geo-reference?)"
        )
    box = full if bounds is None else _box_inside(bounds, full, source)

    # (1) the index window whose samples cover the box
    c0 = max(0, int(np.floor((box[0] - lon_first) / dlon + 1e-9)))
    c1 = min(ncols - 1, int(np.ceil((box[2] - lon_first) / dlon - 1e-9)))
    r0 = max(0, int(np.floor((lat_first - box[3]) / dlat + 1e-9)))
    r1 = min(nrows - 1, int(np.ceil((lat_first - box[1]) / dlat - 1e-9)))
    c1, r1 = max(c1, min(c0 + 1, ncols - 1)), max(r1, min(r0 + 1, nrows - 1))
    window = np.asarray(grid[r0 : r1 + 1, c0 : c1 + 1], dtype=float)

    # (2) voids
    void = ~np.isfinite(window)
    if nodata is not None and np.isfinite(nodata):
        void |= window == nodata
    if valid_range is not None:
        void |= (window < valid_range[0]) | (window > valid_range[1])
    void_fraction = float(void.mean())
    if void_fraction > MAX_VOID_FRACTION:
        raise ValueError(
            f"{source}: the window lon=[{box[0]:.6f}, {box[2]:.6f}], lat=[{box[1]:.6f}, {box[3]:.6f}] deg is "
            f"(nearly) all void ({100 * void_fraction:.2f} % of {void.size} samples, more than "
            f"{100 * MAX_VOID_FRACTION:.0f} %): too little terrain to interpolate from; choose a window with more land"
        )
    if void.any():
        window = fill_voids(window, void)

    # (3) one projection to the local frame, native spacing at the window centre, bilinear sampling
    lon_c, lat_c = 0.5 * (box[0] + box[2]), 0.5 * (box[1] + box[3])
    georef = GeoReference.local(box[0], box[1], lon_c)
    (x_lo, x_hi), (y_lo, y_hi) = inscribed_rectangle(georef, *box)
    e, n = georef.from_lonlat(
        np.array([lon_c - dlon / 2, lon_c + dlon / 2, lon_c, lon_c]),
        np.array([lat_c, lat_c, lat_c - dlat / 2, lat_c + dlat / 2]),
    )
    dx, dy = float(e[1] - e[0]), float(n[3] - n[2])
    nx = int(np.floor((x_hi - x_lo) / dx + 1e-9)) + 1
    ny = int(np.floor((y_hi - y_lo) / dy + 1e-9)) + 1
    if nx < 2 or ny < 2:
        why = ""
        if window.shape[0] < 3 or window.shape[1] < 3:
            why = (
                f" (the grid has only {window.shape[0]} x {window.shape[1]} samples there: projected to metres, its "
                "inner rectangle is narrower than two samples; a DEM needs at least 3 x 3 samples)"
            )
        elif max(abs(box[1]), abs(box[3])) > 80:
            why = (
                f" (at lat {max(abs(box[1]), abs(box[3])):.1f} deg, near the pole, the local metric frame this reader "
                "projects to does not hold a window: DEMs beyond 80 deg of latitude are not supported)"
            )
        raise ValueError(
            f"{source}: bounds lon=[{box[0]}, {box[2]}], lat=[{box[1]}, {box[3]}] deg hold fewer than 2 x 2 "
            f"samples of {dx:.1f} x {dy:.1f} m{why}"
        )
    xs, ys = np.meshgrid(x_lo + np.arange(nx) * dx, y_lo + np.arange(ny) * dy, indexing="ij")
    lon, lat = georef.to_lonlat(xs, ys)
    rows = (lat_first - r0 * dlat - lat) / dlat
    cols = (lon - (lon_first + c0 * dlon)) / dlon
    heights = ndimage.map_coordinates(window, np.stack([rows.ravel(), cols.ravel()]), order=1, mode="nearest")
    return Terrain(heights.reshape(nx, ny), (dx, dy), georef.shifted(x_lo, y_lo), void_fraction, source)


def _box_inside(bounds: Bounds, full: Bounds, source: str) -> Bounds:
    """``bounds`` clipped to the grid's ``full`` range, or ValueError when it lies outside (beyond 1e-6 deg)."""
    b = _validate_bounds(bounds)
    t = _BOUNDS_TOL_DEG
    if b[0] < full[0] - t or b[1] < full[1] - t or b[2] > full[2] + t or b[3] > full[3] + t:
        raise ValueError(
            f"{source}: bounds lon=[{b[0]}, {b[2]}], lat=[{b[1]}, {b[3]}] deg lie outside the grid's "
            f"lon=[{full[0]:.6f}, {full[2]:.6f}], lat=[{full[1]:.6f}, {full[3]:.6f}] deg"
        )
    return max(b[0], full[0]), max(b[1], full[1]), min(b[2], full[2]), min(b[3], full[3])


# ---------------------------------------------------------------------------------------------- GeoTIFF
_METRE_NAMES = frozenset({"m", "metre", "metres", "meter", "meters"})
_FOOT_M = {"ft": 0.3048, "foot": 0.3048, "feet": 0.3048, "international foot": 0.3048}
_FOOT_M |= {"us-ft": 1200 / 3937, "ftus": 1200 / 3937, "us survey foot": 1200 / 3937, "foot_us": 1200 / 3937}


def _height_unit_m(band_unit: str, crs_unit: str, crs_unit_m: float, source: str) -> float:
    """Metres of one unit of a projected GeoTIFF's heights.

    The band's unit (GDAL's unit type: ``m``, ``ft``, ``US survey foot``, ...) when the file names one; else the
    assumption that the heights are in the CRS's linear unit ``crs_unit`` (``crs_unit_m`` metres each), as in the
    usual DEMs of a state-plane CRS in feet: a 2D CRS carries no vertical unit. An unknown band unit is an error."""
    name = band_unit.strip().lower()
    if not name:
        return crs_unit_m
    if name in _METRE_NAMES:
        return 1.0
    if name in _FOOT_M:
        return _FOOT_M[name]
    known = sorted(_METRE_NAMES | set(_FOOT_M))
    raise ValueError(
        f"{source}: its heights are in {band_unit!r}, a unit this reader does not know (its CRS is in {crs_unit!r}); "
        f"known height units: {known}"
    )


def _read_geotiff(path: Path, bounds: Bounds | None) -> Terrain:
    """First band of a GeoTIFF: geographic CRS -> projected like SRTM; projected CRS -> re-ordered as is.

    A projected CRS whose linear unit is not the metre (US survey feet, EPSG:2229) is converted by its
    ``crs.linear_units_factor``: the cell size and the origin, and the heights by the band's unit when the file
    names one, else by the CRS's unit (assumed the same as the horizontal one; see :func:`_height_unit_m`)."""
    rasterio = import_rasterio()
    try:
        with rasterio.open(path) as ds:
            crs, t, nodata, band_unit = ds.crs, ds.transform, ds.nodata, (ds.units or ("",))[0] or ""
            if crs is None:
                raise ValueError(f"{path.name}: GeoTIFF has no CRS; a geographic or projected CRS is required")
            if t.b != 0 or t.d != 0:
                raise ValueError(f"{path.name}: rotated or sheared transform {tuple(t)[:6]} is not supported")
            grid = ds.read(1)
    except rasterio.errors.RasterioError as exc:  # not a GeoTIFF (a text file named .tif), truncated, unreadable
        raise ValueError(f"{str(path)!r} is not a readable GeoTIFF: {' '.join(str(exc).split())}") from None
    nrows, ncols = grid.shape
    if crs.is_geographic:
        # pixel centre (r, c) = transform * (c + 0.5, r + 0.5); make it north-up, west -> east
        lon_first, lat_first = t.c + 0.5 * t.a, t.f + 0.5 * t.e
        if t.a < 0:
            grid, lon_first = grid[:, ::-1], t.c + (ncols - 0.5) * t.a
        if t.e > 0:
            grid, lat_first = grid[::-1, :], t.f + (nrows - 0.5) * t.e
        return geographic_grid_to_terrain(
            grid, lon_first, lat_first, (abs(t.a), abs(t.e)), bounds, nodata, path.name, valid_range=EARTH_RANGE_M
        )

    # projected: heights[i, j] with i east, j north, converted to metres by the CRS's linear unit
    unit, factor = crs.linear_units_factor if crs.is_projected else ("metre", 1.0)
    unit_m, z_m = float(factor), _height_unit_m(band_unit, unit, float(factor), path.name)
    raw = np.asarray(grid, dtype=float).T
    if t.a < 0:
        raw = raw[::-1, :]
    if t.e < 0:
        raw = raw[:, ::-1]
    hxy = raw * z_m if z_m != 1.0 else raw
    e0 = t.c + ((0 if t.a > 0 else ncols - 1) + 0.5) * t.a  # the south-west pixel centre (no rotation), CRS units
    n0 = t.f + ((nrows - 1 if t.e < 0 else 0) + 0.5) * t.e
    epsg = crs.to_epsg()
    projection = utm_projection(epsg) if epsg is not None and unit_m == 1.0 else None
    projection = projection if projection is not None else ProjCRS(crs.to_wkt(), unit_m)
    georef = GeoReference(projection, float(e0) * unit_m, float(n0) * unit_m)
    void = ~np.isfinite(hxy) | (hxy < EARTH_RANGE_M[0]) | (hxy > EARTH_RANGE_M[1])
    if nodata is not None and np.isfinite(nodata):
        void |= raw == nodata  # nodata is a value of the file, in its own unit
    void_fraction = float(void.mean())
    if void_fraction > MAX_VOID_FRACTION:
        raise ValueError(
            f"{path.name}: the raster is (nearly) all void ({100 * void_fraction:.2f} % of {void.size} samples, "
            f"more than {100 * MAX_VOID_FRACTION:.0f} %): too little terrain to interpolate from"
        )
    cell = (abs(t.a) * unit_m, abs(t.e) * unit_m)
    terrain = Terrain(fill_voids(hxy, void), cell, georef, void_fraction, path.name)
    if bounds is None:
        return terrain
    cropped = terrain.crop_lonlat(*bounds)
    if void_fraction > 0:  # the void share of the kept window: crop the mask exactly like the heights
        mask = Terrain(void.astype(float), cell, georef).crop_lonlat(*bounds)
        cropped = Terrain(cropped.heights, cell, cropped.georef, float(mask.heights.mean()), path.name)
    return cropped


# ---------------------------------------------------------------------------------------------- samples
@functools.lru_cache(maxsize=1)
def _jacksboro_raw() -> tuple[np.ndarray, float, float, float, float, float, float]:
    """matplotlib's jacksboro_fault_dem.npz: (elevation (read-only), dx, dy, xmin, xmax, ymin, ymax)."""
    from matplotlib import cbook

    with cbook.get_sample_data("jacksboro_fault_dem.npz") as npz:
        elevation = np.array(npz["elevation"])
        meta = tuple(float(npz[k]) for k in ("dx", "dy", "xmin", "xmax", "ymin", "ymax"))
    elevation.setflags(write=False)
    return (elevation, *meta)  # type: ignore[return-value]


def _first_centre(lo: float, hi: float, n: int, step: float, what: str) -> float:
    """Centre of the first sample of ``n`` spanning [lo, hi]: the span is n steps (pixel edges, as in this
    file) or n - 1 steps (sample nodes)."""
    span = hi - lo
    if abs(span - n * step) <= 1e-3 * step:
        return lo + 0.5 * step
    if abs(span - (n - 1) * step) <= 1e-3 * step:
        return lo
    raise ValueError(f"sample {what} span {span} deg matches neither {n} nor {n - 1} steps of {step} deg")


def read_sample(name: str = "jacksboro", bounds: Bounds | None = None) -> Terrain:
    """A DEM shipped by a dependency (no download), projected like an SRTM tile.

    ``"jacksboro"``: matplotlib's ``jacksboro_fault_dem.npz``, 344 x 403 samples at 3 arc-seconds, 236-1076 m,
    Cumberland Mountains, Tennessee. Its row 0 is the north edge although its ``ymin`` is the larger latitude;
    ``xmin..xmax`` and ``ymin..ymax`` are pixel edges.
    """
    if name not in SAMPLE_NAMES:
        raise ValueError(f"unknown sample name={name!r}; valid names are {SAMPLE_NAMES}")
    elevation, dx, dy, xmin, xmax, ymin, ymax = _jacksboro_raw()
    nrows, ncols = elevation.shape
    west = _first_centre(min(xmin, xmax), max(xmin, xmax), ncols, dx, "longitude")
    south_first = _first_centre(min(ymin, ymax), max(ymin, ymax), nrows, dy, "latitude")
    north = south_first + (nrows - 1) * dy  # row 0 = north edge, whatever order ymin/ymax come in
    return geographic_grid_to_terrain(elevation, west, north, (dx, dy), bounds, None, name)


install_reader("file", read_dem)  # Terrain.from_file
install_reader("sample", read_sample)  # Terrain.from_sample
