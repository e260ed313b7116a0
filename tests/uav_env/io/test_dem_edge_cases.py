"""DEMs the readers cannot take are named for what they are: tiles that are not adjacent, a box or a GeoTIFF across
the antimeridian, a grid too small, a projected CRS in feet (read in metres)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.uav_env.io.test_mosaic import write_tile
from uav_env.io.dem_readers import geographic_grid_to_terrain, read_dem
from uav_env.io.mosaic import read_mosaic


def test_tiles_that_are_not_adjacent_are_named_not_a_memory_error(tmp_path) -> None:
    write_tile(tmp_path, 86, 27, 1201)
    write_tile(tmp_path, 8, 46, 1201)
    with pytest.raises(
        ValueError, match=r"not covered by the tiles .*: tile N27E008 is missing \(the tiles are not adj"
    ):
        read_mosaic([tmp_path / "N27E086.hgt", tmp_path / "N46E008.hgt"])


@pytest.mark.parametrize("reader", ["mosaic", "dem"])
def test_a_box_across_the_antimeridian_is_named(tmp_path, reader) -> None:
    write_tile(tmp_path, 86, 27, 1201)
    box = (179.5, 10.0, -179.5, 11.0)
    with pytest.raises(ValueError, match=r"lon_min > lon_max: a box across the antimeridian .* not supported"):
        if reader == "mosaic":
            read_mosaic([tmp_path / "N27E086.hgt"], box)
        else:
            read_dem(tmp_path / "N27E086.hgt", box)


def test_a_grid_across_the_antimeridian_is_named() -> None:
    grid = np.full((50, 50), 100.0)
    with pytest.raises(ValueError, match=r"across the antimeridian \(lon \+-180 deg\), which is not supported"):
        geographic_grid_to_terrain(grid, 179.8, 10.0, (0.01, 0.01), None, None, "x.tif")


def test_a_two_by_two_dem_says_it_is_too_small() -> None:
    with pytest.raises(ValueError, match=r"the grid has only 2 x 2 samples there.*at least 3 x 3"):
        geographic_grid_to_terrain(np.full((2, 2), 100.0), 10.0, 45.0, (0.01, 0.01), None, None, "tiny.tif")


US_FT = 1200 / 3937  # metres of a US survey foot


def _write_tif(path, crs: str, cell: float, east: float, north: float, heights: np.ndarray, unit: str = "") -> None:
    """A north-up GeoTIFF of ``heights`` (rows north -> south) with ``cell`` pixels from the corner (east, north)."""
    rasterio = pytest.importorskip("rasterio")
    rows, cols = heights.shape
    profile = {"driver": "GTiff", "height": rows, "width": cols, "count": 1, "dtype": "float64", "crs": crs}
    with rasterio.open(path, "w", transform=rasterio.Affine(cell, 0.0, east, 0.0, -cell, north), **profile) as ds:
        ds.write(heights[None])
        if unit:
            ds.set_band_unit(1, unit)


def test_a_projected_geotiff_in_feet_is_read_in_metres(tmp_path) -> None:
    """The same world in US survey feet (EPSG:2229) and in metres (EPSG:26945, the same Lambert zone): the same
    cell size, heights and geo-reference within rounding; a band unit of metres leaves the heights as they are."""
    rng = np.random.default_rng(0)
    heights_m = 300.0 + 50.0 * rng.random((30, 40))
    east_ft, north_ft, cell_ft = 6_400_000.0, 1_900_000.0, 100.0
    _write_tif(tmp_path / "ft.tif", "EPSG:2229", cell_ft, east_ft, north_ft, heights_m / US_FT)
    _write_tif(tmp_path / "ftm.tif", "EPSG:2229", cell_ft, east_ft, north_ft, heights_m, unit="metre")
    _write_tif(tmp_path / "m.tif", "EPSG:26945", cell_ft * US_FT, east_ft * US_FT, north_ft * US_FT, heights_m)
    feet, feet_m, metres = (read_dem(tmp_path / f"{n}.tif") for n in ("ft", "ftm", "m"))
    for t in (feet, feet_m):
        np.testing.assert_allclose(t.cell_size, metres.cell_size, rtol=1e-12)
        np.testing.assert_allclose(t.heights, metres.heights, rtol=1e-9)
        assert t.heights.shape == (40, 30)
        xs, ys = np.array([0.0, 1000.0, 3000.0]), np.array([0.0, 500.0, 2000.0])
        np.testing.assert_allclose(t.georef.to_lonlat(xs, ys), metres.georef.to_lonlat(xs, ys), atol=1e-8)
    assert feet.cell_size == pytest.approx((30.48006096, 30.48006096))  # 100 ft, not 100 m
    lon, lat = metres.georef.to_lonlat(np.array([200.0, 800.0]), np.array([150.0, 600.0]))
    box = (float(lon[0]), float(lat[0]), float(lon[1]), float(lat[1]))
    crop_ft, crop_m = read_dem(tmp_path / "ft.tif", box), read_dem(tmp_path / "m.tif", box)
    assert crop_ft.heights.shape == crop_m.heights.shape
    np.testing.assert_allclose(crop_ft.heights, crop_m.heights, rtol=1e-9)


def test_a_geotiff_with_an_unknown_height_unit_is_refused_naming_it(tmp_path) -> None:
    _write_tif(tmp_path / "fathom.tif", "EPSG:2229", 100.0, 6_400_000.0, 1_900_000.0, np.ones((5, 5)), "fathom")
    with pytest.raises(ValueError, match=r"fathom.tif: its heights are in 'fathom'.*known height units"):
        read_dem(tmp_path / "fathom.tif")
