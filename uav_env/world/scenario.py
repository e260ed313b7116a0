"""Scenario: one planning problem (terrain, weather, obstacles, start, goal, UAV limits, cost weights), and the
single answer to "is this point or segment flyable?" used by the grid, the planners, smoothing, the env and the
metrics."""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field, replace
from dataclasses import fields as dataclass_fields
from typing import Any, TypeVar

import numpy as np

from uav_env.world.airframe import Airframe
from uav_env.world.fields import EnvironmentalField, ThreatCells, check_field
from uav_env.world.limits import UAVLimits
from uav_env.world.objective import Objective
from uav_env.world.obstacles import NoFlyZone, Sphere
from uav_env.world.terrain import Terrain
from uav_env.world.violations import Violation
from uav_env.world.weather import WeatherCell, in_any_core, threat_at
from uav_env.world.wind_grid import WindGrid, wind_grid

T = TypeVar("T")


def _point(value: Sequence[float], name: str) -> np.ndarray:
    try:
        p = np.array(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        p = np.zeros(0)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(f"{name}={value!r} must be three finite numbers (x, y, z) in metres")
    p.setflags(write=False)
    return p


def as_points(points: np.ndarray | Sequence[float]) -> np.ndarray:
    """(N, 3) float view of one point (3,) or many (N, 3)."""
    p = np.asarray(points, dtype=float)
    if p.ndim == 1:
        p = p[None, :]
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (3,) or (N, 3), got {np.shape(points)}")
    return p


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated planning problem. Coordinates in metres: x east, y north from the terrain's south-west
    sample, z above sea level.

    Attributes:
        terrain: the ground.
        start, goal: (3,) read-only arrays (x, y, z) metres.
        limits: the UAV's kinematic limits.
        weather: threat cells (cores are impassable, the rest costs threat).
        spheres: solid spherical obstacles.
        no_fly: no-fly cylinders.
        weights: (k1, k2, k3) of the move cost (distance, climb, threat), each >= 0, summing to 1 (ISAA eq. 4).
        name: a label.
        airframe: the aircraft's mass and aerodynamics (the energy of a leg; ``uav_env.world.airframe``).
        fields: environmental fields beyond the weather cells (``uav_env.world.fields``; a registered kind each).
        objective: what a path's cost measures (``uav_env.world.objective``: the ISAA cost by default, or the flight
            time, the energy, a weighted mix).
    """

    terrain: Terrain
    start: np.ndarray
    goal: np.ndarray
    limits: UAVLimits = field(default_factory=UAVLimits)
    weather: tuple[WeatherCell, ...] = ()
    spheres: tuple[Sphere, ...] = ()
    no_fly: tuple[NoFlyZone, ...] = ()
    weights: tuple[float, float, float] = (0.6, 0.2, 0.2)
    name: str = "custom"
    airframe: Airframe = field(default_factory=Airframe)
    fields: tuple[EnvironmentalField, ...] = ()
    objective: Objective = field(default_factory=Objective)
    _cache: dict[Hashable, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    def cached(self, key: Hashable, make: Callable[[], T]) -> T:
        """A value derived from this scenario (its planning grid, the env's kernel tables, a planner's search
        arrays), built once by ``make()`` and kept as long as the scenario lives. The cache is an attribute of
        the scenario, so it is freed with it even when the values refer back to the scenario (a weak-keyed
        global table would keep such a scenario alive forever). It is not pickled."""
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    def derived(self, key: Hashable) -> Any:
        """The value :meth:`cached` holds under ``key``, or None when it has not been built."""
        return self._cache.get(key)

    def clear_cache(self) -> None:
        """Drop the derived data. Its values refer back to the scenario, so a dropped scenario with a full cache is
        a reference cycle that only a full garbage collection frees; owners that discard scenarios at a high rate
        (the envs' random draws, the generator's rejected draws) clear them instead. Harmless otherwise: the
        data is rebuilt on demand."""
        self._cache.clear()

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop("_cache", None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        for k, v in state.items():
            object.__setattr__(self, k, v)
        object.__setattr__(self, "_cache", {})

    def __post_init__(self) -> None:
        if not isinstance(self.terrain, Terrain):
            raise ValueError(f"terrain must be a Terrain, got {type(self.terrain).__name__}")
        if not isinstance(self.limits, UAVLimits):
            raise ValueError(f"limits must be a UAVLimits, got {type(self.limits).__name__}")
        if not isinstance(self.airframe, Airframe):
            raise ValueError(f"airframe must be an Airframe, got {type(self.airframe).__name__}")
        if not isinstance(self.objective, Objective):
            raise ValueError(f"objective must be an Objective, got {type(self.objective).__name__}")
        if isinstance(self.fields, (str, bytes)) or not hasattr(self.fields, "__iter__"):
            raise ValueError(f"fields={self.fields!r} must be a sequence of environmental fields")
        object.__setattr__(self, "fields", tuple(self.fields))
        for k, f in enumerate(self.fields):
            check_field(f, f"fields[{k}]")
        if not isinstance(self.name, str):
            raise ValueError(f"name={self.name!r} must be a str")
        for attr, cls in (("weather", WeatherCell), ("spheres", Sphere), ("no_fly", NoFlyZone)):
            value = getattr(self, attr)
            if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
                raise ValueError(f"{attr}={value!r} must be a sequence of {cls.__name__}")
            items = tuple(value)
            for k, item in enumerate(items):
                if not isinstance(item, cls):
                    raise ValueError(f"{attr}[{k}] must be a {cls.__name__}, got {type(item).__name__}")
            object.__setattr__(self, attr, items)
        object.__setattr__(self, "weights", _validate_weights(self.weights))
        object.__setattr__(self, "start", _point(self.start, "start"))
        object.__setattr__(self, "goal", _point(self.goal, "goal"))
        for name in ("start", "goal"):
            self._check_endpoint(name, getattr(self, name))
        gap = float(np.linalg.norm(self.goal - self.start))
        if gap < self.limits.step_m:
            raise ValueError(
                f"start and goal are {gap:.1f} m apart; they must be at least one leg (step_m="
                f"{self.limits.step_m:.1f} m) apart"
            )

    # ------------------------------------------------------------------ validation
    def _check_endpoint(self, name: str, p: np.ndarray) -> None:
        x, y, z = (float(v) for v in p)
        w, h = self.terrain.extent
        where = f"at x={x:.1f}, y={y:.1f}"
        if not self.terrain.contains(x, y):
            raise ValueError(f"{name} x={x:.1f}, y={y:.1f} m is outside the area x=[0, {w:.1f}], y=[0, {h:.1f}] m")
        ground = float(self.terrain.height_at(x, y))
        clearance = self.limits.min_clearance_m
        if z < ground + clearance:
            raise ValueError(
                f"{name} z={z:.1f} m is below terrain {ground:.1f} m + clearance {clearance:.1f} m {where}"
            )
        if z > self.limits.ceiling_m:
            raise ValueError(f"{name} z={z:.1f} m is above the ceiling {self.limits.ceiling_m:.1f} m {where}")
        for k, cell in enumerate(self.weather):
            if cell.in_core(x, y, z):
                raise ValueError(
                    f"{name} is inside the core of weather[{k}] (centre {cell.center}, core radius "
                    f"{cell.core_radius:.1f} m) {where}"
                )
        for k, f in enumerate(self.fields):
            if f.in_core(np.array([[x, y, z]]))[0]:
                raise ValueError(f"{name} is inside the core of fields[{k}] ({f.kind}) {where}")
        for k, zone in enumerate(self.no_fly):
            if zone.contains(x, y, z):
                raise ValueError(f"{name} is inside no_fly[{k}] (centre {zone.center}, radius {zone.radius:.1f} m)")
        for k, sphere in enumerate(self.spheres):
            if sphere.contains(x, y, z):
                raise ValueError(
                    f"{name} is inside spheres[{k}] (centre {sphere.center}, radius {sphere.radius:.1f} m)"
                )

    # ------------------------------------------------------------------ feasibility (the one source of truth)
    def violation_codes(
        self,
        x: np.ndarray,
        y: np.ndarray,
        z: np.ndarray,
        t: float = 0.0,
        ground: np.ndarray | None = None,
    ) -> np.ndarray:
        """Violation code (int8, see :class:`Violation`) per broadcast point; ``ground`` may pass the terrain
        height already sampled at (x, y) (the planning grid does, once per column)."""
        x, y, z = (np.asarray(a, dtype=float) for a in (x, y, z))
        shape = np.broadcast_shapes(x.shape, y.shape, z.shape)
        if ground is None:
            ground = self.terrain.height_at(*np.broadcast_arrays(x, y))
        codes = np.zeros(shape, dtype=np.int8)

        def mark(mask: np.ndarray, code: Violation) -> None:
            codes[(codes == 0) & np.broadcast_to(mask, shape)] = code

        # Marked in priority order; a point keeps the first (smallest) code that applies.
        mark(~self.terrain.contains(x, y), Violation.OUTSIDE)
        # 1e-9 m of slack: a layer placed exactly at terrain + clearance must not fail on interpolation noise
        mark(z < np.asarray(ground) + self.limits.min_clearance_m - 1e-9, Violation.TERRAIN)
        mark(z > self.limits.ceiling_m, Violation.CEILING)
        if self.weather:
            mark(in_any_core(self.weather, x, y, z, t), Violation.WEATHER_CORE)
        hazards = self.hazard_fields
        if hazards:
            pts = np.stack([a.ravel() for a in np.broadcast_arrays(x, y, z)], axis=1)
            for f in hazards:
                mark(f.in_core(pts, t).reshape(shape), Violation.WEATHER_CORE)
        for zone in self.no_fly:
            mark(zone.contains(x, y, z), Violation.NO_FLY)
        for sphere in self.spheres:
            mark(sphere.contains(x, y, z), Violation.SPHERE)
        return codes

    def violations(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """(N,) int8 violation codes of (N, 3) points at time t seconds."""
        p = as_points(points)
        return self.violation_codes(p[:, 0], p[:, 1], p[:, 2], t)

    def is_free(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """(N,) True where the point is flyable."""
        return self.violations(points, t) == Violation.FREE

    @property
    def threat_fields(self) -> tuple[EnvironmentalField, ...]:
        """Every field with a threat: the weather cells (:class:`ThreatCells`), then ``fields``."""
        return (ThreatCells(self.weather), *self.fields)

    @property
    def hazard_fields(self) -> tuple[EnvironmentalField, ...]:
        """The fields that may put a threat or a core somewhere: ``fields`` less those that declare none (a class
        attribute ``threatless = True``, as every wind field does), which the samplers of threat and feasibility
        skip."""
        return tuple(f for f in self.fields if not getattr(f, "threatless", False))

    @property
    def has_threat(self) -> bool:
        """True when some field can put a threat anywhere (weather cells, or a field with threat rows)."""
        return bool(self.weather) or any(len(f.rows()) for f in self.fields)

    def threat_at(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """(N,) threat W in [0, 1] at (N, 3) points and time t seconds: the max over the weather cells and the
        other fields."""
        p = as_points(points)
        w = threat_at(self.weather, p[:, 0], p[:, 1], p[:, 2], t)
        for f in self.hazard_fields:
            np.maximum(w, f.threat(p, t), out=w)
        return w

    @property
    def wind_fields(self) -> tuple[EnvironmentalField, ...]:
        """The fields with a wind (a ``velocity`` method; ``uav_env.world.wind``)."""
        return tuple(f for f in self.fields if hasattr(f, "velocity"))

    def wind_at(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """(N, 3) wind m/s (east, north, up; the way the air moves) at (N, 3) points and time t seconds: the sum
        of the wind fields' velocities (zero in still air)."""
        p = as_points(points)
        out = np.zeros((len(p), 3))
        for f in self.wind_fields:
            out += f.velocity(p, t, self.terrain)
        return out

    def wind_grid(self) -> WindGrid:
        """The wind fields packed once on a terrain-following grid (``uav_env.world.wind_grid``; cached)."""
        return self.cached("wind_grid", lambda: wind_grid(self))

    def forecast_wind(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """(N, 3) wind m/s at (N, 3) points and time t as every consumer sees it: sampled from :meth:`wind_grid`
        (the flight model, the planners and the env's kernels use this; zero in still air)."""
        p = as_points(points)
        if not self.wind_fields:
            return np.zeros((len(p), 3))
        agl = p[:, 2] - self.terrain.height_at(p[:, 0], p[:, 1])
        return self.wind_grid().sample(p[:, 0], p[:, 1], agl, t)

    def clearance_at(self, points: np.ndarray) -> np.ndarray:
        """(N,) height above the terrain, metres."""
        p = as_points(points)
        return p[:, 2] - self.terrain.height_at(p[:, 0], p[:, 1])

    @property
    def sample_spacing(self) -> float:
        """Spacing (metres) of the dense checks of segments: a quarter of the finest terrain cell or obstacle."""
        sizes = [min(self.terrain.cell_size)]
        sizes += [c.core_radius for c in self.weather] + [s.radius for s in self.spheres]
        sizes += [z.radius for z in self.no_fly]
        return 0.25 * min(sizes)

    def densify(self, path: np.ndarray, spacing: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Dense samples along a polyline: ((M, 3) points, (M,) index of the leg each sample lies on)."""
        pts, leg, _ = self.densify_many([path], spacing)
        return pts, leg

    def densify_many(
        self, paths: Sequence[np.ndarray], spacing: float | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Dense samples of several polylines at once, each exactly as :meth:`densify` samples it alone: ((M, 3)
        points, (M,) index of the leg each sample lies on in its own path, (n + 1,) offsets: the samples of
        ``paths[i]`` are ``points[offsets[i]:offsets[i + 1]]``). Each leg gets max(1, ceil(length / spacing))
        equally spaced samples from its start (``spacing`` metres, default :attr:`sample_spacing`), each path then
        its last vertex. An empty path is an error naming its index."""
        ps = [as_points(q) for q in paths]
        for i, q in enumerate(ps):
            if len(q) == 0:
                raise ValueError(f"paths[{i}] has no points; a polyline needs at least one (N, 3) point")
        if not ps:
            return np.zeros((0, 3)), np.zeros(0, dtype=np.int64), np.zeros(1, dtype=np.int64)
        ds = self.sample_spacing if spacing is None else float(spacing)
        p = np.concatenate(ps)
        sizes = np.array([len(q) for q in ps], dtype=np.int64)
        first = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        last = first + sizes - 1
        lengths = np.linalg.norm(np.diff(p, axis=0), axis=1)
        counts = np.append(np.maximum(1, np.ceil(lengths / ds).astype(np.int64)), 1)
        counts[last] = 1  # a path's last vertex is one sample (a joint to the next path is not a leg)
        leg = np.repeat(np.arange(len(p)), counts)
        starts = np.concatenate([[0], np.cumsum(counts)[:-1]])
        frac = (np.arange(counts.sum()) - np.repeat(starts, counts)) / np.repeat(counts, counts)
        nxt = np.minimum(leg + 1, len(p) - 1)
        pts = p[leg] + frac[:, None] * (p[nxt] - p[leg])
        offsets = np.concatenate([[0], np.cumsum(np.add.reduceat(counts, first))])
        ends = offsets[1:] - 1
        pts[ends] = p[last]
        local = leg - np.repeat(first, sizes)[leg]
        local[ends] = np.maximum(sizes - 2, 0)
        return pts, local, offsets

    def first_violation(
        self, path: np.ndarray, t: float = 0.0, spacing: float | None = None
    ) -> tuple[Violation, np.ndarray | None]:
        """The first violation met along a polyline by dense sampling, and where (None when clear)."""
        pts, _ = self.densify(path, spacing)
        codes = self.violations(pts, t)
        bad = np.flatnonzero(codes)
        if bad.size == 0:
            return Violation.FREE, None
        return Violation(int(codes[bad[0]])), pts[bad[0]]

    def segment_clear(self, p: np.ndarray, q: np.ndarray, t: float = 0.0, spacing: float | None = None) -> bool:
        """True when the straight segment p -> q is flyable at every dense sample (terrain + clearance, ceiling,
        weather cores, no-fly zones, spheres, inside the area)."""
        return self.first_violation(np.vstack([_point(p, "p"), _point(q, "q")]), t, spacing)[0] == Violation.FREE

    # ------------------------------------------------------------------ convenience
    def replace(self, **overrides: Any) -> Scenario:
        """A validated copy with fields replaced; unknown names are an error listing the valid ones."""
        valid = [f.name for f in dataclass_fields(self) if f.init]
        unknown = sorted(set(overrides) - set(valid))
        if unknown:
            raise ValueError(f"unknown Scenario field(s) {unknown}; valid fields: {valid}")
        if isinstance(overrides.get("limits"), dict):
            overrides["limits"] = _replace_limits(self.limits, overrides["limits"])
        return replace(self, **overrides)

    def summary(self) -> str:
        """A few human-readable lines describing the scenario."""
        t = self.terrain
        w, h = t.extent
        gap = float(np.linalg.norm(self.goal[:2] - self.start[:2]))
        lines = [
            f"scenario {self.name!r}: {w / 1000:.2f} x {h / 1000:.2f} km, terrain {t.min_height:.0f}-"
            f"{t.max_height:.0f} m ({t.source}, cells {t.cell_size[0]:.1f} x {t.cell_size[1]:.1f} m, "
            f"voids filled {100 * t.void_fraction:.2f} %)",
            f"start ({_fmt(self.start)}) m -> goal ({_fmt(self.goal)}) m, {gap / 1000:.2f} km apart horizontally",
            f"weather cells: {len(self.weather)}, spheres: {len(self.spheres)}, no-fly zones: {len(self.no_fly)}",
            f"limits: step {self.limits.step_m:.0f} m, turn {self.limits.max_turn_deg:.0f} deg, climb "
            f"{self.limits.max_climb_deg:.0f} deg, dive {self.limits.max_dive_deg:.0f} deg, clearance "
            f"{self.limits.min_clearance_m:.0f} m, ceiling {self.limits.ceiling_m:.0f} m",
            f"cost weights k1, k2, k3 = {self.weights}",
        ]
        if t.lonlat_bounds is not None:
            b = t.lonlat_bounds
            lines.insert(1, f"lon {b[0]:.4f}..{b[2]:.4f} deg, lat {b[1]:.4f}..{b[3]:.4f} deg")
        return "\n".join(lines)


def _fmt(p: np.ndarray) -> str:
    return ", ".join(f"{v:.0f}" for v in p)


def _validate_weights(weights: Sequence[float]) -> tuple[float, float, float]:
    try:
        w = tuple(float(v) for v in weights)
    except (TypeError, ValueError):
        raise ValueError(f"weights={weights!r} must be three finite numbers (k1, k2, k3)") from None
    if len(w) != 3 or not all(map(math.isfinite, w)):
        raise ValueError(f"weights={tuple(weights)} must be three finite numbers (k1, k2, k3)")
    if min(w) < 0 or abs(sum(w) - 1.0) > 1e-9:
        raise ValueError(f"weights (k1, k2, k3)={w} must each be >= 0 and sum to 1 (sum={sum(w):.6g})")
    return w  # type: ignore[return-value]


def _replace_limits(limits: UAVLimits, changes: dict[str, Any]) -> UAVLimits:
    valid = [f.name for f in dataclass_fields(limits)]
    unknown = sorted(set(changes) - set(valid))
    if unknown:
        raise ValueError(f"unknown UAVLimits field(s) {unknown}; valid fields: {valid}")
    return replace(limits, **changes)
