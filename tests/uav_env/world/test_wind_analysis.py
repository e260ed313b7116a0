"""WindAnalysis: a gridded analysis of the wind as a wind field (uav_env.world.wind_analysis), and the standard
atmosphere (uav_env.world.atmosphere). The arrays tests need nothing optional; the GFS oracles read the real file
(skipped without it or without the 'weather' extra)."""

from __future__ import annotations

import numpy as np
import pytest

from uav_env.world.atmosphere import standard_height, standard_temperature
from uav_env.world.fields import FIELD_KINDS
from uav_env.world.geo import GeoReference
from uav_env.world.presets import load_scenario
from uav_env.world.terrain import Terrain
from uav_env.world.wind_analysis import PackedWind, WindAnalysis

LEVELS_PA = np.array([100000.0, 85000.0, 70000.0, 50000.0])


def _analysis(heights: np.ndarray | None = None, nt: int = 1, **kw) -> WindAnalysis:
    """A 3 x 3-node analysis over 83..86 W, 35..38 N (covers Jacksboro) on 4 levels; u = level index + 10 * time,
    v = -u, w = 0.1 * level index."""
    lon, lat = np.array([-86.0, -84.5, -83.0]), np.array([35.0, 36.5, 38.0])
    h = np.array([100.0, 1500.0, 3000.0, 5500.0]) if heights is None else heights
    shape = (nt, len(h), 3, 3)
    hh = np.broadcast_to(np.asarray(h, dtype=float)[None, :, None, None], shape)
    u = np.arange(len(h))[None, :, None, None] + 10.0 * np.arange(nt)[:, None, None, None] + np.zeros(shape)
    kw.setdefault(
        "times", None if nt == 1 else np.datetime64("2010-10-26T12:00") + np.arange(nt) * np.timedelta64(6, "h")
    )
    return WindAnalysis(lon, lat, hh, u, -u, 0.1 * (u - 10.0 * np.arange(nt)[:, None, None, None]), **kw)


def _flat_terrain(lon0: float, lat0: float, ground: float, size_m: float = 10_000.0) -> Terrain:
    h = np.full((11, 11), ground)
    return Terrain.from_array(h, size_m / 10, georef=GeoReference.local(lon0, lat0), source=f"flat {ground:g} m")


# ---------------------------------------------------------------------- the standard atmosphere
def test_standard_atmosphere_layer_bases_and_the_icao_table() -> None:
    base = standard_height([101325.0, 22632.06, 5474.889, 868.0187])
    np.testing.assert_allclose(base, [0.0, 11000.0, 20000.0, 32000.0], atol=0.5)
    # ICAO table values: 1000 hPa 111 m, 850 hPa 1457 m, 700 hPa 3012 m, 500 hPa 5574 m, 300 hPa 9164 m.
    np.testing.assert_allclose(standard_height([1e5, 85e3, 70e3, 50e3, 30e3]), [111, 1457, 3012, 5574, 9164], atol=1.0)
    np.testing.assert_allclose(standard_temperature([0.0, 11000.0, 15000.0, 32000.0]), [288.15, 216.65, 216.65, 228.65])
    assert np.all(np.diff(standard_height(np.geomspace(1e5, 900.0, 200))) > 0)
    with pytest.raises(ValueError, match=r"pressure level 500.0 Pa .* allowed 868 Pa"):
        standard_height([50000.0, 500.0])


# ---------------------------------------------------------------------- interpolation and masking on arrays
def test_registered_and_linear_in_height_between_levels() -> None:
    assert FIELD_KINDS["wind-analysis"] is WindAnalysis
    a = _analysis()
    got = a.at([-84.0, -84.0, -84.0], [36.6] * 3, [800.0, 2250.0, 9000.0])
    np.testing.assert_allclose(got[:, 0], [0.5, 1.5, 3.0])  # halfway 100-1500 m, halfway 1500-3000, above the top
    np.testing.assert_allclose(got[:, 1], -got[:, 0])
    np.testing.assert_allclose(got[:, 2], 0.1 * got[:, 0])


def test_levels_below_the_ground_are_masked_not_extrapolated() -> None:
    a = _analysis()
    lon, lat = [-84.0] * 3, [36.6] * 3
    # ground 2000 m: the 100 m and 1500 m levels are not used; below the lowest valid level (3000 m) its wind holds.
    got = a.at(lon, lat, [1000.0, 2500.0, 4250.0], ground=[2000.0] * 3)
    np.testing.assert_allclose(got[:, 0], [2.0, 2.0, 2.5])
    # without a ground, the same heights interpolate between the low levels
    np.testing.assert_allclose(a.at(lon, lat, [1000.0, 2500.0, 4250.0])[:, 0], [9 / 14, 5 / 3, 2.5])
    # a level exactly at the ground is used
    assert a.at([-84.0], [36.6], [1500.0], ground=[1500.0])[0, 0] == pytest.approx(1.0)


def test_a_missing_level_is_skipped_and_a_column_without_levels_is_an_error() -> None:
    lon, lat = np.array([-86.0, -83.0]), np.array([35.0, 38.0])
    h = np.broadcast_to(np.array([100.0, 1500.0, 3000.0])[:, None, None], (3, 2, 2)).copy()
    u = np.broadcast_to(np.array([0.0, 5.0, 6.0])[:, None, None], (3, 2, 2)).copy()
    u[1, 0, 0] = np.nan  # the 1500 m level is missing at one node: not used where that node has a weight
    a = WindAnalysis(lon, lat, h, u, np.zeros_like(u))
    assert a.at([-84.5], [36.5], [1500.0])[0, 0] == pytest.approx(0.0 + 6.0 * 1400 / 2900)
    assert a.at([-83.0], [38.0], [1500.0])[0, 0] == pytest.approx(5.0)  # zero weight on the missing node
    with pytest.raises(ValueError, match=r"no valid level above the ground at 1 of 1 points, .*ground 3500 m"):
        a.at([-84.5], [36.5], [4000.0], ground=[3500.0])


def test_bilinear_in_lon_lat() -> None:
    lon, lat = np.array([-86.0, -83.0]), np.array([35.0, 38.0])
    lo, la = np.meshgrid(lon, lat)  # (nlat, nlon)
    u = np.stack([2.0 * lo + 3.0 * la, 2.0 * lo + 3.0 * la + 1.0])  # (2 levels, nlat, nlon)
    a = WindAnalysis(lon, lat, np.stack([np.zeros((2, 2)), np.full((2, 2), 1000.0)]), u, u * 0.0)
    q_lon, q_lat = np.array([-85.3, -83.2]), np.array([37.9, 35.4])
    np.testing.assert_allclose(a.at(q_lon, q_lat, [0.0, 500.0])[:, 0], 2.0 * q_lon + 3.0 * q_lat + [0.0, 0.5])


def test_linear_in_time_held_for_hold_s_and_an_error_beyond() -> None:
    a = _analysis(nt=2)
    p = ([-84.0], [36.6], [1500.0])
    assert a.at(*p, t=0.0)[0, 0] == pytest.approx(1.0)
    assert a.at(*p, t=3 * 3600.0)[0, 0] == pytest.approx(6.0)  # halfway between the two analyses 6 h apart
    assert a.at(*p, t=-3 * 3600.0)[0, 0] == pytest.approx(1.0)  # within hold_s of the first: it holds
    assert a.at(*p, t=9 * 3600.0)[0, 0] == pytest.approx(11.0)
    with pytest.raises(
        ValueError, match=r"t=-10801.0 s \(2010-10-26T08:59\) is not covered .* allowed -10800 to 32400 s"
    ):
        a.at(*p, t=-10801.0)
    with pytest.raises(ValueError, match=r"t='soon' s is not covered"):
        a.at(*p, t="soon")
    late = _analysis(nt=2, start_time=np.datetime64("2010-10-26T15:00"))
    assert late.at(*p, t=0.0)[0, 0] == pytest.approx(6.0)
    with pytest.raises(
        ValueError, match=r"start_time=.*2010-10-27T06:00.* allowed 2010-10-26T09:00 to 2010-10-26T21:00"
    ):
        _analysis(nt=2, start_time="2010-10-27T06:00")


def test_bad_arrays_name_the_field_value_and_what_is_allowed() -> None:
    a = _analysis()
    with pytest.raises(ValueError, match=r"WindAnalysis.lon must be .* strictly ascending"):
        WindAnalysis(a.lon[::-1], a.lat, a.heights, a.u, a.v)
    with pytest.raises(ValueError, match=r"WindAnalysis.u has shape \(1, 4, 3, 2\): allowed"):
        WindAnalysis(a.lon, a.lat, a.heights, a.u[..., :2], a.v)
    with pytest.raises(ValueError, match=r"WindAnalysis.hold_s=-1 must be"):
        WindAnalysis(a.lon, a.lat, a.heights, a.u, a.v, hold_s=-1)
    with pytest.raises(ValueError, match=r"times=None \(a steady field\) allows one time"):
        WindAnalysis(
            a.lon, a.lat, np.concatenate([a.heights] * 2), np.concatenate([a.u] * 2), np.concatenate([a.v] * 2)
        )


# ---------------------------------------------------------------------- terrain, window, scenario
def test_a_terrain_without_geo_reference_or_outside_the_grid_is_a_clear_error() -> None:
    a = _analysis()
    with pytest.raises(ValueError, match=r"needs a geo-referenced terrain .* terrain 'array' has no geo-reference"):
        a.velocity(np.zeros((1, 3)), 0.0, Terrain.from_array(np.zeros((3, 3)), 10.0))
    far = _flat_terrain(-105.0, 39.0, 2000.0)
    with pytest.raises(
        ValueError,
        match=r"window of terrain 'flat 2000 m' lon -105.0000..-104.88\d+, lat 38.9999..39.0901 deg is not covered by ",
    ):
        a.check_covers(far)
    with pytest.raises(ValueError, match=r"allowed lon -86..-83, lat 35..38 deg"):
        a.velocity(np.zeros((1, 3)), 0.0, far)


def test_no_level_above_the_terrain_is_a_clear_error() -> None:
    low = _analysis(heights=np.array([10.0, 50.0, 100.0, 200.0]))
    s = load_scenario("jacksboro")
    with pytest.raises(
        ValueError, match=r"no level above the terrain of 'jacksboro': .* at 200 m, the terrain rises to 1073 m"
    ):
        low.check_covers(s.terrain)


def test_the_scenario_sums_it_and_pack_agrees_at_its_nodes() -> None:
    a = _analysis(nt=2)
    s = load_scenario("jacksboro").replace(fields=(a,))
    t = s.terrain
    pts = np.array([[1000.0, 2000.0, 900.0], [20_000.0, 25_000.0, 2600.0]])
    lon, lat = t.to_lonlat(pts[:, 0], pts[:, 1])
    np.testing.assert_allclose(
        s.wind_at(pts, 3600.0), a.at(lon, lat, pts[:, 2], 3600.0, t.height_at(pts[:, 0], pts[:, 1]))
    )
    packed = a.pack(t, nx=5, ny=4, heights_agl=(0.0, 100.0, 1000.0))
    assert isinstance(packed, PackedWind) and packed.wind.shape == (2, 5, 4, 3, 3)
    np.testing.assert_allclose(packed.t, [0.0, 6 * 3600.0])
    assert (packed.t_min, packed.t_max) == (-10800.0, 6 * 3600.0 + 10800.0)
    gx, gy = np.meshgrid(packed.x, packed.y, indexing="ij")
    for k, agl in enumerate(packed.heights_agl):
        nodes = np.column_stack([gx.ravel(), gy.ravel(), t.height_at(gx.ravel(), gy.ravel()) + agl])
        want = a.velocity(nodes, 6 * 3600.0, t).reshape(5, 4, 3)
        np.testing.assert_allclose(packed.wind[1, :, :, k], want, atol=1e-12)
        np.testing.assert_allclose(packed.sample(nodes, 6 * 3600.0).reshape(5, 4, 3), want, atol=1e-9)
    with pytest.raises(ValueError, match=r"pack heights_agl=\[100.0, 50.0\] must be .* strictly ascending"):
        a.pack(t, heights_agl=(100.0, 50.0))
    with pytest.raises(ValueError, match=r"pack nx=1 must be an int >= 2"):
        a.pack(t, nx=1)


# ---------------------------------------------------------------------- the real GFS analysis
@pytest.fixture(scope="module")
def gfs(weather_file) -> WindAnalysis:
    from uav_env.io.weather_readers import read_analysis

    return read_analysis(weather_file("GFS_test.nc"))


def test_gfs_at_39n_105w_the_850_hpa_surface_is_below_the_terrain_and_masked(gfs: WindAnalysis) -> None:
    # No DEM of ours covers 39 N 105 W (the Front Range south-west of Denver): a flat stand-in at 2,500 m, its corner
    # (x, y) = (0, 0) at the node. The 850 hPa surface (1,396 m) and the 750 hPa one (2,393 m) lie below it.
    i, j = int(np.searchsorted(gfs.lon, -105.0)), int(np.searchsorted(gfs.lat, 39.0))
    lev = {p: int(np.flatnonzero(gfs.levels_pa == p)[0]) for p in (85000.0, 75000.0, 70000.0)}
    assert gfs.heights[0, lev[70000.0], j, i] == pytest.approx(2936.0, abs=0.5)
    assert gfs.u[0, lev[70000.0], j, i] == pytest.approx(9.5, abs=0.05)
    assert gfs.heights[0, lev[85000.0], j, i] == pytest.approx(1396.0, abs=0.5)
    u850 = gfs.u[0, lev[85000.0], j, i]
    terrain = _flat_terrain(-105.0, 39.0, 2500.0)
    at = {z: gfs.velocity(np.array([[0.0, 0.0, z]]), 0.0, terrain)[0] for z in (1396.4, 2500.0, 2936.124)}
    assert at[2936.124][0] == pytest.approx(9.5, abs=0.05)
    # the masked 850 hPa wind is not used: below the lowest level above ground (700 hPa) its wind holds
    np.testing.assert_allclose(at[1396.4], at[2936.124])
    np.testing.assert_allclose(at[2500.0], at[2936.124])
    assert abs(at[1396.4][0] - u850) > 5.0
    # without the terrain (no mask) the file's 850 hPa value comes back
    assert gfs.at([-105.0], [39.0], [gfs.heights[0, lev[85000.0], j, i]])[0, 0] == pytest.approx(u850)


def _xarray_oracle(path, lon: float, lat: float, z: float, ground: float) -> np.ndarray:
    """u, v at a point by xarray's own bilinear interp of the file, then linear in height over the levels above the
    ground (an independent path to the same definition)."""
    import xarray as xr

    with xr.open_dataset(path) as ds:
        col = ds[["u-component_of_wind_isobaric", "v-component_of_wind_isobaric", "Geopotential_height_isobaric"]]
        col = col.interp(lat=lat, lon=lon % 360.0).isel(time=0).sortby("isobaric3", ascending=False)
        h = col["Geopotential_height_isobaric"].values.astype(float)
        keep = h >= ground
        uv = [
            col[n].values.astype(float)[keep] for n in ("u-component_of_wind_isobaric", "v-component_of_wind_isobaric")
        ]
        return np.array([np.interp(z, h[keep], c) for c in uv])


def test_gfs_over_jacksboro_the_readme_facts(gfs: WindAnalysis, weather_file) -> None:
    # The README's facts are the values at the GFS node 37 N, 84 W (nearest to Jacksboro): speeds and heights.
    i, j = int(np.searchsorted(gfs.lon, -84.0)), int(np.searchsorted(gfs.lat, 37.0))
    facts = {100000.0: (8.4, 37), 92500.0: (23.3, 708), 85000.0: (33.3, 1433), 70000.0: (22.9, 3054)}
    for p, (speed, height) in facts.items():
        k = int(np.flatnonzero(gfs.levels_pa == p)[0])
        h = gfs.heights[0, k, j, i]
        assert h == pytest.approx(height, abs=0.6)
        assert np.hypot(*gfs.at([-84.0], [37.0], [h])[0, :2]) == pytest.approx(speed, abs=0.05)
    # Over the Jacksboro scenario (36.45-36.73 N, 84.41-84.08 W, ground 239-1073 m) the wind is interpolated between
    # the nodes 36-37 N, 84-85 W: it matches xarray's own interpolation of the file, not the single node's value.
    s = load_scenario("jacksboro")
    t = s.terrain
    w, h = t.extent
    ground = float(t.height_at(w / 2, h / 2))
    lon, lat = (float(v) for v in t.to_lonlat(w / 2, h / 2))
    for z in (1433.0, 3054.0):
        got = gfs.velocity(np.array([[w / 2, h / 2, z]]), 0.0, t)[0]
        want = _xarray_oracle(weather_file("GFS_test.nc"), lon, lat, z, ground)
        np.testing.assert_allclose(got[:2], want, atol=1e-4)
        assert got[2] == 0.0  # GFS_test.nc has no vertical wind
    # 37 m (the 1000 hPa surface) lies below the ground there: the lowest level above the ground holds
    low = gfs.velocity(np.array([[w / 2, h / 2, 37.0], [w / 2, h / 2, ground]]), 0.0, t)
    np.testing.assert_allclose(low[0], low[1])


def test_pickles_and_replaces() -> None:
    import dataclasses
    import pickle

    a = _analysis(nt=2)
    b = pickle.loads(pickle.dumps(a))
    np.testing.assert_array_equal(b.at([-84.0], [36.6], [2000.0], t=3600.0), a.at([-84.0], [36.6], [2000.0], t=3600.0))
    later = dataclasses.replace(a, start_time=np.datetime64("2010-10-26T18:00"))
    assert later.at([-84.0], [36.6], [1500.0])[0, 0] == pytest.approx(11.0)


def test_the_packed_forecast_holds_the_last_analysis_for_a_mission_that_outlasts_it() -> None:
    """The rule of uav_env.world.wind_grid: the start must be covered (checked when the analysis is built); once
    flying, the first analysis holds before it and the last after it, for ever, in the Python sampler and the
    compiled one alike, while the analysis sampled directly refuses a time beyond hold_s."""
    from uav_env.world import _wind_kernels as WK

    a = _analysis(nt=2)  # analyses at 0 and 6 h from the start; u = level index + 10 * time index
    s = load_scenario("jacksboro").replace(fields=(a,))
    g = s.wind_grid()
    np.testing.assert_allclose(g.times, [0.0, 6 * 3600.0])
    flat = g.flat()
    nt, nx, ny, nz, _ = g.values.shape
    x, y, agl = np.array([3000.0, 20_000.0]), np.array([4000.0, 25_000.0]), np.array([80.0, 1500.0])
    last = g.sample(x, y, agl, 6 * 3600.0)
    first = g.sample(x, y, agl, 0.0)
    assert np.all(last[:, 0] - first[:, 0] == pytest.approx(10.0))  # the two analyses differ by 10 m/s in u
    for t, want in ((-7200.0, first), (10 * 3600.0, last), (30 * 86400.0, last)):
        np.testing.assert_array_equal(g.sample(x, y, agl, t), want)
        for i in range(2):
            got = WK.sample_wind(flat, 0, nx, ny, nz, nt, g.dx, g.dy, x[i], y[i], agl[i], t)
            np.testing.assert_allclose(got, want[i], rtol=1e-12, atol=1e-12)
    # a time per point: each point's own time, as if sampled alone
    per_point = g.sample(x, y, agl, np.array([3 * 3600.0, 30 * 86400.0]))
    np.testing.assert_array_equal(per_point[0], g.sample(x[:1], y[:1], agl[:1], 3 * 3600.0)[0])
    np.testing.assert_array_equal(per_point[1], last[1])
    with pytest.raises(ValueError, match=r"t=36000.0 s \(2010-10-26T22:00\) is not covered by analysis 'array'"):
        a.at([-84.0], [36.6], [1500.0], t=10 * 3600.0)
    with pytest.raises(ValueError, match=r"WindAnalysis.start_time=.*2010-10-25T12:00.* is not covered by analysis"):
        _analysis(nt=2, start_time="2010-10-25T12:00")


def test_a_path_in_a_changing_analysis_flies_each_leg_at_its_own_time() -> None:
    """fly_path's departure times are the sequential ones (each leg at the arrival of the one before it), though
    the durations depend on those times (the analyses differ by 10 m/s in 6 h)."""
    from uav_env.world.flight import fly_legs, fly_path

    a = _analysis(nt=2, start_time=np.datetime64("2010-10-26T14:59"))  # 3 h 1 min before the second analysis
    s = load_scenario("jacksboro").replace(fields=(a,))
    rng = np.random.default_rng(4)
    p = np.column_stack([rng.uniform(2000, 20_000, 40), rng.uniform(2000, 20_000, 40), rng.uniform(1500, 2000, 40)])
    path = np.cumsum(np.vstack([p[:1], rng.normal(0.0, 400.0, (39, 3)) * [1.0, 1.0, 0.05]]), axis=0)
    flight = fly_path(s, path[:-1], path[1:], 0.0)
    t, times, durations = 0.0, [], []
    for k in range(len(path) - 1):
        leg = fly_legs(s, path[k], path[k + 1], t)
        times.append(t)
        durations.append(float(leg.duration_s[0]))
        t = t + float(leg.duration_s[0])
    np.testing.assert_allclose(flight.depart_s, times, rtol=1e-12)
    np.testing.assert_allclose(flight.duration_s, durations, rtol=1e-12)
    at_start = fly_legs(s, path[:-1], path[1:], 0.0).duration_s
    assert not np.allclose(at_start, durations, rtol=1e-6)  # the time mattered
