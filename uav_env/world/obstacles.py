"""Static obstacles: spheres (the fluid-flow paper's obstacles) and no-fly cylinders."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


def _finite_tuple(value: Sequence[float], n: int, what: str) -> tuple[float, ...]:
    t = tuple(float(v) for v in value)
    if len(t) != n or not all(map(math.isfinite, t)):
        raise ValueError(f"{what}={tuple(value)} must be {n} finite numbers in metres")
    return t


@dataclass(frozen=True)
class Sphere:
    """A solid sphere: centre (x, y, z) metres, radius metres."""

    center: tuple[float, float, float]
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _finite_tuple(self.center, 3, "sphere center"))
        if not (math.isfinite(float(self.radius)) and float(self.radius) > 0):
            raise ValueError(f"sphere radius={self.radius} must be > 0 metres")
        object.__setattr__(self, "radius", float(self.radius))

    def surface_distance(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        """Signed distance (metres) to the surface: negative inside; broadcasts."""
        cx, cy, cz = self.center
        d = np.sqrt((np.asarray(x) - cx) ** 2 + (np.asarray(y) - cy) ** 2 + (np.asarray(z) - cz) ** 2)
        return d - self.radius

    def contains(self, x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        """True inside or on the sphere."""
        return self.surface_distance(x, y, z) <= 0.0


@dataclass(frozen=True)
class NoFlyZone:
    """A vertical no-fly cylinder: centre (x, y) metres, radius metres, between floor and top (metres AMSL)."""

    center: tuple[float, float]
    radius: float
    floor: float = -math.inf
    top: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _finite_tuple(self.center, 2, "no-fly center"))
        if not (math.isfinite(float(self.radius)) and float(self.radius) > 0):
            raise ValueError(f"no-fly radius={self.radius} must be > 0 metres")
        if not float(self.floor) < float(self.top):
            raise ValueError(f"no-fly floor={self.floor} must be below top={self.top} metres")
        object.__setattr__(self, "radius", float(self.radius))
        object.__setattr__(self, "floor", float(self.floor))
        object.__setattr__(self, "top", float(self.top))

    def contains(self, x: np.ndarray, y: np.ndarray, z: np.ndarray | None = None) -> np.ndarray:
        """True inside the cylinder; z None tests the horizontal disc only."""
        cx, cy = self.center
        inside = np.hypot(np.asarray(x, dtype=float) - cx, np.asarray(y, dtype=float) - cy) <= self.radius
        if z is None:
            return inside
        z = np.asarray(z, dtype=float)
        return inside & (z >= self.floor) & (z <= self.top)
