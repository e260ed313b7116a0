"""Seeded scenario generator: a random window of a real DEM, weather cells, start and goal, guaranteed connected.

Like Gymnasium's frozen_lake generator, it draws, tests (a cheap connectivity test on the planning grid) and
retries; every draw comes from the ``numpy.random.Generator`` passed in, so the same generator state gives the
same scenario. The DEM and its metric grid are read once per process and cached (``load_dem``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np

from uav_env.world.grid import carry_planning_grid, grid_shape, planning_grid
from uav_env.world.limits import UAVLimits
from uav_env.world.memory import GRID_BYTES_PER_VOXEL, memory_budget_bytes
from uav_env.world.objective import Objective, as_objective
from uav_env.world.scenario import Scenario
from uav_env.world.terrain import SAMPLE_NAMES, Terrain
from uav_env.world.weather import WeatherCell
from uav_env.world.wind import WindDraw


@functools.lru_cache(maxsize=8)
def _load_dem_cached(key: str) -> Terrain:
    return Terrain.from_sample(key) if key in SAMPLE_NAMES else Terrain.from_file(key)


def load_dem(dem: str | Path | Terrain) -> Terrain:
    """A Terrain from a sample name (``"jacksboro"``), a DEM file path, or a Terrain (returned as is);
    names and paths are read once per process."""
    if isinstance(dem, Terrain):
        return dem
    return _load_dem_cached(str(dem))


@dataclass(frozen=True)
class GeneratorConfig:
    """What :func:`generate_scenario` draws.

    Attributes:
        size_m: (width, height) of the terrain window, metres, rounded to whole DEM cells; a window larger than
            the DEM is an error (it names both).
        n_weather: number of weather cells.
        core_radius_m: (low, high) core radius r, metres.
        influence_factor: (low, high) of R / r.
        min_distance_frac: start-goal horizontal distance >= this share of the window's diagonal.
        altitude_above_ground_m: (low, high) height of start and goal above the terrain + clearance.
        ceiling_above_max_m: ceiling = highest terrain of the window + this, when ``limits`` is not given.
        drift_speed_mps: (low, high) drift speed of each weather cell, metres per second; the cell drifts across
            the start-goal line (towards it, within 30 deg of its normal), so a plan made at t = 0 meets it
            elsewhere. (0, 0): static weather, and no extra draws (the static suites do not change).
        max_tries: draws before giving up.
        wind: how a wind is drawn (:class:`uav_env.world.wind.WindDraw`, or a mapping of its fields); None: still
            air, and no extra draws (the suites without wind do not change). It is drawn after everything else.
        objective: what every drawn scenario's cost measures (``uav_env.world.objective``): None (the scenario's
            default, the ISAA cost), an objective's kind (``"isaa"``, ``"time"``, ``"energy"``), an
            :class:`Objective`, or a mapping of its fields (``{"kind": "mix", "weights": (0.5, 0.5, 0)}``); the
            env's reward is then ``-cost / scale`` under it. It draws nothing.
    """

    size_m: tuple[float, float] = (10_000.0, 10_000.0)
    n_weather: int = 2
    core_radius_m: tuple[float, float] = (300.0, 900.0)
    influence_factor: tuple[float, float] = (2.0, 3.5)
    min_distance_frac: float = 0.5
    altitude_above_ground_m: tuple[float, float] = (30.0, 200.0)
    ceiling_above_max_m: float = 400.0
    drift_speed_mps: tuple[float, float] = (0.0, 0.0)
    max_tries: int = 50
    wind: WindDraw | None = None
    objective: Objective | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "objective", as_objective(self.objective, "GeneratorConfig.objective"))
        if isinstance(self.wind, dict):
            object.__setattr__(self, "wind", WindDraw(**self.wind))
        if self.wind is not None and not isinstance(self.wind, WindDraw):
            raise ValueError(f"wind={self.wind!r} must be None, a WindDraw or a mapping of its fields")
        if len(self.size_m) != 2 or min(self.size_m) <= 0:
            raise ValueError(f"size_m={self.size_m} must be two positive lengths in metres")
        if self.n_weather < 0:
            raise ValueError(f"n_weather={self.n_weather} must be >= 0")
        for name in ("core_radius_m", "influence_factor", "altitude_above_ground_m", "drift_speed_mps"):
            lo, hi = getattr(self, name)
            if not 0 <= lo <= hi:
                raise ValueError(f"{name}=({lo}, {hi}) must satisfy 0 <= low <= high")
        if self.influence_factor[0] <= 1.0:
            raise ValueError(f"influence_factor={self.influence_factor} must be > 1 (R > r)")
        if not 0.0 < self.min_distance_frac < 1.0:
            raise ValueError(f"min_distance_frac={self.min_distance_frac} must lie in (0, 1)")
        if self.max_tries < 1:
            raise ValueError(f"max_tries={self.max_tries} must be >= 1")


def generate_scenario(
    rng: np.random.Generator,
    dem: str | Path | Terrain = "jacksboro",
    limits: UAVLimits | None = None,
    config: GeneratorConfig | None = None,
    weights: tuple[float, float, float] = (0.6, 0.2, 0.2),
    **overrides: object,
) -> Scenario:
    """A random, connected scenario over a window of ``dem``; ``overrides`` set GeneratorConfig fields
    (e.g. ``size_m=(8000, 8000), n_weather=3``). Raises RuntimeError after ``max_tries`` failed draws."""
    if not isinstance(rng, np.random.Generator):
        raise ValueError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    cfg = config or GeneratorConfig()
    if overrides:
        valid = [f.name for f in fields(GeneratorConfig)]
        unknown = sorted(set(overrides) - set(valid))
        if unknown:
            raise ValueError(f"unknown generator option(s) {unknown}; valid: {valid}")
        cfg = replace(cfg, **overrides)  # type: ignore[arg-type]
    full = load_dem(dem)
    base_limits = limits or UAVLimits()  # the UAV's own leg, whatever the DEM's resolution
    # The window is whole samples: cw x ch cells, placed at a random sample of the DEM.
    (nx, ny), (dx, dy) = full.shape, full.cell_size
    cw, ch = max(1, round(cfg.size_m[0] / dx)), max(1, round(cfg.size_m[1] / dy))
    if cw > nx - 1 or ch > ny - 1:
        w, h = full.extent
        raise ValueError(
            f"size_m=({cfg.size_m[0]:g}, {cfg.size_m[1]:g}) m is larger than the DEM {full.source!r}, whose extent "
            f"is ({w:.1f}, {h:.1f}) m; ask for a window inside it (or use a larger DEM / a mosaic of tiles)"
        )
    reasons: list[str] = []
    for _ in range(cfg.max_tries):
        i0, j0 = int(rng.integers(0, nx - cw)), int(rng.integers(0, ny - ch))
        terrain = full.crop(i0 * dx, j0 * dy, (i0 + cw) * dx, (j0 + ch) * dy)
        lim = base_limits
        if limits is None:
            lim = replace(base_limits, ceiling_m=math.ceil(terrain.max_height + cfg.ceiling_above_max_m))
        scenario = _draw(rng, terrain, lim, cfg, weights)
        if scenario is None:
            reasons.append("no valid start/goal/weather placement")
            continue
        cell = _check_cell(scenario)
        grid = planning_grid(scenario, cell_m=cell)
        if grid.connected(scenario.start, scenario.goal):
            extra: dict[str, object] = {} if cfg.objective is None else {"objective": cfg.objective}
            if cfg.wind is not None:  # drawn last, so that the rest of the scenario is the still-air draw's
                extra["fields"] = (*scenario.fields, *cfg.wind.draw(rng))
            if not extra:
                return scenario
            out = scenario.replace(**extra)
            carry_planning_grid(scenario, out, cell)  # the objective and the wind leave the grid as it is
            scenario.clear_cache()
            return out
        scenario.clear_cache()
        reasons.append("start and goal not connected")
    raise RuntimeError(
        f"generate_scenario: no connected scenario in {cfg.max_tries} tries over {full.source!r} "
        f"({reasons[-1] if reasons else 'no tries'}); enlarge size_m, lower n_weather or raise the ceiling"
    )


def _check_cell(scenario: Scenario) -> float | None:
    """The cell of the connectivity check: the leg (None) when that grid fits half the memory budget, else the
    smallest whole multiple of the leg that does (a long mission is planned coarse first, on such a grid)."""
    leg = scenario.limits.step_m
    half = memory_budget_bytes() / 2
    for f in range(1, 65):
        if math.prod(grid_shape(scenario, leg * f)) * GRID_BYTES_PER_VOXEL <= half:
            return None if f == 1 else leg * f
    return leg * 64


def _drift_towards_line(
    rng: np.random.Generator, c: np.ndarray, a: np.ndarray, b: np.ndarray, speed: tuple[float, float]
) -> tuple[float, float]:
    """A drift velocity (m/s) across the line a-b: towards it from centre c, within 30 deg of its normal."""
    d = (b - a) / max(math.dist(a, b), 1e-9)
    normal = np.array([-d[1], d[0]])
    side = float(np.dot(c - a, normal))
    towards = -normal if side > 0 else normal if side < 0 else normal * rng.choice([-1.0, 1.0])
    angle = rng.uniform(-math.pi / 6, math.pi / 6) + math.atan2(towards[1], towards[0])
    v = rng.uniform(*speed)
    return (float(v * math.cos(angle)), float(v * math.sin(angle)))


def _draw(
    rng: np.random.Generator, terrain: Terrain, lim: UAVLimits, cfg: GeneratorConfig, weights: tuple[float, ...]
) -> Scenario | None:
    """One draw of start, goal and weather; None when it breaks a rule (start in a core, too close, ...)."""
    w, h = terrain.extent
    margin = min(lim.step_m, 0.05 * min(w, h))
    min_dist = cfg.min_distance_frac * math.hypot(w, h)
    for _ in range(20):
        a = rng.uniform((margin, margin), (w - margin, h - margin))
        b = rng.uniform((margin, margin), (w - margin, h - margin))
        if math.dist(a, b) >= min_dist:
            break
    else:
        return None
    za = float(terrain.height_at(*a)) + lim.min_clearance_m + rng.uniform(*cfg.altitude_above_ground_m)
    zb = float(terrain.height_at(*b)) + lim.min_clearance_m + rng.uniform(*cfg.altitude_above_ground_m)
    if max(za, zb) > lim.ceiling_m:
        return None
    cells = []
    for _ in range(cfg.n_weather):
        r = rng.uniform(*cfg.core_radius_m)
        big_r = r * rng.uniform(*cfg.influence_factor)
        # Centres near the start-goal line, where weather matters, but never over the endpoints' cores.
        s = rng.uniform(0.2, 0.8)
        c = a + s * (b - a) + rng.normal(0.0, 0.15 * math.dist(a, b), 2)
        c = np.clip(c, 0.0, (w, h))
        if min(math.dist(c, a), math.dist(c, b)) <= r + lim.step_m:
            return None
        velocity = (0.0, 0.0)
        if cfg.drift_speed_mps[1] > 0:
            velocity = _drift_towards_line(rng, c, a, b, cfg.drift_speed_mps)
        cells.append(WeatherCell((float(c[0]), float(c[1])), r, big_r, velocity=velocity))
    try:
        return Scenario(
            terrain,
            start=(float(a[0]), float(a[1]), za),
            goal=(float(b[0]), float(b[1]), zb),
            limits=lim,
            weather=tuple(cells),
            weights=weights,  # type: ignore[arg-type]
            name="random",
        )
    except ValueError:
        return None
