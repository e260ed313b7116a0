"""Wind: the air the UAV flies through moves, and a wind field says how.

A wind field is an environmental field (``uav_env.world.fields``) whose effect is a velocity: ``velocity(points, t,
terrain)`` gives the (N, 3) vector the air moves *towards*, east, north, up, in m/s, at (N, 3) points (metres) and
time t (seconds from the mission's start), over the scenario's terrain (some models follow the ground). The
scenario sums the velocities of its wind fields (``Scenario.wind_at``).

Directions at the boundary (configs, CLI, presets) are the meteorologists' "from" directions, in degrees clockwise
from north: a wind *from* 270 deg (a westerly) blows towards the east, +x. :func:`wind_vector` is the one place that
turns a (speed, from-direction) pair into the vector used inside.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from uav_env.world.fields import N_THREAT_COLUMNS, register_field


def check_speed(value: Any, name: str) -> float:
    """A wind speed >= 0 m/s, or a ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
        raise ValueError(f"{name}={value!r} must be a finite speed >= 0 m/s")
    return float(value)


def check_direction(value: Any, name: str) -> float:
    """A direction the wind comes from, in [0, 360) degrees, or a ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value < 360.0:
        raise ValueError(f"{name}={value!r} must be a direction the wind comes from, in [0, 360) degrees")
    return float(value)


def wind_vector(speed_mps: float, from_deg: float) -> np.ndarray:
    """(3,) east, north, up m/s of a horizontal wind of ``speed_mps`` coming *from* ``from_deg`` (clockwise from
    north): from 0 (a northerly) it blows towards the south, from 90 towards the west."""
    a = math.radians(from_deg)
    return np.array([-speed_mps * math.sin(a), -speed_mps * math.cos(a), 0.0])


class WindField:
    """Base of a wind field: ``velocity(points, t, terrain)`` is its effect; it has no threat and no core
    (``threatless``: the threat and feasibility samplers skip it)."""

    kind: ClassVar[str] = ""
    threatless: ClassVar[bool] = True

    def velocity(self, points: np.ndarray, t: float, terrain: Any) -> np.ndarray:
        """(N, 3) m/s east, north, up (towards) at (N, 3) points metres, time t seconds, over ``terrain``."""
        raise NotImplementedError

    def threat(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        return np.zeros(len(np.asarray(points).reshape(-1, 3)))

    def in_core(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        return np.zeros(len(np.asarray(points).reshape(-1, 3)), dtype=bool)

    def rows(self) -> np.ndarray:
        return np.zeros((0, N_THREAT_COLUMNS))


@register_field("uniform-wind")
@dataclass(frozen=True)
class UniformWind(WindField):
    """The same horizontal wind everywhere and always: ``speed_mps`` (>= 0) from ``from_deg`` ([0, 360), clockwise
    from north, as meteorologists give it)."""

    speed_mps: float
    from_deg: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed_mps", check_speed(self.speed_mps, "UniformWind.speed_mps"))
        object.__setattr__(self, "from_deg", check_direction(self.from_deg, "UniformWind.from_deg"))

    def velocity(self, points: np.ndarray, t: float, terrain: Any) -> np.ndarray:
        n = len(np.asarray(points).reshape(-1, 3))
        return np.broadcast_to(wind_vector(self.speed_mps, self.from_deg), (n, 3)).copy()


def _positive(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value) and value > 0


def _agl(points: np.ndarray, terrain: Any) -> np.ndarray:
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    return p[:, 2] - terrain.height_at(p[:, 0], p[:, 1])


PROFILES = ("power", "log")


@register_field("shear-wind")
@dataclass(frozen=True)
class ShearWind(WindField):
    """A horizontal wind from ``from_deg`` whose speed grows with the height h above the terrain below: ``speed_mps``
    at ``reference_height_m`` (10 m, the anemometer height), and

    - ``profile="power"``: V(h) = V_ref (h / h_ref)^exponent (the power law; exponent 1/7 over open terrain);
    - ``profile="log"``: V(h) = V_ref ln(h / z0) / ln(h_ref / z0) (the neutral log law; z0 = ``roughness_m``),

    with h floored at ``min_height_m`` (the wind is that of the floor below it) and capped at ``max_height_m`` (the
    profile holds in the surface layer only; above, the wind is that of the cap)."""

    speed_mps: float
    from_deg: float
    profile: str = "power"
    exponent: float = 1.0 / 7.0
    roughness_m: float = 0.1
    reference_height_m: float = 10.0
    min_height_m: float = 1.0
    max_height_m: float = 1000.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed_mps", check_speed(self.speed_mps, "ShearWind.speed_mps"))
        object.__setattr__(self, "from_deg", check_direction(self.from_deg, "ShearWind.from_deg"))
        if self.profile not in PROFILES:
            raise ValueError(f"ShearWind.profile={self.profile!r} must be one of {list(PROFILES)}")
        for name in ("exponent", "roughness_m", "reference_height_m", "min_height_m", "max_height_m"):
            value = getattr(self, name)
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not (math.isfinite(value) and value > 0)
            ):
                raise ValueError(f"ShearWind.{name}={value!r} must be a finite number > 0")
        if not self.min_height_m < self.max_height_m:
            raise ValueError(
                f"ShearWind.min_height_m={self.min_height_m} must be below max_height_m={self.max_height_m}"
            )
        if self.profile == "log" and not self.roughness_m < min(self.min_height_m, self.reference_height_m):
            raise ValueError(
                f"ShearWind.roughness_m={self.roughness_m} must be below min_height_m={self.min_height_m} and "
                f"reference_height_m={self.reference_height_m} (the log law is 0 at z0)"
            )

    def speed_at(self, height_agl: np.ndarray) -> np.ndarray:
        """(N,) wind speed m/s at heights above the terrain (metres)."""
        h = np.clip(np.asarray(height_agl, dtype=float), self.min_height_m, self.max_height_m)
        if self.profile == "power":
            return self.speed_mps * (h / self.reference_height_m) ** self.exponent
        z0 = self.roughness_m
        return self.speed_mps * np.log(h / z0) / math.log(self.reference_height_m / z0)

    def velocity(self, points: np.ndarray, t: float, terrain: Any) -> np.ndarray:
        unit = wind_vector(1.0, self.from_deg)
        return self.speed_at(_agl(points, terrain))[:, None] * unit[None, :]


@register_field("slope-wind")
@dataclass(frozen=True)
class SlopeWind(WindField):
    """The vertical wind a mean flow makes over sloping terrain: ``w = V . grad(h) exp(-h_agl / decay_m)``.

    At the ground the flow follows the surface (the kinematic boundary condition, w = V . grad h), and the induced
    vertical motion fades with height above it (exponentially, over ``decay_m``; the evanescent regime of linear
    mountain-wave theory). ``speed_mps`` from ``from_deg`` is the mean horizontal flow (give the same as the
    scenario's horizontal wind field; this field adds the vertical part only). The slope is the terrain's, by
    central differences over ``slope_step_m``."""

    speed_mps: float
    from_deg: float
    decay_m: float = 300.0
    slope_step_m: float = 50.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "speed_mps", check_speed(self.speed_mps, "SlopeWind.speed_mps"))
        object.__setattr__(self, "from_deg", check_direction(self.from_deg, "SlopeWind.from_deg"))
        for name in ("decay_m", "slope_step_m"):
            value = getattr(self, name)
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not (math.isfinite(value) and value > 0)
            ):
                raise ValueError(f"SlopeWind.{name}={value!r} must be a finite number of metres > 0")

    def velocity(self, points: np.ndarray, t: float, terrain: Any) -> np.ndarray:
        p = np.asarray(points, dtype=float).reshape(-1, 3)
        x, y, e = p[:, 0], p[:, 1], self.slope_step_m
        gx = (terrain.height_at(x + e, y) - terrain.height_at(x - e, y)) / (2.0 * e)
        gy = (terrain.height_at(x, y + e) - terrain.height_at(x, y - e)) / (2.0 * e)
        v = wind_vector(self.speed_mps, self.from_deg)
        out = np.zeros((len(p), 3))
        out[:, 2] = (v[0] * gx + v[1] * gy) * np.exp(-np.maximum(_agl(p, terrain), 0.0) / self.decay_m)
        return out


WIND_KEYS = ("speed_mps", "from_deg", "profile", "exponent", "roughness_m", "slope", "slope_decay_m")
"""The keys of a wind given as a mapping (:func:`wind_fields`)."""


def wind_fields(spec: Any, name: str = "wind") -> tuple[WindField, ...]:
    """The wind fields of a config value: None (still air), a wind field, a sequence of them, or a mapping of
    :data:`WIND_KEYS`: ``speed_mps`` and ``from_deg`` (required), ``profile`` ("uniform", "power" (default) or
    "log") with its ``exponent`` / ``roughness_m``, and ``slope`` (default True: add the slope-induced vertical
    wind, fading over ``slope_decay_m``, 300 m). ``name`` names the value in errors."""
    if spec is None:
        return ()
    if isinstance(spec, WindField):
        return (spec,)
    if isinstance(spec, dict) or hasattr(spec, "keys"):
        unknown = sorted(set(spec) - set(WIND_KEYS))
        if unknown:
            raise ValueError(f"{name}: unknown key(s) {unknown}; valid keys: {list(WIND_KEYS)}")
        missing = [k for k in ("speed_mps", "from_deg") if k not in spec]
        if missing:
            raise ValueError(f"{name}: missing key(s) {missing} (a wind needs speed_mps and from_deg)")
        speed, frm = spec["speed_mps"], spec["from_deg"]
        profile = spec.get("profile", "power")
        if profile == "uniform":
            out: list[WindField] = [UniformWind(speed, frm)]
        elif profile in PROFILES:
            kw = {k: spec[k] for k in ("exponent", "roughness_m") if k in spec}
            out = [ShearWind(speed, frm, profile=profile, **kw)]
        else:
            raise ValueError(f"{name}: profile={profile!r} must be one of {['uniform', *PROFILES]}")
        if spec.get("slope", True):
            out.append(SlopeWind(speed, frm, decay_m=spec.get("slope_decay_m", 300.0)))
        return tuple(out)
    if isinstance(spec, (list, tuple)) and all(isinstance(f, WindField) for f in spec):
        return tuple(spec)
    raise ValueError(
        f"{name}={spec!r} must be None, a wind field, a sequence of wind fields or a mapping of {list(WIND_KEYS)}"
    )


@dataclass(frozen=True)
class WindDraw:
    """How the scenario generator draws a wind (``GeneratorConfig.wind``): a speed in ``speed_mps`` (low, high) at
    10 m above ground, from a direction uniform in [0, 360), with the ``profile`` and the slope wind of
    :func:`wind_fields`."""

    speed_mps: tuple[float, float] = (0.0, 15.0)
    profile: str = "power"
    slope: bool = True

    def __post_init__(self) -> None:
        lo, hi = (check_speed(v, "WindDraw.speed_mps") for v in self.speed_mps)
        if lo > hi:
            raise ValueError(f"WindDraw.speed_mps={self.speed_mps} must satisfy low <= high")
        if self.profile not in ("uniform", *PROFILES):
            raise ValueError(f"WindDraw.profile={self.profile!r} must be one of {['uniform', *PROFILES]}")
        object.__setattr__(self, "speed_mps", (lo, hi))

    def draw(self, rng: np.random.Generator) -> tuple[WindField, ...]:
        """The wind fields of one draw (two draws from ``rng``: the speed, then the direction)."""
        speed = float(rng.uniform(*self.speed_mps))
        frm = float(rng.uniform(0.0, 360.0))
        return wind_fields({"speed_mps": speed, "from_deg": frm % 360.0, "profile": self.profile, "slope": self.slope})
