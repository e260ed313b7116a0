"""scripts/flown_heights.py: the height above ground of a flown path and the wind along its track."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.scripts import load_script
from uav_env.world.limits import UAVLimits
from uav_env.world.scenario import Scenario
from uav_env.world.terrain import Terrain
from uav_env.world.wind import UniformWind


@pytest.fixture(scope="module")
def fh():
    return load_script("flown_heights")


def _ramp(wind: UniformWind) -> Scenario:
    """Terrain rising 0.1 m per m eastwards (x), a westerly wind (blowing towards +x)."""
    heights = np.tile(10.0 * np.arange(51.0)[:, None], (1, 51))  # indexed [x, y], cells 100 m
    t = Terrain.from_array(heights, 100.0)
    return Scenario(t, (500.0, 500.0, 300.0), (4500.0, 500.0, 800.0), limits=UAVLimits(speed_mps=15.0), fields=(wind,))


def test_heights_and_headwind(fh) -> None:
    s = _ramp(UniformWind(8.0, 270.0))  # 8 m/s towards +x
    assert s.terrain.height_at(np.array([1000.0]), np.array([500.0]))[0] == pytest.approx(100.0)
    # east 1000 m at 300 m (AGL 200 -> 100), back west 1000 m at 400 m (AGL 200 -> 300)
    path = np.array([[1000.0, 500.0, 300.0], [2000.0, 500.0, 300.0], [1000.0, 500.0, 400.0]])
    agl, along, into = fh.path_heights(s, path, 5.0)
    assert agl == pytest.approx((200.0 + 100.0 + 300.0) / 3)
    assert along == pytest.approx(0.0)  # +8 out, -8 back
    assert into == pytest.approx(200.0)  # the westbound leg's midpoint: 350 m over terrain at 150 m
    _, _, none = fh.path_heights(s, path, 9.0)  # no leg meets a headwind above 9 m/s
    assert math.isnan(none)


def test_a_hover_leg_is_left_out_of_the_track_wind(fh) -> None:
    s = _ramp(UniformWind(8.0, 270.0))
    path = np.array([[1000.0, 500.0, 300.0], [1000.0, 500.0, 350.0], [2000.0, 500.0, 350.0]])
    _, along, _ = fh.path_heights(s, path, 5.0)
    assert along == pytest.approx(8.0)
