"""Terrain from arrays and peaks: sampling, crops, resampling, smoothing, voids."""

import numpy as np
import pytest

from uav_env.world.geo import GeoReference
from uav_env.world.terrain import Terrain, peak_heights
from uav_env.world.voids import fill_voids


def plane(nx=21, ny=11, cell=(10.0, 20.0)):
    x = np.arange(nx)[:, None] * cell[0]
    y = np.arange(ny)[None, :] * cell[1]
    return Terrain.from_array(100.0 + 0.5 * x + 0.25 * y + 0 * x * y, cell)


def test_layout_extent_and_axes():
    t = plane()
    assert t.shape == (21, 11)
    assert t.extent == (200.0, 200.0)
    np.testing.assert_allclose(t.x[:3], [0, 10, 20])
    np.testing.assert_allclose(t.y[:3], [0, 20, 40])
    assert t.heights[2, 1] == 100.0 + 0.5 * 20 + 0.25 * 20
    assert not t.heights.flags.writeable


def test_height_at_is_bilinear_and_vectorised():
    h = np.array([[0.0, 10.0], [20.0, 40.0]])  # h[i, j] at x = 100 i, y = 100 j
    t = Terrain.from_array(h, 100.0)
    # bilinear at (25, 50): (1-.25)(1-.5)*0 + (1-.25)(.5)*10 + (.25)(.5)*20 + (.25)(.5)*40 = 3.75 + 2.5 + 5 = 11.25
    assert t.height_at(25.0, 50.0) == pytest.approx(11.25)
    out = t.height_at(np.array([[0.0, 100.0], [100.0, 50.0]]), np.array([[0.0, 0.0], [100.0, 0.0]]))
    np.testing.assert_allclose(out, [[0.0, 20.0], [40.0, 10.0]])
    # outside: clamped to the edge
    assert t.height_at(-50.0, 0.0) == 0.0


def test_plane_is_reproduced_exactly_by_resampling():
    t = plane()
    r = t.resample(7.0)
    assert r.cell_size == (7.0, 7.0)
    assert r.shape == (29, 29)  # floor(200 / 7) + 1
    x, y = np.meshgrid(r.x, r.y, indexing="ij")
    np.testing.assert_allclose(r.heights, 100.0 + 0.5 * x + 0.25 * y)


def test_crop_keeps_samples_and_shifts_origin_and_georef():
    g = GeoReference.local(10.0, 45.0)
    t = Terrain.from_array(np.arange(21 * 11, dtype=float).reshape(21, 11), 10.0, georef=g)
    c = t.crop(25.0, 30.0, 100.0, 80.0)
    np.testing.assert_array_equal(c.heights, t.heights[3:11, 3:9])
    lon, lat = c.to_lonlat(0.0, 0.0)
    lon2, lat2 = t.to_lonlat(30.0, 30.0)
    assert (lon, lat) == pytest.approx((lon2, lat2), abs=1e-12)
    with pytest.raises(ValueError, match=r"crop window x=\[150.0, 300.0\].*inside the terrain extent x=\[0, 200.0\]"):
        t.crop(150.0, 0.0, 300.0, 50.0)
    with pytest.raises(ValueError, match="fewer than 2 x 2 samples"):
        t.crop(21.0, 0.0, 29.0, 50.0)


def test_crop_lonlat_inside_the_box_and_errors():
    g = GeoReference.local(10.0, 45.0, lon_c=10.05)
    t = Terrain.from_array(np.zeros((101, 121)), 100.0, georef=g)
    b = t.lonlat_bounds
    # the frame's x axis is a grid line, not a parallel: the box dips ~2e-5 deg below the origin latitude
    assert b[0] == pytest.approx(10.0, abs=1e-3) and b[1] == pytest.approx(45.0, abs=1e-4)
    c = t.crop_lonlat(10.02, 45.02, 10.08, 45.08)
    cb = c.lonlat_bounds
    assert cb[0] >= 10.02 - 1e-9 and cb[2] <= 10.08 + 1e-9 and cb[1] >= 45.02 - 1e-9 and cb[3] <= 45.08 + 1e-9
    assert cb[2] - cb[0] > 0.055 and cb[3] - cb[1] > 0.055
    with pytest.raises(ValueError, match=r"lie outside the terrain's lon="):
        t.crop_lonlat(9.0, 45.0, 10.05, 45.05)
    with pytest.raises(ValueError, match="no geo-reference"):
        plane().crop_lonlat(0, 0, 1, 1)
    with pytest.raises(ValueError, match="no geo-reference"):
        plane().to_lonlat(0.0, 0.0)


def test_smoothing_keeps_planes_and_flattens_spikes():
    h = np.zeros((41, 41))
    h[20, 20] = 100.0
    t = Terrain.from_array(h, 10.0)
    s = t.smoothed(20.0)
    assert s.heights.max() < 10.0 and s.heights.sum() == pytest.approx(100.0, rel=1e-6)
    assert t.smoothed(0.0) is t
    with pytest.raises(ValueError, match=r"sigma_m=-1\.0"):
        t.smoothed(-1.0)


def test_from_array_rejects_nan_unless_asked_to_fill():
    h = np.ones((10, 10)) * 50.0
    h[4, 4] = np.nan
    with pytest.raises(ValueError, match=r"1 NaN/inf samples \(1.00 %\); pass fill_voids=True"):
        Terrain.from_array(h, 10.0)
    t = Terrain.from_array(h, 10.0, fill_voids=True)
    assert t.void_fraction == pytest.approx(0.01) and t.heights[4, 4] == pytest.approx(50.0)
    with pytest.raises(ValueError, match="nothing to interpolate from"):
        Terrain.from_array(np.full((10, 10), np.nan), 10.0, fill_voids=True)


@pytest.mark.parametrize(
    ("heights", "cell", "match"),
    [
        (np.zeros(5), 10.0, "2D array"),
        (np.zeros((1, 5)), 10.0, r"at least 2 x 2 samples, got shape \(1, 5\)"),
        (np.zeros((5, 5)), 0.0, r"cell_size=\(0.0, 0.0\) must be two positive"),
        (np.zeros((5, 5)), (10.0, -1.0), "cell_size"),
    ],
)
def test_bad_arrays(heights, cell, match):
    with pytest.raises(ValueError, match=match):
        Terrain.from_array(heights, cell)


def test_peak_formula_and_seeded_peaks():
    params = np.array([[500.0, 500.0, 300.0, 200.0, 100.0]])
    # z(600, 550) = 300 exp(-(100/200)^2 - (50/100)^2) = 300 exp(-0.5)
    assert peak_heights(600.0, 550.0, params) == pytest.approx(300.0 * np.exp(-0.5))
    t = Terrain.from_peak_params(params, size_m=(1000.0, 1000.0), cell_m=100.0, base_m=10.0)
    assert t.heights[5, 5] == pytest.approx(310.0) and t.shape == (11, 11)
    a = Terrain.peaks(np.random.default_rng(3), n_peaks=5)
    b = Terrain.peaks(np.random.default_rng(3), n_peaks=5)
    c = Terrain.peaks(np.random.default_rng(4), n_peaks=5)
    np.testing.assert_array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, c.heights)
    assert a.extent == (10_000.0, 10_000.0) and a.min_height >= 0.0
    with pytest.raises(ValueError, match=r"numpy\.random\.Generator"):
        Terrain.peaks(3)
    with pytest.raises(ValueError, match="height_range_m"):
        Terrain.peaks(np.random.default_rng(0), height_range_m=(5.0, 1.0))


def test_fill_voids_is_exact_on_planes_and_bounded():
    x, y = np.meshgrid(np.arange(30.0), np.arange(20.0), indexing="ij")
    h = 3.0 * x - 2.0 * y + 7.0
    void = np.zeros_like(h, dtype=bool)
    void[5:12, 4:9] = True  # an interior hole: harmonic filling reproduces a plane exactly
    void[20, 10] = True
    np.testing.assert_allclose(fill_voids(np.where(void, -32768.0, h), void), h, atol=1e-9)
    rng = np.random.default_rng(0)
    r = rng.uniform(100.0, 200.0, (40, 40))
    v = rng.random((40, 40)) < 0.3
    f = fill_voids(r, v)
    assert f[v].min() >= r[~v].min() - 1e-9 and f[v].max() <= r[~v].max() + 1e-9
    np.testing.assert_array_equal(f[~v], r[~v])
    with pytest.raises(ValueError, match="shape"):
        fill_voids(r, v[:5])


@pytest.mark.parametrize("path", [None, 3, True, ["a.hgt"]])
def test_from_file_names_a_bad_path(path: object) -> None:
    with pytest.raises(ValueError, match=r"path=.* must be the path of a DEM file \(str or os.PathLike"):
        Terrain.from_file(path)  # type: ignore[arg-type]


def test_crop_larger_than_the_terrain_names_window_and_extent():
    t = Terrain.from_array(np.zeros((11, 21)), 100.0)  # 1000 x 2000 m
    msg = r"crop window x=\[0.0, 5000.0\], y=\[0.0, 5000.0\] m .* extent x=\[0, 1000.0\]"
    with pytest.raises(ValueError, match=msg):
        t.crop(0.0, 0.0, 5000.0, 5000.0)


def test_height_at_is_map_coordinates_bit_for_bit_inside_at_the_edges_and_outside() -> None:
    """The compiled sampler inside the grid and scipy's at its edges give map_coordinates' order-1, "nearest"
    values exactly: random points over and around the area, points on the sample lattice, NaN."""
    from scipy import ndimage

    from uav_env.world.generator import load_dem

    t = load_dem("jacksboro")
    rng = np.random.default_rng(5)
    w, h = t.extent
    x = rng.uniform(-0.05 * w, 1.05 * w, 100_000)
    y = rng.uniform(-0.05 * h, 1.05 * h, 100_000)
    x[:2000] = np.round(x[:2000] / t.cell_size[0]) * t.cell_size[0]
    y[2000:4000] = np.round(y[2000:4000] / t.cell_size[1]) * t.cell_size[1]
    x[:10] = np.nan
    want = ndimage.map_coordinates(
        t.heights, np.stack([x / t.cell_size[0], y / t.cell_size[1]]), order=1, mode="nearest"
    )
    got = t.height_at(x, y)
    np.testing.assert_array_equal(got, want)
    assert got.shape == x.shape and t.height_at(x.reshape(500, 200), y.reshape(500, 200)).shape == (500, 200)
    assert t.height_at(w / 2, h / 2).shape == ()
