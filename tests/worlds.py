"""Small synthetic worlds shared by the metric and grid tests."""

from __future__ import annotations

import numpy as np

from uav_env.world.scenario import Scenario
from uav_env.world.terrain import Terrain


def flat(h0: float = 0.0) -> Terrain:
    """1000 m x 1000 m of flat terrain at h0 metres, 10 m samples (the dense-check spacing is 2.5 m)."""
    return Terrain.from_array(np.zeros((101, 101)) + h0, 10.0)


def scen(terrain: Terrain | None = None, **kw: object) -> Scenario:
    """A scenario over ``terrain`` (flat 0 m by default), start (100, 100, 200), goal (900, 900, 200)."""
    kw.setdefault("start", (100.0, 100.0, 200.0))
    kw.setdefault("goal", (900.0, 900.0, 200.0))
    return Scenario(flat() if terrain is None else terrain, **kw)  # type: ignore[arg-type]
