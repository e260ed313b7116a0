"""What a path's cost measures: the scenario's objective.

- ``"isaa"`` (the default): ISAA eq. 4, ``k1 L + k2 climb + k3 L (W_p + W_q) / 2`` with the scenario's weights
  (metres of weighted distance);
- ``"time"``: the flight time, seconds (the flight model's duration, in the wind);
- ``"energy"``: the energy spent, joules (the airframe's power times the duration);
- ``"mix"``: ``w_isaa c_isaa + w_time V_a t + w_energy E / e_level``, the three in metres: the time at the airspeed
  ``V_a``, the energy over ``e_level``, the energy per metre of level still-air flight (so each term of a level
  still-air leg with k1 = 1 is its length). The weights are >= 0, finite and not all 0.

The cost of a leg is :meth:`Objective.leg_cost`; ``uav_env.world.flight`` gives it, so ``move_cost``,
``path_cost``, ``path_metrics`` and the env's reward (``-cost / scale``, with :meth:`Objective.scale` the cost of one
level still-air leg) all measure it. The planners plan under the ISAA cost today (the wind-aware planners will plan
under any objective).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

KINDS = ("isaa", "time", "energy", "mix")
KIND_CODE = {k: i for i, k in enumerate(KINDS)}  # the kernels' code of each kind


@dataclass(frozen=True)
class Objective:
    """The objective of a scenario: ``kind`` in :data:`KINDS`; for ``"mix"``, ``weights`` = (w_isaa, w_time,
    w_energy)."""

    kind: str = "isaa"
    weights: tuple[float, float, float] = (1.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"Objective.kind={self.kind!r} must be one of {list(KINDS)}")
        try:
            w = tuple(float(v) for v in self.weights)
        except (TypeError, ValueError):
            w = ()
        if len(w) != 3 or not all(math.isfinite(v) and v >= 0 for v in w) or sum(w) <= 0:
            raise ValueError(
                f"Objective.weights={self.weights!r} must be three finite numbers >= 0, not all 0 "
                "(w_isaa, w_time, w_energy)"
            )
        object.__setattr__(self, "weights", w)

    def mix_weights(self) -> tuple[float, float, float]:
        """(w_isaa, w_time, w_energy) of the kind: (1, 0, 0), (0, 1, 0), (0, 0, 1) or the mix's."""
        return {"isaa": (1.0, 0.0, 0.0), "time": (0.0, 1.0, 0.0), "energy": (0.0, 0.0, 1.0)}.get(
            self.kind, self.weights
        )

    def leg_cost(
        self, isaa: np.ndarray, duration: np.ndarray, energy: np.ndarray, airspeed: float, level_j_per_m: float
    ) -> np.ndarray:
        """(N,) cost of legs from their ISAA cost, duration (s) and energy (J)."""
        if self.kind == "isaa":
            return isaa
        if self.kind == "time":
            return duration
        if self.kind == "energy":
            return energy
        a, b, c = self.weights
        return a * isaa + b * airspeed * duration + c * energy / level_j_per_m

    def scale(self, step_m: float, k1: float, airspeed: float, level_j_per_m: float) -> float:
        """The cost of one level still-air leg of ``step_m`` metres: the env's reward unit."""
        isaa = k1 * step_m if k1 > 0 else step_m
        if self.kind == "isaa":
            return isaa
        if self.kind == "time":
            return step_m / airspeed
        if self.kind == "energy":
            return step_m * level_j_per_m
        a, b, c = self.weights
        return a * isaa + b * step_m + c * step_m


def as_objective(value: Any, name: str = "objective") -> Objective | None:
    """``value`` as an Objective: None stays None; a kind's name (``"time"``), an Objective, or a mapping of its
    fields (``{"kind": "mix", "weights": [0.5, 0.5, 0]}``, as a YAML config gives it); anything else is a
    ValueError naming ``name``, the value and what is allowed."""
    if value is None or isinstance(value, Objective):
        return value
    if isinstance(value, str):
        if value not in KINDS:
            raise ValueError(f"{name}={value!r} must be one of {list(KINDS)}, an Objective or a mapping of its fields")
        return Objective(value)
    if isinstance(value, Mapping):
        valid = [f.name for f in fields(Objective)]
        unknown = sorted(set(value) - set(valid))
        if unknown:
            raise ValueError(f"{name}: unknown key(s) {unknown}; valid keys: {valid}")
        return Objective(**dict(value))  # its own checks name a bad kind or weights
    raise ValueError(
        f"{name}={value!r} must be None, one of {list(KINDS)}, an Objective or a mapping of its fields (kind, weights)"
    )
