"""Named suites: bad sizes and a DEM the presets would ignore are errors naming them."""

import numpy as np
import pytest

from agents.benchmark.suites import suite


@pytest.mark.parametrize("n", ["abc", True, 2.5])
def test_suite_size_must_be_an_integer(n):
    with pytest.raises(ValueError, match=rf"n={n!r} must be an integer in \[1, 1000\] for suite 'quick'"):
        suite("quick", n=n)


def test_more_windows_than_the_standard_count_add_fresh_ones_and_keep_the_first() -> None:
    standard = suite("quick")
    more = suite("quick", n=8)
    assert len(standard) == 6 and len(more) == 8
    for a, b in zip(standard, more[:6], strict=True):
        assert a.id == b.id
        assert np.array_equal(a.scenario.start, b.scenario.start) and np.array_equal(a.scenario.goal, b.scenario.goal)
        assert np.array_equal(a.scenario.terrain.heights, b.scenario.terrain.heights)
    assert more[6].id == "quick/006"
    assert not any(np.array_equal(more[6].scenario.start, e.scenario.start) for e in standard)
    with pytest.raises(ValueError, match=r"n=1001 must lie in \[1, 1000\] for suite 'wind' \(its standard 30"):
        suite("wind", n=1001)


def test_presets_refuse_a_dem_they_would_ignore():
    with pytest.raises(ValueError, match=r"dem='N27E086.hgt' does not apply to suite 'presets'"):
        suite("presets", dem="N27E086.hgt")
    with pytest.raises(ValueError, match=r"n=9 must lie in \[1, 4\] for suite 'presets'"):
        suite("presets", n=9)
    [entry] = suite("presets", n=1)
    assert entry.id == "presets/jacksboro"


def test_a_dem_smaller_than_the_window_gets_a_fitted_window_with_a_note() -> None:
    from agents.benchmark.suites import window_for
    from uav_env.world.generator import load_dem

    small = load_dem("jacksboro").crop(0, 0, 5600, 4900)  # a 5.6 x 4.9 km DEM (a 10 m LiDAR tile's size)
    (w, h), note = window_for("quick", small, None)
    assert w < 5600 and h < 4900 and "is smaller than suite 'quick''s 10 x 10 km window" in note
    [entry] = suite("quick", dem=small, n=1)
    assert entry.scenario.terrain.extent[0] < 5600
    assert window_for("quick", small, (3000.0, 3000.0)) == ((3000.0, 3000.0), "")
    with pytest.raises(ValueError, match=r"window_m=\(9000.0, 3000.0\) must be .* inside the DEM"):
        window_for("quick", small, (9000.0, 3000.0))


def test_uav_compare_window_km(tmp_path, capsys) -> None:
    from agents.benchmark.cli import main

    argv = ["--quick", "--n", "1", "--no-agents", "--policies", "random", "--out", str(tmp_path / "o")]
    assert main([*argv, "--window-km", "4"]) == 0
    assert main([*argv, "--window-km", "0"]) == 2
    assert "--window-km '0' must be W or W,H" in capsys.readouterr().err


def test_uav_compare_first_flies_only_the_later_windows(tmp_path, capsys) -> None:
    from agents.benchmark.cli import main
    from agents.benchmark.records import read_records

    out = tmp_path / "o"
    argv = ["--quick", "--n", "3", "--no-agents", "--policies", "random", "--workers", "1", "--out", str(out)]
    assert main([*argv, "--first", "2"]) == 0
    ids = [r.scenario for r in read_records(out / "records.jsonl")]
    assert ids == [suite("quick", n=3)[2].id]
    assert main([*argv, "--first", "3"]) == 2
    assert "--first 3 must be in [0, 3): the suite has 3 windows here" in capsys.readouterr().err
    assert main([*argv, "--first", "-1"]) == 2
